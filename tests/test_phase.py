"""Exact propagation and the double phase plane against independent routes."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from flexcraft.errors import ModelError
from flexcraft.modal import ModalModel
from flexcraft.phase import alpha_star, double_phase_plane, propagate, washout
from flexcraft.simulate import simulate
from flexcraft.control import OpenLoop


def axis_model(omega, k, inertia=120.0, name="test", mechanism_k=()):
    omega, k = np.asarray(omega, float), np.asarray(k, float)
    mk = np.asarray(mechanism_k, float)
    return ModalModel(axis="x", omega=omega, k=k, inertia=inertia, participation=np.sqrt(k / inertia),
                      mechanism_k=mk, mechanism_participation=np.sqrt(mk / inertia), clusters=(),
                      translation="free", name=name)


def reference(model, torque, dt, x0, zeta):
    """solve_ivp of eq. 13 in the paper's coordinates, restarted at every interval."""
    j, w, k, g = model.inertia, model.omega, model.k, model.rigid_gain
    y = np.array(x0, float)
    out = [y[0] + y[2::2].sum()]
    for tq, h in zip(torque, dt):
        f = tq / j

        def rhs(_t, s):
            ds = np.empty_like(s)
            ds[0], ds[1] = s[1], g * f
            ds[2::2] = s[3::2]
            ds[3::2] = k * f - w**2 * s[2::2] - 2 * zeta * w * s[3::2]
            return ds

        y = solve_ivp(rhs, (0, h), y, method="DOP853", rtol=1e-12, atol=1e-15).y[:, -1]
        out.append(y[0] + y[2::2].sum())
    return np.array(out), y


def test_propagation_matches_solve_ivp_over_many_intervals():
    m = axis_model([0.3, 1.7, 4.2], [2.5, 0.4, 0.05])
    rng = np.random.default_rng(3)
    n = 60
    torque = rng.choice([-1.0, 0.0, 1.0], n) * 0.8
    dt = rng.uniform(0.05, 3.0, n)
    x0 = np.array([0.01, -0.002, 0.001, 0.0, -0.0005, 0.001, 0.0, 0.0])
    zeta = np.array([0.0, 0.01, 0.05])
    p = propagate(m, torque, dt, x0=x0, damping=zeta)
    ref, y_end = reference(m, torque, dt, x0, zeta)
    np.testing.assert_allclose(p.alpha, ref, rtol=1e-10, atol=1e-13)
    # Final modal state back in the paper's coordinates α̃_i = c_i η_i.
    c = np.sqrt(m.k / m.inertia)
    np.testing.assert_allclose(p.state[2::2] * c, y_end[2::2], rtol=1e-9, atol=1e-13)


def test_step_from_rest_is_eq_22_23():
    m = axis_model([0.4, 2.0], [3.0, 0.2], mechanism_k=[0.5])
    f = 0.02
    t = np.linspace(0, 30, 7)
    p = propagate(m, np.full(6, f * m.inertia), np.diff(t))
    want = m.rigid_gain * f * t**2 / 2 + (m.alpha_c(f) * (1 - np.cos(np.outer(t, m.omega)))).sum(axis=1)
    np.testing.assert_allclose(p.alpha, want, rtol=1e-12)
    np.testing.assert_allclose(p.rate[-1], m.rigid_gain * f * 30 + np.sum(m.alpha_c(f) * m.omega * np.sin(30 * m.omega)),
                               rtol=1e-12)


def test_alpha_star_is_the_crossing_of_eq_26_and_27():
    m = axis_model([0.6, 3.0], [3.2, 0.1])
    f = 0.05
    w, k = m.omega[0], m.k[0]
    ac = f * k / w**2
    # In (α, α̇): parabola α̇² = 2fα, ellipse α̇²/ω² + (α − α_c)² = α_c².
    gap = lambda a: 2 * f * a / w**2 + (a - ac) ** 2 - ac**2  # noqa: E731
    root = brentq(gap, 1e-9 * ac, 2 * ac)
    assert alpha_star(m, f) == pytest.approx(root, rel=1e-12)
    assert alpha_star(m, f) == pytest.approx(2 * f * (k - 1) / w**2, rel=1e-15)


def test_washout_width_by_hand():
    m = axis_model([0.5, 1.0, 2.0], [1.0, 2.0, 0.8])
    ac = np.array([1 / 0.25, 2.0, 0.2])
    r = washout(m)
    assert r["dominant"] == 0
    assert r["chi"] == pytest.approx((2.0 + 0.2) / 4.0)
    assert r["width"] == pytest.approx(2.2)
    np.testing.assert_allclose(r["alpha_c"], ac)


def test_double_phase_plane_parabola_and_circle_under_constant_torque():
    m = axis_model([0.5, 2.0, 5.0], [3.0, 0.3, 0.2])
    gamma = 1.5
    sim = simulate(m, OpenLoop(gamma), t_end=40.0, t_eval=np.linspace(0, 40, 801))
    dpp = double_phase_plane(sim, m)
    f = gamma / m.inertia
    acd = f * m.k[0] / m.omega[0] ** 2
    # eq. 16 from rest: ᾱ = k_d β̄²/(2 α̃_c(u)).
    np.testing.assert_allclose(dpp.rigid, m.k[0] * dpp.rigid_beta**2 / (2 * acd), rtol=1e-10, atol=1e-15)
    # eq. 17–18: a circle of radius α̃_cd about (α̃_cd, 0).
    np.testing.assert_allclose(dpp.centre, acd)
    np.testing.assert_allclose(dpp.rho, acd, rtol=1e-10)
    # eq. 19: the phase turns clockwise at ω_d, starting at π.
    turn = np.angle(np.exp(1j * (dpp.phi - (m.omega[0] * dpp.t + np.pi))))
    np.testing.assert_allclose(turn, 0.0, atol=1e-9)
    assert dpp.width == pytest.approx(washout(m, f)["width"])
    # The noisy ring's mean radius is α̃_cΣ-ish: within the ring width of α̃_cd.
    assert abs(dpp.mean_radius - acd) <= dpp.width


def test_bad_inputs_are_model_errors():
    m = axis_model([1.0], [1.0])
    with pytest.raises(ModelError, match="damping"):
        propagate(m, [1.0], [1.0], damping=1.0)
    with pytest.raises(ModelError, match="dt"):
        propagate(m, [1.0], [-1.0])
    with pytest.raises(ModelError, match="x0"):
        propagate(m, [1.0], [1.0], x0=[1.0, 2.0, 3.0])
    with pytest.raises(ModelError, match="mode"):
        alpha_star(m, 1.0, mode=3)
