"""The PD law in the core's event engine against the Python route it replaces
(``flexcraft._pd``), on every PD case of the suite."""

from __future__ import annotations

import numpy as np
import pytest

import flexcraft
from craft import hinged_panel, hub
from flexcraft import _pd
from flexcraft._progress import Progress
from flexcraft.control import PD
from flexcraft.errors import ModelError
from flexcraft.modal import ModalModel
from flexcraft.phase import plant
from flexcraft.simulate import _native


def axis_model(omega, k, inertia=100.0):
    omega, k = np.asarray(omega, float), np.asarray(k, float)
    return ModalModel(axis="x", omega=omega, k=k, inertia=inertia, participation=np.sqrt(k / inertia),
                      mechanism_k=np.zeros(0), mechanism_participation=np.zeros(0), clusters=(),
                      translation="free", name="test")


FLEX = axis_model([0.5, 2.0, 6.0], [3.0, 0.3, 0.05])
LIGHT = flexcraft.modal_model(flexcraft.Spacecraft.from_dict({"hub": hub(), "hinged_panel": [hinged_panel()]}), "y")
EO = flexcraft.modal_model(flexcraft.examples.load("eo_smallsat"), "x")

#: (model, law, t_end, x0, n_t, damping): the PD runs of test_simulate, test_capture
#: and test_robustness, a grid over the hypothesis ranges, damped loops and the example.
#: STIFF (kp = 1e14 N·m/rad, cond(V) = 7e6) is resolved by either route only to
#: about 1e-6 of its rates (both measured against a 60-digit matrix exponential:
#: 7e-7 the Python route, 1.2e-6 the core's at t = 2 s); its documented accuracy
#: is the energy balance to 1e-3 of test_robustness.
STIFF = (LIGHT, PD(1e14, 1.0), 2.0, (0.0, 0.01), 2001, 0.0)
CASES = [STIFF,
    (FLEX, PD(20.0, 200.0, torque_limit=0.1), 150.0, (0.04, 0.0), 2001, 0.0),
    (FLEX, PD(20.0, 200.0, torque_limit=0.1, momentum_limit=0.3), 150.0, (0.04, 0.0), 2001, 0.0),
    (FLEX, PD(20.0, 200.0, torque_limit=0.1, momentum_limit=0.3), 200.0, (0.05, 0.0), 20001, 0.0),
    (FLEX, PD(20.0, 200.0, torque_limit=0.1), 300.0, (0.01, 0.0), 2001, 0.0),
    (FLEX, PD(20.0, 200.0, torque_limit=0.1, momentum_limit=0.3), 200.0, (0.05, 0.0), 2001, 0.03),
    (axis_model([0.7], [1.5]), PD(5.0, 40.0), 30.0, (0.02, 0.0), 31, 0.0),
    (LIGHT, PD(1.0, 2.2250738585072014e-308, torque_limit=1.0), 10.0, (0.01, 1e-3), 2001, 0.0),
    (LIGHT, PD(1.0, 1e-3, torque_limit=1.0), 10.0, (0.01, 1e-3), 2001, 0.0),
    (LIGHT, PD(1e-38, 1.0, torque_limit=1.0, momentum_limit=10.0), 10.0, (0.01, 1e-3), 11, 0.0),
    (LIGHT, PD(1e-30, 1.0, torque_limit=1.0), 10.0, (0.01, 1e-3), 11, 0.0),
    *[(LIGHT, PD(10.0**lkp, 10.0**lkd), 10.0, (0.01, rate), 6, 0.0)
      for lkp in (-30.0, -12.0, -3.0, 0.0, 3.0, 6.0) for lkd in (-8.0, -2.0, 1.0, 4.0) for rate in (-1e-2, 3e-3)],
    (EO, PD(20.0, 200.0, torque_limit=0.01, momentum_limit=0.05), 300.0, (0.05, 0.0), 2001, 0.0),
    (EO, PD(2.0, 60.0, torque_limit=0.005), 400.0, (0.02, -1e-3), 2001, 0.01),
]

