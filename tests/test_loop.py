"""The attitude loop (flexcraft.loop_analysis): closed forms, python-control and
scipy as independent routes, Nyquist consistency, the sampled loop against a
simulated closed loop."""

from __future__ import annotations

import json

import control
import numpy as np
import pytest
from loop_reference import axis_model, dense_grid, dense_margins, plant_ss
from scipy.signal import cont2discrete

import flexcraft
from flexcraft.control import PD, LinearController, Notch, Sampled
from flexcraft.errors import ModelError


def match(a: np.ndarray, b: np.ndarray) -> float:
    """Largest distance from a point of b to the nearest of a, relative to its size."""
    return max(float(np.min(np.abs(a - p)) / max(abs(p), 1e-300)) for p in b)


# -- closed forms --------------------------------------------------------------------


@pytest.mark.parametrize(("j", "kp", "kd"), [(500.0, 20.0, 300.0), (21317.0, 53.3, 1492.0), (1.0, 1.0, 0.1)])
def test_rigid_pd_phase_margin_crossover_and_delay_margin(j, kp, kd):
    a = flexcraft.loop_analysis(axis_model(j, [], []), LinearController(kp, kd))
    # |kp + i kd ω| = J ω²  ⇒  ω² = (kd² + √(kd⁴ + 4 J² kp²)) / (2 J²); PM = atan(kd ω / kp).
    wc = np.sqrt((kd**2 + np.sqrt(kd**4 + 4 * j**2 * kp**2)) / (2 * j**2))
    pm = np.degrees(np.arctan2(kd * wc, kp))
    assert a.stable
    assert a.phase_margins.shape == (1, 2)
    assert a.phase_margin_frequency == pytest.approx(wc, rel=1e-12)
    assert a.phase_margin_deg == pytest.approx(pm, rel=1e-11)
    assert a.delay_margin == pytest.approx(np.radians(pm) / wc, rel=1e-11)
    assert a.gain_margins.shape == (0, 2) and a.gain_margin_db == np.inf
    assert match(a.closed_loop_poles, np.roots([j, kd, kp])) < 1e-12
    # min |1 + L| (here → 1 as ω → ∞ from above): dense check.
    w = np.geomspace(wc / 100, wc * 1e6, 200001)
    l = (kp + 1j * kd * w) / (-j * w**2)
    assert a.modulus_margin == pytest.approx(np.min(np.abs(1 + l)), rel=1e-8)


def test_one_mode_collocated_pd_is_phase_stabilised_with_the_quartic_poles():
    j, w, k, z = 100.0, 1.0, 0.5, 0.01
    c = LinearController.from_bandwidth(j, 1.0, 0.7)
    a = flexcraft.loop_analysis(axis_model(j, [w], [k]), c, damping=z)
    # J s²(s² + 2ζωs + ω²) + (kd s + kp)[(s² + 2ζωs + ω²) + k s²] = 0
    quad = np.array([1.0, 2 * z * w, w * w])
    char = np.polyadd(j * np.polymul([1, 0, 0], quad), np.polymul([c.kd, c.kp], np.polyadd(quad, [k, 0, 0])))
    cl = np.roots(char)
    assert a.stable and list(a.mode_class) == ["phase"]
    assert a.mode_peak_gain_db[0] > 0 and a.mode_phase_distance_deg[0] > 0
    assert match(a.closed_loop_poles, cl) < 1e-12
    mode = cl[np.argmin(np.abs(cl - a.mode_cl_pole[0]))]
    assert a.mode_cl_frequency[0] == pytest.approx(abs(mode), rel=1e-12)
    assert a.mode_cl_damping[0] == pytest.approx(-mode.real / abs(mode), rel=1e-10)


def test_sampled_delay_margin_bounds_the_whole_period_delays():
    # Whole periods multiply the discrete response by e^{−iωmT} exactly.
    m, t = axis_model(500.0, [], []), 0.1
    c = LinearController(20.0, 300.0, rolloff=(2, 3.0))
    a = flexcraft.loop_analysis(m, c, sample_time=t)
    periods = a.delay_margin / t
    assert 1 < periods < 100
    assert flexcraft.loop_analysis(m, c, sample_time=t, delay=np.floor(periods) * t).stable
    assert not flexcraft.loop_analysis(m, c, sample_time=t, delay=np.ceil(periods) * t).stable


# -- against python-control ----------------------------------------------------------


