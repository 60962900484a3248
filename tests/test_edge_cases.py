"""Numerical edge cases with right answers (issue 7, part 2).

Each case is checked against a closed form or an independent computation:

- the hub attitude compliance α/Γ at real s (s² > 0), solved directly from the
  *raw* Lagrange matrices, ``e_αᵀ (s² M + K)⁻¹ e_α`` (numpy; no condensation, no
  modes; a singular M is fine because K holds every massless combination),
  against the modal form ``(g/s² + Σ k_i/(s² + ω_i²))/J_α``;
- the generalized eigenvalues of the raw pencil (K, M) by QZ (scipy), where a
  massless combination is an infinite eigenvalue;
- closed forms for hinged point masses: a panel of mass m on an arm d whose
  hinge sits at R from the hub centre couples with δ = m d (R + d), has
  μ = m d² about its hinge and adds m (R + d)² to J; with K = diag(0, κ) the
  mode is ω² = κ J/(J μ − δ²), k = δ²/(J μ − δ²), and N identical panels
  around the axis give one such mode with N δ² and N − 1 modes at κ/μ, k = 0;
- 60-digit mpmath for the 12-orders-of-magnitude cases.
"""

from __future__ import annotations

import mpmath
import numpy as np
import pytest
import scipy.linalg
from hypothesis import example, given, settings
from hypothesis import strategies as st

import flexcraft
from craft import hinged_panel, hub, rotated, rotation, solar_panel
from mp_reference import mp_point_craft

# Mass and stiffness ratios of 1e12 are the point here, not a unit slip.
pytestmark = pytest.mark.filterwarnings("ignore::flexcraft.PlausibilityWarning")
from flexcraft import Spacecraft

#: k that is zero by symmetry comes back below this fraction of the axis's
#: largest k (measured: at most 2e-29); docs/robustness.md documents it.
K_ZERO_RTOL = 1e-20

POINT = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]
#: Both eigen-solvers of modal_model (``solver="auto"`` picks one by size).
SOLVERS = ("dense", "structured")


def point_panel(hinge, axis, arm, mass, c):
    return hinged_panel(hinge=list(hinge), hinge_axis=list(axis), arm=list(arm), mass=mass, inertia=POINT, stiffness=c)


def craft(panels, *, translation="locked", j0=(900.0, 900.0, 600.0), mass=1000.0, solar=()):
    doc = {
        "spacecraft": {"translation": translation},
        "hub": hub(mass=mass, inertia=np.diag(j0).tolist()),
        "hinged_panel": list(panels),
    }
    if solar:
        doc["solar_panel"] = list(solar)
    return doc


def ring(n, *, radius=1.0, arm=2.0, mass=10.0, c=300.0):
    """N identical point panels around z, hinge axis z, arms radial."""
    out = []
    for j in range(n):
        u = np.array([np.cos(2 * np.pi * j / n), np.sin(2 * np.pi * j / n), 0.0])
        out.append(point_panel(radius * u, (0, 0, 1), arm * u, mass, c))
    return out


def closed_form(j0, n, *, radius=1.0, arm=2.0, mass=10.0, c=300.0):
    """ω and k of the one coupled mode of n identical point panels (locked)."""
    j = j0 + n * mass * (radius + arm) ** 2
    delta, mu = mass * arm * (radius + arm), mass * arm**2
    det = j * mu - n * delta**2
    return np.sqrt(c * j / det), n * delta**2 / det, j


def direct_compliance(sc, axis, s2):
    """e_αᵀ (s² M + K)⁻¹ e_α from the raw (uncondensed) Lagrange matrices."""
    lag = flexcraft.lagrange_model(sc)
    e = lag.input[:, "xyz".index(axis)]
    return float(e @ np.linalg.solve(s2 * lag.mass + lag.stiffness, e))


def modal_compliance(m, s2):
    return float((m.rigid_gain / s2 + np.sum(m.k / (s2 + m.omega**2))) / m.inertia)


