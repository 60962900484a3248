"""Control laws to insert in a closed-loop :func:`flexcraft.simulate`.

Every law acts on what the hub attitude sensor sees, α = ᾱ + Σ α̃_i and α̇, and
commands a hub torque Γ (N·m). Sign convention: a positive torque accelerates
α positively. For a three-axis model each parameter may be a scalar (the same on
every axis) or a (3,) array.

- :class:`OpenLoop`: a given torque history (constant, or sampled and held).
- :class:`Relay`: on-off thrusters on a switching line σ = α + τ α̇ with dead
  band, hysteresis (Schmitt trigger) and minimum on-time (minimum impulse bit
  Γ_max·t_min). Switches at the exact state-dependent instants.
- :class:`PWPF`: pulse-width pulse-frequency modulator (lag filter + Schmitt
  trigger) turning a PD command into pulses of the same thrusters.
- :class:`PD`: continuous PD with torque saturation and, for reaction wheels,
  a wheel momentum limit.
- :class:`Sampled`: any Python callable ``fn(t, measurement) -> torque`` run at
  a period T_s with zero-order hold.

Linear controllers for :func:`flexcraft.loop_analysis` (margins of the
attitude loop): :class:`LinearController` (PD/PID, roll-off, notches) and
:class:`Notch`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ._linear_controller import LinearController, Notch
from ._inputs import law_value
from ._validate import show
from .errors import ModelError

__all__ = ["PD", "PWPF", "LinearController", "Notch", "OpenLoop", "Relay", "Sampled"]


def per_axis(value: np.ndarray, m: int, name: str) -> np.ndarray:
    """Broadcast a law parameter to the model's m axes."""
    if m == 1 and isinstance(value, (float, int)):  # the common scalar case, without numpy overhead
        return np.array([float(value)])
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 1 and m == 1:
        raise ModelError(name, "a (3,) value needs the three-axis model (modal_model(sc, axis=None))")
    return np.broadcast_to(arr, (m,)).astype(float)


@dataclass(frozen=True)
class OpenLoop:
    """A given hub torque history (open loop).

    Parameters
    ----------
    torque : float, (3,) array, callable or (n_k,) / (n_k, 3) array, N·m
        A constant torque; a callable ``torque(t)`` evaluated at t = 0, T, 2T, …
        and held over each period; or the samples themselves, held over
        ``period`` each and zero after the last one.
    period : float, s, optional
        Hold period, required for a callable or an array of samples.

    Examples
    --------
    >>> law = OpenLoop(0.01)                        # constant 0.01 N·m
    >>> law = OpenLoop([1.0, -1.0, 0.0], period=5.0)  # a doublet then coast
    """

    torque: Any
    period: float | None = None

    def __post_init__(self) -> None:
        if self.period is not None:
            law_value(self.period, "period", strict=True)
        if callable(self.torque):
            if self.period is None:
                raise ModelError("period", "a callable torque needs the hold period (s) it is sampled at")
            return
        arr = np.asarray(self.torque, dtype=float) if _numeric(self.torque) else None
        if arr is None or not np.all(np.isfinite(arr)):
            raise ModelError("torque", f"must be finite numbers or a callable of t, got {show(self.torque)}")
        if arr.ndim == 2 and arr.shape[1] != 3:
            raise ModelError("torque", f"samples must be (n_k,) or (n_k, 3), got shape {arr.shape}")
        if arr.ndim > 2:
            raise ModelError("torque", f"must be at most 2-dimensional, got shape {arr.shape}")
        if arr.size == 0:
            raise ModelError("torque", "no samples: give at least one torque (N·m) per hold period")
        if arr.ndim >= 1 and arr.shape != (3,) and self.period is None:
            raise ModelError("period", "samples of a torque history need the hold period (s)")


def _numeric(value: Any) -> bool:
    try:
        np.asarray(value, dtype=float)
    except (TypeError, ValueError, OverflowError):
        return False
    return True


