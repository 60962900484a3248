"""Every argument of the public functions, one hostile value at a time.

The hypothesis properties in ``test_robustness.py`` vary all arguments at once,
so the first bad one is rejected and the later ones are rarely reached (a long
run found ``cluster_tol="x"`` and ``reference_time=10**400`` escaping as
TypeError and OverflowError). Here each argument alone takes every value of
``HOSTILE`` while the others stay valid: each call must return (with no NaN
outside the documented fields) or raise a flexcraft error, and never hang.
"""

from __future__ import annotations

import numpy as np
import pytest
from test_robustness import HOSTILE, LIGHT, MODEL, SC, SMALL, call

import flexcraft
from flexcraft import phase, slew
from flexcraft.control import PD, PWPF, OpenLoop, Relay, Sampled

RELAY = Relay(0.1, 1e-3)
SIM = flexcraft.simulate(LIGHT, RELAY, t_end=5.0, progress=False)
PLAN = flexcraft.plan_slew(LIGHT, 0.1, 1.0, starts=2)
TRACKED = flexcraft.portrait(SMALL, {"hub.mass": [800.0, 900.0, 1000.0]}, axis="z", order="tracked", progress=False)

#: (name, call with one keyword replaced, the keywords to try).
CASES = [
    ("modal_model", lambda **kw: flexcraft.modal_model(SC, **({"axis": "z"} | kw)),
     ["axis", "translation", "cluster_tol", "method", "solver"]),
    ("lagrange_model", lambda **kw: flexcraft.lagrange_model(SC, **kw), ["translation", "condensed"]),
    ("classify", lambda **kw: flexcraft.classify(MODEL, **kw), ["reference_time"]),
    ("classify_spacecraft", lambda **kw: list(flexcraft.classify_spacecraft(SC, **kw)),
     ["reference_time", "translation", "cluster_tol"]),
    ("reduce", lambda **kw: flexcraft.reduce(MODEL, **kw), ["threshold", "method", "n_modes", "keep", "f", "horizon"]),
    ("alpha_c", lambda **kw: MODEL.alpha_c(**kw), ["f"]),
    ("step_response", lambda **kw: MODEL.step_response(**({"t": [0.0, 1.0]} | kw)), ["t", "f", "torque"]),
    ("transfer_function", lambda **kw: flexcraft.transfer_function(MODEL, **kw), ["input", "k_min"]),
    ("modal_from_transfer_function",
     lambda **kw: flexcraft.modal_from_transfer_function([1.0, 0.0, 2.0], [1.0, 0.0, 1.0, 0.0, 0.0], **kw),
     ["input", "inertia", "odd_tol", "cluster_tol", "precision", "rtol", "k_tol", "name"]),
    ("portrait", lambda **kw: flexcraft.portrait(SMALL, {"hub.mass": [900.0, 1000.0]}, **({"progress": False} | kw)),
     ["axis", "f", "order", "track", "reference_time", "mac_min", "cluster_tol", "chunk", "threads", "solver"]),
    ("simulate", lambda **kw: flexcraft.simulate(LIGHT, RELAY, **({"t_end": 5.0, "progress": False} | kw)),
     ["t_end", "t_eval", "x0", "damping", "max_switches", "chunk", "band", "min_impulse_bit"]),
    ("double_phase_plane", lambda **kw: flexcraft.double_phase_plane(SIM, LIGHT, **kw), ["mode", "samples_per_period"]),
    ("sweep_closed_loop",
     lambda **kw: flexcraft.sweep_closed_loop(SMALL, {"hub.mass": [900.0]}, RELAY,
                                              **({"axis": "y", "t_end": 2.0, "progress": False} | kw)),
     ["axis", "t_end", "x0", "damping", "band", "samples", "translation", "max_switches", "threads", "chunk"]),
    ("plan_slew", lambda **kw: flexcraft.plan_slew(LIGHT, **({"angle": 0.1, "torque": 1.0, "starts": 2} | kw)),
     ["angle", "torque", "modes", "threshold", "objective", "t_max", "pulses", "min_pulse", "starts", "seed"]),
    ("alpha_star", lambda **kw: phase.alpha_star(LIGHT, **kw), ["f", "mode"]),
    ("washout", lambda **kw: phase.washout(LIGHT, **kw), ["f"]),
    ("propagate", lambda **kw: phase.propagate(LIGHT, **({"torque": [0.1, 0.0], "dt": [1.0, 2.0]} | kw)),
     ["torque", "dt", "x0", "damping"]),
    ("equivalent_process", lambda **kw: phase.equivalent_process(MODEL, **({"n_samples": 256} | kw)),
     ["f", "seed", "n_samples", "duration", "components"]),
    ("bang_bang", lambda **kw: slew.bang_bang(LIGHT, **({"angle": 0.1, "torque": 1.0} | kw)), ["angle", "torque"]),
    ("fly_slew", lambda **kw: slew.fly_slew(PLAN, LIGHT, **kw), ["t_end", "t_eval", "damping", "period"]),
    ("minima", lambda **kw: TRACKED.minima(**kw), ["quantity", "mode", "control_axis", "along", "periodic", "refine", "rel_tol"]),
    # A law's constructor checks its own arguments; one it accepts must then run.
    *[(law.__name__, (lambda law, base: lambda **kw: flexcraft.simulate(
        LIGHT, law(**(base | kw)), t_end=2.0, progress=False))(law, base), list(keys))
      for law, base, keys in [
          (OpenLoop, {"torque": [0.1, -0.1, 0.0], "period": 0.5}, ["torque", "period"]),
          (Relay, {"torque": 0.1, "deadband": 1e-3}, ["torque", "deadband", "hysteresis", "lead", "min_on"]),
          (PWPF, {"torque": 0.1, "kp": 1.0, "kd": 2.0},
           ["torque", "kp", "kd", "gain", "time_constant", "on", "off"]),
          (PD, {"kp": 2.0, "kd": 1.0}, ["kp", "kd", "torque_limit", "momentum_limit"]),
          (Sampled, {"fn": lambda t, y: -0.1 * y[0], "period": 0.1}, ["period"]),
      ]],
    # (``fn`` is also call()'s own first parameter: passed under another name.)
    ("Sampled fn", lambda **kw: flexcraft.simulate(LIGHT, Sampled(kw.get("law_fn", lambda t, y: -0.1 * y[0]), 0.1), t_end=2.0, progress=False),
     ["law_fn"]),
    ("fit_solar_panel",
     lambda **kw: flexcraft.fit_solar_panel(**({"mass": 60.0, "inertia": [20.0, 300.0],
                                                "frequencies_hz": {"bending": 0.2, "torsion": 0.6}} | kw)),
     ["mass", "frequencies_hz", "span", "chord", "inertia", "span_tolerance", "fixed", "ties", "initial", "tol"]),
]