def assert_routes_agree(sc, axes="xyz", rtol=1e-10, solver="auto"):
    for axis in axes:
        m = flexcraft.modal_model(sc, axis, solver=solver)
        scale = (m.omega.min() if m.n_modes else 1.0) ** 2
        for s2 in scale * np.array([1e-2, 0.7, 3.0, 1e2]):
            assert modal_compliance(m, s2) == pytest.approx(direct_compliance(sc, axis, s2), rel=rtol)


# -- massless combinations --------------------------------------------------------------


@pytest.mark.parametrize("translation", ["free", "locked"])
def test_each_solar_panel_has_one_massless_combination_condensed_out(translation):
    doc = craft([], translation=translation, solar=[solar_panel(), solar_panel(root=(0, -1, 0), axis=(0, -1, 0))])
    sc = Spacecraft.from_dict(doc)
    lag = flexcraft.lagrange_model(sc)
    nr = lag.n_rigid
    mu = np.linalg.eigvalsh(lag.mass[nr:, nr:])
    assert np.sum(mu < 1e-10 * mu.max()) == 2  # one per panel: (0, 0, -1, -1, 1)
    m = flexcraft.modal_model(sc, "z")
    assert m.n_modes == sc.n_elastic - 2
    # QZ on the raw pencil: rigid coordinates give 0, massless combinations ∞.
    lam = scipy.linalg.eigvals(lag.stiffness, lag.mass)
    finite = np.sort(lam[np.isfinite(lam)].real)
    np.testing.assert_allclose(np.sqrt(finite[nr:]), m.omega, rtol=1e-9)
    assert np.sum(~np.isfinite(lam)) == 2
    assert_routes_agree(sc)


# -- zero-stiffness mechanisms ----------------------------------------------------------


def test_a_free_hinge_is_an_extra_rigid_mode_with_the_closed_form_gain():
    # z: a free point panel (c = 0) and a sprung one; both couple with θz only.
    free_panel = point_panel((1, 0, 0), (0, 0, 1), (2, 0, 0), 10.0, 0.0)
    sprung = point_panel((-1, 0, 0), (0, 0, 1), (-2, 0, 0), 10.0, 300.0)
    sc = Spacecraft.from_dict(craft([free_panel, sprung]))
    m = flexcraft.modal_model(sc, "z")
    assert m.n_modes == 1 and m.mechanism_k.shape == (1,)
    j = 600.0 + 2 * 10 * 3.0**2
    delta, mu = 10 * 2 * 3.0, 10 * 2.0**2
    # The sprung panel's mode with the free one eliminated: M* = μ - δ²/(J - δ²/μ).
    j_eff = j - delta**2 / mu
    assert m.omega[0] ** 2 == pytest.approx(300.0 * j_eff / (j_eff * mu - delta**2), rel=1e-12)
    assert m.mechanism_k[0] == pytest.approx(delta**2 / (j * mu - delta**2), rel=1e-12)
    assert m.rigid_gain == pytest.approx(j * mu / (j * mu - delta**2), rel=1e-12)
    assert_routes_agree(sc, axes="z")


@pytest.mark.parametrize("bending", [1e3, 1e9, 1e14, 1e30])
@pytest.mark.parametrize("solver", ["dense", "structured"])
def test_a_soft_link_torsion_next_to_a_stiff_bending_stays_a_mode(bending, solver):
    # The link runs along z through the hub centre and the tip body sits on it,
    # so the torsion couples with θz alone, a two-inertia system whatever the
    # bending: ω² = (GJ/L)(J + I)/(J I), k = I/J. Mechanisms were once found by
    # a stiffness eigenvalue below 1e-11 of the largest, and bending 1e14
    # (3.6e14 N/m against 2000 N·m/rad) turned this mode into a mechanism.
    plat = {
        "attach": [0.0, 0.0, 1.0], "axis": [0.0, 0.0, 1.0], "length": 1.5, "bending": bending,
        "torsion": 3000.0, "mass": 50.0, "inertia": [[5.0, 0, 0], [0, 6.0, 0], [0, 0, 8.0]],
        "offset": [0.0, 0.0, 0.0],
    }
    doc = craft([], j0=(900.0, 900.0, 600.0))
    doc["platform"] = [plat]
    m = flexcraft.modal_model(Spacecraft.from_dict(doc), "z", solver=solver)
    assert m.mechanism_k.shape == (0,) and m.n_modes == 5
    i = int(np.argmax(m.k))
    assert m.omega[i] ** 2 == pytest.approx(2000.0 * (600.0 + 8.0) / (600.0 * 8.0), rel=1e-14)
    assert m.k[i] == pytest.approx(8.0 / 600.0, rel=1e-14)
    assert np.all(np.delete(m.k, i) <= 1e-20 * m.k[i])


