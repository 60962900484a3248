"""Stored portraits: a streamed run killed mid-way resumes (or its leftovers of
other inputs are removed), and a wrong path to load says what was expected
(both formats through one loader: test_distributed)."""

from __future__ import annotations

import os
import shutil
import textwrap

import numpy as np
import pytest

import flexcraft
from flexcraft import FlexcraftWarning, ModelError, load_portrait, portrait
from flexcraft.lfs import margins
from killed_run import kill_when_done, partials

# Portrait values are accurate to ~1e-13 relative in ω and normwise per mode in k
# (docs: accuracy); a resumed run may continue a grid line from another point.
RTOL = 1e-12

SWEEPS = {
    "tracked": ("{'hub.mass': np.linspace(700, 900, 12), 'solar_panel[0].drive_angle_deg': np.linspace(0, 90, 25)}",
                {"order": "tracked", "chunk": 7}),
    "frequency": ("{'solar_panel[*].drive_angle_deg': np.linspace(0, 180, 300)}", {"order": "frequency", "chunk": 10}),
}

SCRIPT = """
import sys, time
import numpy as np
import flexcraft
sc = flexcraft.examples.load("geo_comsat")
def slow(done, total):
    time.sleep(0.05)
flexcraft.portrait(sc, {sweeps}, axis="z", out=sys.argv[1], progress=slow, **{options})
"""


def _assert_same(a, b):
    np.testing.assert_allclose(a.omega, b.omega, rtol=RTOL)
    scale = np.max(np.abs(b.k), axis=-1, keepdims=True)
    assert np.all(np.abs(a.k - b.k) <= RTOL * scale)
    np.testing.assert_array_equal(a.dominant, b.dominant)


@pytest.mark.parametrize("kind", sorted(SWEEPS))
def test_a_killed_streamed_run_resumes_and_equals_an_uninterrupted_one(tmp_path, kind):
    sweeps_src, options = SWEEPS[kind]
    out_dir = tmp_path / "out"
    out_dir.mkdir()
    out = out_dir / "p.npz"
    script = tmp_path / "run.py"
    script.write_text(textwrap.dedent(SCRIPT.format(sweeps=sweeps_src, options=options)))
    kill_when_done(script, out, 40)
    assert not out.exists() and len(partials(out_dir)) == 1

    sc = flexcraft.examples.load("geo_comsat")
    sweeps = eval(sweeps_src, {"np": np})
    # The same partial run without one of its arrays (as one of an older
    # flexcraft would be) is refused, not resumed with that array unwritten.
    other_dir = tmp_path / "other"
    shutil.copytree(out_dir, other_dir)
    os.remove(other_dir / partials(other_dir)[0] / "k_margin.npy")
    with pytest.raises(ModelError, match="holds no k_margin.*start afresh"), \
            pytest.warns(FlexcraftWarning, match="resuming an interrupted run"):
        portrait(sc, sweeps, axis="z", out=other_dir / "p.npz", progress=False, **options)
    with pytest.warns(FlexcraftWarning, match="resuming an interrupted run"):
        resumed = portrait(sc, sweeps, axis="z", out=out, progress=False, **options)
    whole = portrait(sc, sweeps, axis="z", progress=False, **options)
    _assert_same(resumed, whole)
    # The points stored before the kill kept their margins (written with their rows).
    for name, values in margins(resumed.omega, resumed.k, 1.0).items():
        np.testing.assert_array_equal(getattr(resumed, name), values, err_msg=name)
    assert sorted(os.listdir(out_dir)) == ["p.npz"]


def test_leftovers_of_other_inputs_are_removed_and_said(tmp_path):
    sc = flexcraft.examples.load("geo_comsat")
    out = tmp_path / "p.npz"
    stale = tmp_path / ".p.npz.0123456789abcdef.partial"
    stale.mkdir()
    (stale / "omega.npy").write_bytes(b"half a run")
    (stale / "owner").write_text("999999999 0")  # no such process
    with pytest.warns(FlexcraftWarning, match="removed .p.npz.0123456789abcdef.partial"):
        p = portrait(sc, {"hub.mass": [900.0, 1000.0]}, axis="z", out=out, progress=False)
    assert p.omega.shape[0] == 2 and sorted(os.listdir(tmp_path)) == ["p.npz"]


def test_a_run_another_live_process_writes_is_refused_and_left_alone(tmp_path):
    sc = flexcraft.examples.load("geo_comsat")
    sweeps = {"hub.mass": [900.0, 1000.0]}
    out = tmp_path / "p.npz"
    with pytest.warns(FlexcraftWarning):  # one leftover of unknown inputs, removed
        bogus = tmp_path / ".p.npz.ffffffffffffffff.partial"
        bogus.mkdir()
        portrait(sc, sweeps, axis="z", out=out, progress=False)
    # The same inputs' folder, named as a run sees it, owned by a live process.
    live = os.getppid()
    names = []

    def spy(done, total):
        names.extend(partials(tmp_path))

    portrait(sc, sweeps, axis="z", out=out, progress=spy, chunk=1)
    assert len(set(names)) == 1
    folder = tmp_path / names[0]
    folder.mkdir()
    (folder / "owner").write_text(f"{live} ")
    with pytest.raises(ModelError, match="being written by another process"):
        portrait(sc, sweeps, axis="z", out=out, progress=False)
    assert folder.is_dir()


def test_a_wrong_path_says_what_was_expected(tmp_path):
    (tmp_path / "folder").mkdir()
    (tmp_path / "notes.npz").write_text("not a zip")
    with pytest.raises(ModelError, match="not a Zarr store"):
        load_portrait(tmp_path / "folder")
    with pytest.raises(ModelError, match="expected an .npz file"):
        load_portrait(tmp_path / "notes.npz")
    with pytest.raises(FileNotFoundError):
        load_portrait(tmp_path / "missing.npz")


def test_leftovers_of_another_output_file_are_not_touched(tmp_path):
    sc = flexcraft.examples.load("geo_comsat")
    other = tmp_path / ".p.npz.x.0123456789abcdef.partial"  # belongs to out="p.npz.x"
    other.mkdir()
    (other / "owner").write_text("999999999 0")
    portrait(sc, {"hub.mass": [900.0, 1000.0]}, axis="z", out=tmp_path / "p.npz", progress=False)
    assert sorted(os.listdir(tmp_path)) == [other.name, "p.npz"]
