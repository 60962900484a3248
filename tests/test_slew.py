"""Vibration-free slews: closed forms by hand, independent propagation, the unplanned bang-bang."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import example, given, settings, strategies as st
from scipy.linalg import expm

import flexcraft
from flexcraft.errors import ModelError
from flexcraft.modal import ModalModel
from flexcraft.slew import bang_bang, plan_slew, residual_amplitude


def axis_model(omega, k, inertia=100.0, name="test"):
    omega, k = np.asarray(omega, float), np.asarray(k, float)
    return ModalModel(axis="x", omega=omega, k=k, inertia=inertia, participation=np.sqrt(k / inertia),
                      mechanism_k=np.zeros(0), mechanism_participation=np.zeros(0), clusters=(),
                      translation="free", name=name)


FULL = axis_model([0.9, 2.3, 5.1, 14.0], [2.5, 1.2, 0.4, 0.002], name="full")


def expm_flight(model, bounds, torques):
    """State [ᾱ, ᾱ̇, α̃_1, α̃̇_1, …] after piecewise-constant torques, by the state-space matrix exponential."""
    a, b, _, _ = model.to_state_space()
    n = a.shape[0]
    x = np.zeros(n)
    for h, tq in zip(np.diff(bounds), torques):
        aug = np.zeros((n + 1, n + 1))
        aug[:n, :n], aug[:n, n] = a, b[:, 0] * tq
        x = (expm(aug * h) @ np.append(x, 1.0))[:n]
    return x


def amplitudes(model, x):
    """Modal amplitudes √(α̃² + (α̃̇/ω)²), rad."""
    return np.hypot(x[2::2], x[3::2] / model.omega)


def test_one_mode_minimum_time_is_the_best_whole_number_of_periods():
    # By hand: pulse width or pulse spacing a = m·2π/ω, T = a + θ'/a, θ' = θ/f.
    m = axis_model([0.8], [2.0])
    theta, gamma = 0.2, 1.0
    f = gamma / m.inertia
    th = theta / f
    a = np.arange(1, 40) * 2 * np.pi / 0.8
    best = np.min(a + th / a)
    plan = plan_slew(m, theta, gamma, starts=48)
    assert plan.duration == pytest.approx(best, rel=1e-10)
    assert plan.rigid_time == pytest.approx(2 * np.sqrt(th), rel=1e-14)
    # One accelerating pulse and its braking mirror image: two firings.
    assert plan.firings == 2 and list(plan.levels) == [1, 0, -1]
    x = expm_flight(m, plan.bounds, plan.levels * gamma)
    assert amplitudes(m, x)[0] < 1e-9 * plan.alpha_c[0]
    assert x[0] == pytest.approx(theta, rel=1e-10) and abs(x[1]) < 1e-12 * theta


def test_one_mode_minimum_propellant_spends_the_longest_whole_period_spacing():
    # On-time 2τ with τ = θ'/s, s = m·2π/ω the spacing of the pulses, s + τ ≤ t_max.
    m = axis_model([0.8], [2.0])
    theta, gamma, t_max = 0.2, 1.0, 60.0
    th = theta / (gamma / m.inertia)
    s = np.arange(1, 40) * 2 * np.pi / 0.8
    ok = (s + th / s <= t_max) & (s * s >= th)
    plan = plan_slew(m, theta, gamma, objective="propellant", t_max=t_max, starts=48)
    assert plan.on_time == pytest.approx(2 * th / s[ok].max(), rel=1e-9)
    assert plan.duration <= t_max + 1e-9
    assert plan.impulse == pytest.approx(gamma * plan.on_time)


def test_planned_slew_leaves_every_kept_mode_at_rest_by_independent_propagation():
    theta, gamma = 0.15, 2.0
    plan = plan_slew(FULL, theta, gamma, modes=[0, 1, 2], starts=24)
    assert len(plan.modes) == 3 and plan.firings == 4  # ⌈(3 + 1)/2⌉ = 2 pulses each way
    x = expm_flight(FULL, plan.bounds, plan.levels * gamma)
    amp = amplitudes(FULL, x)
    assert np.all(amp[:3] < 1e-9 * plan.alpha_c)
    # The uncancelled fourth mode keeps the residual the closed form predicts.
    ac = FULL.alpha_c(gamma / FULL.inertia)
    assert amp[3] == pytest.approx(residual_amplitude(plan.bounds, plan.levels, FULL.omega[3:], ac[3:])[0], rel=1e-6)
    assert amp[3] > 1e-3 * ac[3]
    # Rest to rest of the rigid mode.
    assert x[0] == pytest.approx(theta, rel=1e-10) and abs(x[1]) < 1e-12
    assert plan.duration >= plan.rigid_time


def test_unplanned_bang_bang_leaves_four_sin_squared_of_a_quarter_period():
    theta, gamma = 0.15, 2.0
    bb = bang_bang(FULL, theta, gamma)
    t0 = bb.rigid_time
    ac = FULL.alpha_c(gamma / FULL.inertia)
    expected = 4 * ac * np.sin(FULL.omega * t0 / 4) ** 2
    x = expm_flight(FULL, bb.bounds, bb.levels * gamma)
    np.testing.assert_allclose(amplitudes(FULL, x), expected, rtol=1e-7)
    np.testing.assert_allclose(bb.fly(FULL).residual, expected, rtol=1e-9)
    assert x[0] == pytest.approx(theta, rel=1e-12) and abs(x[1]) < 1e-14
    # The planned slew on the same modes removes what the bang-bang leaves.
    plan = plan_slew(FULL, theta, gamma, modes=[0, 1], starts=24)
    flight = plan.fly(FULL)
    assert np.all(flight.relative_residual[:2] < 1e-9)
    assert expected[0] > ac[0]  # the bang-bang leaves mode 1 swinging at more than its α_c


def test_plan_on_the_reduced_model_flown_on_the_full_one():
    theta, gamma = 0.1, 2.0
    red = flexcraft.reduce(FULL, threshold=0.1, f=gamma / FULL.inertia)
    plan = plan_slew(FULL, theta, gamma, starts=16)
    np.testing.assert_array_equal(plan.modes, red.kept)
    flight = plan.fly(FULL, t_end=2 * plan.duration)
    kept = plan.modes
    dropped = np.setdiff1d(np.arange(FULL.n_modes), kept)
    assert np.all(flight.relative_residual[kept] < 1e-9)
    ac = FULL.alpha_c(gamma / FULL.inertia)
    np.testing.assert_allclose(flight.residual[dropped],
                               residual_amplitude(plan.bounds, plan.levels, FULL.omega[dropped], ac[dropped]), rtol=1e-8)
    assert flight.final_angle == pytest.approx(theta, rel=1e-12) and abs(flight.final_rate) < 1e-14
    # Once the jets are off, the sensor holds still up to the dropped modes' vibration.
    sim = flight.simulation
    after = sim.t > plan.duration
    assert np.max(np.abs(sim.alpha[after] - theta)) < 1.01 * np.sum(flight.residual[dropped]) + 1e-12
    assert np.all(sim.torque[after] == 0)


def test_negative_angle_mirrors_the_plan():
    pos = plan_slew(FULL, 0.1, 2.0, modes=[0], starts=16)
    neg = plan_slew(FULL, -0.1, 2.0, modes=[0], starts=16)
    np.testing.assert_allclose(neg.bounds, pos.bounds, rtol=1e-12)
    np.testing.assert_array_equal(neg.levels, -pos.levels)
    assert neg.fly(FULL).final_angle == pytest.approx(-0.1, rel=1e-12)


def test_thruster_clock_residual_shrinks_with_the_period():
    plan = plan_slew(FULL, 0.1, 2.0, modes=[0, 1], starts=16)
    coarse = plan.fly(FULL, period=0.05).relative_residual[:2].max()
    fine = plan.fly(FULL, period=0.005).relative_residual[:2].max()
    assert 1e-9 < fine < coarse < 0.5
    assert fine < 0.3 * coarse


def test_minimum_pulse_is_respected():
    free = plan_slew(FULL, 0.1, 2.0, modes=[0, 1], starts=24)
    assert np.diff(free.bounds)[free.levels != 0].min() < 0.25  # the unconstrained plan has a short pulse
    plan = plan_slew(FULL, 0.1, 2.0, modes=[0, 1], min_pulse=0.3, starts=24)
    widths = np.diff(plan.bounds)[plan.levels != 0]
    assert np.all(widths >= 0.3 - 1e-9) and widths.min() == pytest.approx(0.3, abs=1e-9)
    assert np.all(plan.residual < 1e-12 * plan.alpha_c)
    assert plan.duration >= free.duration - 1e-9


@settings(max_examples=6, deadline=None)
@given(w1=st.floats(0.3, 2.0), ratio=st.floats(1.5, 4.0), theta=st.floats(0.02, 0.5))
@example(w1=1.79296875, ratio=3.0, theta=0.25)  # a pulse of zero width: found by a long run
def test_two_mode_plans_cancel_both_modes(w1, ratio, theta):
    m = axis_model([w1, w1 * ratio], [2.0, 0.8])
    plan = plan_slew(m, theta, 1.0, modes=[0, 1], starts=16)
    assert np.all(plan.residual < 1e-10 * plan.alpha_c)
    x = expm_flight(m, plan.bounds, plan.levels * 1.0)
    assert np.all(amplitudes(m, x) < 1e-8 * plan.alpha_c)
    assert x[0] == pytest.approx(theta, rel=1e-9)


def test_bad_arguments():
    with pytest.raises(ModelError, match="one axis"):
        plan_slew(flexcraft.modal_model(flexcraft.examples.load("eo_smallsat"), None), 0.1, 1.0)
    with pytest.raises(ModelError, match="angle"):
        plan_slew(FULL, 0.0, 1.0)
    with pytest.raises(ModelError, match="torque"):
        plan_slew(FULL, 0.1, -1.0)
    with pytest.raises(ModelError, match="t_max"):
        plan_slew(FULL, 0.1, 1.0, objective="propellant")
    with pytest.raises(ModelError, match="T₀"):
        plan_slew(FULL, 0.1, 1.0, t_max=1.0)
    with pytest.raises(ModelError, match="pulses"):
        plan_slew(FULL, 0.1, 1.0, modes=[0, 1, 2], pulses=1)
    with pytest.raises(ModelError, match="modes"):
        plan_slew(FULL, 0.1, 1.0, modes=[7])
    with pytest.raises(ModelError, match="objective"):
        plan_slew(FULL, 0.1, 1.0, objective="fuel")
    plan = plan_slew(FULL, 0.1, 1.0, modes=[0], starts=4)
    with pytest.raises(ModelError, match="t_end"):
        plan.fly(FULL, t_end=plan.duration / 2)


def test_slew_plane_draws_the_planned_circles_back_to_the_origin():
    import matplotlib

    matplotlib.use("Agg")
    from flexcraft import plot

    plan = plan_slew(FULL, 0.1, 2.0, modes=[0, 1], starts=16)
    flight = plan.fly(FULL)
    ref = bang_bang(FULL, 0.1, 2.0).fly(FULL, t_end=flight.simulation.t[-1])
    ax = plot.slew_plane(flight, reference=ref)
    planned, switches, unplanned, ring, centres = ax.lines
    d = 0  # the planned mode of largest α_c
    np.testing.assert_allclose(planned.get_xdata(), flight.simulation.modal[:, d])
    np.testing.assert_allclose(planned.get_ydata(), flight.simulation.modal_rate[:, d] / FULL.omega[d])
    assert abs(planned.get_xdata()[-1]) < 1e-12 and abs(planned.get_ydata()[-1]) < 1e-12
    assert len(switches.get_xdata()) == len(plan.switch_times)
    assert np.hypot(ring.get_xdata(), ring.get_ydata()) == pytest.approx(ref.residual[d])
    np.testing.assert_allclose(centres.get_xdata(), [-flight.alpha_c[d], 0, flight.alpha_c[d]])
    assert "mode 1" in ax.get_title() and "β̃_1" in ax.get_ylabel()
    ax.figure.canvas.draw()
    with pytest.raises(ModelError, match="mode"):
        plot.slew_plane(flight, mode=9)


def test_cli_slew_json_and_figure(tmp_path, capsys):
    import json

    from flexcraft.cli import main

    out = tmp_path / "slew.png"
    path = flexcraft.examples.path("eo_smallsat")
    code = main(["slew", str(path), "--axis", "x", "--angle-deg", "5", "--torque", "0.5", "--starts", "16",
                 "--json", "--out", str(out)])
    assert code == 0
    report = json.loads(capsys.readouterr().out)
    assert report["final_angle"] == pytest.approx(np.radians(5), rel=1e-10)
    kept = report["modes"]
    assert kept and max(report["relative_residual"][i] for i in kept) < 1e-9
    assert min(report["bang_bang_residual"][i] / report["alpha_c"][j] for j, i in enumerate(kept)) > 1e-6
    assert report["switch_times"][0] == 0 and report["switch_times"][-1] == pytest.approx(report["duration"])
    assert out.stat().st_size > 10_000
    assert main(["slew", str(path), "--axis", "x", "--angle-deg", "5", "--torque", "-1"]) == 2
    assert "torque" in capsys.readouterr().err