def test_a_platform_with_no_link_stiffness_has_five_mechanisms():
    plat = {
        "attach": [0.2, 0.1, 1.0], "axis": [0.0, 0.2, 1.0], "length": 1.5, "bending": 0.0, "torsion": 0.0,
        "mass": 50.0, "inertia": [[5.0, 0, 0], [0, 6.0, 0], [0, 0, 8.0]], "offset": [0.1, 0.0, 0.3],
    }
    doc = craft([hinged_panel()], translation="free")
    doc["platform"] = [plat]
    sc = Spacecraft.from_dict(doc)
    m = flexcraft.modal_model(sc, axis=None)
    assert m.mechanism_k.shape == (5, 3) and m.n_modes == 1
    assert np.all(m.omega > 0)
    # g/J_α = e_αᵀ N (NᵀMN)⁻¹ Nᵀ e_α with N spanning null(K): the s → 0 limit of
    # the direct compliance, independent of the modal solver.
    lag = flexcraft.lagrange_model(sc)
    null = scipy.linalg.null_space(lag.stiffness)
    low = null @ np.linalg.solve(null.T @ lag.mass @ null, null.T)
    for i, axis in enumerate("xyz"):
        mi = flexcraft.modal_model(sc, axis)
        assert mi.rigid_gain / mi.inertia == pytest.approx(low[i, i], rel=1e-10)
    assert_routes_agree(sc)


# -- repeated and nearly repeated frequencies ---------------------------------------------


def xy_pair(c_a=300.0, c_b=300.0, radius=1.0, arm=2.0, mass=10.0):
    """Panel A couples with θx only, panel B with θy only; equal when c_a == c_b."""
    a = point_panel((0, radius, 0), (1, 0, 0), (0, arm, 0), mass, c_a)
    b = point_panel((radius, 0, 0), (0, 1, 0), (arm, 0, 0), mass, c_b)
    return Spacecraft.from_dict(craft([a, b], j0=(900.0, 900.0, 600.0)))


def test_exactly_repeated_frequencies_form_one_cluster_with_the_closed_form_k():
    sc = xy_pair()
    w, k, _ = closed_form(900.0, 1)
    m3 = flexcraft.modal_model(sc, axis=None)
    assert m3.clusters == ((0, 2),)
    np.testing.assert_allclose(m3.omega, [w, w], rtol=1e-13)
    # The cluster's total k per axis is basis-independent.
    np.testing.assert_allclose(m3.k.sum(axis=0), [k, k, 0.0], rtol=1e-12, atol=1e-30)
    for axis in "xy":
        m = flexcraft.modal_model(sc, axis)
        assert m.k[0] == pytest.approx(k, rel=1e-12)
        assert m.k[1] == 0.0  # concentrated in the cluster's first mode
    assert_routes_agree(sc)


def test_a_1e7_detuning_separates_the_modes_and_each_keeps_its_own_k():
    sc = xy_pair(c_b=300.0 * (1 + 1e-7))
    (w_a, k_a, _), (w_b, k_b, _) = closed_form(900.0, 1), closed_form(900.0, 1, c=300.0 * (1 + 1e-7))
    m3 = flexcraft.modal_model(sc, axis=None)
    assert m3.clusters == ()
    np.testing.assert_allclose(m3.omega, [w_a, w_b], rtol=1e-13)
    # Eigenvectors of a 1e-7 gap are accurate to eps/gap ~ 2e-9: k to ~1e-17 absolute.
    np.testing.assert_allclose(m3.k[:, :2], [[k_a, 0.0], [0.0, k_b]], rtol=1e-10, atol=1e-12 * k_a)
    # A tolerance wider than the gap merges them again, totals unchanged.
    merged = flexcraft.modal_model(sc, axis=None, cluster_tol=1e-6)
    assert merged.clusters == ((0, 2),)
    np.testing.assert_allclose(merged.k.sum(axis=0)[:2], [k_a, k_b], rtol=1e-12)
    assert_routes_agree(sc, axes="xy")


