"""Margin portraits on disk and on a cluster: ``out=`` streaming (a run killed
mid-way resumes equal to an uninterrupted one, an interrupted one leaves
nothing), save and load (memory-mapped, still refining), and the Dask backend
against the local run."""

from __future__ import annotations

import os
import textwrap

import numpy as np
import pytest

import flexcraft
from craft import geo_yaw_pd
from flexcraft import FlexcraftWarning, ModelError, load_margin_portrait, margin_portrait
from flexcraft._margin_io import ARRAYS
from flexcraft.control import LinearController
from killed_run import done, kill_when_done, partials

WINGS = "solar_panel[0].drive_angle_deg|-solar_panel[1].drive_angle_deg"
GRID = {WINGS: np.linspace(0.0, 180.0, 30), "hub.mass": [2500.0, 3000.0, 3500.0]}
LOOP = {"axis": "z", "sample_time": 0.1, "delay": 0.02}

SCRIPT = """
import sys, time
import numpy as np
import flexcraft
from flexcraft.control import LinearController
sc = flexcraft.examples.load("geo_comsat")
c = LinearController.from_bandwidth(flexcraft.modal_model(sc, axis="z").inertia, 0.05, 0.7, rolloff=(2, 0.5))
def slow(done, total):
    time.sleep(0.05)
flexcraft.margin_portrait(sc, {grid}, c, out=sys.argv[1], progress=slow, chunk=3, **{loop})
"""


@pytest.fixture(scope="module")
def craft():
    return geo_yaw_pd()


@pytest.fixture(scope="module")
def whole(craft):
    sc, c = craft
    return margin_portrait(sc, GRID, c, progress=False, **LOOP)


def assert_same(a, b):
    """Every point is solved on its own from the same inputs: the same values, bit for bit."""
    assert a.dims == b.dims and a.shape == b.shape
    for name in ARRAYS:
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    for p in b.coords:
        np.testing.assert_array_equal(a.coords[p], b.coords[p])


def test_a_killed_streamed_run_resumes_and_equals_an_uninterrupted_one(tmp_path, craft, whole):
    out_dir = tmp_path / "out"
    out_dir.mkdir()
    out = out_dir / "mp.npz"
    script = tmp_path / "run.py"
    grid = "{%r: np.linspace(0.0, 180.0, 30), 'hub.mass': [2500.0, 3000.0, 3500.0]}" % WINGS
    script.write_text(textwrap.dedent(SCRIPT.format(grid=grid, loop=LOOP)))
    kill_when_done(script, out, 30)
    assert not out.exists() and len(partials(out_dir)) == 1
    killed_at = done(out_dir)
    assert 30 <= killed_at < 90

    sc, c = craft
    seen = []
    with pytest.warns(FlexcraftWarning, match=f"resuming an interrupted run of the same inputs at point {killed_at}"):
        resumed = margin_portrait(sc, GRID, c, out=out, chunk=3, progress=lambda d, t: seen.append(d), **LOOP)
    assert seen == [killed_at, *range(killed_at + 3, 91, 3)]  # only the points left were solved
    assert_same(resumed, whole)
    assert isinstance(resumed.phase_margin_deg, np.memmap)
    assert sorted(os.listdir(out_dir)) == ["mp.npz"]


def test_an_interrupted_run_leaves_nothing_and_other_inputs_do_not_resume(tmp_path, craft, whole):
    sc, c = craft
    out = tmp_path / "mp.npz"

    def stop(done, total):
        if done >= 6:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        margin_portrait(sc, GRID, c, out=out, chunk=3, progress=stop, **LOOP)
    assert os.listdir(tmp_path) == []
    # A folder left by a killed run of another controller is not continued: removed, said.
    stale = tmp_path / ".mp.npz.0123456789abcdef.partial"
    stale.mkdir()
    (stale / "owner").write_text("999999999 0")
    with pytest.warns(FlexcraftWarning, match="removed .mp.npz.0123456789abcdef.partial"):
        streamed = margin_portrait(sc, GRID, c, out=out, chunk=7, progress=False, **LOOP)
    assert_same(streamed, whole)
    assert sorted(os.listdir(tmp_path)) == ["mp.npz"]


