"""Figures of the LFS definition and of model-order reduction (paper sections 4 and 6)."""

from __future__ import annotations

from typing import Any

import numpy as np

from .._inputs import finite_array, whole
from ..errors import ModelError
from ..lfs import K_THRESHOLD
from .base import axes

# Marker areas (pt²) of the classification chart: the dominant mode gets the largest.
_SIZE_MIN, _SIZE_SPAN = 20.0, 300.0
# Modes with k below this fraction of the largest k (or of π²/4) are left out of
# the chart: numerically zero excitabilities (symmetry) would stretch the log axis.
_K_FLOOR = 1e-6
# Lower end of the ranking's log axis, relative to α̃_cd.
_ALPHA_FLOOR = 1e-9
# Modes beyond which the ranking's tick labels drop the frequency line.
_RANKING_DETAIL = 20


def classification_chart(result: Any, *, ax: Any = None, **style: Any) -> Any:
    """The (k, ω²) plane of one axis: LFS boundaries, LFS region, every mode.

    Boundaries k = π²/4 (eq. 25) and ω² = 2k/t_ref² (eq. 29); the region where
    both hold is shaded. Each mode with k > 0 is a point labelled with its
    number (ascending frequency, from 1), its area proportional to α̃_c;
    significant modes in red, the dominant mode ringed and its number in bold;
    the legend beside the axes. Log-log axes: modes with k below 1e-6 of the largest k (or
    of π²/4), including k = 0 (not excited on this axis), are not drawn, and
    their count is written in the corner.

    Parameters
    ----------
    result : Classification
        From :func:`flexcraft.classify`.
    ax : matplotlib Axes, optional
    **style
        Passed to the mode markers (e.g. ``edgecolor``).

    Returns
    -------
    matplotlib Axes
    """
    ax = axes(ax)
    t2 = result.reference_time**2
    floor = _K_FLOOR * max(float(result.k.max(initial=0.0)), K_THRESHOLD)
    shown = result.k >= floor
    k, w2 = result.k[shown], result.omega[shown] ** 2
    xs = np.concatenate([k, [K_THRESHOLD]])
    x_lo, x_hi = xs.min() / 5, xs.max() * 5
    ys = np.concatenate([w2, [2 * K_THRESHOLD / t2]])
    y_lo, y_hi = ys.min() / 5, ys.max() * 5
    x = np.geomspace(K_THRESHOLD, x_hi, 200)
    ax.fill_between(x, y_lo, np.maximum(2 * x / t2, y_lo), color="C1", alpha=0.15, label="LFS region", linewidth=0)
    ax.axvline(K_THRESHOLD, color="C1", linestyle="--", label="k = π²/4")
    x_all = np.geomspace(x_lo, x_hi, 200)
    ax.plot(x_all, 2 * x_all / t2, color="C2", linestyle="-.",
            label=f"ω² = 2k/t_ref² (t_ref = {result.reference_time:g} s)")
    peak = result.alpha_c.max() if result.alpha_c.size and result.alpha_c.max() > 0 else 1.0
    sizes = _SIZE_MIN + _SIZE_SPAN * result.alpha_c[shown] / peak
    numbers = np.flatnonzero(shown) + 1
    sig = result.significant[shown]
    for mask, color, label in ((sig, "C3", "significant mode"), (~sig, "C0", "mode")):
        if mask.any():
            ax.scatter(k[mask], w2[mask], s=sizes[mask], color=color, edgecolor="k", linewidth=0.5, label=label,
                       zorder=3, **style)
    if result.dominant is not None and shown[result.dominant]:
        d = result.dominant
        ax.scatter([result.k[d]], [result.omega[d] ** 2], s=(_SIZE_MIN + _SIZE_SPAN) * 2.2, facecolor="none",
                   edgecolor="k", linewidth=1.5, label="_nolegend_", zorder=4)
        ax.plot([], [], marker="o", markersize=10, markerfacecolor="none", markeredgecolor="k", linestyle="none",
                label=f"dominant: mode {d + 1}")
    for n, kx, wy in zip(numbers, k, w2):
        ring = n - 1 == result.dominant
        ax.annotate(str(n), (kx, wy), textcoords="offset points", xytext=(14, 8) if ring else (6, 4), fontsize=8,
                    fontweight="bold" if ring else "normal")
    hidden = int((~shown).sum())
    if hidden:
        ax.text(0.02, 0.02, f"{hidden} mode(s) with k < {floor:.2g} not shown", transform=ax.transAxes,
                va="bottom", fontsize=8)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(x_lo, x_hi)
    ax.set_ylim(y_lo, y_hi)
    ax.set_xlabel("excitability coefficient k")
    ax.set_ylabel("ω² (rad²/s²)")
    verdict = "LFS" if result.is_lfs else "not LFS"
    ax.set_title(f"{result.name}, axis {result.axis}: {verdict}")
    ax.grid(True, which="both", alpha=0.2)
    # Beside the axes: inside, it would hide modes.
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    return ax