RING_CASES = [
    ("locked", "dense"),
    ("free", "dense"),
    ("free", "structured"),
    ("locked", "structured"),
]


@pytest.mark.parametrize(("translation", "solver"), RING_CASES)
def test_two_hundred_identical_panels_give_one_coupled_mode_and_199_with_k_zero(translation, solver):
    n = 200
    sc = Spacecraft.from_dict(craft(ring(n), translation=translation))
    w, k, j = closed_form(600.0, n)
    m = flexcraft.modal_model(sc, "z", solver=solver)
    assert m.n_modes == n
    assert m.inertia == pytest.approx(j, rel=1e-13)
    top = int(np.argmax(m.k))
    assert m.omega[top] == pytest.approx(w, rel=1e-12)
    assert m.k[top] == pytest.approx(k, rel=1e-12)
    others = np.delete(m.k, top)
    assert np.all(others <= K_ZERO_RTOL * k)
    # Locked: all N - 1 others sit at the hub-fixed κ/μ. Free: the two coupled
    # with hub translation move up, the other N - 3 stay.
    fixed = np.sqrt(300.0 / (10 * 2.0**2))
    at_fixed = np.isclose(np.delete(m.omega, top), fixed, rtol=1e-12)
    assert at_fixed.sum() == (n - 1 if translation == "locked" else n - 3)
    assert_routes_agree(sc, axes="z", rtol=1e-9, solver=solver)


def test_k_zero_by_symmetry_stays_below_the_documented_tolerance_in_any_frame():
    doc = craft(ring(7))
    r = rotation([1.0, 2.0, 3.0], 0.7)
    m = flexcraft.modal_model(Spacecraft.from_dict(rotated(doc, r)), axis=None)
    # The ring's symmetry axis is r·z: along it only the coupled mode has k.
    axis = r @ [0.0, 0.0, 1.0]
    along = (m.participation @ axis) ** 2  # L_i·a squared, per mode
    top = int(np.argmax(along))
    assert np.all(np.delete(along, top) <= K_ZERO_RTOL * along[top])
    assert_routes_agree(Spacecraft.from_dict(rotated(doc, r)), rtol=1e-9)


# -- 12 orders of magnitude ---------------------------------------------------------------


def mp_modes(j0, panels):
    """ω and k (60 digits) of point panels on the z axis, locked: (m, R, d, κ)."""
    mpmath.mp.dps = 60
    f = mpmath.mpf
    j = f(j0) + sum(f(m) * (f(r) + f(d)) ** 2 for m, r, d, _ in panels)
    delta = [f(m) * f(d) * (f(r) + f(d)) for m, r, d, _ in panels]
    n = len(panels)
    mstar = mpmath.matrix(n, n)
    kk = mpmath.matrix(n, n)
    for i, (m, _, d, c) in enumerate(panels):
        kk[i, i] = f(c)
        for l in range(n):
            mstar[i, l] = (f(m) * f(d) ** 2 if i == l else 0) - delta[i] * delta[l] / j
    li = mpmath.inverse(mpmath.cholesky(mstar))
    lam, y = mpmath.eigsy(li * kk * li.T)
    phi = li.T * y
    modes = sorted(
        (lam[i], j * (sum(delta[r] * phi[r, i] for r in range(n)) / j) ** 2) for i in range(n)
    )
    return np.array([float(mpmath.sqrt(x)) for x, _ in modes]), np.array([float(x) for _, x in modes])


