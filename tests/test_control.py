"""Control-law parameters: ranges and messages."""

from __future__ import annotations

import numpy as np
import pytest

from flexcraft.control import PD, PWPF, OpenLoop, Relay, Sampled
from flexcraft.errors import ModelError


@pytest.mark.parametrize("make, field", [
    (lambda: Relay(0.0, 0.01), "torque"),
    (lambda: Relay(1.0, 0.0), "deadband"),
    (lambda: Relay(1.0, 0.01, hysteresis=0.02), "hysteresis"),
    (lambda: Relay(1.0, 0.01, lead=-1.0), "lead"),
    (lambda: Relay(1.0, 0.01, min_on=np.nan), "min_on"),
    (lambda: Relay([1.0, 2.0], 0.01), "torque"),
    (lambda: PWPF(1.0, 1.0, 1.0, on=0.1, off=0.2), "off"),
    (lambda: PWPF(1.0, 1.0, 1.0, time_constant=0.0), "time_constant"),
    (lambda: PD(0.0, 1.0), "kp"),
    (lambda: PD(1.0, 1.0, torque_limit=-1.0), "torque_limit"),
    (lambda: PD(1.0, 1.0, momentum_limit=0.0), "momentum_limit"),
    (lambda: OpenLoop(lambda t: 1.0), "period"),
    (lambda: OpenLoop([1.0, 2.0]), "period"),
    (lambda: OpenLoop("x"), "torque"),
    (lambda: Sampled(3.0, 1.0), "fn"),
    (lambda: Sampled(lambda t, y: 0.0, 0.0), "period"),
])
def test_bad_parameters_name_the_field(make, field):
    with pytest.raises(ModelError) as err:
        make()
    assert err.value.path == field


def test_native_parameters_broadcast_per_axis():
    # The core reads a law's fields by name: a (3,) value gives each axis its own,
    # a scalar every axis the same; a (3,) value on one axis is refused.
    import flexcraft

    sc = flexcraft.Spacecraft.from_dict({"hub": {"mass": 100.0, "inertia": [[10.0, 0, 0], [0, 14.0, 0], [0, 0, 7.0]]}})
    x0 = np.array([[0.02, -0.02, 0.015], [0.0, 0.0, 0.0]])
    run = dict(t_end=40.0, t_eval=np.linspace(0.0, 40.0, 401), progress=False)
    three = flexcraft.simulate(flexcraft.modal_model(sc, axis=None), Relay([1.0, 2.0, 3.0], 0.01, hysteresis=0.002, lead=2.0),
                               x0=x0, **run)
    for a, (axis, torque) in enumerate(zip("xyz", (1.0, 2.0, 3.0))):
        one = flexcraft.simulate(flexcraft.modal_model(sc, axis), Relay(torque, 0.01, hysteresis=0.002, lead=2.0),
                                 x0=x0[:, a], **run)
        np.testing.assert_array_equal(np.unique(np.abs(three.segment_torque[:, a])), [0.0, torque])
        np.testing.assert_allclose(three.alpha[:, a], one.alpha, rtol=0, atol=1e-12)
    single = flexcraft.modal_model(sc, "x")
    with pytest.raises(ModelError, match="three-axis"):
        flexcraft.simulate(single, Relay([1.0, 2.0, 3.0], 0.01), **run)
    # Every PWPF field reaches the core under its own name: the defaults spelled
    # out fly the same run, a different trigger level another one.
    base = flexcraft.simulate(single, PWPF(1.0, 50.0, 300.0), x0=(0.02, 0.0), **run)
    spelled = flexcraft.simulate(single, PWPF(1.0, 50.0, 300.0, gain=3.0, time_constant=0.5, on=0.5, off=0.1),
                                 x0=(0.02, 0.0), **run)
    np.testing.assert_array_equal(base.switch_times, spelled.switch_times)
    other = flexcraft.simulate(single, PWPF(1.0, 50.0, 300.0, on=0.6), x0=(0.02, 0.0), **run)
    assert base.switch_times.size and not np.array_equal(base.switch_times[:3], other.switch_times[:3])