def random_loop(seed: int, *, notch: bool = True):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 6))
    j = 10 ** rng.uniform(1, 4)
    omega = np.sort(10 ** rng.uniform(-0.5, 1.5, n))
    k = 10 ** rng.uniform(-3, 0.3, n)
    zeta = 10 ** rng.uniform(-3, -1.5, n)
    bw = omega[0] * 10 ** rng.uniform(-1.5, 0.3)
    notches = [Notch(omega[0] * rng.uniform(0.8, 1.2), 0.1, 0.3)] if notch and rng.random() < 0.5 else []
    c = LinearController.from_bandwidth(j, bw, rng.uniform(0.5, 1.0), rolloff=(2, bw * rng.uniform(4, 20)),
                                        notches=notches)
    return axis_model(j, omega, k), c, zeta


def features(m, zeta, c):
    wd = m.omega * np.sqrt(1 - zeta**2)
    _, z, p = c.zpk()
    roots = np.concatenate([z, p])
    return [(w, s * w / np.sqrt(1 - s * s)) for w, s in zip(wd, zeta)] + [(abs(r.imag), abs(r.real)) for r in roots]


@pytest.mark.parametrize("seed", range(10))
def test_random_loops_against_python_control(seed):
    m, c, zeta = random_loop(seed)
    a = flexcraft.loop_analysis(m, c, damping=zeta)
    loop = plant_ss(m, zeta) * control.ss(c.to_control())
    assert match(a.closed_loop_poles, control.feedback(loop, 1).poles()) < 1e-7
    assert a.stable == bool(np.all(control.feedback(loop, 1).poles().real < 0))
    grid = dense_grid(features(m, zeta, c), 1e-4 * m.omega[0], 1e3 * m.omega[-1])
    gm, pm, (mm, _), (dm, _) = dense_margins(loop, grid)
    # The dense sweep's crossings are the core's (a pair closer than both grids is documented as missed).
    assert len(a.phase_margins) == len(pm)
    np.testing.assert_allclose(a.phase_margins, np.array(pm).reshape(-1, 2), rtol=1e-7, atol=1e-7)
    assert len(a.gain_margins) == len(gm)
    np.testing.assert_allclose(a.gain_margins[:, 1], np.array(gm).reshape(-1, 2)[:, 1], rtol=1e-6)
    assert a.modulus_margin == pytest.approx(mm, rel=1e-7)
    if a.stable:
        assert a.disk_margin == pytest.approx(dm, rel=1e-7)
        # python-control's disk margin on the same grid (no refinement) is at least that.
        assert control.disk_margins(loop, grid)[0] >= a.disk_margin * (1 - 1e-9)
        assert a.delay_margin == pytest.approx(min(np.radians(p % 360) / w for p, w in pm), rel=1e-7)


def test_low_order_loop_against_stability_margins():
    # One mode: python-control's polynomial route is reliable at this order.
    m = axis_model(200.0, [1.5], [0.3])
    c = LinearController.from_bandwidth(200.0, 0.2, 0.7, rolloff=(1, 3.0))
    a = flexcraft.loop_analysis(m, c, damping=0.02)
    loop = plant_ss(m, 0.02) * control.ss(c.to_control())
    gm, pm, sm, wg, wp, ws = control.stability_margins(control.tf(loop), returnall=True)
    np.testing.assert_allclose(a.phase_margins[:, 0], pm, rtol=1e-8)
    np.testing.assert_allclose(a.phase_margins[:, 1], wp, rtol=1e-8)
    np.testing.assert_allclose(a.gain_margins[:, 0], 20 * np.log10(gm), rtol=1e-7)
    np.testing.assert_allclose(a.gain_margins[:, 1], wg, rtol=1e-8)
    assert a.modulus_margin == pytest.approx(np.min(sm), rel=1e-8)


@pytest.mark.parametrize("seed", range(10))
def test_nyquist_encirclements_count_the_unstable_closed_loop_poles(seed):
    m, c, zeta = random_loop(100 + seed, notch=False)
    # Gains from stable to unstable: scale the controller.
    scale = 10 ** np.random.default_rng(seed).uniform(-1, 2.5)
    c = LinearController(c.kp * scale, c.kd * scale, rolloff=c.rolloff)
    a = flexcraft.loop_analysis(m, c, damping=zeta)
    loop = plant_ss(m, zeta) * control.ss(c.to_control())
    grid = dense_grid(features(m, zeta, c), 1e-5 * m.omega[0], 1e4 * m.omega[-1], n=50000)
    # Contour: up the imaginary axis with a small indentation to the right of s = 0
    # (open-loop poles there are outside), closed by the large arc where L → 0.
    eps = grid[0]
    theta = np.linspace(-np.pi / 2, np.pi / 2, 2001)
    s = np.concatenate([-1j * grid[::-1], eps * np.exp(1j * theta), 1j * grid])
    one = 1 + np.asarray(loop(s)).ravel()
    winding = np.sum(np.angle(one[1:] / one[:-1])) / (2 * np.pi)
    clockwise = -int(np.round(winding))
    assert abs(winding - np.round(winding)) < 1e-6
    assert clockwise == int(np.sum(a.closed_loop_poles.real > 0))  # Z = N + P, P = 0


