"""Model-order reduction by modal excitability (the paper's eq. 15) and by frequency.

The paper ranks the flexure modes of one axis by their static deflection
α̃_ci = f k_i/ω_i² (eq. 14) and drops every mode with α̃_ci ≤ 0.1 α̃_cd, d the
dominant mode, because the lowest modes are not always the most excited ones.
Truncation by frequency (keep the N lowest) is offered for comparison.

Dropping modes leaves the rigid part of the model untouched, so the reduced
model's hub attitude after a step of f from rest differs from the full one by
exactly the dropped modes' motion (eq. 23),

    e(t) = Σ_dropped α̃_ci (1 − cos ω_i t) ≥ 0,

whose mean is the static deflection left out, Σ_dropped α̃_ci, and whose least
upper bound over all t ≥ 0 is 2 Σ_dropped α̃_ci (approached when all the
dropped modes peak together; reached only if their frequencies are
commensurate). :class:`Reduction` reports the three: the mean, the maximum over
a finite horizon, and the bound.

The maximum over the horizon costs the same whatever the frequency spread:
the lowest modes are sampled (a grid set by their curvature) as long as the
grid holds at most 2·10⁶ (time, mode) evaluations, the faster ones are brought to their peak
1 − cos ω_i t = 2 one after the other, each within half its period of the
slow maximum (see :func:`worst_step_error`), and the gap to the true maximum
is bounded and reported.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from . import _inputs
from ._display import Displayed, Report
from .errors import ModelError
from ._modal_model import require_single_axis
from .lfs import dominant_mode, positive_time
from .modal import ModalModel

__all__ = ["METHODS", "Reduction", "reduce", "worst_step_error"]

#: The reduction methods of :func:`reduce`.
METHODS = ("excitability", "frequency")

# Relative accuracy of the sampled search for the worst error (see worst_step_error).
_SAMPLING_RTOL = 1e-4
# Most sampled peaks refined by golden-section search.
_N_REFINED = 256
# Largest number of (time, mode) evaluations held in memory at once.
_CHUNK = 1 << 20
# Most (time, mode) evaluations of the sampled search; faster modes are phased (see worst_step_error).
_BUDGET = 2_000_000


@dataclass(frozen=True, eq=False)
class Reduction(Displayed):
    """A reduced single-axis model, what was dropped, and its error against the full one.

    Attributes
    ----------
    model : ModalModel
        The reduced model: the kept modes of ``full`` in ascending frequency,
        with the same inertia, mechanisms and rigid gain.
    full : ModalModel
        The model that was reduced.
    kept : (n_kept,) int ndarray
        Indices into ``full``'s modes of the kept modes, ascending.
    dropped : (n_dropped,) int ndarray
        Indices of the dropped modes, ascending.
    forced : (n_forced,) int ndarray
        The modes kept because ``keep=`` asked for them, ascending.
    dominant : int or None
        Index d of the mode with the largest α̃_c (``None`` if none is excited).
    method : {"excitability", "frequency"}
    threshold : float
        The relative threshold of eq. 15 (used by the excitability method).
    f : float, rad/s²
        The control acceleration Γ/J of the step the errors refer to.
    horizon : float, s
        End of the interval [0, horizon] of ``worst_error``.
    static_error : float, rad
        Σ_dropped α̃_ci: the summed static deflection left out, the mean of e(t).
    worst_error : float, rad
        e(``worst_time``): the worst hub-attitude error of the reduced model's
        step response over [0, horizon] that was found, attained at
        ``worst_time``. The true maximum is within
        [worst_error, worst_error + worst_error_margin].
    worst_time : float, s
        Where ``worst_error`` occurs.
    worst_error_margin : float, rad
        Proven bound on (max of e over [0, horizon]) − ``worst_error``: at most
        1e-4 · ``static_error`` when all the dropped modes are sampled (in
        practice the refined result is then exact to rounding); with modes
        too fast to sample (see :func:`worst_step_error`), it also holds what
        their phasing one after the other did not reach of their bound 2 α̃_ci.
    error_bound : float, rad
        2 Σ_dropped α̃_ci: sup of e(t) over all t ≥ 0, approached as the dropped
        modes come into phase, attained only for commensurate frequencies.
    chi : float
        The wash-out ratio χ = Σ_{i≠d} α̃_ci / α̃_cd of the full model (eq. 20);
        0 when no mode is excited.
    chi_reduced : float
        Σ_{kept, i≠d} α̃_ci / α̃_cd: the same ratio over the kept modes (still
        relative to the full model's α̃_cd when the frequency method drops d).
    """

    model: ModalModel
    full: ModalModel
    kept: np.ndarray
    dropped: np.ndarray
    forced: np.ndarray
    dominant: int | None
    method: str
    threshold: float
    f: float
    horizon: float
    static_error: float
    worst_error: float
    worst_time: float
    worst_error_margin: float
    error_bound: float
    chi: float
    chi_reduced: float

    @property
    def alpha_c(self) -> np.ndarray:
        """α̃_ci = f k_i/ω_i² of every mode of the full model, (n_modes,), rad."""
        return self.full.alpha_c(self.f)

    def _report(self) -> Report:
        full = self.full
        title = [f"{full.name}, axis {full.axis}: {self.method} reduction keeps {self.kept.size} of "
                 f"{full.n_modes} modes"
                 + (f" (dominant: mode {self.dominant + 1})" if self.dominant is not None else " (no mode excited)")]
        kept = set(self.kept.tolist())
        rows = [[i + 1, full.omega[i], full.k[i], self.alpha_c[i], "kept" if i in kept else "dropped"]
                for i in range(full.n_modes)]
        notes = [
            f"\nthreshold {self.threshold:g}·α_cd = {self.threshold_value:.6g} rad",
            f"static deflection left out  Σ α_c(dropped) = {self.static_error:.6g} rad",
            f"worst step-response error over [0, {self.horizon:.6g} s] = {self.worst_error:.6g} rad "
            f"at t = {self.worst_time:.6g} s",
            f"bound for all t (2 Σ α_c(dropped)) = {self.error_bound:.6g} rad",
            f"wash-out ratio χ (eq. 20): full {self.chi:.6g}, reduced {self.chi_reduced:.6g}",
        ]
        return Report(title, ["mode", "ω (rad/s)", "k", f"α_c (rad, f={self.f:g})", ""], rows, notes)

    @property
    def threshold_value(self) -> float:
        """threshold · α̃_cd, rad: the α̃_c a mode must exceed to be kept by eq. 15."""
        return 0.0 if self.dominant is None else self.threshold * float(self.alpha_c[self.dominant])

    @property
    def ring_width(self) -> float:
        """w = χ α̃_cd of the full model, rad: the wash-out ring's width (eq. 20)."""
        return 0.0 if self.dominant is None else self.chi * float(self.alpha_c[self.dominant])

    def error(self, t: Any) -> np.ndarray:
        """e(t) = Σ_dropped α̃_ci (1 − cos ω_i t): full minus reduced step response.

        Parameters
        ----------
        t : (n_t,) array_like, s

        Returns
        -------
        (n_t,) ndarray, rad
        """
        t = _inputs.finite_array(t, "t", ndim=1)
        return _step_error(t, self.alpha_c[self.dropped], self.full.omega[self.dropped])


def reduce(
    model: ModalModel,
    *,
    threshold: float = 0.1,
    method: str = "excitability",
    n_modes: int | None = None,
    keep: Iterable[int] = (),
    f: float = 1.0,
    horizon: float | None = None,
) -> Reduction:
    """Reduce a single-axis modal model to the modes the control design must keep.

    Parameters
    ----------
    model : ModalModel
        A single-axis model, ``modal_model(sc, axis="x"|"y"|"z")``.
    threshold : float, default 0.1
        ``method="excitability"``: keep the modes with α̃_ci > threshold · α̃_cd
        (eq. 15), and always the dominant mode d. Must be finite and ≥ 0.
    method : {"excitability", "frequency"}, default "excitability"
        ``"frequency"`` keeps the ``n_modes`` lowest-frequency modes among those
        this axis excites (k > 0; the k = 0 partners of an equal-frequency
        cluster are never counted), for comparison.
    n_modes : int, optional
        Number of modes the frequency method keeps; by default as many as the
        excitability method keeps at ``threshold``, so that the two compare at
        equal order. Only with ``method="frequency"``.
    keep : iterable of int, default ()
        Indices (0-based, ascending-frequency order) of modes kept whatever the
        method decides.
    f : float, default 1.0
        Control acceleration Γ/J in rad/s² of the step the error measures refer
        to (the selection does not depend on it). Must be finite and > 0.
    horizon : float, optional
        End in s of the interval of the worst-case error; by default ten periods
        of the full model's lowest flexure mode, 10 · 2π/ω_1.

    Returns
    -------
    Reduction
        ``.model`` is the reduced :class:`ModalModel`.

    Raises
    ------
    ModelError
        A three-axis model, a model without flexure modes, an unknown method,
        or a bad threshold, ``n_modes``, ``keep``, ``f`` or ``horizon``.

    Examples
    --------
    >>> import numpy as np
    >>> from flexcraft.modal import ModalModel
    >>> m = ModalModel(axis="z", omega=np.array([0.4, 1.9, 7.0]), k=np.array([0.005, 3.0, 0.9]),
    ...                inertia=300.0, participation=np.zeros(3), mechanism_k=np.zeros(0),
    ...                mechanism_participation=np.zeros(0), clusters=(), translation="free",
    ...                name="demo")
    >>> r = reduce(m)
    >>> r.kept.tolist(), r.dropped.tolist()          # mode 2 dominates; α_c1 = 0.031 < 0.083
    ([1], [0, 2])
    >>> reduce(m, method="frequency").kept.tolist()  # the lowest mode, not the dominant one
    [0]
    """
    require_single_axis(model, "reduce")
    if model.n_modes == 0:
        raise ModelError("model", "has no flexure modes: nothing to reduce (the rigid model is already minimal)")
    threshold = _inputs.number(threshold, "threshold", ">= 0")
    f = _inputs.number(f, "f", "> 0")
    if method not in METHODS:
        raise ModelError("method", f"must be one of {', '.join(map(repr, METHODS))}, got {method!r}")
    omega = np.asarray(model.omega, dtype=float)
    alpha_c = model.alpha_c(f)
    d = dominant_mode(alpha_c)
    by_excitability = _excitability_selection(alpha_c, d, threshold)
    if method == "excitability":
        if n_modes is not None:
            raise ModelError("n_modes", "applies to method='frequency' only (the excitability method uses threshold)")
        chosen = by_excitability
    else:
        count = int(by_excitability.sum()) if n_modes is None else _count(n_modes, model.n_modes)
        chosen = _frequency_selection(model.k, count)
    forced = _inputs.mode_indices(keep, "keep", model.n_modes)
    chosen[forced] = True
    kept = np.flatnonzero(chosen)
    dropped = np.flatnonzero(~chosen)
    horizon = 10 * 2 * math.pi / float(omega[0]) if horizon is None else positive_time(horizon, "horizon")
    worst, when, margin = _worst_step_error(alpha_c[dropped], omega[dropped], horizon)
    return Reduction(
        model=_subset(model, kept),
        full=model,
        kept=kept,
        dropped=dropped,
        forced=forced,
        dominant=d,
        method=method,
        threshold=threshold,
        f=f,
        horizon=horizon,
        static_error=float(alpha_c[dropped].sum()),
        worst_error=worst,
        worst_time=when,
        worst_error_margin=margin,
        error_bound=float(2 * alpha_c[dropped].sum()),
        chi=_chi(alpha_c, np.arange(model.n_modes), d),
        chi_reduced=_chi(alpha_c, kept, d),
    )


def worst_step_error(alpha_c: Any, omega: Any, horizon: float) -> tuple[float, float]:
    """Maximum of e(t) = Σ_i α̃_ci (1 − cos ω_i t) over [0, horizon], and where.

    *Slow* modes, the lowest ones as long as the grid below holds at most
    2·10⁶ (time, mode) evaluations (all the modes for a frequency spread ×
    horizon of up to about 10⁴ periods), are sampled on a grid whose step h
    satisfies Σ α̃_ci ω_i² h²/8 ≤ 1e-4 Σ α̃_ci: since |e''| ≤
    Σ α̃_ci ω_i² and e' = 0 at an interior maximum, the best sample is below
    the true maximum by at most 1e-4 Σ α̃_ci. The sampled peaks within that
    margin of the best (at most 256) are then refined by golden-section search
    within one step either side, and the earliest of the equal maxima is kept
    (a periodic e(t) repeats its maximum). This finds the slow maximum
    E_S at t_S to within 1e-4 Σ_slow α̃_ci, at a cost independent of the
    fast modes.

    *Fast* modes are then phased in ascending frequency: t moves to the
    nearest peak ω_i t ≡ π (mod 2π) of each in turn, a shift of at most π/ω_i,
    which costs the slower ones (already phased) a fraction of order
    (ω_slower/ω_i)² of their amplitude. The value returned is e(t) at the time
    returned, so it is attained; the true maximum is at most
    E_S + 1e-4 Σ_slow α̃_ci + 2 Σ_fast α̃_ci (each fast mode at its bound),
    which :attr:`Reduction.worst_error_margin` reports as a gap. With
    fast frequencies well apart (ratios of a thousand and more) the gap is
    a few 1e-6 of the static error; with close incommensurate fast
    frequencies they may not peak together within the horizon, and the gap
    says how much may be missed.

    Parameters
    ----------
    alpha_c : (n,) array_like, rad
        Static deflections α̃_ci ≥ 0 of the modes.
    omega : (n,) array_like, rad/s
        Their frequencies.
    horizon : float, s
        ≥ 0.

    Returns
    -------
    value : float, rad
    time : float, s
    """
    value, time, _ = _worst_step_error(alpha_c, omega, horizon)
    return value, time


def _worst_step_error(alpha_c: Any, omega: Any, horizon: float,
                      budget: float = _BUDGET) -> tuple[float, float, float]:
    """(value, time, margin) of :func:`worst_step_error`; margin bounds max e − value."""
    a = np.asarray(alpha_c, dtype=float)
    w = np.asarray(omega, dtype=float)
    total = float(a.sum())
    if a.size == 0 or total <= 0 or horizon <= 0:
        return 0.0, 0.0, 0.0
    fast = _too_fast(a, w, horizon, budget)
    slow_a, slow_w = a[~fast], w[~fast]
    if float(slow_a.sum()) > 0:
        e_slow, t = _sampled_max(slow_a, slow_w, horizon)
        reach = e_slow + _SAMPLING_RTOL * float(slow_a.sum())
    else:
        e_slow, t, reach = 0.0, 0.0, 0.0
    order = np.flatnonzero(fast)[np.argsort(w[fast], kind="stable")]
    for i in order:
        t = _nearest_peak(t, float(w[i]), horizon)
    value = float(_step_error(np.array([t]), a, w)[0]) if order.size else e_slow
    reach += 2 * float(a[fast].sum())
    return value, float(t), max(reach - value, 0.0)


def _too_fast(a: np.ndarray, w: np.ndarray, horizon: float, budget: float) -> np.ndarray:
    """The modes left out of the sampled search: all but the longest prefix in
    ascending ω whose grid (step from its curvature) fits in ``budget`` evaluations."""
    order = np.argsort(w, kind="stable")
    tot, curv = np.cumsum(a[order]), np.cumsum((a * w**2)[order])
    with np.errstate(divide="ignore", invalid="ignore"):
        samples = horizon * np.sqrt(curv / (8 * _SAMPLING_RTOL * tot))
    cost = np.where(tot > 0, samples, 0.0) * np.arange(1, a.size + 1)
    fits = np.flatnonzero(~(cost <= budget))
    fast = np.zeros(a.size, dtype=bool)
    if fits.size:
        fast[order[fits[0]:]] = True
    return fast


def _nearest_peak(t: float, w: float, horizon: float) -> float:
    """The time nearest t in [0, horizon] where 1 − cos ωt = 2 (ωt = π mod 2π)."""
    m = round((w * t - math.pi) / (2 * math.pi))
    best = (2 * math.pi * m + math.pi) / w
    if best > horizon:
        best -= 2 * math.pi / w
    if best < 0:
        best += 2 * math.pi / w
    return min(max(best, 0.0), horizon)


def _sampled_max(a: np.ndarray, w: np.ndarray, horizon: float) -> tuple[float, float]:
    """The sampled-and-refined maximum of e over [0, horizon] (the slow modes' search)."""
    total = float(a.sum())
    curvature = float((a * w**2).sum())
    h = math.sqrt(8 * _SAMPLING_RTOL * total / curvature)
    n = int(math.ceil(horizon / h)) + 1
    step = horizon / (n - 1)
    peaks_t: list[np.ndarray] = []
    peaks_e: list[np.ndarray] = []
    rows = max(3, _CHUNK // a.size)
    for start in range(0, n, rows):
        # One sample of overlap each side, so that peaks at chunk edges are seen.
        lo, hi = max(start - 1, 0), min(start + rows + 1, n)
        t = np.arange(lo, hi) * step
        if hi == n:
            t[-1] = horizon  # exactly, whatever the rounding of (n - 1)·step
        e = _step_error(t, a, w)
        inner = np.arange(start - lo, min(start + rows, n) - lo)
        left = np.where(inner > 0, e[np.maximum(inner - 1, 0)], -np.inf)
        right = np.where(inner < len(e) - 1, e[np.minimum(inner + 1, len(e) - 1)], -np.inf)
        is_peak = (e[inner] >= left) & (e[inner] >= right)
        peaks_t.append(t[inner[is_peak]])
        peaks_e.append(e[inner[is_peak]])
    t_peak = np.concatenate(peaks_t)
    e_peak = np.concatenate(peaks_e)
    # Every sampled peak that may hide the true maximum (at most the _N_REFINED best).
    contenders = np.flatnonzero(e_peak >= e_peak.max() - _SAMPLING_RTOL * total)
    best = contenders[np.argsort(-e_peak[contenders], kind="stable")[:_N_REFINED]]
    t_hump, e_hump = _golden_max(t_peak[best], e_peak[best], a, w, step, horizon)
    # The earliest of the maxima equal to rounding (a periodic e(t) repeats its peak).
    near = np.flatnonzero(e_hump >= e_hump.max() - 1e-12 * total)
    i = near[np.argmin(t_hump[near])]
    return float(e_hump[i]), float(t_hump[i])


def _step_error(t: np.ndarray, a: np.ndarray, w: np.ndarray) -> np.ndarray:
    return (1.0 - np.cos(np.outer(t, w))) @ a


def _golden_max(
    centre: np.ndarray, e_centre: np.ndarray, a: np.ndarray, w: np.ndarray, step: float, horizon: float
) -> tuple[np.ndarray, np.ndarray]:
    # Golden-section search for the maximum within [centre - step, centre + step] ∩ [0, horizon];
    # per bracket the best of the sample and the search's points.
    lo = np.maximum(centre - step, 0.0)
    hi = np.minimum(centre + step, horizon)
    g = (math.sqrt(5) - 1) / 2
    x1, x2 = hi - g * (hi - lo), lo + g * (hi - lo)
    e1, e2 = _step_error(x1, a, w), _step_error(x2, a, w)
    for _ in range(60):
        left = e1 >= e2  # the maximum is in [lo, x2]
        hi = np.where(left, x2, hi)
        lo = np.where(left, lo, x1)
        x2n = np.where(left, x1, lo + g * (hi - lo))
        x1n = np.where(left, hi - g * (hi - lo), x2)
        e_new = _step_error(np.where(left, x1n, x2n), a, w)
        e2, e1 = np.where(left, e1, e_new), np.where(left, e_new, e2)
        x1, x2 = x1n, x2n
    t = np.stack([centre, x1, x2, lo, hi])
    e = np.stack([e_centre, e1, e2, _step_error(lo, a, w), _step_error(hi, a, w)])
    pick = np.argmax(e, axis=0)
    cols = np.arange(centre.size)
    return t[pick, cols], e[pick, cols]


def _excitability_selection(alpha_c: np.ndarray, d: int | None, threshold: float) -> np.ndarray:
    if d is None:
        return np.zeros(alpha_c.shape, dtype=bool)
    chosen = alpha_c > threshold * alpha_c[d]
    chosen[d] = True
    return chosen


def _frequency_selection(k: np.ndarray, count: int) -> np.ndarray:
    excited = np.flatnonzero(k > 0)  # already in ascending frequency
    chosen = np.zeros(k.shape, dtype=bool)
    chosen[excited[:count]] = True
    return chosen


def _chi(alpha_c: np.ndarray, modes: np.ndarray, d: int | None) -> float:
    if d is None:
        return 0.0
    others = float(alpha_c[modes].sum()) - (float(alpha_c[d]) if d in modes else 0.0)
    return others / float(alpha_c[d])


def _subset(model: ModalModel, kept: np.ndarray) -> ModalModel:
    position = {int(i): j for j, i in enumerate(kept)}
    clusters = []
    for start, stop in model.clusters:
        inside = [position[i] for i in range(start, stop) if i in position]
        if len(inside) > 1:
            clusters.append((inside[0], inside[-1] + 1))
    return replace(
        model,
        omega=model.omega[kept].copy(),
        k=model.k[kept].copy(),
        participation=model.participation[kept].copy(),
        clusters=tuple(clusters),
    )


def _count(n_modes: Any, n: int) -> int:
    return min(_inputs.whole(n_modes, "n_modes", 0), n)


