"""The dense route solves consecutive points in groups, one per SIMD lane: a
point's results must not depend on its group (chunk boundaries, threads) nor
on the kernels the CPU runs (AVX2 or portable), bit for bit."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

import flexcraft
from flexcraft import portrait

FIELDS = ("omega", "k", "alpha_c", "lfs", "dominant", "mac")

# Written to a file by a subprocess with other kernels, read back here.
SCRIPT = """
import sys
import numpy as np
import flexcraft
sc = flexcraft.examples.load("geo_comsat")
p = flexcraft.portrait(sc, {{"solar_panel[*].drive_angle_deg": np.linspace(0.0, 180.0, 31)}},
                       axis=None, order={order!r}, solver="dense", threads=1, progress=False)
np.savez(sys.argv[1], **{{name: getattr(p, name) for name in {fields!r} if getattr(p, name) is not None}})
"""


def _run(order, **kw):
    sc = flexcraft.examples.load("geo_comsat")
    return portrait(sc, {"solar_panel[*].drive_angle_deg": np.linspace(0.0, 180.0, 31)}, axis=None,
                    order=order, solver="dense", progress=False, **kw)


def _fields(p):
    """The result arrays of `p` (no MAC in frequency order)."""
    return {name: getattr(p, name) for name in FIELDS if getattr(p, name) is not None}


def _assert_identical(a, b):
    assert a.keys() == b.keys()
    for name in a:
        x, y = np.asarray(a[name]), np.asarray(b[name])
        if x.dtype.kind == "f":
            x, y = x.view(np.uint64), y.view(np.uint64)  # NaN MACs compare equal as bits
        np.testing.assert_array_equal(x, y, err_msg=name)


@pytest.mark.parametrize("order", ["frequency", "tracked"])
def test_points_are_bit_identical_whatever_their_group(order):
    # 31 points: one chunk (groups of four, the last three alone), chunks of
    # one (every point alone), of five (partial groups everywhere), two threads.
    runs = [_run(order, threads=t, chunk=c) for t, c in ((1, None), (1, 1), (1, 5), (2, 3))]
    for other in runs[1:]:
        _assert_identical(_fields(runs[0]), _fields(other))


@pytest.mark.parametrize("order", ["frequency", "tracked"])
def test_portable_and_vector_kernels_give_the_same_bits(order, tmp_path):
    out = tmp_path / "portable.npz"
    env = dict(os.environ, FLEXCRAFT_KERNELS="portable")
    script = SCRIPT.format(order=order, fields=FIELDS)
    subprocess.run([sys.executable, "-c", script, str(out)], check=True, env=env)
    here = _run(order, threads=1)
    _assert_identical(_fields(here), dict(np.load(out)))
