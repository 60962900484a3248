"""The documented example of a beam and an FE-derived modal appendage
(docs/examples/boom_sat.toml with reflector_modes.csv)."""

from __future__ import annotations

import pathlib
import sys

import numpy as np
import pytest

import flexcraft

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "docs" / "examples"
sys.path.insert(0, str(EXAMPLES))
from make_reflector_modes import BOOM, cantilever_modes  # noqa: E402


def test_the_modes_table_is_what_its_script_writes():
    freq, part = cantilever_modes()
    table = flexcraft.read_modes(EXAMPLES / "reflector_modes.csv")
    np.testing.assert_allclose(table["frequencies_hz"], freq, rtol=1e-14)
    np.testing.assert_allclose(np.asarray(table["participation"]), part, rtol=1e-12, atol=1e-12)


def test_fe_appendage_reproduces_the_explicit_beam_it_came_from():
    sc = flexcraft.load(EXAMPLES / "boom_sat.toml")
    doc = sc.to_dict()
    beam = {**BOOM, "name": "reflector", "root": [0.0, 0.0, 0.9]}
    explicit = {k: v for k, v in doc.items() if k != "modal_appendage"}
    explicit["beam"] = [*doc["beam"], beam]
    ref = flexcraft.Spacecraft.from_dict(explicit)
    for axis in "xyz":
        a, b = flexcraft.modal_model(sc, axis), flexcraft.modal_model(ref, axis)
        assert a.inertia == pytest.approx(b.inertia, rel=1e-12)
        # Six kept modes of the reflector: the low modes agree, the truncated
        # high ones only bound the error (residual mass stays on the hub).
        sig = b.k > 1e-3
        lows = b.omega[sig][:3]
        for w in lows:
            assert np.min(np.abs(a.omega / w - 1)) < 1e-5
        assert a.k.sum() == pytest.approx(b.k.sum(), rel=2e-2)
