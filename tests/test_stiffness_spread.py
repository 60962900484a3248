"""Soft modes next to elements 1e12 … 1e100 times stiffer (docs/robustness.md,
"Spreads beyond Rayleigh–Ritz").

References, independent of both routes:

- mpmath from the *parameters* (not from float matrices) of a hub with hinged
  point panels, with enough digits for the spread (60 + log10 of it);
- the same craft with the stiff panels welded on (their hinge coordinates
  removed), which the soft modes must approach as the stiffness grows;
- for the reported craft, the other route and the limit of a stiffening link.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import flexcraft
from craft import hinged_panel, hub, mixed
from mp_reference import mp_point_craft
from flexcraft import Spacecraft
from flexcraft.errors import ConditioningError

SOLVERS = ("dense", "structured")
POINT = [[0.0] * 3 for _ in range(3)]
SPREADS = (1e12, 1e16, 1e20, 1e40, 1e100)


def panels_doc(stiffnesses, translation="free"):
    """Point panels around a hub with products of inertia, hinge axes tilted so
    every mode reaches every axis; panel i has stiffness ``stiffnesses[i]``."""
    panels = []
    n = len(stiffnesses)
    for i, c in enumerate(stiffnesses):
        a = 2 * np.pi * i / n + 0.3
        u = [np.cos(a), np.sin(a), 0.15 * (i - 1)]
        panels.append(hinged_panel(hinge=u, hinge_axis=[-np.sin(a), np.cos(a), 0.4 + 0.1 * i],
                                   arm=[0.8 * u[0], 0.8 * u[1], 0.1], mass=5.0 + 3.0 * i, inertia=POINT,
                                   stiffness=c))
    return {
        "spacecraft": {"translation": translation},
        "hub": hub(mass=300.0, inertia=((200.0, 5.0, -3.0), (5.0, 180.0, 2.0), (-3.0, 2.0, 150.0))),
        "hinged_panel": panels,
    }


@pytest.mark.parametrize("translation", ["free", "locked"])
@pytest.mark.parametrize("spread", SPREADS)
def test_soft_and_stiff_panels_match_the_parameters_to_full_precision(spread, translation):
    # Two soft hinges (c = 1, 2.5) and two stiff ones (spread, 1.7 spread).
    # Measured, both routes, every spread: ω within 4e-16, k within 2e-15 of the
    # largest, J within 3e-16.
    doc = panels_doc([1.0, 2.5, spread, 1.7 * spread], translation)
    omega, k, j = mp_point_craft(doc)
    sc = Spacecraft.from_dict(doc)
    for solver in SOLVERS:
        for i, axis in enumerate("xyz"):
            m = flexcraft.modal_model(sc, axis, solver=solver)
            assert np.all(np.isfinite(m.omega)) and np.all(m.omega > 0)
            np.testing.assert_allclose(m.omega, omega, rtol=1e-14)
            np.testing.assert_allclose(m.k, k[i], rtol=0, atol=1e-14 * k.max())
            assert m.inertia == pytest.approx(j[i], rel=1e-14)


@pytest.mark.parametrize("stiffnesses", [[0.01, 1e6, 1e20], [1.0, 1e6, 1e100], [1.0, 1e8, 1e100]])
def test_a_mode_between_the_soft_and_the_stiff_end_keeps_full_precision(stiffnesses):
    # The middle mode (ω² 1e6 … 1e8 above the softest) comes from the reciprocal
    # problem, where it is K-orthogonal to the softest only to ~ε: 1e-12 in its k
    # before the M*-Gram–Schmidt, and 5e-11 in ω before its Rayleigh quotient.
    doc = panels_doc(stiffnesses)
    omega, k, _ = mp_point_craft(doc)
    sc = Spacecraft.from_dict(doc)
    for solver in SOLVERS:
        for i, axis in enumerate("xyz"):
            m = flexcraft.modal_model(sc, axis, solver=solver)
            np.testing.assert_allclose(m.omega, omega, rtol=1e-14)
            np.testing.assert_allclose(m.k, k[i], rtol=0, atol=1e-14 * k.max())


@pytest.mark.parametrize("spread", SPREADS)
def test_the_soft_modes_approach_those_with_the_stiff_panels_welded_on(spread):
    doc = panels_doc([1.0, 2.5, spread, 1.7 * spread])
    omega, k, _ = mp_point_craft(doc, welded=(2, 3))
    sc = Spacecraft.from_dict(doc)
    # The stiff hinges' finite stiffness moves the soft modes by O(1/spread)
    # (measured 7e-15 at 1e12).
    rtol = 1e-14 + 100 / spread
    for solver in SOLVERS:
        for i, axis in enumerate("xyz"):
            m = flexcraft.modal_model(sc, axis, solver=solver)
            np.testing.assert_allclose(m.omega[:2], omega, rtol=rtol)
            np.testing.assert_allclose(m.k[:2], k[i], rtol=0, atol=rtol * k.max())


def _reported_craft():
    doc = mixed()
    doc["platform"][0]["bending"] = 2.1256172587704526e108
    return doc


def test_the_reported_craft_agrees_on_both_routes_with_no_zero_frequency_and_no_nan():
    # Found by hypothesis: the dense route returned ω = 0 for the three softest
    # modes and classify then divided k by ω² = 0. The platform's torsion,
    # 3000 next to a bending of 2e108, is a mode (15.4 rad/s), not a mechanism.
    sc = Spacecraft.from_dict(_reported_craft())
    for axis in "xyz":
        dense, structured = (flexcraft.modal_model(sc, axis, solver=s) for s in SOLVERS)
        for m in (dense, structured):
            assert np.all(np.isfinite(m.omega)) and np.all(m.omega > 0)
            assert np.all(np.isfinite(m.k)) and np.all(m.k >= 0)
        np.testing.assert_allclose(dense.omega, structured.omega, rtol=1e-12)
        np.testing.assert_allclose(dense.k, structured.k, rtol=0, atol=1e-12 * structured.k.max())
        np.testing.assert_allclose(dense.mechanism_k, structured.mechanism_k, rtol=1e-12)
        c = flexcraft.classify(dense)
        for field in dataclasses.fields(c):
            value = getattr(c, field.name)
            if isinstance(value, np.ndarray) and value.dtype.kind == "f":
                assert not np.any(np.isnan(value)), field.name


def test_the_reported_craft_is_the_limit_of_a_stiffening_link():
    # Reference where Rayleigh–Ritz resolves everything: bending 1e15 and 1e16
    # (ω² spread ~1e16), extrapolated in 1/b.
    def at(b):
        doc = mixed()
        doc["platform"][0]["bending"] = b
        return Spacecraft.from_dict(doc)

    n_soft = 10  # the panels' nine and the link's torsion; its four bending modes are far above
    for axis in "xyz":
        lo, hi = (flexcraft.modal_model(at(b), axis, solver="dense") for b in (1e15, 1e16))
        assert len(lo.mechanism_k) == len(hi.mechanism_k) == 0
        omega = hi.omega[:n_soft] + (hi.omega[:n_soft] - lo.omega[:n_soft]) / 9
        k = hi.k[:n_soft] + (hi.k[:n_soft] - lo.k[:n_soft]) / 9
        for solver in SOLVERS:
            m = flexcraft.modal_model(Spacecraft.from_dict(_reported_craft()), axis, solver=solver)
            assert len(m.mechanism_k) == 0
            np.testing.assert_allclose(m.omega[:n_soft], omega, rtol=1e-12)
            np.testing.assert_allclose(m.k[:n_soft], k, rtol=0, atol=1e-12 * k.max())


def _stiff_link(b):
    doc = mixed()
    doc["platform"][0].update(bending=b, torsion=b)  # the whole link stiffens
    return Spacecraft.from_dict(doc)


@pytest.mark.parametrize("b", SPREADS)
def test_a_stiffening_platform_link_converges_to_the_rigid_limit_on_both_routes(b):
    # The craft that breaks the refinement: a platform whose link couples five
    # coordinates (ω² spread ≈ 2b). Before, on this craft's Rust twin, the dense
    # route was off by 4e-12 in ω at b = 1e20, 7e-9 at 1e24, 1e-2 at 1e30, 4e3
    # at 1e40, and returned ω = 0 from 1e100 on (the point panels above, one
    # coordinate each, never went wrong). Reference: the dense
    # route at b = 1e15 and 1e16 (spread 2e16, where Rayleigh–Ritz resolves
    # everything), extrapolated in 1/b; the link's finite stiffness moves the
    # panel modes by up to ~700/b (measured at 1e12).
    n_soft = 9  # the panels' modes; the platform's five are far above
    rtol = 1e-13 + 2000 / b
    for axis in "xyz":
        lo, hi = (flexcraft.modal_model(_stiff_link(x), axis, solver="dense") for x in (1e15, 1e16))
        omega = hi.omega[:n_soft] + (hi.omega[:n_soft] - lo.omega[:n_soft]) / 9
        k = hi.k[:n_soft] + (hi.k[:n_soft] - lo.k[:n_soft]) / 9
        for solver in SOLVERS:
            m = flexcraft.modal_model(_stiff_link(b), axis, solver=solver)
            assert np.all(np.isfinite(m.omega)) and np.all(m.omega > 0)
            np.testing.assert_allclose(m.omega[:n_soft], omega, rtol=rtol)
            np.testing.assert_allclose(m.k[:n_soft], k, rtol=0, atol=rtol * k.max())


def test_a_mode_neither_end_resolves_is_a_conditioning_error_on_the_dense_route():
    # Stiffnesses 1, 1e50, 1e100: the middle mode is 1e50 from either end, past
    # the 1e18 each formulation resolves. The structured route solves each
    # element's frequencies on its own and gets all three.
    doc = panels_doc([1.0, 1e50, 1e100])
    with pytest.raises(ConditioningError, match="structured"):
        flexcraft.modal_model(Spacecraft.from_dict(doc), "z", solver="dense")
    omega, k, _ = mp_point_craft(doc)
    m = flexcraft.modal_model(Spacecraft.from_dict(doc), "z", solver="structured")
    np.testing.assert_allclose(m.omega, omega, rtol=1e-14)
    np.testing.assert_allclose(m.k, k[2], rtol=0, atol=1e-14 * k.max())
    # solver="auto" picks the dense route for so small a craft, and falls back
    # to the structured one when the dense route cannot resolve it.
    auto = flexcraft.modal_model(Spacecraft.from_dict(doc), "z")
    np.testing.assert_array_equal(auto.omega, m.omega)
    np.testing.assert_array_equal(auto.k, m.k)


@pytest.mark.parametrize("name", flexcraft.examples.names())
def test_no_bundled_example_comes_near_the_flexibility_route(name):
    # The dense route solves the reciprocal problem only when the refined ω²
    # spread over more than 1e18; the examples stay below 1e12.
    m = flexcraft.modal_model(flexcraft.examples.load(name), None, solver="dense")
    assert m.omega[-1] ** 2 / m.omega[0] ** 2 < 1e12


@pytest.mark.parametrize("bending", [1e9, 1e11, 1e13])
def test_an_element_stiff_in_bending_and_soft_in_torsion_agrees_on_both_routes(bending):
    # The spread inside one element: the structured route solves each element's
    # constrained modes on its own, and left the soft ones unrefined (6e-10 in ω
    # at 1e9, 4e-6 at 1e13, against the dense route); now refined as the dense
    # route refines the craft's.
    doc = mixed()
    doc["platform"][0]["bending"] = bending
    sc = Spacecraft.from_dict(doc)
    for axis in "xyz":
        d = flexcraft.modal_model(sc, axis, solver="dense")
        s = flexcraft.modal_model(sc, axis, solver="structured")
        np.testing.assert_allclose(s.omega, d.omega, rtol=1e-12)
        np.testing.assert_allclose(s.k, d.k, rtol=0, atol=1e-12 * d.k.max())
