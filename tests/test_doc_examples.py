"""The documented example of a beam and an FE-derived modal appendage
(docs/examples/boom_sat.toml with reflector_modes.csv)."""

from __future__ import annotations

import pathlib
import sys

import numpy as np
import pytest
import scipy.linalg

import flexcraft

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "docs" / "examples"
sys.path.insert(0, str(EXAMPLES))
from make_reflector_modes import BOOM, boom_matrices, cantilever_modes  # noqa: E402


def test_the_modes_table_is_what_its_script_writes():
    """The stored table against a recomputation on this machine, at the accuracy
    LAPACK documents for the symmetric-definite problem K x = λ M x (Users' Guide,
    "Error bounds for the generalized symmetric definite eigenproblem"):
    |δλ| ≤ ε‖K‖‖M⁻¹‖, and a cluster's invariant subspace turns by at most
    ε‖K‖‖M⁻¹‖κ(M)^½ over its gap. The table was written on another CPU, whose
    BLAS rounds differently; equal-frequency pairs are compared through their
    basis-free effective-mass matrices Σ p pᵀ."""
    freq, part = cantilever_modes()
    table = flexcraft.read_modes(EXAMPLES / "reflector_modes.csv")
    stored_f, stored_p = np.asarray(table["frequencies_hz"]), np.asarray(table["participation"])
    mass, stiffness = boom_matrices()
    eps = np.finfo(float).eps
    spread = np.linalg.norm(stiffness, 2) * np.linalg.norm(np.linalg.inv(mass), 2)
    lam = (2 * np.pi * freq) ** 2
    # ω = √λ: half of λ's relative error.
    np.testing.assert_array_less(np.abs(stored_f / freq - 1), eps * spread / (2 * lam))
    clusters = np.split(np.arange(freq.size), np.flatnonzero(np.diff(freq) > 1e-6 * freq[1:]) + 1)
    every = np.sort(scipy.linalg.eigvalsh(stiffness, mass))
    for c in clusters:
        others = every[(every < lam[c].min() * (1 - 1e-6)) | (every > lam[c].max() * (1 + 1e-6))]
        gap = np.min(np.abs(others - lam[c].mean()))
        turn = eps * spread * np.sqrt(np.linalg.cond(mass)) / gap
        g, g_stored = part[:, c] @ part[:, c].T, stored_p[:, c] @ stored_p[:, c].T
        assert np.max(np.abs(g_stored - g)) <= 2 * turn * np.max(np.abs(g)), c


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


@pytest.mark.filterwarnings("ignore::flexcraft.errors.ClosedLoopWarning")  # a lead-free relay: flows, not captures
def test_new_elements_flow_through_portrait_classification_and_simulation():
    from flexcraft.control import Relay

    sc = flexcraft.load(EXAMPLES / "boom_sat.toml")
    lengths = np.array([2.0, 3.0, 4.0])
    p = flexcraft.portrait(sc, {"beam[0].length": lengths}, axis="x", order="frequency", progress=False)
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
