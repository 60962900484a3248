"""Linear attitude controllers for :func:`flexcraft.loop_analysis`: PD/PID with
roll-off and notch filters (:class:`LinearController`), and the zero-pole-gain
form every controller is analysed in, continuous or sampled.

Loop convention: L = C·G, negative feedback, Γ = −C α; C(s) = (kd s² + kp s +
ki)/s · R(s) · Π N_j(s) with a Butterworth roll-off R of unit DC gain and notches
N_j of unit gain far from their centre.

A continuous controller run at a period T is discretised by Tustin's map,
each notch prewarped so that its centre stays at its frequency; a discrete
python-control system is used as it is.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._validate import number, show
from .errors import ModelError

__all__ = ["LinearController", "Notch"]


def _positive(value: Any, name: str, *, zero: bool = False) -> float:
    return number(value, name, ">= 0" if zero else "> 0")


@dataclass(frozen=True)
class Notch:
    """A notch filter N(s) = (s² + 2·depth·width·ω_n s + ω_n²)/(s² + 2·width·ω_n s + ω_n²).

    Parameters
    ----------
    frequency : float, rad/s
        Centre ω_n (> 0).
    depth : float, dimensionless
        Gain at the centre, 0 ≤ depth < 1 (0.1 is −20 dB; 0 puts the zeros on
        the imaginary axis).
    width : float, dimensionless
        Damping ratio of the notch poles (> 0): the −3 dB band is about
        2·width·ω_n wide.

    Examples
    --------
    >>> n = Notch(2.0, 0.1, 0.3)
    >>> float(round(abs(n.zeros_poles()[0][0]), 12))   # |zero| = ω_n
    2.0
    """

    frequency: float
    depth: float
    width: float

    def __post_init__(self) -> None:
        _positive(self.frequency, "notch.frequency")
        if not (0.0 <= float(self.depth) < 1.0):
            raise ModelError("notch.depth", f"is the gain at the centre: 0 ≤ depth < 1, got {show(self.depth)}")
        _positive(self.width, "notch.width")

    def zeros_poles(self) -> tuple[np.ndarray, np.ndarray]:
        """Zeros and poles in s (rad/s)."""
        w = float(self.frequency)
        return _quadratic(w, self.depth * self.width), _quadratic(w, self.width)


def _quadratic(w: float, zeta: float) -> np.ndarray:
    """Roots of s² + 2ζω s + ω²."""
    if zeta < 1.0:
        d = np.sqrt(1.0 - zeta * zeta)
        return np.array([complex(-zeta * w, w * d), complex(-zeta * w, -w * d)])
    d = np.sqrt(zeta * zeta - 1.0)
    return np.array([-w * (zeta - d), -w * (zeta + d)], dtype=complex)


@dataclass(frozen=True)
class LinearController:
    """PD/PID attitude controller with roll-off and notch filters.

    C(s) = (kd s² + kp s + ki)/s · R(s) · Π N_j(s) (without ki: kd s + kp).

    Parameters
    ----------
    kp : float, N·m/rad
        Proportional gain (> 0).
    kd : float, N·m·s/rad, default 0
        Derivative gain (≥ 0).
    ki : float, N·m/(rad·s), default 0
        Integral gain (≥ 0).
    rolloff : (int, float), optional
        ``(order, frequency)``: a Butterworth low-pass of that order and corner
        frequency (rad/s), unit DC gain.
    notches : sequence of Notch or (frequency, depth, width)
        Notch filters (see :class:`Notch`).

    Examples
    --------
    >>> c = LinearController.from_bandwidth(1000.0, 0.1, 0.7, rolloff=(2, 1.0))
    >>> round(c.kp, 6), round(c.kd, 6)
    (10.0, 140.0)
    """

    kp: float
    kd: float = 0.0
    ki: float = 0.0
    rolloff: tuple[int, float] | None = None
    notches: tuple[Notch, ...] = field(default=())

    def __post_init__(self) -> None:
        _positive(self.kp, "kp")
        _positive(self.kd, "kd", zero=True)
        _positive(self.ki, "ki", zero=True)
        if self.rolloff is not None:
            try:
                order, freq = self.rolloff
            except (TypeError, ValueError):
                raise ModelError("rolloff", f"must be (order, frequency), got {show(self.rolloff)}") from None
            if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or not 1 <= order <= 8:
                raise ModelError("rolloff", f"order must be an integer from 1 to 8, got {show(order)}")
            object.__setattr__(self, "rolloff", (int(order), _positive(freq, "rolloff frequency")))
        notches = []
        for i, n in enumerate(self.notches):
            if isinstance(n, Notch):
                notches.append(n)
                continue
            try:
                notches.append(Notch(*n))
            except TypeError:
                raise ModelError(f"notches[{i}]", f"must be a Notch or (frequency, depth, width), got {show(n)}") from None
        object.__setattr__(self, "notches", tuple(notches))

    @classmethod
    def from_bandwidth(cls, inertia: float, bandwidth: float, damping: float = 0.7, **options: Any) -> LinearController:
        """The PD placing the rigid closed-loop poles at s² + 2ζω_b s + ω_b² = 0.

        Parameters
        ----------
        inertia : float, kg·m²
            Rigid inertia J of the axis.
        bandwidth : float, rad/s
            ω_b.
        damping : float, default 0.7
            ζ of the rigid closed loop.
        **options
            ``ki``, ``rolloff``, ``notches`` as for the constructor.

        Returns
        -------
        LinearController
            kp = J ω_b², kd = 2 ζ J ω_b.
        """
        j, w, z = _positive(inertia, "inertia"), _positive(bandwidth, "bandwidth"), _positive(damping, "damping")
        return cls(kp=j * w * w, kd=2.0 * z * j * w, **options)

    def zpk(self, sample_time: float | None = None) -> tuple[float, np.ndarray, np.ndarray]:
        """Gain, zeros and poles: in s, or in z for a controller run at ``sample_time``
        (Tustin, notches prewarped).

        Returns
        -------
        gain : float
        zeros, poles : complex ndarray
        """
        # The PID's numerator kd s² + kp s + ki (over s when ki > 0), from its leading coefficient.
        coeffs = np.trim_zeros(np.array([self.kd, self.kp, self.ki]) if self.ki > 0 else np.array([self.kd, self.kp]), "f")
        pd_gain, pd = coeffs[0], np.roots(coeffs)
        factors: list[tuple[float, np.ndarray, np.ndarray, float | None]] = [
            (pd_gain, np.asarray(pd, complex), np.array([0j]) if self.ki > 0 else np.array([], complex), None)
        ]
        if self.rolloff is not None:
            n, w = self.rolloff
            k = np.arange(1, n + 1)
            poles = w * np.exp(1j * np.pi * (2 * k + n - 1) / (2 * n))
            factors.append((w**n, np.array([], complex), poles, None))
        for notch in self.notches:
            factors.append((1.0, *notch.zeros_poles(), notch.frequency))
        gain, zeros, poles = 1.0, [], []
        for g, z, p, centre in factors:
            if sample_time is not None and centre is not None:
                z, p = _prewarped(notch_of=centre, zeros=z, poles=p, t=sample_time)
            gain *= g
            zeros.append(z)
            poles.append(p)
        z, p = np.concatenate(zeros), np.concatenate(poles)
        if sample_time is not None:
            # One map of the whole controller: per-factor maps would add cancelling roots at z = −1.
            gain, z, p = tustin(gain, z, p, sample_time)
        return float(np.real(gain)), z, p

    def to_control(self, sample_time: float | None = None) -> Any:
        """The controller as a python-control ``TransferFunction`` (discrete at ``sample_time``)."""
        import control

        gain, z, p = self.zpk(sample_time)
        num = np.real(gain * np.poly(z)) if z.size else np.array([gain])
        den = np.real(np.poly(p)) if p.size else np.array([1.0])
        return control.tf(num, den, sample_time) if sample_time is not None else control.tf(num, den)


def _prewarped(*, notch_of: float, zeros: np.ndarray, poles: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray]:
    """A notch's roots scaled so that Tustin's map keeps its centre at ``notch_of``."""
    if notch_of * t >= np.pi:
        raise ModelError("notches", f"a notch at {notch_of:g} rad/s is above the Nyquist frequency π/T = "
                                    f"{np.pi / t:g} rad/s: it cannot act on the sampled loop")
    scale = (2.0 / t) * np.tan(notch_of * t / 2.0) / notch_of
    return zeros * scale, poles * scale


def tustin(gain: complex, zeros: np.ndarray, poles: np.ndarray, t: float) -> tuple[complex, np.ndarray, np.ndarray]:
    """Tustin's map s = (2/T)(z − 1)/(z + 1) of a zero-pole-gain factor.

    Each root r becomes (1 + rT/2)/(1 − rT/2) with a factor (2/T − r); the
    excess of poles over zeros puts zeros at z = −1 (and conversely).
    """
    c = 2.0 / t
    for r in (*zeros, *poles):
        if abs(c - r) <= 1e-12 * c:
            raise ModelError("controller", f"a zero or pole at s = 2/T = {c:g} has no image under Tustin's map")
    g = gain * np.prod(c - zeros) / np.prod(c - poles)
    zd = (c + zeros) / (c - zeros)
    pd = (c + poles) / (c - poles)
    excess = len(poles) - len(zeros)
    if excess > 0:
        zd = np.concatenate([zd, -np.ones(excess, complex)])
    elif excess < 0:
        pd = np.concatenate([pd, -np.ones(-excess, complex)])
    return g, zd, pd


def zpk_of(controller: Any, sample_time: float | None) -> tuple[float, np.ndarray, np.ndarray, float | None]:
    """Gain, zeros, poles (in s, or z when sampled) and the sample time of any
    supported controller: a :class:`LinearController`, or a SISO python-control
    ``TransferFunction``/``StateSpace`` (continuous, or discrete at ``sample_time``)."""
    if isinstance(controller, LinearController):
        return (*controller.zpk(sample_time), sample_time)
    try:
        import control
    except ImportError:
        control = None
    if control is None or not isinstance(controller, control.LTI):
        raise ModelError("controller", "must be a flexcraft.control.LinearController or a python-control "
                                       f"TransferFunction/StateSpace, got {type(controller).__name__}")
    if controller.ninputs != 1 or controller.noutputs != 1:
        raise ModelError("controller", f"must be SISO (one axis), got {controller.noutputs}×{controller.ninputs}")
    dt = controller.dt
    if dt not in (0, None):
        if dt is True:
            if sample_time is None:
                raise ModelError("sample_time", "the controller is discrete with an unspecified period: give sample_time")
            dt = sample_time
        if sample_time is not None and abs(float(dt) - sample_time) > 1e-12 * sample_time:
            raise ModelError("sample_time", f"the controller runs at dt = {dt}, not {sample_time}")
        sample_time = float(dt)
    tf = control.tf(controller)
    num = np.trim_zeros(np.atleast_1d(np.asarray(tf.num[0][0], float)), "f")
    den = np.trim_zeros(np.atleast_1d(np.asarray(tf.den[0][0], float)), "f")
    if num.size == 0:
        raise ModelError("controller", "is zero")
    gain, zeros, poles = num[0] / den[0], np.roots(num).astype(complex), np.roots(den).astype(complex)
    if sample_time is not None and dt in (0, None):
        gain, zeros, poles = tustin(gain, zeros, poles, sample_time)
    return float(np.real(gain)), zeros, poles, sample_time
