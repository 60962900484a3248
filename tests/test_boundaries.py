"""Boundaries located beyond the grid: closed forms, a finer grid, classify's verdicts."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq

import flexcraft
from flexcraft import boundaries, classify, modal_model, portrait
from flexcraft.errors import ModelError
from flexcraft.lfs import K_THRESHOLD

ANGLE = "solar_panel[0].drive_angle_deg|-solar_panel[1].drive_angle_deg"
LENGTH = "solar_panel[*].lengths[1]"
STIFFNESS = "hinged_panel[0].stiffness"
INERTIA = "hinged_panel[0].inertia[2][2]"


def pinned(j0=100.0, mass=50.0, hinge=1.0, arm=2.0, ip=10.0, stiffness=300.0):
    """One hinged panel (axis z) on a hub pinned at its CoM: θz and β alone couple."""
    return flexcraft.Spacecraft.from_dict({
        "spacecraft": {"name": "pinned", "translation": "locked"},
        "hub": {"mass": 500.0, "inertia": [[j0, 0, 0], [0, j0, 0], [0, 0, j0]]},
        "hinged_panel": [{"hinge": [hinge, 0.0, 0.0], "hinge_axis": [0.0, 0.0, 1.0], "arm": [arm, 0.0, 0.0],
                          "mass": mass, "inertia": [[ip, 0, 0], [0, ip, 0], [0, 0, ip]], "stiffness": stiffness}],
    })


def closed_form(j0=100.0, mass=50.0, hinge=1.0, arm=2.0, ip=10.0):
    """M = [[J, δ], [δ, μ]] over (θz, β), K = diag(0, κ): k = δ²/(Jμ − δ²), ω² = κJ/(Jμ − δ²);
    the frequency condition 2k ≥ ω² holds up to κ* = 2δ²/J."""
    r = hinge + arm
    big_j, delta, mu = j0 + mass * r * r + ip, mass * r * arm + ip, mass * arm * arm + ip
    k = delta**2 / (big_j * mu - delta**2)
    return k, 2.0 * delta**2 / big_j


def test_closed_form_craft_matches_its_modal_model():
    k, kappa_star = closed_form()
    m = modal_model(pinned(stiffness=kappa_star), "z")
    assert m.k[0] == pytest.approx(k, rel=1e-12)
    assert m.omega[0] ** 2 == pytest.approx(2 * k, rel=1e-12)  # on the boundary: ω² = 2k


def test_1d_boundary_is_the_closed_form_to_the_tolerance():
    k, kappa_star = closed_form()
    assert k > K_THRESHOLD  # the k condition holds: the frequency condition makes the boundary
    values = np.linspace(100.0, 900.0, 9)
    p = portrait(pinned(), {STIFFNESS: values}, axis="z", progress=False)
    b = p.boundary("lfs")
    assert b.shape == (1,)
    assert abs(b[0] - kappa_star) <= 1e-9 * np.ptp(values)
    # Tighter asked, tighter given (the grid's own spacing is 100).
    assert abs(p.boundary("lfs", tol=1e-12)[0] - kappa_star) <= 1e-11 * np.ptp(values)


def test_2d_boundary_curve_lies_on_the_closed_form():
    stiffness, inertia = np.linspace(150.0, 700.0, 12), np.linspace(2.0, 18.0, 8)
    p = portrait(pinned(), {INERTIA: inertia, STIFFNESS: stiffness}, axis="z", progress=False)
    curves = p.boundary("lfs")
    # One crossing per inertia row, and some on stiffness columns.
    rows = np.isclose(curves[0][:, :1], inertia, rtol=0, atol=1e-12).any(axis=1)
    assert len(curves) == 1 and rows.sum() == len(inertia) and (~rows).sum() > 0
    for ip, kappa in curves[0]:
        on_row = np.isclose(ip, inertia, rtol=0, atol=1e-12).any()
        if on_row:  # refined along the stiffness: κ = κ*(I)
            assert abs(kappa - closed_form(ip=ip)[1]) <= 1e-9 * np.ptp(stiffness)
        else:  # refined along the inertia: I solves κ*(I) = κ
            exact = brentq(lambda i: closed_form(ip=i)[1] - kappa, inertia[0], inertia[-1], xtol=1e-14)
            assert abs(ip - exact) <= 1e-9 * np.ptp(inertia)
    # The refined curve is not the grid's linear interpolation: that one is off by far more than tol.
    lin = [np.interp(0.0, -p.lfs_margin[i], stiffness) for i in range(len(inertia))]
    exact_row = [closed_form(ip=i)[1] for i in inertia]
    assert np.max(np.abs(np.subtract(lin, exact_row))) > 1e-4 * np.ptp(stiffness)


def test_margins_are_stored_and_agree_with_classify():
    values = np.linspace(100.0, 900.0, 9)
    p = portrait(pinned(), {STIFFNESS: values}, axis="z", progress=False)
    for i, kappa in enumerate(values):
        c = classify(modal_model(pinned(stiffness=kappa), "z"))
        np.testing.assert_allclose(p.k_margin[i], c.k_margin, rtol=1e-10)
        np.testing.assert_allclose(p.frequency_margin[i], c.frequency_margin, rtol=1e-10, atol=1e-10)
        np.testing.assert_allclose(p.significance_margin[i], c.significance_margin, rtol=1e-10, atol=1e-12)
        assert (p.lfs_margin[i] >= 0) == c.is_lfs == (c.lfs_margin >= 0)


def test_margins_are_saved_and_loaded(tmp_path):
    p = portrait(pinned(), {STIFFNESS: np.linspace(100.0, 900.0, 5)}, axis=None, progress=False,
                 out=tmp_path / "p.npz")
    q = flexcraft.load_portrait(tmp_path / "p.npz")
    assert q.lfs_margin.shape == (5, 3) and q.significance_margin.shape == (5, 1, 3)
    np.testing.assert_array_equal(q.lfs_margin, p.lfs_margin)
    np.testing.assert_array_equal(np.asarray(q.frequency_margin), np.asarray(p.frequency_margin))
    assert q.boundary("lfs", control_axis="z") == pytest.approx(p.boundary("lfs", control_axis="z"), abs=1e-6)


def test_refine_locates_at_the_portrait_and_figures_use_it():
    p = portrait(pinned(), {STIFFNESS: np.linspace(100.0, 900.0, 9)}, axis="z", progress=False,
                 refine=("lfs", "significance", "minima"), tol=1e-10)
    b = p.refined[("boundary", "lfs", None, None, 1e-10)]
    assert b[0] == pytest.approx(closed_form()[1], abs=1e-8)
    assert p.boundary("lfs", tol=1e-10) is b
    # One mode: its significance boundary is the craft's.
    np.testing.assert_array_equal(p.refined[("boundary", "significance", 0, None, 1e-10)], b)
    from flexcraft import plot

    ax = plot.portrait_lines(p, "k")
    marks = [ln for ln in ax.get_lines() if ln.get_label() == "LFS boundary"]
    assert len(marks) == 1 and marks[0].get_xdata()[0] == pytest.approx(b[0])


def test_refinement_of_the_map_equals_a_ten_times_finer_grid():
    """Every crossing on the coarse grid's lines lies in the fine grid's bracket of it, and
    the fine grid finds no crossing on those lines that refinement misses."""
    sc = flexcraft.examples.load("geo_comsat")
    lengths, angles = np.linspace(6.0, 9.0, 4), np.linspace(20.0, 50.0, 4)
    coarse = portrait(sc, {LENGTH: lengths, ANGLE: angles}, axis="z", progress=False)
    curves = coarse.boundary("lfs")
    points = np.concatenate(curves)
    fine_a, fine_l = np.linspace(20.0, 50.0, 31), np.linspace(6.0, 9.0, 31)
    rows = portrait(sc, {LENGTH: lengths, ANGLE: fine_a}, axis="z", progress=False).lfs_margin
    cols = portrait(sc, {LENGTH: fine_l, ANGLE: angles}, axis="z", progress=False).lfs_margin
    found = 0
    for line, (along, fixed, values, s) in enumerate(
            [(1, lengths, fine_a, rows)] + [(0, angles, fine_l, cols.T)]):
        for j, v in enumerate(fixed):
            sign = s[j] >= 0
            brackets = np.flatnonzero(sign[1:] != sign[:-1])
            on = points[np.isclose(points[:, 1 - along], v, rtol=0, atol=1e-9)][:, along]
            assert len(on) == len(brackets)
            for x, i in zip(np.sort(on), brackets):
                assert values[i] <= x <= values[i + 1]
            found += len(on)
    assert found == len(points) > 0


@settings(max_examples=15, deadline=None)
@given(mass=st.floats(20.0, 120.0), arm=st.floats(1.0, 3.0), ip=st.floats(1.0, 40.0), j0=st.floats(50.0, 400.0))
def test_margin_changes_sign_exactly_where_classify_changes_its_verdict(mass, arm, ip, j0):
    _, kappa_star = closed_form(j0=j0, mass=mass, arm=arm, ip=ip)
    values = np.linspace(kappa_star / 3.0, 3.0 * kappa_star, 7)
    craft = pinned(j0=j0, mass=mass, arm=arm, ip=ip)
    p = portrait(craft, {STIFFNESS: values}, axis="z", progress=False)
    tol = 1e-9
    found = p.boundary("lfs", tol=tol)
    verdicts = [classify(modal_model(pinned(j0=j0, mass=mass, arm=arm, ip=ip, stiffness=v), "z")).is_lfs
                for v in values]
    assert [bool(s >= 0) for s in p.lfs_margin] == verdicts
    changes = int(np.sum(np.diff(verdicts) != 0))
    assert len(found) == changes
    step = 3 * tol * np.ptp(values)
    for b in found:
        below = classify(modal_model(pinned(j0=j0, mass=mass, arm=arm, ip=ip, stiffness=b - step), "z"))
        above = classify(modal_model(pinned(j0=j0, mass=mass, arm=arm, ip=ip, stiffness=b + step), "z"))
        assert below.is_lfs != above.is_lfs


def test_mode_boundaries_of_geo_comsat():
    sc = flexcraft.examples.load("geo_comsat")
    angles = np.linspace(0.0, 180.0, 19)
    for order in ("tracked", "frequency"):
        p = portrait(sc, {ANGLE: angles}, axis="z", order=order, progress=False)
        lfs = p.boundary("lfs")
        # The craft is an LFS through its second mode alone: the two boundaries coincide.
        significant = [m for m in range(p.n_modes) if (p.significance_margin[:, m] >= 0).any()]
        assert len(lfs) == 2 and significant == [1]
        np.testing.assert_allclose(p.boundary("significance", mode=1), lfs, atol=1e-6)
        d = p.boundary("dominant", mode=1)
        assert len(d) == int(np.sum(np.diff(p.dominant == 1) != 0)) > 0
        for x in d:  # the dominance field changes sign there: dominant mode changes
            q = portrait(sc, {ANGLE: [x - 1e-6, x + 1e-6]}, axis="z", progress=False)
            assert (q.dominant[0] == 1) != (q.dominant[1] == 1)


def test_n_d_boundary_is_crossings_on_edges():
    values, inertia, j0 = np.linspace(100.0, 900.0, 5), np.linspace(5.0, 15.0, 3), [100.0, 120.0]
    p = portrait(pinned(), {"hub.inertia[2][2]": j0, INERTIA: inertia, STIFFNESS: values}, axis="z", progress=False)
    pts = p.boundary("lfs")
    assert pts.shape[1] == 3 and len(pts) >= len(j0) * len(inertia)
    for j, ip, kappa in pts:
        if np.isclose(j, j0).any() and np.isclose(ip, inertia).any():
            assert abs(kappa - closed_form(j0=j, ip=ip)[1]) <= 1e-9 * np.ptp(values)


def test_bad_requests_are_model_errors():
    p = portrait(pinned(), {STIFFNESS: np.linspace(100.0, 900.0, 5)}, axis="z", progress=False)
    with pytest.raises(ModelError, match="mode"):
        p.boundary("significance")
    with pytest.raises(ModelError, match="quantity"):
        p.boundary("stable")
    with pytest.raises(ModelError, match="tol"):
        p.boundary("lfs", tol=0.0)
    with pytest.raises(ModelError, match="refine"):
        portrait(pinned(), {STIFFNESS: [1.0, 2.0]}, refine="everything", progress=False)
    pts = portrait(pinned(), [{STIFFNESS: 100.0}, {STIFFNESS: 200.0}], progress=False)
    with pytest.raises(ModelError, match="product grid"):
        pts.boundary()
    with pytest.raises(ModelError, match="strictly increasing"):
        boundaries.locate([np.array([0.0, 2.0, 1.0])], boundaries.Field("x", np.array([-1.0, 1.0, 2.0]), None))


def _two_hinges(c2, *, coupled):
    """Locked hub, two point-mass hinged panels: about x and z (uncoupled), or both about z."""
    first = {"hinge": [0.0, 1.0, 0.0], "hinge_axis": [1.0, 0.0, 0.0], "arm": [0.0, 1.0, 0.0], "mass": 3.0,
             "inertia": np.zeros((3, 3)).tolist(), "stiffness": 100.0}
    if coupled:
        first.update(hinge=[-1.0, 0.0, 0.0], hinge_axis=[0.0, 0.0, 1.0], arm=[-1.0, 0.0, 0.0])
    second = {"hinge": [1.0, 0.0, 0.0], "hinge_axis": [0.0, 0.0, 1.0], "arm": [1.0, 0.0, 0.0], "mass": 3.0,
              "inertia": np.zeros((3, 3)).tolist(), "stiffness": c2}
    return flexcraft.Spacecraft.from_dict({
        "spacecraft": {"translation": "locked"},
        "hub": {"mass": 500.0, "inertia": [[40.0, 0, 0], [0, 45.0, 0], [0, 0, 40.0]]},
        "hinged_panel": [first, second],
    })


@pytest.mark.parametrize("order", ["tracked", "frequency"])
def test_approaches_locate_a_crossing_in_closed_form_and_tell_a_veering(order):
    # Uncoupled: ω1² = 100/3 · 52/40 (panel 1 about x), ω2² = c/3 · 64/52 (panel 2 about z):
    # they cross at c = 100 · (52/40) · (52/64) = 105.625.
    c2 = np.linspace(50.0, 200.0, 16)
    p = portrait(_two_hinges(50.0, coupled=False), {"hinged_panel[1].stiffness": c2}, axis="z", order=order,
                 progress=False, refine="modes")
    (a,) = p.refined[("approaches",)]
    assert a.crossing and a.modes == (0, 1) and a.gap < 1e-6
    assert a.coords["hinged_panel[1].stiffness"] == pytest.approx(105.625, abs=1e-6)
    (v,) = portrait(_two_hinges(50.0, coupled=True), {"hinged_panel[1].stiffness": c2}, axis="z", order=order,
                    progress=False).approaches()
    assert not v.crossing and v.relative_gap > 0.05
    fine = portrait(_two_hinges(50.0, coupled=True), {"hinged_panel[1].stiffness": np.linspace(
        c2[v.grid_index[0] - 1], c2[v.grid_index[0] + 1], 2001)}, axis="z", progress=False)
    gap = np.diff(np.sort(fine.omega, axis=-1), axis=-1)[:, 0]
    assert v.gap <= gap.min() + 1e-12  # no point of a fine grid comes closer