def z_panels(panels, j0):
    """Point panels at angles spread round z, as (m, R, d, κ) tuples."""
    out = []
    for i, (m, r, d, c) in enumerate(panels):
        u = np.array([np.cos(2.1 * i), np.sin(2.1 * i), 0.0])
        out.append(point_panel(r * u, (0, 0, 1), d * u, m, c))
    return Spacecraft.from_dict(craft(out, j0=(j0, j0, j0)))


def test_a_1e_minus_6_flap_on_a_1e6_hub_keeps_full_precision():
    spec = [(1e-6, 0.0, 1.0, 1e-3)]  # 1e-6 kg·m² about its hinge
    m = flexcraft.modal_model(z_panels(spec, 1e6), "z")
    w, k = mp_modes(1e6, spec)
    np.testing.assert_allclose(m.omega, w, rtol=1e-14)
    np.testing.assert_allclose(m.k, k, rtol=1e-13)
    assert m.k[0] == pytest.approx(1e-12, rel=1e-11)  # tiny but real: not zeroed


#: (hub J0, panels (m, R, d, κ)): stiffness ratio 1e12 on one hub; masses 1e-6..1e6 kg.
GRADED = {
    "1e9 and 1e-3 hinges": (1000.0, [(10.0, 1.0, 2.0, 1e9), (10.0, 1.0, 2.0, 1e-3)]),
    "masses 1e-6..1e6": (1e6, [(1e-6, 0.0, 1.0, 1e-3), (1e3, 1.0, 3.0, 1e9), (1e6, 1.0, 2.0, 1.0)]),
}


@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("case", GRADED)
def test_k_survives_mass_and_stiffness_ratios_of_1e12(case, solver):
    j0, spec = GRADED[case]
    m = flexcraft.modal_model(z_panels(spec, j0), "z", solver=solver)
    w, k = mp_modes(j0, spec)
    np.testing.assert_allclose(m.k, k, rtol=1e-10, atol=1e-14 * k.max())
    np.testing.assert_allclose(m.omega, w, rtol=1e-12)


def test_the_structured_route_keeps_a_tiny_k_to_relative_precision():
    j0, spec = GRADED["masses 1e-6..1e6"]
    m = flexcraft.modal_model(z_panels(spec, j0), "z", solver="structured")
    _, k = mp_modes(j0, spec)
    np.testing.assert_allclose(m.k, k, rtol=1e-10)


@pytest.mark.parametrize("case", GRADED)
def test_the_soft_frequency_survives_a_stiffness_ratio_of_1e12(case):
    j0, spec = GRADED[case]
    m = flexcraft.modal_model(z_panels(spec, j0), "z", solver="dense")
    w, _ = mp_modes(j0, spec)
    # The dense eigensolver alone leaves ω² an absolute error ~ε·ω²_max: 1.1e-5
    # and 2.3e-6 relative in ω here before modal.rs refined the soft modes by
    # Rayleigh–Ritz over their span (docs/robustness.md).
    np.testing.assert_allclose(m.omega, w, rtol=1e-12)


# -- many elements -------------------------------------------------------------------------


@pytest.mark.parametrize("solver", SOLVERS)
def test_hundreds_of_mixed_elements_satisfy_the_identity_and_the_direct_route(solver):
    rng = np.random.default_rng(7)
    panels = []
    for _ in range(150):
        u = rng.normal(size=3)
        h = np.cross(u, rng.normal(size=3))
        panels.append(
            point_panel(u, h, 0.5 * u + 0.1 * rng.normal(size=3), float(rng.uniform(1, 20)),
                        float(10 ** rng.uniform(0, 4)))
        )
    solar = [solar_panel(root=(0.0, 1.0 + 0.01 * i, 0.0), drive=3.0 * i) for i in range(50)]
    sc = Spacecraft.from_dict(craft(panels, translation="free", j0=(9e3, 8e3, 7e3), solar=solar))
    assert sc.n_elastic == 150 + 5 * 50
    m3 = flexcraft.modal_model(sc, axis=None, solver=solver)
    assert m3.n_modes == 150 + 4 * 50
    # 1 + Σk = J_α/J_hf,α, J_hf from the whole condensed mass matrix.
    mc_inv = np.linalg.inv(flexcraft.lagrange_model(sc, condensed=True).mass)
    for i, axis in enumerate("xyz"):
        m = flexcraft.modal_model(sc, axis, solver=solver)
        assert 1 + m.k.sum() == pytest.approx(m.inertia * mc_inv[i, i], rel=1e-9)
    assert_routes_agree(sc, rtol=1e-8, solver=solver)