def mode_ranking(result: Any, *, ax: Any = None, **style: Any) -> Any:
    """α̃_c of every mode, ranked, on a log axis, with the threshold of eq. 15.

    Bars from the most to the least excited mode, kept and dropped in two
    colours; each tick names the mode's number in ascending-frequency order
    (and its ω while there are few), so the frequency order of the ranking
    shows. The horizontal line is threshold · α̃_cd. The log axis ends at
    1e-9 α̃_cd: smaller α̃_c are marked by a triangle at its foot; modes with
    α̃_c = 0 are counted in the corner.

    Parameters
    ----------
    result : Reduction
        From :func:`flexcraft.reduce`.
    ax : matplotlib Axes, optional
    **style
        Passed to the bars (e.g. ``edgecolor``).

    Returns
    -------
    matplotlib Axes
    """
    ax = axes(ax)
    alpha_c = result.alpha_c
    order = [int(i) for i in np.argsort(-alpha_c, kind="stable") if alpha_c[i] > 0]
    kept = set(result.kept.tolist())
    pos = np.arange(len(order))
    is_kept = np.array([i in kept for i in order], dtype=bool)
    heights = alpha_c[order]
    for mask, color, label in ((is_kept, "C0", "kept"), (~is_kept, "0.65", "dropped")):
        if mask.any():
            ax.bar(pos[mask], heights[mask], color=color, label=label, **style)
    if result.dominant is not None:
        ax.axhline(result.threshold_value, color="C3", linestyle="--",
                   label=f"threshold {result.threshold:g}·α̃_cd (eq. 15)")
        at = order.index(result.dominant)
        ax.annotate("d", (at, heights[at]), textcoords="offset points", xytext=(0, 3), ha="center")
    detail = len(order) <= _RANKING_DETAIL
    ax.set_xticks(pos)
    ax.set_xticklabels(
        [f"{i + 1}\n{result.full.omega[i]:.3g}" if detail else str(i + 1) for i in order],
        fontsize=7, rotation=0 if detail else 90,
    )
    hidden = int((alpha_c <= 0).sum())
    if hidden:
        ax.text(0.98, 0.98, f"{hidden} mode(s) with α̃_c = 0 not shown", transform=ax.transAxes,
                ha="right", va="top", fontsize=8)
    ax.set_yscale("log")
    if heights.size:
        top = heights.max()
        floor = max(min(heights.min(), result.threshold_value or top) / 3, _ALPHA_FLOOR * top)
        low = heights < floor
        if low.any():
            ax.plot(pos[low], np.full(int(low.sum()), floor * 2), linestyle="none", marker="v", color="0.4",
                    label=f"below {floor:.2g} rad")
        ax.set_ylim(floor, top * 10)
    ax.set_xlabel("modes ranked by α̃_c (tick: mode number in ascending ω" + (", ω in rad/s)" if detail else ")"))
    ax.set_ylabel(f"α̃_c (rad, f = {result.f:g} rad/s²)")
    ax.set_title(f"{result.full.name}, axis {result.full.axis}: {result.method} reduction keeps "
                 f"{result.kept.size} of {result.full.n_modes}")
    ax.grid(True, axis="y", which="both", alpha=0.2)
    ax.legend(fontsize=8)
    return ax