FIELDS = ("alpha", "rate", "torque", "rigid", "rigid_rate", "modal", "modal_rate", "energy", "work", "state",
          "modal_energy")


def _both(model, law, t_end, x0, n_t, damping):
    pl = plant(model, damping)
    state0 = pl.state_from_user(x0)
    t_eval = np.linspace(0.0, t_end, n_t)
    bar = Progress(False, t_end, desc="pd", unit="s")
    with np.errstate(over="raise"):
        old = _pd.run_pd(pl, law, state0, t_end, t_eval, "m", 65536, bar)
        new = _native(pl, law, state0, t_end, t_eval, 1_000_000, 65536, bar, "m")
    return old, new


def _differences(old, new, x0):
    """Largest difference of every field, relative to its scale: the attitude the
    initial state can reach (|α0| + t_end·|α̇0|, as the matrix-exponential checks
    of test_robustness) for the angles, the largest energy for the energies and
    the work, else the field's largest value."""
    t_end = old.bounds[-1]
    reach = abs(x0[0]) + t_end * abs(x0[1])
    joules = np.max(np.abs(old.energy))
    out = {}
    for name in FIELDS:
        a, b = np.asarray(getattr(old, name)), np.asarray(getattr(new, name))
        scale = max(np.max(np.abs(a), initial=0.0), np.finfo(float).tiny)
        if name in ("alpha", "rigid", "modal", "state"):
            scale = max(scale, reach)
        elif name in ("energy", "work", "modal_energy"):
            scale = max(scale, joules)
        out[name] = float(np.max(np.abs(a - b), initial=0.0) / scale)
    out["impulse"] = abs(old.impulse - new.impulse) / max(abs(old.impulse), np.finfo(float).tiny)
    out["switch_times"] = float(np.max(np.abs(old.switch_times - new.switch_times), initial=0.0) / t_end)
    return out


@pytest.mark.parametrize("case", CASES, ids=range(len(CASES)))
def test_the_core_flies_pd_as_the_python_route_did(case):
    old, new = _both(*case)
    # The same arcs, of the same kinds, in the same order.
    assert old.switch_times.size == new.switch_times.size
    np.testing.assert_array_equal(old.segment_torque, new.segment_torque)
    diff = _differences(old, new, case[3])
    # Both are the closed forms (eq. 16–17 and the loop's modal expansion): they
    # agree to the eigen-solvers' rounding, far inside the 1e-10 of the
    # matrix-exponential checks of the suite (the impulse to Simpson's rounding).
    assert max(diff.values()) <= (1e-5 if case is STIFF else 1e-9), diff


def test_both_routes_refuse_three_axes():
    m3 = flexcraft.modal_model(flexcraft.examples.load("eo_smallsat"), axis=None)
    for route in (_pd.run_pd, None):
        with pytest.raises(ModelError, match="^law: PD runs on a single-axis model"):
            if route is None:
                flexcraft.simulate(m3, PD(1.0, 1.0), t_end=1.0, progress=False)
            else:
                pl = plant(m3)
                route(pl, PD(1.0, 1.0), np.zeros(pl.n * 2 + 6), 1.0, np.zeros(1), "m", 1, Progress(False, 1.0, desc="pd", unit="s"))


def test_record_the_largest_differences(capsys):
    worst = {}
    for case in CASES:
        key = "stiff" if case is STIFF else "others"
        for k, v in _differences(*_both(*case), case[3]).items():
            worst.setdefault(k, {"others": 0.0, "stiff": 0.0})
            worst[k][key] = max(worst[k][key], v)
    with capsys.disabled():
        print(f"\nPD core vs Python route, largest relative differences, {len(CASES) - 1} cases / the stiff one:")
        for k, v in worst.items():
            print(f"  {k:13s} {v['others']:.2e}  {v['stiff']:.2e}")