# -- the sampled loop ----------------------------------------------------------------


def sampled_reference(m, zeta, lags, t, delay):
    """The ZOH plant with a delay from scipy's cont2discrete of the full state space."""
    g = plant_ss(m, zeta, lags=lags)
    whole = int(np.floor(delay / t + 1e-12))
    frac = delay / t - whole
    ph0, g0, *_ = cont2discrete((g.A, g.B, g.C, g.D), (1 - frac) * t, "zoh")
    if frac > 0:
        ph1, g1, *_ = cont2discrete((g.A, g.B, g.C, g.D), frac * t, "zoh")
        n = g.A.shape[0]
        a = np.block([[ph0 @ ph1, ph0 @ g1], [np.zeros((1, n + 1))]])
        gd = control.ss(a, np.vstack([g0, [[1.0]]]), np.hstack([g.C, [[0.0]]]), 0.0, t)
    else:
        gd = control.ss(ph0, g0, g.C, 0.0, t)
    return gd * control.tf([1.0], [1.0] + [0.0] * whole, t) if whole else gd


@pytest.mark.parametrize("delay", [0.0, 0.03, 0.1, 0.17])
@pytest.mark.parametrize("lags", [(), (0.02,), (0.02, 0.05)])
def test_exact_discretisation_against_cont2discrete(delay, lags):
    sc = flexcraft.examples.load("geo_comsat")
    m = flexcraft.modal_model(sc, axis="z")
    c = LinearController.from_bandwidth(m.inertia, 0.05, 0.7, rolloff=(2, 0.5), notches=[(1.1, 0.1, 0.3)])
    t, zeta = 0.1, 0.005
    kw = {"actuator_lag": lags[0] if lags else None, "sensor_lag": lags[1] if len(lags) > 1 else None}
    a = flexcraft.loop_analysis(m, c, damping=zeta, sample_time=t, delay=delay, **kw)
    loop = sampled_reference(m, zeta, lags, t, delay) * control.ss(c.to_control(t))
    w = np.array([0.01, 0.3, 1.1, 2.9, 11.7, 20.0, 31.0])
    ref = np.asarray(loop(np.exp(1j * w * t))).ravel()
    # The controller's polynomial form limits the reference to ~1e-11.
    np.testing.assert_allclose(a.frequency_response(w), ref, rtol=1e-9)
    cl = control.feedback(loop, 1).poles()
    assert len(cl) == len(a.closed_loop_poles)
    assert max(np.min(np.abs(a.closed_loop_poles - p)) for p in cl) < 1e-9


