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


def test_new_elements_flow_through_portrait_classification_and_simulation():
    from flexcraft.control import Relay

    sc = flexcraft.load(EXAMPLES / "boom_sat.toml")
    lengths = np.array([2.0, 3.0, 4.0])
    p = flexcraft.portrait(sc, {"beam[0].length": lengths}, axis="x", progress=False)
    for i, length in enumerate(lengths):
        one = flexcraft.modal_model(sc.with_values({"beam[0].length": float(length)}), "x")
        np.testing.assert_allclose(p.omega[i], one.omega, rtol=1e-10)
        np.testing.assert_allclose(p.k[i], one.k, rtol=1e-8, atol=1e-14)
    freq = flexcraft.portrait(sc, {"modal_appendage[0].frequencies_hz[0]": [0.6, 0.835]}, axis="x",
                              progress=False)
    assert freq.omega[0, 0] < freq.omega[1, 0]

    m = flexcraft.modal_model(sc, "x")
    report = flexcraft.classify(m)
    assert report.omega.shape == m.omega.shape and report.dominant is not None
    sim = flexcraft.simulate(m, Relay(0.5, 1e-3, hysteresis=2e-4), t_end=20.0, x0=(2e-3, 0.0))
    assert sim.switch_times.size > 0 and np.all(np.isfinite(sim.alpha))
