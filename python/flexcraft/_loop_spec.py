"""The attitude loop of one axis as the core takes it: the plant G(s) =
(1/J)[g/s² + Σ k_i/(s² + 2ζ_iω_i s + ω_i²)] with optional first-order actuator
and sensor lags, a controller in zero-pole-gain form (in s, or in z when
sampled), the sample time and the computation delay; validated once."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from . import _core, _inputs
from ._linear_controller import zpk_of
from .errors import ModelError

#: Default structural damping ratio ζ of every flexible mode.
DEFAULT_DAMPING = 0.005


def damping_array(damping: Any, n_modes: int) -> np.ndarray:
    """ζ per mode from one value or one per mode, each in (0, 1)."""
    z = _inputs.finite_array(damping, "damping")
    if z.ndim == 0:
        z = np.full(n_modes, float(z))
    if z.shape != (n_modes,):
        raise ModelError("damping", f"give one ζ or one per mode ({n_modes}), got shape {z.shape}")
    if np.any(z <= 0) or np.any(z >= 1):
        raise ModelError("damping", "every ζ must be in (0, 1): an undamped mode (ζ = 0) puts poles on the "
                                    "stability boundary where margins are undefined; give the structure's damping "
                                    f"(typically 0.001–0.01, default {DEFAULT_DAMPING})")
    return z


def lag(value: Any, name: str) -> float:
    """A first-order lag time constant (s), 0 for none."""
    if value is None:
        return 0.0
    return _inputs.number(value, name, "> 0")


@dataclass(frozen=True)
class Closing:
    """The loop around the plant of one axis: the controller in zero-pole-gain form
    (roots in s, or in z when sampled), the sample time, the computation delay and
    the lags (all s). The core reads it by attribute."""

    gain: float
    zeros: np.ndarray
    poles: np.ndarray
    sample_time: float | None
    delay: float
    actuator_lag: float
    sensor_lag: float

    @classmethod
    def build(cls, controller: Any, *, sample_time: Any, delay: Any, sensor_lag: Any, actuator_lag: Any) -> Closing:
        t = None if sample_time is None else _inputs.number(sample_time, "sample_time", "> 0")
        d = _inputs.number(delay, "delay", ">= 0")
        gain, zeros, poles, t = zpk_of(controller, t)
        return cls(gain=gain, zeros=np.asarray(zeros, complex), poles=np.asarray(poles, complex), sample_time=t,
                   delay=d, actuator_lag=lag(actuator_lag, "actuator_lag"), sensor_lag=lag(sensor_lag, "sensor_lag"))


@dataclass(frozen=True)
class LoopSpec:
    """Everything the core needs for one loop (SI units): the plant of one axis
    and the loop closing it. The core reads it by attribute."""

    inertia: float
    rigid_gain: float
    omega: np.ndarray
    k: np.ndarray
    damping: np.ndarray
    closing: Closing

    @classmethod
    def build(cls, model: Any, controller: Any, *, damping: Any, sample_time: Any, delay: Any,
              sensor_lag: Any, actuator_lag: Any) -> LoopSpec:
        if getattr(model, "axis", None) is None or not hasattr(model, "omega"):
            raise ModelError("model", "needs a single-axis ModalModel (modal_model(sc, axis='x'|'y'|'z'))")
        closing = Closing.build(controller, sample_time=sample_time, delay=delay, sensor_lag=sensor_lag,
                                actuator_lag=actuator_lag)
        return cls(
            inertia=float(model.inertia), rigid_gain=float(model.rigid_gain),
            omega=np.asarray(model.omega, float), k=np.asarray(model.k, float),
            damping=damping_array(damping, model.n_modes), closing=closing,
        )

    def analyse(self) -> dict[str, Any]:
        return _core.loop_analyse(self)

    def response(self, frequencies: Any) -> np.ndarray:
        """L at ``frequencies`` (rad/s, > 0; below π/T when sampled): complex ndarray of the same shape."""
        w = _inputs.finite_array(frequencies, "frequencies")
        t = self.closing.sample_time
        if np.any(w <= 0) or (t is not None and np.any(w > np.pi / t)):
            raise ModelError("frequencies", "must be > 0 (and ≤ π/T when sampled)")
        re, im = _core.loop_response(self, np.ravel(w).tolist())
        return (np.asarray(re) + 1j * np.asarray(im)).reshape(w.shape)