# -- random craft spanning many orders of magnitude -------------------------------------------

LOG = st.floats(-3.0, 6.0)


@st.composite
def graded_craft(draw):
    """The document of a hub with 1–4 point panels drawn over nine decades of mass and stiffness."""
    panels = []
    for _ in range(draw(st.integers(1, 4))):
        u = np.array(draw(st.lists(st.floats(-1, 1), min_size=3, max_size=3)))
        if np.linalg.norm(u) < 0.1:
            u = np.array([1.0, 0.0, 0.0])
        h = np.cross(u, [0.3, -0.5, 0.8])
        panels.append(point_panel(u, h, 0.7 * u, 10 ** draw(LOG), 10 ** draw(LOG)))
    j0 = 10 ** draw(st.floats(0.0, 6.0))
    return craft(panels, translation=draw(st.sampled_from(["free", "locked"])), j0=(j0, 0.9 * j0, 0.8 * j0))


def inertia_ratio(doc):
    """ρ: the largest of the panels' mass moments Σ m |r|² and masses over the hub's own.

    Eliminating the hub's rigid coordinates subtracts numbers of order ρ to leave
    the hub-free mass, so ω and k carry a relative error of about ε ρ from the
    rounding of the mass matrix alone (docs/robustness.md).
    """
    moment = sum(p["mass"] * np.sum((np.add(p["hinge"], p["arm"])) ** 2) for p in doc["hinged_panel"])
    rho = moment / min(np.diag(doc["hub"]["inertia"]))
    if doc["spacecraft"]["translation"] == "free":
        rho = max(rho, sum(p["mass"] for p in doc["hinged_panel"]) / doc["hub"]["mass"])
    return max(rho, 1.0)


#: Relative accuracy of ω and k (k relative to the largest on any axis) on the graded
#: craft: 2e-10, or 100 ε ρ where the inertia ratio ρ costs digits (measured up to
#: 12 ε ρ, docs/robustness.md). 2e-10: the dense route refines the modes below
#: 1e-6 ω²_max (modal.rs SOFT_MODE_RATIO); one just above keeps ε ω²_max/ω² ≤ 2e-10
#: in ω² (measured 1.4e-11 in ω at ω²/ω²_max = 1.3e-5).
def graded_tolerance(doc):
    return max(2e-10, 100 * np.finfo(float).eps * inertia_ratio(doc))


def _near_equal_poles(spread):
    return craft(
        [point_panel([1.0, 0.0, 0.0], [0.0, -0.8, -0.5], [0.7, 0.0, 0.0], 1.0, c) for c in (1.0, 1.0 + spread)],
        translation="free", j0=(1.0, 0.9, 0.8))


#: Found by long runs: two panels whose stiffness differs by 2.3e-10 (2.3e-12) on
#: a hub of 1 kg·m². The one-pole model started the root between their poles
#: 1e-25 (1e-23) from the other pole, where T's rounding bound (scale 1e25)
#: passed it as converged with a slope of −4e17 (where the counts, rounding
#: too, shrank the bracket onto that pole): a SolverError either way. An
#: iterate now needs a positive slope and a located root to end, and no
#: iterate goes where a pole's term swamps T (roots.rs POLE_GUARD).
NEAR_EQUAL_POLES = _near_equal_poles(2.302585e-10)
NEARER_EQUAL_POLES = _near_equal_poles(2.3026e-12)