def test_sampled_closed_loop_simulation_follows_the_discrete_poles():
    m = axis_model(300.0, [0.8, 3.0], [0.4, 0.2])
    zeta, t = np.array([0.01, 0.02]), 0.2
    c = LinearController.from_bandwidth(300.0, 0.15, 0.8, rolloff=(2, 1.5))
    a = flexcraft.loop_analysis(m, c, damping=zeta, sample_time=t)
    assert a.stable
    ctl = control.ss(c.to_control(t))
    state = {"x": np.zeros(ctl.nstates)}

    def law(_t, y):
        x = state["x"]
        u = -(ctl.C @ x + ctl.D[:, 0] * y[0])[0]
        state["x"] = ctl.A @ x + ctl.B[:, 0] * y[0]
        return u

    steps = 400
    sim = flexcraft.simulate(m, Sampled(law, t), t_end=steps * t, t_eval=np.arange(steps + 1) * t,
                             x0=(0.01, 0.0), damping=zeta)
    alpha = sim.alpha
    # The samples α_k of the autonomous closed loop obey the recurrence whose
    # characteristic roots are the closed-loop poles.
    coeffs = np.real(np.poly(a.closed_loop_poles))
    n = len(coeffs) - 1
    residual = np.array([coeffs @ alpha[i + n : i - 1 if i else None : -1] for i in range(steps - n)])
    assert np.max(np.abs(residual)) < 1e-8 * np.max(np.abs(alpha)) * np.sum(np.abs(coeffs))
    # ... and decay at the slowest pole's rate.
    rate = np.log(np.max(np.abs(a.closed_loop_poles))) / t
    late = np.abs(alpha[steps // 2 :])
    assert np.log(np.max(late[-40:]) / np.max(late[:40])) / ((len(late) - 40) * t) == pytest.approx(rate, rel=0.1)


def test_a_mode_above_nyquist_is_seen_at_its_alias():
    t = 0.1
    m = axis_model(500.0, [0.5, 50.0], [0.3, 0.05])
    c = LinearController.from_bandwidth(500.0, 0.1, 0.7, rolloff=(2, 1.0))
    a = flexcraft.loop_analysis(m, c, sample_time=t)
    band = 2 * np.pi / t
    alias = abs(a.mode_frequency[1] - round(a.mode_frequency[1] / band) * band)
    assert a.mode_aliased_frequency[1] == pytest.approx(alias, rel=1e-12)
    assert abs(a.mode_peak_frequency[1] - alias) < 5 * 0.005 * 50.0
    assert a.mode_cl_frequency[1] == pytest.approx(50.0, rel=1e-2)  # back in its own band


def test_gain_stabilised_modes_and_their_attenuation():
    sc = flexcraft.examples.load("geo_comsat")
    m = flexcraft.modal_model(sc, axis="z")
    c = LinearController.from_bandwidth(m.inertia, 0.02, 0.7, rolloff=(2, 0.2), notches=[(1.12, 0.05, 0.5)])
    a = flexcraft.loop_analysis(m, c)
    assert a.stable and set(a.mode_class) == {"gain"}
    np.testing.assert_array_equal(a.mode_attenuation_db, -a.mode_peak_gain_db)
    # The peak is the largest |L| near the mode: dense check.
    i = int(np.argmax(m.k))
    w = a.mode_frequency[i] * (1 + np.linspace(-0.02, 0.02, 4001))
    assert a.mode_peak_gain_db[i] >= 20 * np.log10(np.max(np.abs(a.frequency_response(w)))) - 1e-9


# -- controllers ---------------------------------------------------------------------


def test_python_control_controllers_continuous_and_discrete():
    m = axis_model(500.0, [1.0], [0.2])
    c = LinearController(20.0, 300.0, rolloff=(2, 2.0))
    a = flexcraft.loop_analysis(m, c)
    b = flexcraft.loop_analysis(m, c.to_control())
    assert match(a.closed_loop_poles, b.closed_loop_poles) < 1e-9
    d = flexcraft.loop_analysis(m, c.to_control(0.1))  # dt = 0.1: sampled
    e = flexcraft.loop_analysis(m, c, sample_time=0.1)
    assert d.sample_time == 0.1
    assert d.phase_margin_deg == pytest.approx(e.phase_margin_deg, rel=1e-9)


def test_tustin_keeps_a_prewarped_notch_centre():
    n = Notch(10.0, 0.01, 0.2)
    c = LinearController(1.0, rolloff=None, notches=[n])
    t = 0.2  # π/T = 15.7 rad/s: warping is strong
    g, z, p = c.zpk(t)
    x = np.exp(1j * 10.0 * t)
    assert abs(g * np.prod(x - z) / np.prod(x - p)) == pytest.approx(0.01, rel=1e-9)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"damping": 0.0}, "damping"),
        ({"damping": [0.01]}, "damping"),
        ({"delay": 0.1}, "delay"),
        ({"sample_time": -1.0}, "sample_time"),
        ({"sensor_lag": 0.1, "actuator_lag": 0.1}, "sensor_lag"),
        ({"sample_time": 1.0, "controller": LinearController(1.0, notches=[(4.0, 0.1, 0.2)])}, "notches"),
        ({"controller": control.tf([1.0, 0.0, 0.0], [1.0])}, "controller"),
        ({"controller": PD(1.0, 1.0, torque_limit=1.0)}, "controller"),
    ],
)
def test_bad_inputs_name_the_field(kwargs, field):
    m = axis_model(100.0, [1.0, 2.0], [0.1, 0.1])
    controller = kwargs.pop("controller", LinearController(1.0, 10.0))
    with pytest.raises(ModelError) as err:
        flexcraft.loop_analysis(m, controller, **kwargs)
    assert err.value.path == field


def test_three_axis_model_is_refused():
    m = flexcraft.modal_model(flexcraft.examples.load("geo_comsat"), axis=None)
    with pytest.raises(ModelError, match="single-axis"):
        flexcraft.loop_analysis(m, LinearController(1.0, 10.0))


def test_table_html_and_json():
    m = flexcraft.modal_model(flexcraft.examples.load("geo_comsat"), axis="z")
    a = flexcraft.loop_analysis(m, LinearController.from_bandwidth(m.inertia, 0.05), sample_time=0.1)
    text = str(a)
    assert "phase margin" in text and "delay margin" in text and text.count("\n") >= m.n_modes + 4
    assert "<table>" in a._repr_html_()
    d = json.loads(json.dumps(a.to_dict()))
    assert len(d["mode_class"]) == m.n_modes and d["stable"] == a.stable