def rigid_vs_flexible(result: Any, *, mode: int | None = None, f: float = 1.0, ax: Any = None,
                      **style: Any) -> Any:
    """The paper's Fig. 8: rigid ᾱ(t) and one mode's α̃(t) after a step, τ = π/ω marked.

    ᾱ(t) = f t²/2 and α̃(t) = α̃_c (1 − cos ω t) with α̃_c = f k/ω² (eq. 22–23)
    over 2.5 τ. At the first maximum τ = π/ω, α̃(τ) = 2 α̃_c and ᾱ(τ) = f π²/(2ω²);
    α̃(τ) ≥ ᾱ(τ) is the condition k ≥ π²/4 (eq. 24–25).

    Parameters
    ----------
    result : Classification
        From :func:`flexcraft.classify`.
    mode : int, optional
        Index of the mode to draw; the dominant mode by default.
    f : float, default 1.0
        Control acceleration, rad/s² (scales both curves alike).
    ax : matplotlib Axes, optional
    **style
        Passed to both curves.

    Returns
    -------
    matplotlib Axes

    Raises
    ------
    ModelError
        No mode is excited on this axis, or ``mode`` is out of range.
    """
    f = float(finite_array(f, "f", ndim=0))
    i = result.dominant if mode is None else mode
    if i is None:
        raise ModelError("result.dominant", "no mode is excited on this axis (all k = 0): pass mode=")
    i = whole(i, "mode", 0, result.n_modes - 1)
    omega, k = float(result.omega[i]), float(result.k[i])
    tau = np.pi / omega
    if not np.isfinite(f * tau**2 * max(1.0, k)):
        raise ModelError("f", f"is too large to draw: f τ² overflows ({f!r} rad/s², τ = {tau:.3g} s)")
    ax = axes(ax)
    t = np.linspace(0.0, 2.5 * tau, 600)
    rigid = f * t**2 / 2
    alpha_c = f * k / omega**2
    flexible = alpha_c * (1 - np.cos(omega * t))
    ax.plot(t, rigid, color="C0", label="rigid ᾱ(t) = f t²/2", **style)
    ax.plot(t, flexible, color="C3", label=f"flexible α̃(t), mode {i + 1}", **style)
    ax.axhline(alpha_c, color="C3", linestyle=":", linewidth=1, label="α̃_c = f k/ω²")
    ax.axvline(tau, color="0.4", linestyle="--", linewidth=1, label=f"τ = π/ω = {tau:.3g} s")
    ax.plot([tau, tau], [f * tau**2 / 2, 2 * alpha_c], linestyle="none", marker="o", color="k",
            label="ᾱ(τ), α̃(τ)")
    relation = "≥" if k >= K_THRESHOLD else "<"
    ax.set_title(f"{result.name}, axis {result.axis}, mode {i + 1}: k = {k:.3g} {relation} π²/4, "
                 f"α̃(τ) {relation} ᾱ(τ)")
    ax.set_xlabel("time t (s)")
    ax.set_ylabel(f"hub attitude (rad, f = {f:g} rad/s²)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return ax


def reduction_response(result: Any, *, t: Any = None, part: str = "flexible", ax: Any = None,
                       **style: Any) -> Any:
    """Full versus reduced step response of the hub attitude, and their difference.

    ``part="flexible"`` draws α(t) − ᾱ(t), where the two models differ (their
    rigid parts are identical, and f t²/2 would hide the difference);
    ``part="total"`` draws α(t) itself. The difference e(t) and its worst value
    over the horizon are marked, with the bound 2 Σ_dropped α̃_c.

    Parameters
    ----------
    result : Reduction
        From :func:`flexcraft.reduce`.
    t : (n_t,) array_like, s, optional
        Times; by default [0, result.horizon] at about 20 samples per period
        of the fastest mode (between 1000 and 20000 samples).
    part : {"flexible", "total"}, default "flexible"
    ax : matplotlib Axes, optional
    **style
        Passed to the two response curves.

    Returns
    -------
    matplotlib Axes
    """
    if part not in ("flexible", "total"):
        raise ModelError("part", f"must be 'flexible' or 'total', got {part!r}")
    ax = axes(ax)
    if t is None:
        per_period = 20 * result.horizon * float(result.full.omega.max()) / (2 * np.pi)
        t = np.linspace(0.0, result.horizon, int(np.clip(per_period, 1000, 20000)))
    full = result.full.step_response(t, result.f)
    reduced = result.model.step_response(t, result.f)
    pick = (lambda r: r.flexible) if part == "flexible" else (lambda r: r.total)
    ax.plot(full.t, pick(full), color="k", label=f"full ({result.full.n_modes} modes)", **style)
    ax.plot(full.t, pick(reduced), color="C0", linestyle="--", label=f"reduced ({result.kept.size} modes)", **style)
    ax.plot(full.t, pick(full) - pick(reduced), color="C3", linewidth=1, label="difference e(t)")
    ax.plot([result.worst_time], [result.worst_error], marker="o", color="C3", linestyle="none",
            label=f"worst e = {result.worst_error:.3g} rad at t = {result.worst_time:.3g} s")
    ax.axhline(result.error_bound, color="C3", linestyle=":", linewidth=1, label="bound 2 Σ_dropped α̃_c")
    ax.set_xlabel("time t (s)")
    ax.set_ylabel(("α(t) − ᾱ(t)" if part == "flexible" else "α(t)") + f" (rad, f = {result.f:g} rad/s²)")
    ax.set_title(f"{result.full.name}, axis {result.full.axis}: step response, full vs reduced ({result.method})")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return ax