@settings(max_examples=30, derandomize=True, deadline=None)
@given(graded_craft())
@example(NEAR_EQUAL_POLES)
@example(NEARER_EQUAL_POLES)
def test_random_graded_craft_match_60_digits_within_their_conditioning(doc):
    sc = Spacecraft.from_dict(doc)
    omega, k, j = mp_point_craft(doc)
    rtol = graded_tolerance(doc)
    for solver in SOLVERS:
        for i, axis in enumerate("xyz"):
            m = flexcraft.modal_model(sc, axis, solver=solver)
            assert np.all(np.isfinite(m.omega)) and np.all(m.k >= 0)
            np.testing.assert_allclose(m.omega, omega, rtol=rtol)
            np.testing.assert_allclose(m.k, k[i], rtol=0, atol=rtol * k.max())
            assert m.inertia == pytest.approx(j[i], rel=rtol)
    assert_routes_agree(sc, rtol=max(1e-9, rtol))


def test_a_panel_a_million_times_the_hub_costs_the_digits_its_inertia_ratio_predicts():
    # Found by a long hypothesis run: a 1e6 kg point panel on a hub of 1 kg·m²
    # (ρ ≈ 3e6). The answer is well conditioned in the parameters (60-digit
    # solutions with every parameter moved by an ulp agree to 4e-15), but
    # the hub-free mass is what is left after subtracting terms of order ρ, so
    # both routes are off by about ε ρ (dense: ω 2e-9, k 6e-9; structured 2e-10,
    # 7e-10), beyond the 1e-9 that a fixed tolerance had promised.
    point = [[0.0] * 3 for _ in range(3)]
    doc = craft([
        {"hinge": [-0.8125, 0.5, 0.0], "hinge_axis": [0.4, 0.65, 0.25625], "arm": [-0.56875, 0.35, 0.0],
         "mass": 1e6, "inertia": point, "stiffness": 1.0},
        {"hinge": [1.0, 0.0, 0.0], "hinge_axis": [0.0, -0.8, -0.5], "arm": [0.7, 0.0, 0.0],
         "mass": 1.0, "inertia": point, "stiffness": 1.0},
        {"hinge": [-0.75, 0.5, 0.0], "hinge_axis": [0.4, 0.6, 0.225], "arm": [-0.525, 0.35, 0.0],
         "mass": 1000.0, "inertia": point, "stiffness": 1.0},
    ], translation="free", j0=(1.0, 0.9, 0.8))
    assert 3e6 < inertia_ratio(doc) < 4e6
    omega, k, _ = mp_point_craft(doc)
    sc = Spacecraft.from_dict(doc)
    for solver in SOLVERS:
        for i, axis in enumerate("xyz"):
            m = flexcraft.modal_model(sc, axis, solver=solver)
            np.testing.assert_allclose(m.omega, omega, rtol=graded_tolerance(doc))
            np.testing.assert_allclose(m.k, k[i], rtol=0, atol=graded_tolerance(doc) * k.max())


def test_a_weak_lone_panel_keeps_its_tiny_k_to_relative_precision_on_both_routes():
    # Found by a long hypothesis run: a 17 g panel on a 3e5 kg·m² hub (k ≈ 1e-7).
    # Its root sits exactly on the interlacing bound p/(1 − ‖C‖²), the bracket
    # collapsed there, and the structured route took T and T' at the absolute λ,
    # whose ulp is a 1e-9 relative error in the offset λ − p and so in k; it now
    # evaluates them about the pole, as everywhere else.
    j0 = 316227.7660168379
    doc = craft([point_panel((1.0, 0.0, 0.0), (0.0, -0.8, -0.5), (0.7, 0.0, 0.0), 0.016622759633871387, 1e5)],
                translation="locked", j0=(j0, 0.9 * j0, 0.8 * j0))
    omega, k, _ = mp_point_craft(doc)
    assert 1e-8 < k.max() < 1e-6
    sc = Spacecraft.from_dict(doc)
    for solver in SOLVERS:
        for i, axis in enumerate("xyz"):
            m = flexcraft.modal_model(sc, axis, solver=solver)
            np.testing.assert_allclose(m.omega, omega, rtol=1e-14)
            np.testing.assert_allclose(m.k, k[i], rtol=1e-13, atol=0)