def test_saved_and_loaded_it_refines_as_before(tmp_path, craft):
    """The file keeps the spacecraft and the loop's options (a LinearController's
    fields, a python-control transfer function), so minima refine again."""
    control = pytest.importorskip("control")
    sc, c = craft
    grid = {WINGS: np.arange(63.0, 124.0, 10.0)}
    for ctl in (LinearController(c.kp, c.kd, rolloff=c.rolloff, notches=[(1.0, 0.1, 0.3)]),
                control.tf(*(np.asarray(x[0][0]) for x in (c.to_control().num, c.to_control().den)))):
        mp = margin_portrait(sc, grid, ctl, progress=False, **LOOP)
        mp.save(tmp_path / "mp.npz")
        back = load_margin_portrait(tmp_path / "mp.npz", mmap=True)
        assert_same(back, mp)
        assert back.minima() == mp.minima() and back.minima()
        assert back.sample_time == mp.sample_time and back.delay == mp.delay
    flexcraft.portrait(sc, {"hub.mass": [900.0]}, axis="z", progress=False).save(tmp_path / "p.npz")
    with pytest.raises(ModelError, match="load_portrait"):
        load_margin_portrait(tmp_path / "p.npz")
    (tmp_path / "notes.npz").write_text("not a zip")
    with pytest.raises(ModelError, match="expected an .npz file"):
        load_margin_portrait(tmp_path / "notes.npz")
    with pytest.raises(FileNotFoundError):
        load_margin_portrait(tmp_path / "none.npz")
    with pytest.raises(ModelError, match="load_margin_portrait"):
        flexcraft.load_portrait(tmp_path / "mp.npz")


# -- Dask ----------------------------------------------------------------------------


@pytest.fixture(scope="module")
def client():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as c:
        yield c


@pytest.mark.parametrize("chunks", [None, 7, {WINGS: 4}, [-1, 1]])
def test_the_dask_backend_equals_the_local_run(client, craft, whole, chunks):
    sc, c = craft
    seen = []
    mp = margin_portrait(sc, GRID, c, backend="dask", client=client, chunks=chunks,
                         progress=lambda done, total: seen.append((done, total)), **LOOP)
    assert_same(mp, whole)
    assert seen[-1] == (90, 90)


def test_the_dask_backend_streams_and_lists_points(client, craft, whole, tmp_path):
    sc, c = craft
    out = tmp_path / "mp.npz"
    mp = margin_portrait(sc, GRID, c, backend="dask", client=client, chunks=10, out=out, progress=False, **LOOP)
    assert_same(mp, whole)
    assert isinstance(mp.stable, np.memmap) and sorted(os.listdir(tmp_path)) == ["mp.npz"]
    points = [{WINGS: float(a), "hub.mass": 3000.0} for a in GRID[WINGS]]
    listed = margin_portrait(sc, points, c, backend="dask", client=client, chunks=8, progress=False, **LOOP)
    np.testing.assert_array_equal(listed.phase_margin_deg, whole.phase_margin_deg[:, 1])
    np.testing.assert_array_equal(listed.mode_cl_damping, whole.mode_cl_damping[:, 1])


def test_a_worker_failure_is_the_local_error_at_the_same_grid_point(client, craft):
    sc, c = craft
    grid = {"hub.mass": [2500.0, 3000.0, -1.0, 3500.0], WINGS: [0.0, 45.0, 90.0]}
    with pytest.raises(ModelError) as local:
        margin_portrait(sc, grid, c, progress=False, chunk=2, **LOOP)
    with pytest.raises(ModelError) as remote:
        margin_portrait(sc, grid, c, backend="dask", client=client, chunks=[1, -1], progress=False, **LOOP)
    assert local.value.grid_index == remote.value.grid_index == 6
    assert local.value.point == remote.value.point == {"hub.mass": -1.0, WINGS: 0.0}


def test_backend_options(craft):
    sc, c = craft
    with pytest.raises(ModelError, match="backend='dask' only"):
        margin_portrait(sc, GRID, c, chunks=4, progress=False, **LOOP)
    with pytest.raises(ModelError, match="'local' or 'dask'"):
        margin_portrait(sc, GRID, c, backend="ray", progress=False, **LOOP)
    with pytest.raises(ModelError, match="npz"):
        margin_portrait(sc, GRID, c, out="mp.zarr", progress=False, **LOOP)
