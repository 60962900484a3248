"""The definition of a Large Flexible Spacecraft (the paper's section 6).

A flexure mode i of one control axis is **significant** when both

    k_i ≥ π²/4                  (eq. 25)
    ω_i² t_ref² ≤ 2 k_i         (eq. 29, with t_ref = 1 s in the paper)

hold, and a spacecraft is an LFS when any of its modes is significant.

Where the two conditions come from (a step of control acceleration f from rest,
eq. 22–23): the rigid motion is ᾱ(t) = f t²/2 and the mode's motion
α̃(t) = α̃_c (1 − cos ω t) with α̃_c = f k/ω². The first condition is
α̃(τ) ≥ ᾱ(τ) at the mode's first maximum τ = π/ω: 2 f k/ω² ≥ f π²/(2ω²). It
does not involve any time scale. The second is α̃_c ≥ F, the flexure circle's
centre beyond the rigid parabola's "F = f/2", and f/2 is ᾱ at t = 1 s: the
paper compares the static deflection with the rigid displacement after one
second. The general form is α̃_c ≥ ᾱ(t_ref) = f t_ref²/2, i.e.
ω² t_ref² ≤ 2k, which is why ``reference_time`` is exposed: an engineer whose
control loop acts on another time scale (a pointing manoeuvre of tens of
seconds, a thruster pulse train of a tenth of a second) can state it. The
default 1 s reproduces the paper's numbers (k > 2.47, ω² < 2k).

Both decisions are taken from the inequalities written exactly as above, so the
boundary cases (k = π²/4, ω² t_ref² = 2k) are significant.

**Margins.** Each condition is a continuous function of the structure, and so
is the mode's significance margin min(k/(π²/4) − 1, 2k/(ω² t_ref²) − 1), ≥ 0
exactly when the mode is significant, and the craft's LFS margin

    S = maxᵢ min(kᵢ/(π²/4) − 1, 2kᵢ/(ωᵢ² t_ref²) − 1),

≥ 0 exactly when the craft is an LFS. S does not depend on how the modes are
ordered, so it stays continuous through crossings of modes, and its zero set
is the LFS boundary of a portrait (:meth:`flexcraft.Portrait.boundary`). Both
ratios are relative (−1 for a mode with k = 0), so the two conditions weigh
alike; without flexure modes S = −1.
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import _inputs
from ._display import Displayed, Report
from .errors import ModelError
from ._modal_model import require_single_axis
from .modal import ModalModel, modal_model
from .spacecraft import Spacecraft

__all__ = ["K_THRESHOLD", "Classification", "SpacecraftClassification", "classify", "classify_spacecraft", "margins"]

#: π²/4 ≈ 2.4674: the least excitability coefficient of a significant mode (eq. 25).
K_THRESHOLD = math.pi**2 / 4


@dataclass(frozen=True, eq=False)
class Classification(Displayed):
    """The LFS report of one control axis: both conditions of every flexure mode.

    Attributes
    ----------
    axis : {"x", "y", "z"}
    name : str
        The spacecraft's name.
    reference_time : float, s
        t_ref of the frequency condition (the paper: 1 s).
    omega : (n_modes,) ndarray, rad/s
        Flexure frequencies ω_i, ascending (mechanisms excluded).
    k : (n_modes,) ndarray
        Excitability coefficients k_i (dimensionless).
    alpha_c : (n_modes,) ndarray, s²
        α̃_ci per unit control acceleration, k_i/ω_i² (rad per rad/s²): the
        static deflection of eq. 14 for f = 1 rad/s², the ranking of eq. 15.
    k_condition : (n_modes,) bool ndarray
        k_i ≥ π²/4 (eq. 25).
    frequency_condition : (n_modes,) bool ndarray
        ω_i² t_ref² ≤ 2 k_i (eq. 29).
    significant : (n_modes,) bool ndarray
        Both conditions.
    k_margin : (n_modes,) ndarray
        k_i − π²/4 (dimensionless); ≥ 0 exactly when ``k_condition``.
    frequency_margin : (n_modes,) ndarray
        2 k_i − ω_i² t_ref² (dimensionless); ≥ 0 exactly when
        ``frequency_condition``.
    significance_margin : (n_modes,) ndarray
        min(k_i/(π²/4) − 1, 2 k_i/(ω_i² t_ref²) − 1) (dimensionless); ≥ 0
        exactly when ``significant`` (see the module notes).
    lfs_margin : float
        S, the largest ``significance_margin`` (dimensionless; −1 without
        modes); ≥ 0 exactly when ``is_lfs``.
    dominant : int or None
        Index d of the mode with the largest α̃_c (the lowest-frequency one on a
        tie), ``None`` when no mode is excited on this axis (all k = 0).
    mechanism_k : (n_mech,) ndarray
        k of zero-stiffness mechanisms. They are not flexure modes and are not
        classified; they raise the rigid gain g = 1 + Σ mechanism k, while the
        criterion compares with the paper's rigid parabola f t²/2 (g = 1).
    rigid_gain : float
        g = 1 + Σ mechanism k.
    """

    axis: str
    name: str
    reference_time: float
    omega: np.ndarray
    k: np.ndarray
    alpha_c: np.ndarray
    k_condition: np.ndarray
    frequency_condition: np.ndarray
    significant: np.ndarray
    k_margin: np.ndarray
    frequency_margin: np.ndarray
    significance_margin: np.ndarray
    lfs_margin: float
    dominant: int | None
    mechanism_k: np.ndarray
    rigid_gain: float

    @property
    def is_lfs(self) -> bool:
        """Whether any mode is significant (the paper's section 6 definition)."""
        return bool(self.significant.any())

    @property
    def n_modes(self) -> int:
        """Number of flexure modes."""
        return int(self.omega.shape[0])

    @property
    def significant_modes(self) -> np.ndarray:
        """Indices of the significant modes, ascending frequency, int ndarray."""
        return np.flatnonzero(self.significant)

    @property
    def frequency_limit(self) -> np.ndarray:
        """√(2 k_i)/t_ref, rad/s, (n_modes,): the highest ω_i meeting eq. 29."""
        return np.sqrt(2.0 * self.k) / self.reference_time

    def _report(self) -> Report:
        title = [f"{self.name}, axis {self.axis}: {'LFS' if self.is_lfs else 'not LFS'}, {self.n_modes} modes, "
                 + (f"dominant mode {self.dominant + 1}" if self.dominant is not None else "no excited mode")
                 + f", LFS margin S = {self.lfs_margin:.6g}"]
        if self.mechanism_k.size:
            title.append(f"  {self.mechanism_k.size} zero-stiffness mechanism(s), not classified; "
                         f"rigid gain g = {self.rigid_gain:.6g}")
        rows = [[i + 1, self.omega[i], self.k[i], self.alpha_c[i], self.k_margin[i], self.frequency_margin[i],
                 self.significance_margin[i], "yes" if self.significant[i] else "no"] for i in range(self.n_modes)]
        headers = ["mode", "ω (rad/s)", "k", "α_c (s²)", "k − π²/4", "2k − ω²t²", "margin", "significant"]
        return Report(title, headers, rows)


def classify(model: ModalModel, *, reference_time: float = 1.0) -> Classification:
    """Classify the flexure modes of one control axis against the LFS definition.

    Parameters
    ----------
    model : ModalModel
        A single-axis model, ``modal_model(sc, axis="x"|"y"|"z")``.
    reference_time : float, default 1.0
        t_ref in s of the condition ω² t_ref² ≤ 2k: the time at which the static
        flexure deflection α̃_c is compared with the rigid displacement f t²/2.
        The paper's criterion is the 1 s case (see the module notes).

    Returns
    -------
    Classification

    Raises
    ------
    ModelError
        A three-axis model (use :func:`classify_spacecraft`, or pick an axis),
        something other than a ModalModel, or a ``reference_time`` that is not
        a finite positive number.

    Examples
    --------
    >>> import numpy as np
    >>> from flexcraft.modal import ModalModel
    >>> m = ModalModel(axis="z", omega=np.array([1.0, 3.0]), k=np.array([3.0, 0.2]),
    ...                inertia=100.0, participation=np.zeros(2), mechanism_k=np.zeros(0),
    ...                mechanism_participation=np.zeros(0), clusters=(), translation="free",
    ...                name="demo")
    >>> c = classify(m)
    >>> c.is_lfs, c.dominant, c.significant.tolist()
    (True, 0, [True, False])
    >>> classify(m, reference_time=2.0).is_lfs   # mode 1: ω² t² = 4 ≤ 2k = 6
    True
    >>> classify(m, reference_time=3.0).is_lfs   # mode 1: ω² t² = 9 > 2k = 6
    False
    """
    require_single_axis(model, "classify")
    t_ref = positive_time(reference_time, "reference_time")
    omega = np.asarray(model.omega, dtype=float)
    k = np.asarray(model.k, dtype=float)
    alpha_c = k / omega**2
    m = margins(omega, k, t_ref)
    k_condition = m["k_margin"] >= 0.0
    frequency_condition = m["frequency_margin"] >= 0.0
    return Classification(
        axis=model.axis,
        name=model.name,
        reference_time=t_ref,
        omega=omega,
        k=k,
        alpha_c=alpha_c,
        k_condition=k_condition,
        frequency_condition=frequency_condition,
        significant=k_condition & frequency_condition,
        k_margin=m["k_margin"],
        frequency_margin=m["frequency_margin"],
        significance_margin=m["significance_margin"],
        lfs_margin=float(m["lfs_margin"]),
        dominant=dominant_mode(alpha_c),
        mechanism_k=np.asarray(model.mechanism_k, dtype=float),
        rigid_gain=float(model.rigid_gain),
    )


@dataclass(frozen=True, eq=False)
class SpacecraftClassification(Displayed):
    """The LFS report of a spacecraft: one :class:`Classification` per axis.

    Attributes
    ----------
    name : str
    reference_time : float, s
    translation : {"free", "locked"}
    x, y, z : Classification
        The three control axes.
    """

    name: str
    reference_time: float
    translation: str
    x: Classification
    y: Classification
    z: Classification

    @property
    def axes(self) -> tuple[Classification, Classification, Classification]:
        """The per-axis reports in the order x, y, z."""
        return (self.x, self.y, self.z)

    def __iter__(self) -> Iterator[Classification]:
        return iter(self.axes)

    @property
    def is_lfs(self) -> bool:
        """Whether any mode of any axis is significant."""
        return any(c.is_lfs for c in self.axes)

    @property
    def lfs_axes(self) -> tuple[str, ...]:
        """The axes with at least one significant mode."""
        return tuple(c.axis for c in self.axes if c.is_lfs)

    def _report(self) -> Report:
        verdict = "a Large Flexible Spacecraft" if self.is_lfs else "not an LFS"
        title = [f"{self.name}: {verdict} (t_ref = {self.reference_time:g} s)"]
        return Report(title, [], [], parts=[c._report() for c in self.axes])


def classify_spacecraft(
    sc: Spacecraft | str | os.PathLike[str],
    *,
    reference_time: float = 1.0,
    translation: str | None = None,
    cluster_tol: float = 1e-9,
) -> SpacecraftClassification:
    """Classify all three control axes of a spacecraft (single-axis models, eq. 13).

    Parameters
    ----------
    sc : Spacecraft or path
        The spacecraft, or the path of its TOML file.
    reference_time : float, default 1.0
        t_ref in s, as in :func:`classify`.
    translation : {"free", "locked"}, optional
        Override the file's setting (see :func:`flexcraft.modal_model`).
    cluster_tol : float, default 1e-9
        As in :func:`flexcraft.modal_model`.

    Returns
    -------
    SpacecraftClassification

    Raises
    ------
    ModelError
        Invalid spacecraft or arguments.
    SolverError
        As :func:`flexcraft.modal_model`.
    """
    sc = _inputs.spacecraft(sc)
    t_ref = positive_time(reference_time, "reference_time")
    reports = [
        classify(modal_model(sc, axis, translation=translation, cluster_tol=cluster_tol), reference_time=t_ref)
        for axis in _inputs.AXES
    ]
    trans = _inputs.translation(translation, sc.translation)
    return SpacecraftClassification(sc.name, t_ref, trans, *reports)


def margins(omega: Any, k: Any, reference_time: float, *, per_axis: bool = False) -> dict[str, Any]:
    """The margins of both LFS conditions per mode, and the craft's LFS margin S.

    Parameters
    ----------
    omega : (..., n_modes) array_like, rad/s
        Flexure frequencies (> 0).
    k : (..., n_modes) array_like, or (..., n_modes, 3) with ``per_axis``
        Excitability coefficients.
    reference_time : float, s
    per_axis : bool, default False
        ``k`` has a last axis of control axes (x, y, z).

    Returns
    -------
    dict of str to ndarray
        ``k_margin`` k − π²/4 and ``frequency_margin`` 2k − ω² t_ref² (shape of
        ``k``), ``significance_margin`` min(k/(π²/4) − 1, 2k/(ω² t_ref²) − 1)
        (shape of ``k``) and ``lfs_margin`` S, its largest value over the modes
        (−1 without modes; shape of ``k`` without the mode axis).

    Examples
    --------
    >>> m = margins(np.array([1.0, 3.0]), np.array([3.0, 0.2]), 1.0)
    >>> [round(float(v), 4) for v in m["significance_margin"]], round(float(m["lfs_margin"]), 4)
    ([0.2159, -0.9556], 0.2159)
    """
    w = omega[..., None] if per_axis else omega
    w2t2 = w * w * (reference_time * reference_time)  # reference_time**2 raises OverflowError at 1e300
    with np.errstate(divide="ignore", invalid="ignore"):  # ω² t_ref² underflowing to 0: the condition holds if k > 0
        ratio = np.where(w2t2 > 0, 2.0 * k / w2t2, np.where(k > 0, np.inf, 0.0))
    significance = np.minimum(k / K_THRESHOLD - 1.0, ratio - 1.0)
    mode_axis = -2 if per_axis else -1
    return {
        "k_margin": k - K_THRESHOLD,
        "frequency_margin": 2.0 * k - w2t2,
        "significance_margin": significance,
        "lfs_margin": significance.max(axis=mode_axis, initial=-1.0),
    }


def dominant_mode(alpha_c: np.ndarray) -> int | None:
    """Index of the largest α̃_c (first on a tie), ``None`` if none is positive."""
    if alpha_c.size == 0 or not np.any(alpha_c > 0):
        return None
    return int(np.argmax(alpha_c))


def positive_time(value: Any, name: str) -> float:
    """A finite time > 0 in s, or a ModelError naming ``name``."""
    t = _inputs.number(value, name)
    if t <= 0:
        raise ModelError(name, f"must be a finite time > 0 s, got {value!r}")
    return t