@dataclass(frozen=True)
class Relay:
    """On-off thrusters switched on the line σ = α + lead·α̇ (Schmitt trigger).

    Off, the thrusters fire −sign(σ)·torque when |σ| reaches ``deadband``; on,
    they stop when σ comes back to ±(deadband − hysteresis), and never before
    ``min_on`` seconds (minimum impulse bit torque·min_on).

    Parameters
    ----------
    torque : float or (3,), N·m
        Thrust level Γ_max (> 0).
    deadband : float or (3,), rad
        Dead band δ (> 0).
    hysteresis : float or (3,), rad, default 0
        0 ≤ h ≤ δ.
    lead : float or (3,), s, default 0
        Rate weight τ of the switching line.
    min_on : float or (3,), s, default 0
        Minimum on-time.
    """

    torque: Any
    deadband: Any
    hysteresis: Any = 0.0
    lead: Any = 0.0
    min_on: Any = 0.0

    def __post_init__(self) -> None:
        law_value(self.torque, "torque", strict=True)
        db = law_value(self.deadband, "deadband", strict=True)
        hy = law_value(self.hysteresis, "hysteresis")
        law_value(self.lead, "lead")
        law_value(self.min_on, "min_on")
        if np.any(hy > db):
            raise ModelError("hysteresis", f"must be ≤ deadband ({self.deadband!r}), got {self.hysteresis!r}")


@dataclass(frozen=True)
class PWPF:
    """Pulse-width pulse-frequency modulator driving on-off thrusters.

    The PD command r = −(kp α + kd α̇)/torque (dimensionless) feeds the lag
    filter time_constant·ẏ + y = gain·(r − u); the Schmitt trigger fires u = ±1
    (torque ±Γ_max) when |y| reaches ``on`` and stops when it falls to ``off``.
    For a steady command the duty cycle approaches |r| (for |r| < 1), the
    minimum pulse is about time_constant·(on − off)/gain.

    Parameters
    ----------
    torque : float or (3,), N·m
        Thrust level Γ_max (> 0).
    kp : float or (3,), N·m/rad
    kd : float or (3,), N·m·s/rad
    gain : float or (3,), default 3.0
        Filter gain K_m (> 0).
    time_constant : float or (3,), s, default 0.5
        Filter time constant τ_m (> 0).
    on, off : float or (3,), default 0.5, 0.1
        Trigger levels, 0 ≤ off < on.
    """

    torque: Any
    kp: Any
    kd: Any
    gain: Any = 3.0
    time_constant: Any = 0.5
    on: Any = 0.5
    off: Any = 0.1

    def __post_init__(self) -> None:
        law_value(self.torque, "torque", strict=True)
        law_value(self.kp, "kp", low=None)
        law_value(self.kd, "kd", low=None)
        law_value(self.gain, "gain", strict=True)
        law_value(self.time_constant, "time_constant", strict=True)
        on = law_value(self.on, "on", strict=True)
        off = law_value(self.off, "off")
        if np.any(off >= on):
            raise ModelError("off", f"must be < on ({self.on!r}), got {self.off!r}")


@dataclass(frozen=True)
class PD:
    """Continuous PD law Γ = −(kp α + kd α̇), saturated, with an optional wheel.

    Parameters
    ----------
    kp : float or (3,), N·m/rad (> 0)
    kd : float or (3,), N·m·s/rad (≥ 0)
    torque_limit : float or (3,), N·m
        |Γ| ≤ torque_limit (> 0; ``np.inf`` for none).
    momentum_limit : float or (3,), N·m·s, optional
        Reaction wheel capacity: the wheel stores h = −∫Γ dt from zero and can
        no longer absorb torque that would take |h| past the limit.
    """

    kp: Any
    kd: Any
    torque_limit: Any = np.inf
    momentum_limit: Any = None

    def __post_init__(self) -> None:
        law_value(self.kp, "kp", strict=True)
        law_value(self.kd, "kd")
        law_value(self.torque_limit, "torque_limit", strict=True, infinite=True)
        if self.momentum_limit is not None:
            law_value(self.momentum_limit, "momentum_limit", strict=True)


@dataclass(frozen=True)
class Sampled:
    """A user law ``fn(t, measurement) -> torque`` sampled at ``period``, held (ZOH).

    Parameters
    ----------
    fn : callable
        Called at t = 0, T_s, 2T_s, … with ``measurement`` = [α, α̇] ((2,) for
        a single axis, (2, 3) for three axes, rad and rad/s); returns the
        torque (float or (3,), N·m) held until the next sample.
    period : float, s
        Sampling period T_s (> 0).
    """

    fn: Callable[[float, np.ndarray], Any]
    period: float

    def __post_init__(self) -> None:
        if not callable(self.fn):
            raise ModelError("fn", f"must be a callable fn(t, measurement) -> torque, got {self.fn!r}")
        law_value(self.period, "period", strict=True)
