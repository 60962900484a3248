"""The margin portrait starts each point's closed-loop pole iteration from the
previous point of its line (a warm start) and iterates on one root of each
conjugate pair: at every point of a random portrait it must give what the
cold, per-point ``loop_analysis`` of that point's own modal model gives."""

from __future__ import annotations

import numpy as np
import pytest

import flexcraft
from flexcraft.control import LinearController
from flexcraft.loop import CLASSES
from flexcraft.spacecraft import Spacecraft

T, DELAY = 0.2, 0.05
PANELS = ("solar_panel[0].drive_angle_deg", "solar_panel[1].drive_angle_deg")


def at_angles(sc: Spacecraft, a0: float, a1: float) -> Spacecraft:
    d = sc.to_dict()
    d["solar_panel"][0]["drive_angle_deg"] = a0
    d["solar_panel"][1]["drive_angle_deg"] = a1
    return Spacecraft.from_dict(d)


def test_a_warm_started_portrait_equals_the_cold_loop_at_every_point():
    sc = flexcraft.examples.load("geo_comsat")
    m = flexcraft.modal_model(sc, axis="z")
    # PD, second-order roll-off and a notch on the second wing family (the benchmark's loop).
    c = LinearController.from_bandwidth(m.inertia, 0.02, 0.7, rolloff=(2, 0.2), notches=[(1.12, 0.05, 0.5)])
    rng = np.random.default_rng(22)
    # Lines of random steps along the last axis (warm starts), a line break every 7 points (cold).
    first = np.sort(rng.uniform(0.0, 180.0, 3))
    second = np.sort(rng.uniform(-180.0, 0.0, 7))
    mp = flexcraft.margin_portrait(sc, {PANELS[0]: first, PANELS[1]: second}, c, axis="z", sample_time=T,
                                   delay=DELAY, progress=False)
    assert mp.shape == (3, 7)
    for i, a0 in enumerate(first):
        for j, a1 in enumerate(second):
            a = flexcraft.loop_analysis(flexcraft.modal_model(at_angles(sc, a0, a1), axis="z"), c, sample_time=T,
                                        delay=DELAY)
            at = (i, j)
            assert mp.stable[at] == a.stable
            assert mp.unstable_poles[at] == np.sum(np.abs(a.closed_loop_poles) >= 1)
            # The margins come from the frequency response alone: the same numbers.
            for q in ("phase_margin_deg", "gain_margin_db", "delay_margin", "modulus_margin", "disk_margin"):
                assert getattr(mp, q)[at] == pytest.approx(getattr(a, q), rel=1e-12, abs=1e-300), q
            assert [CLASSES[k] for k in mp.mode_class[at]] == list(a.mode_class)
            # Closed-loop poles: roots converged to rounding either way, whatever the start.
            np.testing.assert_allclose(mp.mode_cl_frequency[at], a.mode_cl_frequency, rtol=1e-10)
            np.testing.assert_allclose(mp.mode_cl_damping[at], a.mode_cl_damping, rtol=1e-8, atol=1e-13)
