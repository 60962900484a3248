"""The transfer-function route to the modal physical model (the paper's eq. 8–12).

Per axis, the hub attitude answers the control acceleration f = Γ_α/J_α as

    W(s) = α(s)/f(s) = g/s² + Σ_i k_i/(s² + ω_i²) = D(s)/(s² C(s)),

with the paper's normalisation: C monic, c_0 = Π ω_i², d_0 = g c_0 (so
c_0 = d_0 without zero-stiffness mechanisms, g = 1), and

    C(s) = Π_i (s² + ω_i²),   D(s) − g C(s) = s² Σ_i k_i Π_{j≠i} (s² + ω_j²).

Both directions run in the Rust core:

- :func:`transfer_function` (model → polynomials), in the conventions of
  scipy.signal and python-control (highest power of s first);
- :func:`modal_from_transfer_function` (polynomials → modes), for transfer
  functions from system identification, another tool or an FE model.

Where each is reliable
----------------------
Model → polynomials is exact to a few ulps per coefficient (every coefficient is
a sum of positive terms), up to the double-precision range (an error beyond).

Polynomials → modes finds the roots of C in u = s² by Aberth–Ehrlich iteration
with a componentwise stopping test and compensated-Horner Newton refinement, so
each ω_i² is as accurate as its componentwise condition number allows:
κ_i = 2 Π_{j≠i} (ω_i² + ω_j²)/|ω_i² − ω_j²| for coefficients known to full
relative precision. A wide frequency spread costs nothing; what costs is
*closeness* of frequencies (κ grows like 2/(relative gap) per close neighbour)
and *imprecise coefficients* (``precision``): the error bounds returned are
κ_i · precision. ``numpy.roots`` and ``scipy.signal.residue`` use companion
eigenvalues (normwise backward stable), whose low-frequency roots lose
accuracy in proportion to the spread, and ``residue`` merges poles closer than
its ``tol`` (1e-3) into a repeated pole. Roots of C that cannot be told apart
are merged into one mode carrying the combined residue (a contour integral,
well conditioned), reported in ``merged``; when the bounds exceed ``rtol`` the
call raises :class:`~flexcraft.errors.ConditioningError`.

``modal_model(sc, method="partial_fraction")`` builds C and D from M and K
without eigenvectors (characteristic polynomials of the hub-free and of the
hub-clamped problem, through Householder tridiagonalisation), then applies the
partial fractions: it agrees with the eigen route to about κ · ε · (ω_max/ω)²
in ω, the normwise accuracy of the tridiagonal reduction.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import _core, _inputs
from ._native import Tolerances
from ._validate import string
from .errors import ModelError
from ._modal_model import ModalModel

__all__ = [
    "PartialFractionModel",
    "TransferFunction",
    "load_transfer_function",
    "modal_from_transfer_function",
    "transfer_function",
]

INPUTS = ("acceleration", "torque")


def _u_to_s(q_u: np.ndarray, extra: int) -> np.ndarray:
    """Ascending coefficients in u = s² → descending in s, times s^extra."""
    deg = 2 * (len(q_u) - 1) + extra
    out = np.zeros(deg + 1)
    out[deg - extra - 2 * np.arange(len(q_u))] = q_u
    return out


@dataclass(frozen=True, eq=False)
class TransferFunction:
    """W(s) of one axis, as polynomials.

    Attributes
    ----------
    num : (2M + 1,) ndarray
        Numerator in s, highest power first (scipy.signal / python-control
        convention); D(s), divided by J_α when ``input == "torque"``.
    den : (2M + 3,) ndarray
        Denominator in s, highest power first: s² C(s), monic.
    c : (M + 1,) ndarray
        C in powers of s², highest first: c[0] = 1, c[-1] = Π ω_i² (rad/s)^2M.
    d : (M + 1,) ndarray
        D in powers of s², highest first: d[0] = g + Σ k_i, d[-1] = g Π ω_i².
    omega : (M,) ndarray, rad/s
        The modes the polynomials were built from.
    k : (M,) ndarray
        Their excitability coefficients.
    rigid_gain : float
        g, the double-integrator gain (1 without mechanisms).
    inertia : float, kg·m²
        J_α.
    input : {"acceleration", "torque"}
        W = α/f (rad per rad/s², the paper's eq. 8) or α/Γ (rad/(N·m)).
    axis : str or None
    name : str
    """

    num: np.ndarray
    den: np.ndarray
    c: np.ndarray
    d: np.ndarray
    omega: np.ndarray
    k: np.ndarray
    rigid_gain: float
    inertia: float
    input: str
    axis: str | None
    name: str

    def to_scipy(self) -> Any:
        """The transfer function as ``scipy.signal.TransferFunction``."""
        from scipy import signal

        return signal.TransferFunction(self.num, self.den)

    def to_control(self) -> Any:
        """The transfer function as a python-control ``TransferFunction``.

        Raises
        ------
        ImportError
            When python-control is not installed (``pip install control``).
        """
        try:
            import control
        except ImportError as exc:
            raise ImportError("to_control() needs python-control: pip install control") from exc
        return control.tf(self.num, self.den, name=self.name)

    def relations(self) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """The paper's identities (12a)–(12b), both sides, to check.

        (12b): the elementary symmetric sums e_m(ω²), m = 1..M, equal the
        coefficients of C below the leading one, highest first. (12a): for
        m = 0..M−1, Σ_i k_i e_m(ω² without ω_i²) equals the coefficients of
        (D − g C)/s², highest first (the paper writes d − c with g = 1).

        Returns
        -------
        dict
            ``"12a"`` and ``"12b"``: (left side from ω and k, right side from
            the coefficients), each an (M,) ndarray.
        """
        w2 = self.omega**2
        esym = np.poly(-w2)[1:] if w2.size else np.zeros(0)
        k_side = np.zeros(w2.size)
        for i, ki in enumerate(self.k):
            others = np.delete(w2, i)
            k_side += ki * (np.poly(-others) if others.size else np.ones(1))
        d_minus_c = (self.d - self.rigid_gain * self.c)[:-1]
        return {"12a": (k_side, d_minus_c), "12b": (esym, self.c[1:])}


@dataclass(frozen=True, eq=False)
class PartialFractionModel(ModalModel):
    """A :class:`~flexcraft.modal.ModalModel` recovered by partial fractions.

    Attributes
    ----------
    omega_error : (n_modes,) ndarray
        First-order bound of the relative error of each ω_i.
    k_error : (n_modes,) ndarray
        First-order bound of the absolute error of each k_i.
    condition : (n_modes,) ndarray
        Relative condition number of ω_i² under relative perturbations of the
        coefficients (error bound = condition × precision).
    merged : tuple of (index, multiplicity, spread)
        Modes made of several roots of C merged into one (a repeated or
        nearly repeated frequency); ``spread`` is the roots' largest distance
        from their mean, relative to ω². The merged mode occupies ``clusters``
        like an equal-frequency cluster: its first entry carries the combined k.
    precision : float
        The coefficient precision the bounds assume.
    """

    omega_error: np.ndarray = field(default_factory=lambda: np.zeros(0))
    k_error: np.ndarray = field(default_factory=lambda: np.zeros(0))
    condition: np.ndarray = field(default_factory=lambda: np.zeros(0))
    merged: tuple[tuple[int, int, float], ...] = ()
    precision: float = 2.0**-53


def transfer_function(model: ModalModel, *, input: str = "acceleration", k_min: float | None = None) -> TransferFunction:
    """Polynomials C(s), D(s) and W(s) of a single-axis modal model.

    Parameters
    ----------
    model : ModalModel
        A single-axis model (``modal_model(sc, axis="x")``).
    input : {"acceleration", "torque"}, default "acceleration"
        W = α/f with f = Γ/J_α (the paper's eq. 8), or α/Γ (divided by J_α).
    k_min : float, optional
        Leave out the modes with k_i <= k_min (they cancel from W up to
        rounding: equal-frequency partners and modes the axis cannot excite).
        Default: keep every mode, so C is the full characteristic polynomial.

    Returns
    -------
    TransferFunction

    Raises
    ------
    ModelError
        A three-axis model, a bad ``input``, or a zero-frequency mode.
    ConditioningError
        Coefficients beyond the double-precision range (too many modes).

    Examples
    --------
    >>> import numpy as np, flexcraft
    >>> m = flexcraft.modal_model(flexcraft.examples.load("eo_smallsat"), axis="x")
    >>> tf = flexcraft.transfer_function(m)
    >>> bool(np.isclose(tf.c[-1], np.prod(m.omega**2)))
    True
    """
    if not isinstance(model, ModalModel) or model.axis is None:
        raise ModelError("model", "needs a single-axis ModalModel (modal_model(sc, axis='x'))")
    if input not in INPUTS:
        raise ModelError("input", f"must be 'acceleration' or 'torque', got {input!r}")
    keep = np.ones(model.n_modes, dtype=bool) if k_min is None else model.k > float(_inputs.finite_array(k_min, "k_min", ndim=0))
    omega = np.ascontiguousarray(model.omega[keep], dtype=float)
    k = np.ascontiguousarray(model.k[keep], dtype=float)
    g = float(model.rigid_gain)
    c_u, d_u = _core.transfer_polynomials(omega, k, g)
    scale = 1.0 / model.inertia if input == "torque" else 1.0
    return TransferFunction(
        num=_u_to_s(d_u * scale, 0),
        den=_u_to_s(c_u, 2),
        c=c_u[::-1].copy(),
        d=d_u[::-1].copy(),
        omega=omega,
        k=k,
        rigid_gain=g,
        inertia=float(model.inertia),
        input=input,
        axis=model.axis,
        name=model.name,
    )


def _system_coefficients(sys: Any) -> tuple[Any, Any]:
    """num, den of a scipy.signal or python-control SISO continuous system."""
    module = type(sys).__module__
    if module.startswith("control"):
        import control

        if not control.isctime(sys):
            raise ModelError("num", "a discrete-time system: give the continuous-time transfer function")
        if sys.ninputs != 1 or sys.noutputs != 1:
            raise ModelError("num", f"needs a SISO system, got {sys.noutputs} outputs × {sys.ninputs} inputs")
        num, den = control.tfdata(control.tf(sys))
        return num[0][0], den[0][0]
    if hasattr(sys, "to_tf"):
        if getattr(sys, "dt", None) is not None:
            raise ModelError("num", "a discrete-time system: give the continuous-time transfer function")
        tf = sys.to_tf()
        num = np.atleast_2d(tf.num)
        if num.shape[0] != 1:
            raise ModelError("num", f"needs a SISO system, got {num.shape[0]} outputs")
        return num[0], tf.den
    raise ModelError(
        "num",
        f"expected coefficient arrays (num, den), a scipy.signal lti/TransferFunction or a python-control "
        f"TransferFunction, got {type(sys).__name__}",
    )


def _coefficients(value: Any, name: str) -> np.ndarray:
    arr = _inputs.finite_array(value, name)
    if arr.ndim != 1 or arr.size == 0:
        raise ModelError(name, f"must be a non-empty 1-D array of coefficients, highest power first; got shape {arr.shape}")
    return np.ascontiguousarray(arr)


def modal_from_transfer_function(
    num: Any,
    den: Any = None,
    *,
    input: str | None = None,
    inertia: float | None = None,
    odd_tol: float = 1e-9,
    cluster_tol: float = 1e-9,
    precision: float = 2.0**-53,
    rtol: float = 1e-6,
    k_tol: float = 1e-6,
    name: str = "transfer function",
) -> PartialFractionModel:
    """The modal physical model of a transfer function, by partial fractions.

    Parameters
    ----------
    num : (n,) array_like, or a system
        Numerator coefficients in s, highest power first; or, with ``den``
        omitted, a ``scipy.signal`` lti/TransferFunction, a python-control
        TransferFunction or StateSpace (SISO, continuous), or a
        :class:`TransferFunction` of :func:`transfer_function`.
    den : (m,) array_like, optional
        Denominator coefficients in s, highest power first. Must be
        s² × (even polynomial): the rigid-body double integrator and no odd
        powers (no damping).
    input : {"acceleration", "torque"}, optional
        What drives W: the control acceleration f = Γ/J_α (α/f, the paper's
        eq. 8; the default) or the torque Γ (α/Γ, rad/(N·m), what
        ``ModalModel.to_control()`` and most test data give).
    inertia : float, optional, kg·m²
        J_α. For ``input="torque"`` without it, J_α = c_0/d_0 (the rigid term
        1/(J_α s²), no mechanisms). For ``input="acceleration"`` W does not
        contain J_α: without it, 1 kg·m² is recorded (it only scales torques).
    odd_tol : float, default 1e-9
        Odd-power coefficients (and the two trailing ones of ``den``) count as
        zero when below ``odd_tol`` times the geometric mean of their even
        neighbours (a scale-free test): room for rounding noise, e.g. from
        ``control.ss2tf``.
    cluster_tol : float, default 1e-9
        Roots of C closer than this (relative to ω²), or within their error
        bounds, are merged into one mode with the combined residue.
    precision : float, default 2⁻⁵³
        Relative precision of the coefficients; the error bounds scale with it.
        Give e.g. 1e-6 for coefficients known to six digits.
    rtol : float, default 1e-6
        Required relative accuracy of ω and k. Beyond it:
        :class:`ConditioningError`.
    k_tol : float, default 1e-6
        Absolute accuracy of k, relative to g + Σ|k|, that suffices: each k_i
        must be known to max(rtol |k_i|, k_tol (g + Σ|k|)), so a negligible k
        need only be known to be negligible.
    name : str, default "transfer function"

    Returns
    -------
    PartialFractionModel
        A ModalModel (``method="partial_fraction"``) with error bounds,
        condition numbers and the merged roots.

    Raises
    ------
    ModelError
        A coefficient that breaks the structure (the message names it: the
        missing double integrator, an odd power, a repeated pole in s², a
        complex or positive root of C(s²)).
    ConditioningError
        When the coefficients do not determine the modes to ``rtol``.

    Examples
    --------
    One mode, ω = 2 rad/s, k = 0.5: W = 1/s² + 0.5/(s² + 4).

    >>> m = modal_from_transfer_function([1.5, 0, 4], [1, 0, 4, 0, 0])
    >>> [round(float(x), 12) for x in (m.omega[0], m.k[0], m.rigid_gain)]
    [2.0, 0.5, 1.0]
    """
    if den is None:
        if isinstance(num, TransferFunction):
            input = num.input if input is None else input
            inertia = num.inertia if inertia is None else inertia
            name = num.name
            num, den = num.num, num.den
        else:
            num, den = _system_coefficients(num)
    input = "acceleration" if input is None else input
    if input not in INPUTS:
        raise ModelError("input", f"must be 'acceleration' or 'torque', got {input!r}")
    if inertia is not None and not (_inputs.finite_array(inertia, "inertia", ndim=0) > 0):
        raise ModelError("inertia", f"must be finite and > 0 kg·m², got {inertia!r}")
    name = string(name, "name")
    odd = _inputs.number(odd_tol, "odd_tol")
    tols = Tolerances(*(_inputs.number(value, key) for key, value in
                        (("cluster_tol", cluster_tol), ("precision", precision), ("rtol", rtol), ("k_tol", k_tol))))
    raw = _core.transfer_function_modes(_coefficients(num, "num"), _coefficients(den, "den"), odd, tols)
    gain = float(raw["rigid_gain"])
    if input == "torque":
        j = 1.0 / gain if inertia is None else float(inertia)
        raw["k"] = raw["k"] * j
        raw["k_error"] = raw["k_error"] * j
        gain *= j
    else:
        j = 1.0 if inertia is None else float(inertia)
    return _model(raw, gain, j, name=name, axis=None, translation="unknown", precision=tols.precision)


def _model(raw: dict, gain: float, inertia: float, *, name: str, axis: str | None, translation: str,
           precision: float) -> PartialFractionModel:
    """Expand merged modes into equal-frequency clusters and build the model."""
    if gain < 1.0 - 1e-9:
        raise ModelError(
            "num",
            f"the rigid-body term g = {gain:.6g} is below 1: with f = Γ/J_α the double integrator of an "
            "unconstrained craft has g = 1 + Σ(mechanism k) >= 1; check the input and inertia",
        )
    mult = raw["multiplicity"].astype(int)
    reps = np.repeat(np.arange(mult.size), mult)
    first = np.r_[0, np.cumsum(mult)[:-1]]
    k = np.zeros(reps.size)
    k[first] = raw["k"]
    clusters = tuple((int(a), int(a + m)) for a, m in zip(first, mult) if m > 1)
    merged = tuple((int(a), int(m), float(s)) for a, m, s in zip(first, mult, raw["spread"]) if m > 1)
    mech_k = np.array([gain - 1.0]) if gain - 1.0 > 1e-9 else np.zeros(0)
    return PartialFractionModel(
        axis=axis,
        omega=raw["omega"][reps],
        k=k,
        inertia=inertia,
        participation=np.sqrt(np.abs(k) / inertia),
        mechanism_k=mech_k,
        mechanism_participation=np.sqrt(mech_k / inertia),
        clusters=clusters,
        translation=translation,
        name=name,
        method="partial_fraction",
        omega_error=raw["omega_error"][reps],
        k_error=raw["k_error"][reps],
        condition=raw["condition"][reps],
        merged=merged,
        precision=precision,
    )


def structure_modal_model(sc: Any, axis: int, translation: str, cluster_tol: float) -> PartialFractionModel:
    """``modal_model(..., method="partial_fraction")``: C and D from M and K, then partial fractions.

    Parameters
    ----------
    sc : Spacecraft
    axis : int
        0, 1, 2 for x, y, z.
    translation : {"free", "locked"}
    cluster_tol : float

    Returns
    -------
    PartialFractionModel
    """
    c_u, d_u, inertia = _core.structure_polynomials(sc.native(translation), axis)
    precision = 2.0**-53
    raw = _core.partial_fractions(c_u, d_u, Tolerances(cluster_tol, precision, rtol=1e-6, k_tol=1e-6))
    return _model(raw, float(raw["rigid_gain"]), float(inertia), name=sc.name, axis=_inputs.AXES[axis],
                  translation=translation, precision=precision)


def load_transfer_function(path: str | os.PathLike) -> dict[str, Any]:
    """Read a transfer function from JSON: ``{"num": [...], "den": [...]}``.

    Optional keys ``"input"`` ("acceleration" or "torque"), ``"inertia"``
    (kg·m²) and ``"name"``; the output of ``flexcraft tf FILE --json`` is valid
    input. Coefficients in s, highest power first.

    Returns
    -------
    dict
        Keyword arguments for :func:`modal_from_transfer_function`.

    Raises
    ------
    ModelError
        Invalid JSON, a missing key or an unknown key.
    """
    with open(path, encoding="utf-8") as fh:
        try:
            data = json.load(fh)
        except json.JSONDecodeError as exc:
            raise ModelError(os.fspath(path), f"not valid JSON: {exc}") from None
    if not isinstance(data, dict):
        raise ModelError(os.fspath(path), "must hold a JSON object with 'num' and 'den'")
    for key in ("num", "den"):
        if key not in data:
            raise ModelError(f"{os.fspath(path)}: {key}", "missing (coefficients in s, highest power first)")
    allowed = {"num", "den", "input", "inertia", "name"}
    informative = {"axis", "c", "d", "omega", "k", "rigid_gain"}  # written by `flexcraft tf --json`
    unknown = sorted(set(data) - allowed - informative)
    if unknown:
        raise ModelError(f"{os.fspath(path)}: {unknown[0]}", f"unknown key; expected {sorted(allowed)}")
    return {key: data[key] for key in allowed if key in data}
