"""Capture, outcome and pulses of closed-loop runs, against the rigid relay's closed forms."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from test_simulate import FLEX, RIGID, axis_model

import flexcraft
from flexcraft.control import PD, Relay
from flexcraft.errors import ClosedLoopWarning, ModelError
from flexcraft.simulate import simulate

J, GAMMA, DB = 100.0, 1.0, 0.01
F = GAMMA / J


def _peaks(sim):
    """|α| at each turning point (a sign change of the rate) of a finely sampled run."""
    turn = np.nonzero(np.sign(sim.rate[1:]) != np.sign(sim.rate[:-1]))[0]
    return np.maximum(np.abs(sim.alpha[turn]), np.abs(sim.alpha[turn + 1]))  # the sample nearer the turn


@pytest.mark.parametrize(("hysteresis", "outcome"), [(1e-6, "limit cycle"), (4e-4, "diverging")])
def test_a_relay_without_lead_adds_its_hysteresis_to_the_excursion_every_firing(hysteresis, outcome):
    # τ = 0: each firing does work Γ(α_on − α_off) = Γh on the rigid body, so the
    # turning points beyond the band grow as A_n = α0 + n h exactly: never
    # captured, limit-cycling (h → 0 is a neutral cycle) or diverging, and said so.
    # (h = 0 itself slides on the switching level: the core reports chattering.)
    a0, dt = 0.02, 0.01
    with pytest.warns(ClosedLoopWarning, match="diverges" if outcome == "diverging" else "limit-cycles"):
        sim = simulate(RIGID, Relay(GAMMA, DB, hysteresis=hysteresis), t_end=605.5,
                       t_eval=np.arange(0.0, 605.5 + dt / 2, dt), x0=(a0, 0.0))
    peaks = _peaks(sim)
    n = np.arange(len(peaks))
    # Sampling error at a turning point: ½ f (dt/2)²; the first turn is the start.
    np.testing.assert_allclose(peaks, a0 + n * hysteresis, rtol=0, atol=F * dt**2 / 8 + 1e-12)
    assert sim.capture_time is None and sim.outcome == outcome
    # The run ends coasting through the band, so every excursion beyond it holds
    # one turning point: the growth of the last quarter's excess over the
    # quarter before's, in closed form.
    assert abs(sim.alpha[-1]) < DB
    last, q = len(peaks) - 1, len(peaks) // 4
    assert sim.growth == pytest.approx((a0 + last * hysteresis - DB) / (a0 + (last - q) * hysteresis - DB), rel=1e-4)


def test_a_relay_with_lead_captures_when_the_coast_enters_the_band():
    # From rest at α0 > δ the jets fire until σ = α − τ f t₁ = δ − h, i.e.
    # ½ f t₁² + τ f t₁ = α0 − δ + h, then the craft coasts at v = f t₁ and enters
    # the band when α reaches δ; a rate v < 2fτ stops it inside on the far side,
    # and each later firing takes energy out (τ·2v > h): captured for good.
    a0, hy, tau, dt = 0.02, 0.002, 5.0, 0.01
    t1 = (-tau * F + np.sqrt((tau * F) ** 2 + 2 * F * (a0 - DB + hy))) / F
    v = F * t1
    t_c = t1 + (a0 - 0.5 * F * t1**2 - DB) / v
    with warnings.catch_warnings():
        warnings.simplefilter("error", ClosedLoopWarning)
        sim = simulate(RIGID, Relay(GAMMA, DB, hysteresis=hy, lead=tau), t_end=300.0,
                       t_eval=np.arange(0.0, 300.0 + dt / 2, dt), x0=(a0, 0.0))
    assert sim.outcome == "captured"
    assert t_c <= sim.capture_time < t_c + dt + 1e-9
    assert np.all(np.abs(sim.alpha[sim.t >= sim.capture_time]) <= DB)
    assert "captured in ±0.01 rad at t = " in str(sim) and "captured in" in sim._repr_html_()


def test_pulses_of_a_minimum_on_time_are_its_impulse_bit_and_below_it_warn():
    # min_on = t_m with a slow drift: every pulse lasts exactly t_m (Γ t_m N·m·s).
    j, gamma, db, tau, tm = 50.0, 0.5, 0.02, 1.0, 0.4
    model, law = axis_model([], [], inertia=j), Relay(gamma, db, lead=tau, min_on=tm)
    run = lambda **kw: simulate(model, law, t_end=500.0, x0=(0.0, gamma / j * tm / 2), **kw)  # noqa: E731
    with warnings.catch_warnings():
        warnings.simplefilter("error", ClosedLoopWarning)
        sim = run(min_impulse_bit=0.99 * gamma * tm)
    np.testing.assert_allclose(sim.pulses, gamma * tm, rtol=1e-9)
    assert sim.pulses.size == sim.firings
    with pytest.warns(ClosedLoopWarning, match=rf"^{sim.firings} of {sim.firings} thruster pulses deliver less"):
        run(min_impulse_bit=1.01 * gamma * tm)


def test_the_pulses_add_up_to_the_impulse_on_a_flexible_craft_and_three_axes():
    sim = simulate(FLEX, Relay(0.5, 2e-3, hysteresis=5e-4, lead=2.0), t_end=200.0, x0=(0.02, 0.0))
    assert sim.pulses.size == sim.firings > 5
    assert np.sum(sim.pulses) == pytest.approx(sim.impulse, rel=1e-12)
    m3 = flexcraft.modal_model(flexcraft.examples.load("eo_smallsat"), axis=None)
    sim3 = simulate(m3, Relay(0.05, [1e-3, 2e-3, 1e-3], hysteresis=2e-4, lead=2.0), t_end=100.0,
                    x0=[[0.01, -0.01, 0.005], [0.0, 0.0, 0.0]])
    assert sim3.pulses.size == sim3.firings
    assert np.sum(sim3.pulses) == pytest.approx(np.sum(sim3.impulse), rel=1e-12)
    np.testing.assert_array_equal(sim3.capture_band, [1e-3, 2e-3, 1e-3])
    inside = np.all(np.abs(sim3.alpha) <= sim3.capture_band, axis=1)
    after = sim3.t >= sim3.capture_time
    assert np.all(inside[after]) and not inside[np.nonzero(~after)[0][-1]]


def test_a_band_judges_any_law_and_only_a_relay_has_one_by_default():
    law = PD(20.0, 200.0, torque_limit=0.1)
    assert simulate(FLEX, law, t_end=100.0, x0=(0.01, 0.0)).capture_time is None
    sim = simulate(FLEX, law, t_end=300.0, x0=(0.01, 0.0), band=1e-3)
    last_out = sim.t[np.nonzero(np.abs(sim.alpha) > 1e-3)[0][-1]]
    assert sim.capture_time == pytest.approx(last_out + sim.t[1], abs=1e-9) and sim.outcome == "captured"
    assert "no band" in str(simulate(FLEX, law, t_end=10.0))
    for kw, name in [({"band": -1.0}, "band"), ({"band": [1e-3, 1e-3]}, "band"),
                     ({"min_impulse_bit": 0.0}, "min_impulse_bit"), ({"min_impulse_bit": np.nan}, "min_impulse_bit")]:
        with pytest.raises(ModelError, match=rf"^{name}:"):
            simulate(FLEX, law, t_end=1.0, **kw)
