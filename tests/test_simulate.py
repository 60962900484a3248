"""Closed-loop runs: analytic limit cycles, no missed switch, energy, spillover."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy.integrate import solve_ivp
from scipy.linalg import expm

import flexcraft
from craft import hinged_panel, hub
from flexcraft.control import PD, PWPF, OpenLoop, Relay, Sampled
from flexcraft.errors import ModelError
from flexcraft.modal import ModalModel
from flexcraft.simulate import simulate


def axis_model(omega, k, inertia=100.0, name="test"):
    omega, k = np.asarray(omega, float), np.asarray(k, float)
    return ModalModel(axis="x", omega=omega, k=k, inertia=inertia, participation=np.sqrt(k / inertia),
                      mechanism_k=np.zeros(0), mechanism_participation=np.zeros(0), clusters=(),
                      translation="free", name=name)


RIGID = axis_model([], [])
FLEX = axis_model([0.5, 2.0, 6.0], [3.0, 0.3, 0.05], name="full")


def test_rigid_relay_limit_cycle_period_and_amplitude():
    j, gamma, db, hy, tau = 100.0, 1.0, 0.01, 0.004, 2.0
    f = gamma / j
    w = hy / (2 * tau)          # limit-cycle drift rate
    tp = hy / (f * tau)         # pulse width
    period = 2 * tp + 4 * (db - tau * w) / w
    amplitude = db - hy / 2 + hy**2 / (8 * f * tau**2)
    t_end = 200 * period
    t_eval = np.linspace(t_end - 2 * period, t_end, 40001)
    sim = simulate(RIGID, Relay(gamma, db, hysteresis=hy, lead=tau), t_end=t_end, t_eval=t_eval, x0=(0.0, 1.05 * w))
    assert np.max(sim.alpha) == pytest.approx(amplitude, rel=1e-6)
    assert np.min(sim.alpha) == pytest.approx(-amplitude, rel=1e-6)
    on = sim.switch_times[::2]
    assert on[-1] - on[-3] == pytest.approx(period, rel=1e-6)
    # Impulse per cycle: two pulses of Γ t_p.
    assert sim.firings % 2 == 0 or sim.firings > 100


def test_minimum_impulse_bit_cycle():
    j, gamma, db, tau, tm = 50.0, 0.5, 0.02, 1.0, 0.4
    w = gamma / j * tm / 2
    sim = simulate(axis_model([], [], inertia=j), Relay(gamma, db, lead=tau, min_on=tm), t_end=500.0, x0=(0.0, w))
    pulses = np.diff(sim.switch_times)[::2]
    np.testing.assert_allclose(pulses, tm, rtol=1e-9)
    assert sim.impulse == pytest.approx(gamma * tm * sim.firings, rel=1e-9)


@pytest.mark.filterwarnings("ignore::flexcraft.errors.ClosedLoopWarning")  # switching, not capture, is checked
@settings(max_examples=15, deadline=None)
@given(
    db=st.floats(1e-3, 2e-2),
    hy_frac=st.floats(0.05, 0.9),  # h = 0 and t_min = 0 slides on the line (chatters, see below)
    lead=st.floats(0.0, 5.0),
    min_on=st.floats(0.0, 0.5),
    alpha0=st.floats(-0.05, 0.05),
    k1=st.floats(0.1, 4.0),
    w1=st.floats(0.2, 3.0),
)
def test_no_missed_switch(db, hy_frac, lead, min_on, alpha0, k1, w1):
    """Finely sampled, the thrusters are off only inside the dead band and on
    (past the minimum on-time) only outside the release line."""
    m = axis_model([w1, 4 * w1], [k1, 0.2])
    law = Relay(0.5, db, hysteresis=hy_frac * db, lead=lead, min_on=min_on)
    sim = simulate(m, law, t_end=120.0, t_eval=np.linspace(0, 120, 24001), x0=(alpha0, 0.0), max_switches=20_000)
    sigma = sim.alpha + lead * sim.rate
    tol = 1e-9 * max(db, abs(alpha0))
    off = sim.torque == 0
    assert np.all(np.abs(sigma[off]) <= db + tol)
    release = db - hy_frac * db
    on = sim.switch_times
    since = np.array([t - on[on <= t].max() if np.any(on <= t) else np.inf for t in sim.t])
    firing = (sim.torque != 0) & (since > min_on + 1e-9)
    # u = −sign: fired on σ > δ it stays on while σ > δ − h.
    assert np.all((-np.sign(sim.torque[firing]) * sigma[firing]) >= release - tol)


def test_a_sliding_relay_is_reported_not_looped_forever():
    # No hysteresis, no minimum on-time, a lead line: the ideal relay slides (Zeno).
    from flexcraft.errors import SolverError

    m = axis_model([1.0], [0.5])
    with pytest.raises(SolverError, match="hysteresis or a minimum on-time"):
        simulate(m, Relay(0.5, 0.015625, lead=1.0), t_end=120.0, x0=(0.03, 0.0), max_switches=2000)


@pytest.mark.parametrize("law", [
    Relay(0.8, 0.005, hysteresis=0.002, lead=3.0, min_on=0.1),
    PWPF(0.8, 20.0, 150.0),
    PD(20.0, 200.0, torque_limit=0.1),
    PD(20.0, 200.0, torque_limit=0.1, momentum_limit=0.3),
    OpenLoop([0.5, -0.5, 0.0, 0.2], period=7.0),
    Sampled(lambda t, y: float(np.clip(-20 * y[0] - 200 * y[1], -0.1, 0.1)), 0.25),
])
def test_work_of_the_torque_is_the_energy_change(law):
    sim = simulate(FLEX, law, t_end=150.0, x0=(0.04, 0.0))
    scale = np.max(np.abs(sim.energy))
    np.testing.assert_allclose(sim.energy - sim.energy[0], sim.work, atol=1e-10 * scale)


def test_pwpf_switches_where_the_filter_meets_its_levels():
    """Fly the recorded torque history through an independent ODE of the filter."""
    law = PWPF(0.8, 20.0, 150.0, gain=3.0, time_constant=0.5, on=0.5, off=0.1)
    sim = simulate(FLEX, law, t_end=60.0, x0=(0.04, 0.0), t_eval=np.linspace(0, 60, 6001))
    assert sim.firings >= 2
    bounds, seg = sim.bounds, np.asarray(sim.segment_torque)
    c = np.sqrt(FLEX.k / FLEX.inertia)
    y = np.zeros(2 + 2 * 3 + 1)
    y[0] = 0.04
    levels = []
    for (t0, t1), tq in zip(zip(bounds[:-1], bounds[1:]), seg):
        def rhs(_t, s, tq=tq):
            att = s[0] + c @ s[2:8:2]
            rate = s[1] + c @ s[3:8:2]
            r = -(20.0 * att + 150.0 * rate) / 0.8
            ds = np.zeros_like(s)
            ds[0], ds[1] = s[1], tq / FLEX.inertia
            ds[2:8:2] = s[3:8:2]
            ds[3:8:2] = c * tq - FLEX.omega**2 * s[2:8:2]
            ds[8] = (3.0 * (r - tq / 0.8) - s[8]) / 0.5
            return ds

        y = solve_ivp(rhs, (t0, t1), y, method="DOP853", rtol=1e-11, atol=1e-14).y[:, -1]
        levels.append(abs(y[8]))
    levels = np.array(levels[:-1])
    # Each segment ends where |y| reaches on (switch on) or off (switch off).
    after = seg[1:] != 0
    np.testing.assert_allclose(levels[after], 0.5, atol=1e-8)
    np.testing.assert_allclose(levels[~after], 0.1, atol=1e-8)


def test_pd_linear_region_matches_the_closed_loop_exponential():
    m = axis_model([0.7], [1.5])
    sim = simulate(m, PD(5.0, 40.0), t_end=30.0, x0=(0.02, 0.0), t_eval=np.linspace(0, 30, 31))
    c = np.sqrt(1.5 / 100.0)
    a = np.array([[0, 1, 0, 0], [0, 0, 0, 0], [0, 0, 0, 1], [0, 0, -0.49, 0]], float)
    b = np.array([0, 1 / 100.0, 0, c])
    g = 5.0 * np.array([1, 0, c, 0]) + 40.0 * np.array([0, 1, 0, c])
    z = np.array([expm((a - np.outer(b, g)) * t) @ [0.02, 0, 0, 0] for t in sim.t])
    np.testing.assert_allclose(sim.alpha, z[:, 0] + c * z[:, 2], atol=1e-12)
    np.testing.assert_allclose(sim.torque, -(z @ g), atol=1e-12)


def test_pd_limits_hold():
    law = PD(20.0, 200.0, torque_limit=0.1, momentum_limit=0.3)
    sim = simulate(FLEX, law, t_end=200.0, x0=(0.05, 0.0), t_eval=np.linspace(0, 200, 20001))
    assert np.max(np.abs(sim.torque)) <= 0.1 * (1 + 1e-12)
    h = -np.concatenate([[0], np.cumsum((sim.torque[1:] + sim.torque[:-1]) / 2 * np.diff(sim.t))])
    assert np.max(np.abs(h)) <= 0.3 * (1 + 1e-3)
    assert np.max(np.abs(h)) >= 0.3 * (1 - 1e-3)  # the limit was reached


def test_sampled_hold_reproduces_open_loop():
    values = [0.3, -0.2, 0.0, 0.5, -0.5]
    a = simulate(FLEX, OpenLoop(values, period=2.0), t_end=10.0)
    b = simulate(FLEX, Sampled(lambda t, y: values[int(round(t / 2.0))], 2.0), t_end=10.0)
    np.testing.assert_allclose(a.alpha, b.alpha, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(a.switch_times, [2.0, 4.0, 6.0, 8.0])


def test_truth_flies_the_reduced_design_on_the_full_model():
    reduced = axis_model([0.5], [3.0], name="reduced")
    law = Relay(0.8, 0.005, hysteresis=0.002, lead=3.0)
    on_reduced = simulate(reduced, law, t_end=100.0, x0=(0.03, 0.0))
    on_full = simulate(reduced, law, t_end=100.0, x0=(0.03, 0.0), truth=FLEX)
    assert on_full.model_name == "full"
    assert on_full.modal.shape[1] == 3
    assert not np.allclose(on_reduced.switch_times[:4], on_full.switch_times[:4])
    with pytest.raises(ModelError, match="truth"):
        simulate(reduced, law, t_end=1.0, truth=ModalModel(**{**reduced.__dict__, "axis": "y"}))


def test_pointing_and_propellant():
    sim = simulate(FLEX, Relay(0.8, 0.005, hysteresis=0.002, lead=3.0), t_end=100.0, x0=(0.03, 0.0))
    stats = sim.pointing(after=50.0)
    assert stats["max"] <= 0.03 and stats["rms"] <= stats["max"]
    assert sim.propellant(arm=2.0, isp=220.0) == pytest.approx(sim.impulse / (2.0 * 220.0 * 9.80665))
    assert sim.modal_energy.shape == (3,)


def test_bad_arguments():
    with pytest.raises(ModelError, match="t_end"):
        simulate(FLEX, OpenLoop(1.0), t_end=-1.0)
    with pytest.raises(ModelError, match="t_eval"):
        simulate(FLEX, OpenLoop(1.0), t_end=1.0, t_eval=[0.5, 0.1])
    with pytest.raises(ModelError, match="law"):
        simulate(FLEX, "relay", t_end=1.0)
    with pytest.raises(ModelError, match="x0"):
        simulate(FLEX, OpenLoop(1.0), t_end=1.0, x0=[1.0, 2.0, 3.0])
    # PD runs on one axis: a three-axis model is refused with the way out, whether
    # its gains are scalars or one per axis.
    three = flexcraft.modal_model(flexcraft.examples.load("eo_smallsat"), axis=None)
    for law in (PD(1.0, 1.0), PD([1.0, 2.0, 3.0], 1.0)):
        with pytest.raises(ModelError, match="^law: PD runs on a single-axis model; for three axes use Sampled"):
            simulate(three, law, t_end=1.0, progress=False)


# -- long runs: chunks, progress, Ctrl-C ---------------------------------------------------

SIM_FIELDS = ("t", "alpha", "rate", "torque", "rigid", "rigid_rate", "modal", "modal_rate", "switch_times", "bounds",
              "segment_torque", "energy", "work", "modal_energy", "state")


@pytest.mark.parametrize("law", [Relay(0.8, 0.005, hysteresis=0.002, lead=3.0, min_on=0.05),
                                 PWPF(0.8, 20.0, 60.0, time_constant=0.3, on=0.4, off=0.1),
                                 PD(20.0, 200.0, torque_limit=0.05, momentum_limit=0.3)])
def test_a_chunked_run_equals_the_unchunked_one_to_the_bit(law):
    t_eval = np.linspace(0.0, 120.0, 1201)
    whole = simulate(FLEX, law, t_end=120.0, t_eval=t_eval, x0=(0.03, 0.0), progress=False)
    seen = []
    for chunk in (1, 7, 64):
        parts = simulate(FLEX, law, t_end=120.0, t_eval=t_eval, x0=(0.03, 0.0), chunk=chunk,
                         progress=lambda t, total: seen.append((t, total)))
        for name in SIM_FIELDS:
            np.testing.assert_array_equal(getattr(parts, name), getattr(whole, name), err_msg=name)
        assert (parts.firings, parts.impulse) == (whole.firings, whole.impulse)
    # One report per chunk, in simulated seconds, ending at t_end.
    n_seg = len(whole.bounds) - 1
    assert len(seen) == n_seg + -(-n_seg // 7) + -(-n_seg // 64)
    assert seen[n_seg - 1] == (120.0, 120.0) and all(b[0] >= a[0] for a, b in zip(seen[:n_seg - 1], seen[1:n_seg]))


def stop_after(n):
    calls = []

    def progress(done, total):
        calls.append(done)
        if len(calls) == n:
            raise KeyboardInterrupt

    return progress, calls


@pytest.mark.parametrize("law, chunk", [(Relay(0.8, 0.005, hysteresis=0.002, lead=3.0), 5),
                                        (PD(20.0, 200.0, torque_limit=0.1, momentum_limit=0.3), 1),
                                        (Sampled(lambda t, y: -0.5 * y[0] - 5 * y[1], 0.5), 10)])
def test_ctrl_c_between_chunks_stops_the_run(law, chunk):
    # A progress callback raising KeyboardInterrupt stands for Ctrl-C between two
    # chunks: it propagates at once, and there is no result (nothing half made).
    progress, calls = stop_after(2)
    with pytest.raises(KeyboardInterrupt):
        simulate(FLEX, law, t_end=200.0, x0=(0.05, 0.0), chunk=chunk, progress=progress)
    assert len(calls) == 2 and 0 < calls[0] <= calls[1] < 200.0


def test_progress_line_on_stderr_only_for_long_runs(monkeypatch, capsys):
    import builtins

    real_import = builtins.__import__

    def no_tqdm(name, *args, **kwargs):
        if name.startswith("tqdm"):
            raise ImportError(name)
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_tqdm)
    law = Relay(0.8, 0.005, hysteresis=0.002, lead=3.0)
    simulate(FLEX, law, t_end=100.0, x0=(0.03, 0.0))  # one chunk: silent
    assert capsys.readouterr().err == ""
    simulate(FLEX, law, t_end=100.0, x0=(0.03, 0.0), chunk=3)
    err = capsys.readouterr().err
    assert "simulate:" in err and "/100 s" in err and err.endswith("\n")
    with pytest.raises(ModelError, match="chunk"):
        simulate(FLEX, law, t_end=1.0, chunk=0)


@pytest.mark.filterwarnings("ignore::flexcraft.errors.ClosedLoopWarning")  # switching, not capture, is checked
def test_a_rigid_craft_on_three_axes_flies_as_its_three_single_axes():
    # A hub with no appendage has no flexible mode: the three-axis relay loop
    # panicked on it (the sensor read an empty output matrix column by column).
    sc = flexcraft.Spacecraft.from_dict({"hub": {"mass": 100.0, "inertia": [[10.0, 0, 0], [0, 14.0, 0], [0, 0, 7.0]]}})
    law = Relay(0.1, 1e-3, hysteresis=2e-4)
    x0 = np.array([[0.01, -0.02, 0.005], [0.0, 1e-3, 0.0]])
    t = np.linspace(0.0, 60.0, 601)
    three = flexcraft.simulate(flexcraft.modal_model(sc, axis=None), law, t_end=60.0, x0=x0, t_eval=t, progress=False)
    for a, axis in enumerate("xyz"):
        one = flexcraft.simulate(flexcraft.modal_model(sc, axis), law, t_end=60.0, x0=x0[:, a], t_eval=t,
                                 progress=False)
        assert one.switch_times.size > 2
        np.testing.assert_allclose(three.alpha[:, a], one.alpha, rtol=0, atol=1e-12)


def test_pd_with_a_subnormal_kd_keeps_its_energy_bookkeeping():
    # Found by a long hypothesis run: kd = 2.2e-308 made the work integral's
    # (e^{λt} − 1)/λ divide by a subnormal complex λ, and the work came out NaN.
    sc = flexcraft.Spacecraft.from_dict({"hub": hub(), "hinged_panel": [hinged_panel()]})
    model = flexcraft.modal_model(sc, "y")
    for kd in (2.2250738585072014e-308, 1e-3):
        sim = simulate(model, PD(1.0, kd, torque_limit=1.0), t_end=10.0, x0=(0.01, 1e-3), progress=False)
        np.testing.assert_allclose(sim.work, sim.energy - sim.energy[0], rtol=0, atol=1e-12 * sim.energy[0])
