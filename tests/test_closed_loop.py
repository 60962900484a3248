"""Batched closed-loop sweeps: every grid point equals a standalone simulate()."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import flexcraft
from flexcraft.closed_loop import sweep_closed_loop
from flexcraft.control import PD, PWPF, Relay
from flexcraft.errors import ModelError

SC = flexcraft.examples.load("eo_smallsat")
BOOM = "hinged_panel[magnetometer_boom].stiffness"
LAW = Relay(0.05, 1e-3, hysteresis=2e-4, lead=2.0, min_on=0.02)
T_END, SAMPLES, X0 = 60.0, 601, (0.01, 0.0)


def settling(t, alpha, band):
    """First sample from which |α| stays within the band; NaN if outside at the end."""
    out = np.abs(alpha) > band
    if out[-1]:
        return np.nan
    last = np.nonzero(out)[0]
    return t[0] if last.size == 0 else t[last[-1] + 1]


def standalone(values, law, axis="z"):
    sc = SC.with_values(values) if values else SC
    m = flexcraft.modal_model(sc, axis)
    t = np.linspace(0.0, T_END, SAMPLES)
    return flexcraft.simulate(m, law, t_end=T_END, t_eval=t, x0=X0)


def test_every_grid_point_equals_a_standalone_simulation():
    stiff, bands = [240.0, 960.0], [1e-3, 2e-3]
    res = sweep_closed_loop(SC, {BOOM: stiff, "law.deadband": bands}, LAW, axis="z", t_end=T_END, x0=X0,
                            samples=SAMPLES)
    assert res.dims == (BOOM, "law.deadband") and res.shape == (2, 2)
    np.testing.assert_array_equal(res.coords["law.deadband"], bands)
    assert np.all(res.error == "")
    for i, c in enumerate(stiff):
        for j, db in enumerate(bands):
            law = dataclasses.replace(LAW, deadband=db)
            sim = standalone({BOOM: c}, law)
            assert res.firings[i, j] == sim.firings > 0
            assert res.impulse[i, j] == pytest.approx(sim.impulse, rel=1e-9)
            assert res.last_switch[i, j] == pytest.approx(sim.switch_times[-1], rel=1e-9)
            np.testing.assert_allclose(res.modal_energy[i, j], sim.modal_energy, rtol=1e-6, atol=1e-20)
            expected = settling(sim.t, sim.alpha, db)
            assert res.settling_time[i, j] == pytest.approx(expected, rel=1e-12, nan_ok=True)
    # A wider dead band spends less propellant on the same structure.
    assert np.all(res.impulse[:, 1] < res.impulse[:, 0])
    assert np.all(np.isfinite(res.settling_time))


def test_the_sweeps_order_sets_the_axes_order():
    a = sweep_closed_loop(SC, {BOOM: [240.0, 480.0, 960.0], "law.lead": [1.0, 3.0]}, LAW, axis="z", t_end=20.0,
                          x0=X0, samples=101)
    b = sweep_closed_loop(SC, {"law.lead": [1.0, 3.0], BOOM: [240.0, 480.0, 960.0]}, LAW, axis="z", t_end=20.0,
                          x0=X0, samples=101)
    assert a.shape == (3, 2) and b.shape == (2, 3) and b.dims == ("law.lead", BOOM)
    np.testing.assert_array_equal(a.impulse, b.impulse.T)
    np.testing.assert_array_equal(a.modal_energy, np.swapaxes(b.modal_energy, 0, 1))
    # The point at stiffness 480 N·m/rad, lead 3 s is that standalone run.
    sc = SC.with_values({BOOM: 480.0})
    sim = flexcraft.simulate(flexcraft.modal_model(sc, "z"), dataclasses.replace(LAW, lead=3.0), t_end=20.0, x0=X0)
    assert a.firings[1, 1] == sim.firings and a.impulse[1, 1] == pytest.approx(sim.impulse, rel=1e-9)


def test_explicit_points_and_a_pwpf_law():
    pts = [{BOOM: 300.0}, {BOOM: 700.0}]
    law = PWPF(0.05, kp=2.0, kd=10.0)
    res = sweep_closed_loop(SC, pts, law, axis="z", t_end=T_END, x0=X0, band=2e-3, samples=SAMPLES)
    assert res.dims == ("point",) and res.shape == (2,)
    for p, imp, fired in zip(pts, res.impulse, res.firings):
        sim = standalone(p, law)
        assert fired == sim.firings and imp == pytest.approx(sim.impulse, rel=1e-9)
    kg = res.propellant(arm=0.5, isp=220.0)
    np.testing.assert_allclose(kg, res.impulse / (0.5 * 220.0 * 9.80665))


def test_law_only_sweep_runs_the_base_spacecraft():
    res = sweep_closed_loop(SC, {"law.torque": [0.05, 0.1]}, LAW, axis="x", t_end=T_END, x0=X0, samples=SAMPLES)
    sim = standalone({}, dataclasses.replace(LAW, torque=0.1), axis="x")
    assert res.firings[1] == sim.firings and res.impulse[1] == pytest.approx(sim.impulse, rel=1e-9)


def test_a_chunked_sweep_equals_one_call_and_ctrl_c_stops_it():
    sweeps = {BOOM: [240.0, 480.0, 960.0], "law.deadband": [1e-3, 2e-3]}
    kw = dict(axis="z", t_end=20.0, x0=X0, samples=101)
    whole = sweep_closed_loop(SC, sweeps, LAW, progress=False, **kw)
    seen = []
    for chunk in (1, 3, 5):
        parts = sweep_closed_loop(SC, sweeps, LAW, chunk=chunk, progress=lambda d, n: seen.append((d, n)), **kw)
        for name in ("impulse", "firings", "settling_time", "last_switch", "modal_energy", "error"):
            np.testing.assert_array_equal(getattr(parts, name), getattr(whole, name), err_msg=name)
    # Six runs: one per chunk of one point × two laws (chunk 1, 3), three points at once (chunk 5 → 2 per call).
    assert seen == [(2, 6), (4, 6), (6, 6)] * 2 + [(4, 6), (6, 6)]
    laws_only = sweep_closed_loop(SC, {"law.torque": [0.05, 0.1, 0.2]}, LAW, chunk=2, progress=False, **kw)
    np.testing.assert_array_equal(
        laws_only.impulse, sweep_closed_loop(SC, {"law.torque": [0.05, 0.1, 0.2]}, LAW, progress=False, **kw).impulse)

    def stop(done, total):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        sweep_closed_loop(SC, sweeps, LAW, chunk=2, progress=stop, **kw)
    with pytest.raises(ModelError, match="chunk"):
        sweep_closed_loop(SC, sweeps, LAW, chunk=0, **kw)


def test_bad_arguments():
    with pytest.raises(ModelError, match="law.dead_band"):
        sweep_closed_loop(SC, {"law.dead_band": [1e-3]}, LAW, axis="z", t_end=10.0)
    with pytest.raises(ModelError, match="stifness"):
        sweep_closed_loop(SC, {"hinged_panel[0].stifness": [1.0]}, LAW, axis="z", t_end=10.0)
    with pytest.raises(ModelError, match="native"):
        sweep_closed_loop(SC, {"law.kp": [1.0]}, PD(1.0, 1.0), axis="z", t_end=10.0)
    with pytest.raises(ModelError, match="single-axis"):
        sweep_closed_loop(SC, {"law.deadband": [1e-3]}, LAW, axis=None, t_end=10.0)
    with pytest.raises(ModelError, match="product grid"):
        sweep_closed_loop(SC, [{"law.deadband": 1e-3}], LAW, axis="z", t_end=10.0)
    with pytest.raises(ModelError, match="band"):
        sweep_closed_loop(SC, {"law.kp": [1.0]}, PWPF(0.05, 1.0, 1.0), axis="z", t_end=10.0)
    with pytest.raises(ModelError, match="hysteresis"):
        sweep_closed_loop(SC, {"law.deadband": [1e-5]}, LAW, axis="z", t_end=10.0)
    with pytest.raises(ModelError, match="x0"):
        sweep_closed_loop(SC, {"law.deadband": [1e-3]}, LAW, axis="z", t_end=10.0, x0=(1.0, 2.0, 3.0))