def test_every_case_is_valid_before_an_argument_is_spoiled():
    # Otherwise the base call's own error would mask every hostile value.
    for name, fn, _ in CASES:
        assert call(fn) is not None, f"{name}: the valid call raised"


@pytest.mark.parametrize(("name", "fn", "argument"), [(n, f, a) for n, f, args in CASES for a in args],
                         ids=lambda v: v if isinstance(v, str) else "")
def test_one_hostile_argument_gives_a_result_or_a_flexcraft_error(name, fn, argument):
    for value in HOSTILE:
        call(fn, **{argument: value})


def test_ints_beyond_the_float_range_name_the_argument():
    for fn, argument, rule in [
        (lambda **kw: flexcraft.classify(MODEL, **kw), "reference_time", "be finite"),
        (lambda **kw: flexcraft.modal_model(SC, "z", **kw), "cluster_tol", r"be in \[0, 1\)"),
        (lambda **kw: flexcraft.portrait(SMALL, {"hub.mass": [900.0]}, progress=False, **kw), "mac_min",
         r"be in \[0, 1\]"),
    ]:
        with pytest.raises(flexcraft.ModelError, match=rf"^{argument}: must {rule}, got an integer of 401 digits"):
            fn(**{argument: 10**400})
    with pytest.raises(flexcraft.ModelError, match=r"^chunk: must be an integer from 1 to \d+, got 2.5"):
        flexcraft.portrait(SMALL, {"hub.mass": [900.0]}, progress=False, chunk=2.5)
    with pytest.raises(flexcraft.ModelError, match=r"^f: must be a number \(rad/s²\), got shape \(2,\)"):
        MODEL.alpha_c(np.array([1.0, 2.0]))


def _plots():
    import matplotlib

    matplotlib.use("Agg")
    from flexcraft import plot

    red = flexcraft.reduce(MODEL)
    grid = flexcraft.portrait(SMALL, {"hub.mass": [800.0, 900.0], "hinged_panel[0].stiffness": [200.0, 300.0]},
                              axis="z", progress=False)
    dpp = flexcraft.double_phase_plane(SIM, LIGHT)
    flight = slew.fly_slew(PLAN, LIGHT)
    return [
        ("portrait_lines", lambda **kw: plot.portrait_lines(TRACKED, **kw),
         ["quantity", "modes", "at", "control_axis", "minima", "legend", "label"]),
        ("dynamic_portrait", lambda **kw: plot.dynamic_portrait(TRACKED, **kw), ["quantities", "minima", "ax"]),
        ("portrait_map", lambda **kw: plot.portrait_map(grid, **kw),
         ["quantity", "mode", "control_axis", "lfs_boundary", "label"]),
        ("lfs_phase", lambda **kw: plot.lfs_phase(LIGHT, **kw), ["f", "mode"]),
        ("reduction_response", lambda **kw: plot.reduction_response(red, **kw), ["t", "part"]),
        ("rigid_vs_flexible", lambda **kw: plot.rigid_vs_flexible(flexcraft.classify(MODEL), **kw), ["mode", "f"]),
        ("slew_plane", lambda **kw: plot.slew_plane(flight, **kw), ["reference", "mode"]),
        ("time_history", lambda **kw: plot.time_history(SIM, **kw), ["quantity"]),
        ("closed_loop_history", lambda **kw: plot.closed_loop_history(SIM, **kw), ["ax", "title"]),
        ("washout_plane", lambda **kw: plot.washout_plane(dpp, **kw), ["equivalent"]),
    ]


def test_one_hostile_plot_argument_gives_a_figure_or_a_flexcraft_error():
    from matplotlib import pyplot

    for name, fn, arguments in _plots():
        assert call(fn, nan_check=False) is not None, f"{name}: the valid call raised"
        for argument in arguments:
            for value in HOSTILE:
                call(fn, nan_check=False, **{argument: value})
            pyplot.close("all")
