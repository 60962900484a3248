"""Did a closed-loop run capture? Capture time, outcome and thruster pulses of a :class:`Simulation`.

Used by :func:`flexcraft.simulate`. Capture is judged on the output samples
(``t_eval``), as :func:`flexcraft.sweep_closed_loop` judges settling: the run
has captured at the first sample from which the sensor attitude of every axis
stays within ±band to the end of the run, provided that final stay outlasts
every earlier passage through the band (an oscillation that happens to be
crossing the band at t_end has not captured). A run that has not is classed from
its excursions beyond the band (each a maximal run of samples outside it):
the largest excess |α| − band of the last quarter of the excursions against
that of the quarter before.
"""

from __future__ import annotations

import warnings
from typing import Any, NamedTuple

import numpy as np

from ._inputs import law_value
from .control import Relay, per_axis
from .errors import ClosedLoopWarning

#: Excess growth above which a run is called diverging, and below which it is
#: converging (between the two: a limit cycle); as ratios of the last quarter's
#: largest excess over the band to the quarter's before.
DIVERGING, CONVERGING = 1.02, 0.9

#: Fewest excursions beyond the band that give a verdict on a run that has not captured.
MIN_EXCURSIONS = 4


class Capture(NamedTuple):
    """What :func:`judge` finds (see :class:`flexcraft.Simulation`)."""

    time: float | None
    outcome: str | None
    growth: float | None


def judge(t: np.ndarray, alpha: np.ndarray, band: np.ndarray | None) -> Capture:
    """Capture time (s, or None), outcome and excess growth of sensor attitude
    ``alpha`` ((n_t,) or (n_t, m), rad) sampled at ``t`` against ``band`` ((m,), rad)."""
    if band is None:
        return Capture(None, None, None)
    if len(t) == 0:
        return Capture(None, "undecided", None)
    worst = np.max(np.abs(alpha.reshape(len(t), -1)) / band, axis=1)  # > 1: outside the band
    outside = np.nonzero(worst > 1.0)[0]
    if outside.size == 0:
        return Capture(float(t[0]), "captured", None)
    if outside[-1] + 1 < len(t) and t[-1] - t[outside[-1] + 1] > _longest_passage(t, outside):
        return Capture(float(t[outside[-1] + 1]), "captured", None)
    # Excursions: maximal runs of consecutive outside samples; the peak excess of each.
    starts = np.concatenate(([0], np.nonzero(np.diff(outside) > 1)[0] + 1))
    peaks = np.maximum.reduceat(worst[outside], starts) - 1.0
    if len(peaks) < MIN_EXCURSIONS:
        return Capture(None, "undecided", None)
    q = len(peaks) // 4
    growth = float(np.max(peaks[-q:]) / np.max(peaks[-2 * q : -q]))
    outcome = "diverging" if growth > DIVERGING else "converging" if growth < CONVERGING else "limit cycle"
    return Capture(None, outcome, growth)


def pulses(bounds: np.ndarray, segment_torque: np.ndarray) -> np.ndarray:
    """Impulse (N·m·s) of every thruster pulse, in order of start time: a pulse is
    a maximal run of segments of one axis whose torque keeps one nonzero sign."""
    tq = segment_torque.reshape(len(bounds) - 1, -1)
    dt = np.diff(bounds)
    starts, impulses = [], []
    for a in range(tq.shape[1]):
        sign = np.sign(tq[:, a])
        # A pulse starts where the sign turns nonzero or flips.
        new = (sign != 0) & np.concatenate(([True], sign[1:] != sign[:-1]))
        idx = np.cumsum(new) - 1
        on = sign != 0
        impulses.append(np.bincount(idx[on], weights=np.abs(tq[on, a]) * dt[on], minlength=int(new.sum())))
        starts.append(bounds[:-1][new])
    order = np.argsort(np.concatenate(starts), kind="stable")
    return np.concatenate(impulses)[order]


def warn(capture: Capture, pulse_impulse: np.ndarray, min_impulse_bit: float | None, t_end: float) -> None:
    """Issue the :class:`ClosedLoopWarning` a run deserves, if any."""
    if capture.outcome == "diverging":
        warnings.warn(f"the closed loop diverges: its excursions beyond the band grew ×{capture.growth:.3g} over the "
                      f"last quarter of them and it never captured in {t_end:g} s (a relay needs a rate term, "
                      "lead > 0, to take energy out; see the simulation guide)", ClosedLoopWarning, stacklevel=3)
    elif capture.outcome == "limit cycle":
        warnings.warn(f"the closed loop limit-cycles outside its band: excursions beyond it ×{capture.growth:.3g} "
                      f"over the last quarter of them, not captured in {t_end:g} s (a relay needs a rate term, "
                      "lead > 0; see the simulation guide)", ClosedLoopWarning, stacklevel=3)
    if min_impulse_bit is not None:
        short = pulse_impulse < min_impulse_bit
        if np.any(short):
            shortest = float(np.min(pulse_impulse))
            warnings.warn(f"{int(short.sum())} of {pulse_impulse.size} thruster pulses deliver less than the minimum "
                          f"impulse bit {min_impulse_bit:g} N·m·s (shortest {shortest:.3g} N·m·s): real thrusters "
                          "cannot fire them; raise the law's min_on or its hysteresis",
                          ClosedLoopWarning, stacklevel=3)


def band_of(law: Any, band: Any, axes: int) -> np.ndarray | None:
    """The capture band per axis (rad): ``band`` if given, else a relay's dead band, else None."""
    if band is None:
        return per_axis(law.deadband, axes, "deadband") if isinstance(law, Relay) else None
    return per_axis(law_value(band, "band", strict=True), axes, "band")


def _longest_passage(t: np.ndarray, outside: np.ndarray) -> float:
    """Longest earlier stay in the band (s), from a first sample inside to the next
    sample outside: the final stay must outlast it to count as a capture, so that
    an oscillation coasting through the band at t_end is not one."""
    gaps = np.nonzero(np.diff(outside) > 1)[0]  # inside runs between two outside samples
    passages = t[outside[gaps + 1]] - t[outside[gaps] + 1]
    return float(np.max(passages, initial=0.0))

