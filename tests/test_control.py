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
    law = Relay([1.0, 2.0, 3.0], 0.01, hysteresis=0.002)
    native = law.native(3)
    assert [p[1][0] for p in native] == [1.0, 2.0, 3.0]
    assert all(p[0] == "relay" and p[1][2] == 0.002 for p in native)
    with pytest.raises(ModelError, match="three-axis"):
        law.native(1)
    assert PWPF(1.0, 2.0, 3.0).native(1) == [("pwpf", [1.0, 2.0, 3.0, 3.0, 0.5, 0.5, 0.1])]
