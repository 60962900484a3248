"""The independent reference model (tests/reference.py) against closed forms.

The reference is what the package is cross-checked against, so it must first be
right on its own: each test here compares it with a result derived by hand or
by a separate symbolic multibody derivation, never with flexcraft.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg as sla
from hypothesis import given, settings
from hypothesis import strategies as st

from reference import (
    condense,
    link_frame,
    reference_matrices,
    reference_modes,
    sympy_hinged_matrices,
)

EXAMPLES = sorted((Path(__file__).parents[1] / "python" / "flexcraft" / "examples").glob("*.toml"))

positive = st.floats(0.1, 10.0)


def _point_mass_panel(hinge, hinge_axis, arm, mass, stiffness):
    return {
        "name": "p",
        "hinge": list(hinge),
        "hinge_axis": list(hinge_axis),
        "arm": list(arm),
        "mass": mass,
        "inertia": [[0.0] * 3 for _ in range(3)],
        "stiffness": stiffness,
    }


def _modes(doc, translation):
    M, K, _ = reference_matrices(doc, translation)
    return reference_modes(M, K, 6 if translation == "free" else 3)


def _hub_fixed_omega(doc):
    """Frequencies of the appendages with the hub held fixed, rad/s."""
    M, K, _ = reference_matrices(doc, "locked")
    Mc, Kc, _ = condense(M, K, 3)
    return np.sqrt(sla.eigh(Kc[3:, 3:], Mc[3:, 3:], eigvals_only=True))


# ---------------------------------------------------------------------------
# Closed forms
# ---------------------------------------------------------------------------


@settings(max_examples=40, deadline=None)
@given(
    J0=st.floats(10.0, 1000.0),
    m=positive,
    p=st.floats(0.2, 3.0),
    d=st.floats(0.2, 5.0),
    c=st.floats(1.0, 1000.0),
    psi=st.floats(0.0, 2.0 * np.pi),
)
def test_hinged_point_mass_on_pinned_hub(J0, m, p, d, c, psi):
    # A point mass on a radial arm, hinged about z at p from the hub centre, on
    # a hub pinned at its centre: T = 1/2 J0 th'^2 + 1/2 m (R th' + d b')^2 with
    # R = p + d, so omega^2 = c/(m d^2) (J0 + m R^2)/J0 and k = m R^2/J0.
    radial = np.array([np.cos(psi), np.sin(psi), 0.0])
    doc = {
        "hub": {"mass": 100.0, "inertia": np.diag([2.0 * J0, 3.0 * J0, J0]).tolist()},
        "hinged_panel": [_point_mass_panel(p * radial, [0, 0, 1], d * radial, m, c)],
    }
    R = p + d
    modes = _modes(doc, "locked")
    assert modes.omega**2 == pytest.approx([c / (m * d**2) * (J0 + m * R**2) / J0], rel=1e-10)
    np.testing.assert_allclose(modes.k[0], [0.0, 0.0, m * R**2 / J0], rtol=1e-10, atol=1e-14)
    assert modes.inertia[2] == pytest.approx(J0 + m * R**2, rel=1e-12)


@settings(max_examples=60, deadline=None)
@given(
    J=st.floats(1.0, 1e4),
    mu_ratio=st.floats(1.001, 100.0),
    delta=st.floats(0.01, 100.0),
    kappa=st.floats(0.01, 1e4),
    axis=st.integers(0, 2),
)
def test_one_coordinate_formula(J, mu_ratio, delta, kappa, axis):
    # One elastic coordinate: M = [[J, delta], [delta, mu]], K = diag(0, kappa) gives
    # omega^2 = kappa J/(J mu - delta^2) = omega_c^2 (1 + k), k = delta^2/(J mu - delta^2).
    mu = mu_ratio * delta**2 / J  # J mu > delta^2: positive definite
    M = np.diag([2.0 * J, 3.0 * J, 5.0 * J, mu])
    M[axis, axis] = J
    M[axis, 3] = M[3, axis] = delta
    K = np.diag([0.0, 0.0, 0.0, kappa])
    modes = reference_modes(M, K, 3)
    k = delta**2 / (J * mu - delta**2)
    assert modes.omega[0] ** 2 == pytest.approx(kappa * J / (J * mu - delta**2), rel=1e-9)
    assert modes.omega[0] ** 2 == pytest.approx(kappa / mu * (1.0 + k), rel=1e-9)
    expected = np.zeros(3)
    expected[axis] = k
    np.testing.assert_allclose(modes.k[0], expected, rtol=1e-8, atol=1e-15)


def test_solar_panel_kinetic_energy_is_the_papers():
    # Hub held still, the panel's mass block must be the Hessian of the paper's
    # K_S = 1/2 [m1 r1^2 q1'^2 + m2 (l q1' + r2 q2')^2
    #            + m3 (l q1' + r2 q2' + r3 (q3' + g'))^2 + m4 (... r4 (q4' + g'))^2].
    m1, m2, m3, m4 = 3.0, 5.0, 7.0, 11.0
    r1, r2, r3, r4 = 2.0, 3.0, 0.7, -1.1
    doc = {
        "hub": {"mass": 100.0, "inertia": np.eye(3).tolist()},
        "solar_panel": [
            {
                "root": [0.3, 0.5, -0.2],
                "axis": [1.0, 2.0, 2.0],
                "normal": [2.0, 1.0, -2.0],
                "drive_angle_deg": 37.0,
                "masses": [m1, m2, m3, m4],
                "lengths": [r1, r2, r3, r4],
                "bending": [1.0, 1.0, 1.0, 1.0],
                "torsion": 1.0,
            }
        ],
    }
    M, _, _ = reference_matrices(doc, "locked")
    l = r1 + r2
    D = np.array(
        [[r1, 0, 0, 0, 0], [l, r2, 0, 0, 0], [l, r2, r3, 0, r3], [l, r2, 0, r4, r4]]
    )
    np.testing.assert_allclose(M[3:, 3:], D.T @ np.diag([m1, m2, m3, m4]) @ D, rtol=1e-14)


def test_solar_panel_stiffness_is_the_papers():
    # The paper's printed row of eq. 3: b44 = 12 b1 (b1 + b2)/(4 b1 + 21 b2),
    # b45 = -6 b1 b2/(4 b1 + 21 b2); then 3 b3, 3 b4, C_gamma; b_i = B_i/|r_i|.
    B = [200.0, 300.0, 50.0, 70.0]
    r = [2.0, 3.0, 0.5, -0.7]
    doc = {
        "hub": {"mass": 1.0, "inertia": np.eye(3).tolist()},
        "solar_panel": [
            {
                "root": [0, 0, 0],
                "axis": [0, 1, 0],
                "normal": [1, 0, 0],
                "masses": [1, 1, 1, 1],
                "lengths": r,
                "bending": B,
                "torsion": 40.0,
            }
        ],
    }
    _, K, _ = reference_matrices(doc, "locked")
    b1, b2, b3, b4 = (Bi / abs(ri) for Bi, ri in zip(B, r))
    den = 4 * b1 + 21 * b2
    expected = np.zeros((5, 5))
    expected[:2, :2] = [
        [12 * b1 * (b1 + b2) / den, -6 * b1 * b2 / den],
        [-6 * b1 * b2 / den, 12 * b1 * b2 / den],
    ]
    expected[2, 2], expected[3, 3], expected[4, 4] = 3 * b3, 3 * b4, 40.0
    np.testing.assert_allclose(K[3:, 3:], expected, rtol=1e-13, atol=1e-12)


@pytest.mark.parametrize("drive_deg", [0.0, 30.0, 90.0, -60.0])
def test_drive_angle_turns_the_normal_right_handed_about_the_span(drive_deg):
    # A panel along +y from the hub centre with n0 = +x: a right-handed turn by
    # the drive angle g about y gives n = (cos g, 0, -sin g), and a deflection
    # along n at distance s on the y axis carries angular momentum
    # s y x n = s (-sin g, 0, -cos g) per unit velocity.
    g = np.radians(drive_deg)
    doc = {
        "hub": {"mass": 10.0, "inertia": np.eye(3).tolist()},
        "solar_panel": [
            {
                "root": [0, 0, 0],
                "axis": [0, 1, 0],
                "normal": [1, 0, 0],
                "drive_angle_deg": drive_deg,
                "masses": [1.0, 2.0, 0.5, 0.5],
                "lengths": [1.0, 2.0, 0.4, -0.4],
                "bending": [1.0, 1.0, 1.0, 1.0],
                "torsion": 1.0,
            }
        ],
    }
    M, _, labels = reference_matrices(doc, "locked")
    q1 = labels.index("solar_panel[0].q1")
    # Sum over masses of m_j * (deflection of j per q1) * (distance of j along y).
    lever = 1.0 * 1.0 * 1.0 + (2.0 + 0.5 + 0.5) * 3.0 * 3.0
    expected = lever * np.array([-np.sin(g), 0.0, -np.cos(g)])
    np.testing.assert_allclose(M[:3, q1], expected, atol=1e-12)


@pytest.mark.parametrize(
    ("axis", "frame"),
    [
        ([0, 0, 1], [[1, 0, 0], [0, 1, 0], [0, 0, 1]]),
        ([1, 0, 0], [[0, 1, 0], [0, 0, 1], [1, 0, 0]]),
        ([0, 1, 0], [[1, 0, 0], [0, 0, -1], [0, 1, 0]]),
        ([0, 0, -2], [[1, 0, 0], [0, -1, 0], [0, 0, -1]]),
    ],
)
def test_link_frame(axis, frame):
    np.testing.assert_allclose(link_frame(axis), frame, atol=1e-15)


def test_platform_tip_stiffness_is_the_cantilevers():
    # A tip force F along e_x bends a cantilever by F L^3/(3 EI) with slope
    # F L^2/(2 EI); along e_y the slope shows as -phi_x. Static solve K u = f.
    EI, GJ, L = 7.0e3, 4.0e3, 1.7
    doc = {
        "hub": {"mass": 1.0, "inertia": np.eye(3).tolist()},
        "platform": [
            {
                "attach": [0, 0, 0],
                "axis": [0, 0, 1],
                "length": L,
                "bending": EI,
                "torsion": GJ,
                "mass": 1.0,
                "inertia": np.eye(3).tolist(),
            }
        ],
    }
    _, K, _ = reference_matrices(doc, "locked")
    Kp = K[3:, 3:]
    F = 1.0
    qx, qy, fx, fy, fz = np.linalg.solve(Kp, [F, 0, 0, 0, 0])
    assert (qx, fy) == pytest.approx((F * L**3 / (3 * EI), F * L**2 / (2 * EI)), rel=1e-12)
    qx, qy, fx, fy, fz = np.linalg.solve(Kp, [0, F, 0, 0, 0])
    assert (qy, -fx) == pytest.approx((F * L**3 / (3 * EI), F * L**2 / (2 * EI)), rel=1e-12)
    assert np.linalg.solve(Kp, [0, 0, 0, 0, 1.0])[4] == pytest.approx(L / GJ, rel=1e-12)


# ---------------------------------------------------------------------------
# Invariants
# ---------------------------------------------------------------------------


def _random_unit(draw):
    v = np.array(draw(st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3)))
    if np.linalg.norm(v) < 0.2:
        v = np.array([0.3, -0.5, 0.8])
    return v / np.linalg.norm(v)


def _random_inertia(draw, scale):
    # A positive definite inertia with products: principal moments, rotated.
    moments = [draw(st.floats(0.2, 1.0)) * scale for _ in range(3)]
    entries = draw(st.lists(st.floats(-1.0, 1.0), min_size=9, max_size=9))
    Q, _ = np.linalg.qr(np.reshape(entries, (3, 3)) + 3.0 * np.eye(3))
    return (Q @ np.diag(moments) @ Q.T).tolist()


@st.composite
def spacecraft_docs(draw):
    """A hub with up to two elements of each kind, arbitrary geometry."""

    def point():
        return [draw(st.floats(-3.0, 3.0)) for _ in range(3)]

    doc = {"hub": {"mass": draw(st.floats(50.0, 2000.0)), "inertia": _random_inertia(draw, 500.0)}}
    panels = []
    for _ in range(draw(st.integers(0, 2))):
        a = _random_unit(draw)
        # A normal perpendicular to the span: the least aligned axis, projected.
        guide = np.eye(3)[np.argmin(np.abs(a))]
        n0 = guide - np.dot(guide, a) * a
        panels.append(
            {
                "root": point(),
                "axis": a.tolist(),
                "normal": n0.tolist(),
                "drive_angle_deg": draw(st.floats(-180.0, 180.0)),
                "masses": [draw(positive) for _ in range(4)],
                "lengths": [draw(positive), draw(positive), draw(positive), -draw(positive)],
                "bending": [draw(st.floats(10.0, 1e4)) for _ in range(4)],
                "torsion": draw(st.floats(10.0, 1e4)),
            }
        )
    platforms = [
        {
            "attach": point(),
            "axis": _random_unit(draw).tolist(),
            "length": draw(positive),
            "bending": draw(st.floats(10.0, 1e4)),
            "torsion": draw(st.floats(10.0, 1e4)),
            "mass": draw(positive),
            "inertia": _random_inertia(draw, 2.0),
            "offset": point(),
        }
        for _ in range(draw(st.integers(0, 2)))
    ]
    hinged = [
        {
            "hinge": point(),
            "hinge_axis": _random_unit(draw).tolist(),
            "arm": point(),
            "mass": draw(positive),
            "inertia": _random_inertia(draw, 2.0),
            "stiffness": draw(st.floats(10.0, 1e4)),
        }
        for _ in range(draw(st.integers(1 if not panels and not platforms else 0, 2)))
    ]
    doc.update(solar_panel=panels, platform=platforms, hinged_panel=hinged)
    return doc


def _assert_inertia_identity(modes):
    # 1 + sum_i k_ia = J_a/J_hf,a: the high-frequency limit of
    # J_a alpha(s)/Gamma_a(s) s^2 = 1 + sum k_i s^2/(s^2 + omega_i^2).
    ratio = modes.inertia / modes.hub_free_inertia
    np.testing.assert_allclose(1.0 + modes.k.sum(axis=0), ratio, rtol=1e-9)


@settings(max_examples=40, deadline=None)
@given(doc=spacecraft_docs(), translation=st.sampled_from(["free", "locked"]))
def test_inertia_identity_random(doc, translation):
    _assert_inertia_identity(_modes(doc, translation))


@pytest.mark.parametrize("translation", ["free", "locked"])
@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.stem)
def test_inertia_identity_examples(path, translation):
    _assert_inertia_identity(_modes(tomllib.loads(path.read_text()), translation))


@settings(max_examples=30, deadline=None)
@given(doc=spacecraft_docs(), translation=st.sampled_from(["free", "locked"]))
def test_hub_free_route_equals_unconstrained_route(doc, translation):
    # The unconstrained (free-free) problem K_c psi = omega^2 M_c psi has the
    # rigid modes at zero and the same elastic frequencies as the hub-free
    # problem; mass-normalised, its attitude rows are the residues of
    # theta/Gamma, so k_ia = J_a psi_ia^2 per cluster.
    M, K, _ = reference_matrices(doc, translation)
    n_rigid = 6 if translation == "free" else 3
    modes = reference_modes(M, K, n_rigid)
    Mc, Kc, _ = condense(M, K, n_rigid)
    lam, psi = sla.eigh(Kc, Mc)
    elastic = slice(n_rigid, None)
    # The unconstrained problem resolves omega_i^2 only to about
    # eps * omega_max^2 and its eigenvectors only as well as the gap to the
    # rigid modes allows: the reason the package (and reference_modes) take the
    # hub-free route. The tolerances follow that conditioning.
    spread = modes.omega.max() ** 2 / np.maximum(modes.omega**2, 1e-300)
    omega = np.sqrt(np.clip(lam[elastic], 0.0, None))
    bound = (1e-9 + 1e-13 * spread) * modes.omega + 1e-9
    np.testing.assert_array_less(np.abs(omega - modes.omega), bound)
    k_free = modes.inertia[None, :] * psi[:3, elastic].T ** 2
    w2 = np.maximum(modes.cluster_omega() ** 2, 1e-300)
    rtol = 1e-9 + 1e-12 * modes.omega.max() ** 2 / w2
    # Two close modes i, j mix by ~ε ω²_max/|ω_i² − ω_j²| in any dense solution,
    # moving k_i by ~2 √(k_i k_j) times that (3.79164 and 3.79168 rad/s moved a
    # k ~ 1e-4 by 1.1e-10).
    gaps = np.abs(w2[:, None] - w2[None, :])
    np.fill_diagonal(gaps, np.inf)
    mixing = 1e-15 * modes.omega.max() ** 2 / gaps
    for axis in range(3):
        sums = np.array([k_free[c, axis].sum() for c in modes.clusters])
        k = modes.cluster_k(axis)
        atol = 2 * (np.sqrt(np.outer(k, k)) * mixing).sum(axis=1) + 1e-10
        np.testing.assert_array_less(np.abs(sums - k), rtol * sums + atol)


@pytest.mark.parametrize("translation", ["free", "locked"])
def test_point_masses_at_the_hub_centre_give_the_papers_sum(translation):
    # Point masses on elastic links rooted at the hub centre can move in every
    # direction the hub rotation moves them, so at infinite frequency nothing
    # but the hub turns (J_hf = J0) and the paper's sum k = (J - J0)/J0 holds.
    # Zero tip inertia makes the link's tip rotations massless: condensed.
    J0 = np.array([400.0, 500.0, 300.0])
    links = []
    for axis, L, m in [
        ([1, 0, 0], 3.0, 20.0),
        ([0.3, -1, 0.5], 2.0, 35.0),
        ([0.2, 0.4, -1], 4.0, 15.0),
    ]:
        links.append(
            {
                "attach": [0, 0, 0],
                "axis": axis,
                "length": L,
                "bending": 900.0,
                "torsion": 500.0,
                "mass": m,
                "inertia": [[0.0] * 3 for _ in range(3)],
            }
        )
    doc = {"hub": {"mass": 300.0, "inertia": np.diag(J0).tolist()}, "platform": links}
    modes = _modes(doc, translation)
    assert len(modes.omega) == 3 * 2  # the 9 tip rotations carry no mass
    np.testing.assert_allclose(modes.hub_free_inertia, J0, rtol=1e-10)
    np.testing.assert_allclose(modes.k.sum(axis=0), (modes.inertia - J0) / J0, rtol=1e-9)


@pytest.mark.parametrize("p", [0.0, 0.5, 1.0, 2.0])
def test_hinged_rigid_panels_break_the_papers_sum(p):
    # A panel (mass m, inertia I about its CoM) hinged about z at p from the
    # pinned hub's centre, CoM at R = p + d. For a unit hub rate, the hinge
    # rate b that minimizes I (1 + b)^2 + m (R + d b)^2 leaves
    # J_hf = J0 + I m p^2/(I + m d^2): the paper's sum k = (J - J0)/J0 holds
    # only for a hinge at the centre (or a point mass); 1 + sum k = J/J_hf always.
    J0, m, I, d = 300.0, 40.0, 25.0, 1.0
    doc = {
        "hub": {"mass": 500.0, "inertia": np.diag([J0, J0, J0]).tolist()},
        "hinged_panel": [
            {
                "hinge": [p, 0.0, 0.0],
                "hinge_axis": [0, 0, 1],
                "arm": [d, 0.0, 0.0],
                "mass": m,
                "inertia": np.diag([5.0, 20.0, I]).tolist(),
                "stiffness": 500.0,
            }
        ],
    }
    modes = _modes(doc, "locked")
    J_hf = J0 + I * m * p**2 / (I + m * d**2)
    assert modes.hub_free_inertia[2] == pytest.approx(J_hf, rel=1e-12)
    assert modes.inertia[2] == pytest.approx(J0 + I + m * (p + d) ** 2, rel=1e-12)
    assert modes.k[0, 2] == pytest.approx(modes.inertia[2] / J_hf - 1.0, rel=1e-10)
    paper = (modes.inertia[2] - J0) / J0
    assert (paper > modes.k[0, 2] + 1e-3) == (p > 0.0)
    # About x the hinge frees nothing: the panel's 5 kg m^2 turns with the hub.
    assert modes.hub_free_inertia[0] == pytest.approx(J0 + 5.0, rel=1e-12)
    np.testing.assert_allclose(modes.k[:, 0], 0.0, atol=1e-14)


@pytest.mark.parametrize("N", [2, 3, 5])
def test_ring_of_identical_hinged_panels(N):
    # N identical panels around z, each free only in the xy plane: each couples
    # with the hub only through theta_z (and, free-floating, through x and y).
    # Pinned: N - 1 modes stay at the hub-fixed frequency with k = 0 on every
    # axis; free-floating: still N - 1 modes with k = 0.
    c, m, d, Izz = 800.0, 12.0, 1.5, 3.0
    panels = []
    for j in range(N):
        a = 2 * np.pi * j / N + 0.3
        radial = np.array([np.cos(a), np.sin(a), 0.0])
        panels.append(
            {
                "hinge": (1.2 * radial).tolist(),
                "hinge_axis": [0, 0, 1],
                "arm": (d * radial).tolist(),
                "mass": m,
                "inertia": np.diag([Izz, Izz, Izz]).tolist(),
                "stiffness": c,
            }
        )
    hub = {"mass": 400.0, "inertia": np.diag([200.0, 250.0, 150.0]).tolist()}
    doc = {"hub": hub, "hinged_panel": panels}
    hub_fixed = np.sqrt(c / (Izz + m * d**2))
    for translation in ("free", "locked"):
        modes = _modes(doc, translation)
        zero = np.zeros(len(modes.omega), bool)
        for cluster in modes.clusters:
            if np.all(np.abs(modes.k[cluster].sum(axis=0)) < 1e-12):
                zero[cluster] = True
        assert zero.sum() == N - 1
        assert np.all(modes.k[~zero, 2] > 1e-3)
        if translation == "locked":
            np.testing.assert_allclose(modes.omega[zero], hub_fixed, rtol=1e-10)


@pytest.mark.parametrize("translation", ["free", "locked"])
def test_identical_solar_panels_leave_n_minus_one_families(translation):
    # N identical panels on the same root couple identically with the hub:
    # N - 1 families, each a copy of the panel's hub-fixed spectrum (4 modes),
    # with k = 0 on every axis; one family carries all the excitability.
    N = 3
    panel = {
        "root": [0.4, 1.0, -0.3],
        "axis": [0.1, 1.0, 0.2],
        "normal": [1.0, -0.1, 0.0],
        "drive_angle_deg": 25.0,
        "masses": [20.0, 5.0, 4.0, 6.0],
        "lengths": [3.0, 4.0, 0.8, -0.6],
        "bending": [3000.0, 2500.0, 400.0, 500.0],
        "torsion": 300.0,
    }
    hub = {"mass": 800.0, "inertia": [[500.0, 10.0, -5.0], [10.0, 600.0, 8.0], [-5.0, 8.0, 400.0]]}
    hub_fixed = _hub_fixed_omega({"hub": hub, "solar_panel": [panel]})
    modes = _modes({"hub": hub, "solar_panel": [panel] * N}, translation)
    assert len(modes.omega) == 4 * N
    for w in hub_fixed:
        (cluster,) = [c for c in modes.clusters if abs(modes.omega[c[0]] - w) < 1e-8 * w]
        assert len(cluster) == N - 1
        np.testing.assert_allclose(modes.k[cluster].sum(axis=0), 0.0, atol=1e-12)


# ---------------------------------------------------------------------------
# The symbolic multibody derivation
# ---------------------------------------------------------------------------

HINGED = [
    {
        "hinge": [1.1, 0.3, -0.2],
        "hinge_axis": [0.0, 1.0, 0.2],
        "arm": [1.5, 0.1, 0.05],
        "mass": 100.0,
        "inertia": [[33.3, 1.0, 0.0], [1.0, 75.0, -2.0], [0.0, -2.0, 108.3]],
        "stiffness": 300.0,
    },
    {
        "hinge": [-0.9, 0.5, 0.4],
        "hinge_axis": [0.3, 0.0, 1.0],
        "arm": [-1.2, 0.4, 0.3],
        "mass": 60.0,
        "inertia": [[20.0, 0.0, 2.0], [0.0, 30.0, 0.0], [2.0, 0.0, 40.0]],
        "stiffness": 500.0,
    },
]
HUB_INERTIA = [[900.0, 10.0, -5.0], [10.0, 800.0, 3.0], [-5.0, 3.0, 600.0]]


@pytest.mark.parametrize("translation", ["free", "locked"])
@pytest.mark.parametrize("n_panels", [1, 2])
def test_sympy_lagrange_derivation_agrees(n_panels, translation):
    panels = HINGED[:n_panels]
    Ms, Ks = sympy_hinged_matrices(1000.0, HUB_INERTIA, panels, translation)
    doc = {"hub": {"mass": 1000.0, "inertia": HUB_INERTIA}, "hinged_panel": panels}
    M, K, _ = reference_matrices(doc, translation)
    assert Ms.shape == M.shape
    np.testing.assert_allclose(Ms, M, rtol=0, atol=1e-10 * np.abs(M).max())
    np.testing.assert_allclose(Ks, K, rtol=0, atol=1e-10 * np.abs(K).max())
    # Not a trivially equal pair: the panels couple with all three axes.
    assert np.all(np.abs(M[:3, -n_panels:]) > 1.0)
