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


def many_mode_model(n=41, seed=5):
    """A dominant low mode and n − 1 incommensurate modes in a band (2, 3) rad/s."""
    rng = np.random.default_rng(seed)
    omega = np.concatenate([[0.3], rng.uniform(2.0, 3.0, n - 1)])
    k = np.concatenate([[3.0], rng.uniform(0.5, 1.5, n - 1) * omega[1:] ** 2 * 1e-2])
    return axis_model(omega, k, inertia=100.0)


def test_equivalent_process_matches_the_exact_composite_of_the_non_dominant_modes():
    from scipy import stats

    from flexcraft.phase import equivalent_process

    m, f = many_mode_model(), 0.01
    p = equivalent_process(m, f, seed=3)
    assert p.dominant == 0 and list(p.modes) == list(range(1, m.n_modes))
    # The exact composite from rest (eq. 23): Σ_{i≠d} α̃_ci(1 − cos ω_i t), about its
    # centre x = Re z, z = −Σ a_i e^{iω_i t}; ż its closed-form derivative.
    a, w = f * m.k[1:] / m.omega[1:] ** 2, m.omega[1:]
    t = np.linspace(0.0, 4 * p.t[-1], 60_001)
    e = np.exp(1j * np.outer(t, w))
    z, dz = -(e * a).sum(axis=1), -(e * (1j * w * a)).sum(axis=1)
    x = z.real
    # Independent of the process: time averages of the composite give the
    # variance Σa²/2, the power-weighted mean frequency ⟨Im z̄ż⟩/⟨|z|²⟩ and
    # the spread from ⟨|ż|²⟩/⟨|z|²⟩ = ω̄² + σ_ω².
    power = np.mean(np.abs(z) ** 2)
    mean_w = np.mean((np.conj(z) * dz).imag) / power
    spread = np.sqrt(np.mean(np.abs(dz) ** 2) / power - mean_w**2)
    assert np.var(x) == pytest.approx(p.variance, rel=0.03)
    assert p.variance == pytest.approx(np.sum(a**2) / 2, rel=1e-12)
    assert p.mean_frequency == pytest.approx(mean_w, rel=5e-3)
    assert p.frequency_spread == pytest.approx(spread, rel=0.05)
    # The sample path of the process has the composite's statistics.
    assert np.var(p.alpha) == pytest.approx(np.var(x), rel=0.08)
    env2 = p.envelope**2
    assert np.sum(env2 * p.frequency) / np.sum(env2) == pytest.approx(mean_w, rel=0.01)
    # Envelopes: both Rayleigh with scale σ, and close to each other.
    rayleigh = stats.rayleigh(scale=p.sigma).cdf
    assert stats.kstest(np.abs(z), rayleigh).statistic < 0.03
    assert stats.kstest(p.envelope, rayleigh).statistic < 0.06
    assert stats.ks_2samp(np.abs(z), p.envelope).statistic < 0.06
    # A mistaken envelope scale (σ√2, the amplitude of one sinusoid) is far off.
    assert stats.kstest(p.envelope, stats.rayleigh(scale=p.sigma * np.sqrt(2)).cdf).statistic > 0.2


def test_equivalent_process_is_eq_21_and_its_rate_is_the_derivative():
    from flexcraft.phase import equivalent_process

    m = many_mode_model(9, seed=1)
    p = equivalent_process(m, 0.02, seed=7, n_samples=20_001, duration=50.0)
    # α_r = A_r cos(ω̄ t + φ_r).
    np.testing.assert_allclose(p.alpha, p.envelope * np.cos(p.mean_frequency * p.t + p.phase), atol=1e-12 * p.sigma)
    # β_r = α̇_r/ω_d: central differences of α_r.
    h = p.t[1] - p.t[0]
    fd = (p.alpha[2:] - p.alpha[:-2]) / (2 * h) / p.omega_d
    np.testing.assert_allclose(p.beta[1:-1], fd, atol=1e-4 * np.max(np.abs(p.beta)))
    # ω_r = d arg Z/dt: differences of the unwrapped phase.
    arg = np.unwrap(p.phase) + p.mean_frequency * p.t
    np.testing.assert_allclose(p.frequency[1:-1], (arg[2:] - arg[:-2]) / (2 * h), rtol=1e-3, atol=1e-3)
    alpha, beta = p.at(p.t[::1000])
    np.testing.assert_allclose(alpha, p.alpha[::1000], atol=1e-15)
    np.testing.assert_allclose(beta, p.beta[::1000], atol=1e-15)
    # Same seed, same process; the draws stay positive.
    q = equivalent_process(m, 0.02, seed=7, n_samples=20_001, duration=50.0)
    np.testing.assert_array_equal(q.alpha, p.alpha)
    assert np.all(p.frequencies > 0)


def test_equivalent_process_bad_inputs():
    from flexcraft.phase import equivalent_process

    with pytest.raises(ModelError, match="one flexure mode"):
        equivalent_process(axis_model([1.0], [1.0]), 1.0)
    with pytest.raises(ModelError, match="α̃_c = 0"):
        equivalent_process(axis_model([1.0, 2.0], [1.0, 0.0]), 1.0)
    m = many_mode_model(5)
    with pytest.raises(ModelError, match="n_samples"):
        equivalent_process(m, 1.0, n_samples=1)
    with pytest.raises(ModelError, match="duration"):
        equivalent_process(m, 1.0, duration=-1.0)
    with pytest.raises(ModelError, match="components"):
        equivalent_process(m, 1.0, components=0)


def test_core_outputs_match_numpy_on_three_axes_and_reject_bad_shapes():
    """phase_outputs (the one pass behind every Simulation) against numpy: the
    sensor θ̄ + Lᵀη, α̃ = L η per mode and axis, and ½θ̄̇ᵀJθ̄̇ + Σ½(η̇² + ω²η²)
    with a non-diagonal inertia (R = J⁻¹ inverted back)."""
    from flexcraft import _core
    from flexcraft.phase import Plant

    rng = np.random.default_rng(3)
    inertia = np.array([[300.0, 20.0, -5.0], [20.0, 250.0, 8.0], [-5.0, 8.0, 400.0]])
    gain = rng.normal(0.0, 0.02, (4, 3))
    omega = np.array([0.5, 1.2, 2.0, 3.3])
    pl = Plant(3, np.linalg.inv(inertia), omega, np.zeros(4), gain)
    states = rng.normal(size=(5, 14))
    out = _core.phase_outputs(pl.native, states)
    eta, deta = states[:, 6::2], states[:, 7::2]
    np.testing.assert_allclose(out["alpha"], states[:, :3] + eta @ gain, rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(out["rate"], states[:, 3:6] + deta @ gain, rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(out["modal"], eta[:, :, None] * gain[None], rtol=1e-15)
    rate = states[:, 3:6]
    energy = 0.5 * np.einsum("ti,ij,tj->t", rate, inertia, rate) + 0.5 * np.sum(deta**2 + (omega * eta) ** 2, axis=1)
    np.testing.assert_allclose(out["energy"], energy, rtol=1e-12)
    assert "work" not in out
    with pytest.raises(ModelError, match="states"):
        _core.phase_outputs(pl.native, states[:, :10])
    seg = (np.array([0.0, 1.0]), np.ones((1, 3)), np.zeros((3, 3)), np.array([0.0, 0.5, 1.0, 1.0, 1.0]))
    with pytest.raises(ModelError, match="bound_attitude"):
        _core.phase_outputs(pl.native, states, seg)
