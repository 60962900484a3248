"""Figures of the attitude loop: Bode, Nichols and Nyquist with the flexible
modes marked by class, and the margin portrait's maps."""

from __future__ import annotations

from typing import Any

import numpy as np

from .base import axes, instance, minima_list

#: Colour of each mode class.
CLASS_COLOURS = {"gain": "tab:green", "phase": "tab:blue", "unstable": "tab:red"}


def _loop(a: Any) -> Any:
    from ..loop import LoopAnalysis

    return instance(a, "analysis", LoopAnalysis, "a LoopAnalysis (flexcraft.loop_analysis)")


def frequencies(a: Any, n: int = 3000) -> np.ndarray:
    """A plotting grid (rad/s): log-spaced, dense around every mode as the loop sees it."""
    seen = a.mode_aliased_frequency[a.mode_aliased_frequency > 0]
    low = 1e-2 * min([a.phase_margin_frequency if np.isfinite(a.phase_margin_frequency) else 1.0, *seen])
    high = a.nyquist_frequency or 10 * max([1.0, *seen])
    w = [np.geomspace(low, high, n)]
    for f, z in zip(a.mode_aliased_frequency, a.damping):
        w.append(f * (1 + z * np.linspace(-20, 20, 161)))
    w = np.unique(np.concatenate(w))
    return w[(w >= low) & (w <= high)]


def _phase(l: np.ndarray, w: np.ndarray, a: Any) -> np.ndarray:
    """Unwrapped phase (deg), shifted by turns so that it lies in [−360, 0) at crossover."""
    ph = np.degrees(np.unwrap(np.angle(l)))
    wc = a.phase_margin_frequency if np.isfinite(a.phase_margin_frequency) else w[0]
    at = ph[min(np.searchsorted(w, wc), len(w) - 1)]
    return ph - 360.0 * np.floor((at + 360.0) / 360.0)


def _response(a: Any, ax: Any, n: int = 3000) -> tuple[Any, Any, np.ndarray, np.ndarray]:
    """The checked analysis, the axes to draw on, the plotting grid ω (rad/s) and L(iω) on it."""
    a = _loop(a)
    w = frequencies(a, n)
    return a, axes(ax), w, a.frequency_response(w)


def _finish(ax: Any, a: Any, xlabel: str, ylabel: str, chart: str) -> Any:
    """Axis labels, the title naming the loop and the chart, and the legend."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(f"{a.name}, axis {a.axis}: {chart}")
    ax.legend(loc="best", fontsize="small")
    return ax


def _curve(ax: Any, a: Any, x: np.ndarray, y: np.ndarray, w: np.ndarray, label: str, style: dict[str, Any]) -> None:
    """The loop's curve (x, y) over ``w``, then its stretches around the modes by class."""
    ax.plot(x, y, color=style.pop("color", "k"), lw=style.pop("lw", 1.0), label=label, **style)
    _mark_modes(ax, a, x, y, w)


def _mark_modes(ax: Any, a: Any, x: np.ndarray, y: np.ndarray, w: np.ndarray) -> None:
    """The stretch of the curve around each mode's peak, coloured by class, one legend entry per class."""
    seen: set[str] = set()
    for i, cls in enumerate(a.mode_class):
        if not np.isfinite(a.mode_peak_gain_db[i]):
            continue
        f, z = a.mode_aliased_frequency[i], a.damping[i]
        near = np.abs(w - f) <= 4 * z * max(f, 1e-300)
        if not near.any():
            continue
        label = None if cls in seen else f"{cls}-stabilised" if cls != "unstable" else "unstable"
        seen.add(str(cls))
        ax.plot(x[near], y[near], color=CLASS_COLOURS[str(cls)], lw=2.5, label=label)


def loop_bode(a: Any, *, quantity: str = "gain", ax: Any = None, **style: Any) -> Any:
    """Bode plot of L (gain in dB, or phase in degrees) with the modes marked by class.

    Parameters
    ----------
    a : LoopAnalysis
    quantity : {"gain", "phase"}, default "gain"
    ax : matplotlib Axes, optional
    **style
        Passed to the curve's ``plot``.

    Returns
    -------
    matplotlib Axes
    """
    from ..errors import ModelError

    if quantity not in ("gain", "phase"):
        raise ModelError("quantity", f"must be 'gain' or 'phase', got {quantity!r}")
    a, ax, w, l = _response(a, ax)
    y = 20 * np.log10(np.abs(l)) if quantity == "gain" else _phase(l, w, a)
    _curve(ax, a, w, y, w, "L", style)
    ax.set_xscale("log")
    ax.axhline(0.0 if quantity == "gain" else -180.0, color="0.5", lw=0.8, ls="--")
    if a.nyquist_frequency is not None:
        ax.axvline(a.nyquist_frequency, color="0.3", lw=0.8, ls=":", label="π/T")
    return _finish(ax, a, "frequency ω (rad/s)", "|L| (dB)" if quantity == "gain" else "arg L (deg)", "open loop")


def nichols(a: Any, *, requirement: tuple[float, float] = (6.0, 30.0), ax: Any = None, **style: Any) -> Any:
    """Nichols chart of L with the modes' loops by class and the margin region.

    Parameters
    ----------
    a : LoopAnalysis
    requirement : (float, float), default (6, 30)
        Gain (dB ratio) and phase (deg) margins asked for: the region around
        (−180°, 0 dB) the curve must not enter is shaded.
    ax : matplotlib Axes, optional
    **style
        Passed to the curve's ``plot``.

    Returns
    -------
    matplotlib Axes
    """
    from matplotlib.patches import Rectangle

    a, ax, w, l = _response(a, ax)
    gain, phase = 20 * np.log10(np.abs(l)), _phase(l, w, a)
    _curve(ax, a, phase, gain, w, "L", style)
    gm, pm = requirement
    for centre in (-540.0, -180.0, 180.0):
        if phase.min() - pm <= centre <= phase.max() + pm:
            ax.add_patch(Rectangle((centre - pm, -gm), 2 * pm, 2 * gm, color="tab:red", alpha=0.15,
                                   label=f"±{gm:g} dB, ±{pm:g}°" if centre == -180.0 else None))
            ax.plot([centre], [0.0], "r+", ms=10)
    return _finish(ax, a, "arg L (deg)", "|L| (dB)", "Nichols")


def nyquist(a: Any, *, radius: float = 3.0, ax: Any = None, **style: Any) -> Any:
    """Nyquist plot of L near −1, with the modulus-margin circle.

    Parameters
    ----------
    a : LoopAnalysis
    radius : float, default 3
        Half-width of the window around −1, dimensionless.
    ax : matplotlib Axes, optional
    **style
        Passed to the curve's ``plot``.

    Returns
    -------
    matplotlib Axes
    """
    a, ax, w, l = _response(a, ax, n=6000)
    _curve(ax, a, l.real, l.imag, w, "L(iω), ω > 0", style)
    ax.plot(l.real, -l.imag, color="0.6", lw=0.8, ls="--", label="ω < 0")
    t = np.linspace(0, 2 * np.pi, 400)
    ax.plot(-1 + a.modulus_margin * np.cos(t), a.modulus_margin * np.sin(t), color="tab:orange", lw=1.0,
            label=f"modulus margin {a.modulus_margin:.3g}")
    ax.plot([-1.0], [0.0], "r+", ms=12)
    ax.set_xlim(-1 - radius, -1 + radius)
    ax.set_ylim(-radius, radius)
    ax.set_aspect("equal")
    return _finish(ax, a, "Re L", "Im L", "Nyquist near −1")


def _portrait(mp: Any) -> Any:
    from ..margin_portrait import MarginPortrait

    return instance(mp, "portrait", MarginPortrait, "a MarginPortrait (flexcraft.margin_portrait)")


_LABELS = {
    "gain_margin_db": "gain margin (dB)", "phase_margin_deg": "phase margin (deg)", "delay_margin": "delay margin (s)",
    "modulus_margin": "modulus margin", "disk_margin": "disk margin α",
}


def margin_map(mp: Any, quantity: str = "phase_margin_deg", *, minima: Any = None, ax: Any = None,
               **style: Any) -> Any:
    """A margin over the portrait: a curve for a 1-D grid, a coloured map for 2-D.

    Unstable points are drawn as crosses (1-D) or hatched (2-D); refined minima
    of this margin as black diamonds, at their value (1-D) or location (2-D).

    Parameters
    ----------
    mp : MarginPortrait
    quantity : str, default "phase_margin_deg"
        One of ``gain_margin_db``, ``phase_margin_deg``, ``delay_margin``,
        ``modulus_margin``, ``disk_margin``.
    minima : sequence of MarginMinimum, optional
        From :meth:`MarginPortrait.minima`; those of other margins are left out.
    ax : matplotlib Axes, optional
    **style
        Passed to ``plot`` (1-D) or ``pcolormesh`` (2-D).

    Returns
    -------
    matplotlib Axes
    """
    from ..errors import ModelError
    from .._sweep import describe_sweep
    from ..margin_portrait import MarginMinimum

    mp = _portrait(mp)
    if quantity not in _LABELS:
        raise ModelError("quantity", f"must be one of {', '.join(_LABELS)}, got {quantity!r}")
    shown = [m for m in minima_list(minima, MarginMinimum, "MarginPortrait.minima()") if m.quantity == quantity]
    ax = axes(ax)
    v = np.asarray(getattr(mp, quantity), float)
    v = np.where(np.isfinite(v), v, np.nan)
    sc = mp.spacecraft
    if len(mp.shape) == 1:
        path = next(iter(mp.coords))
        x = mp.coords[path]
        ax.plot(x, v, color=style.pop("color", "k"), label=_LABELS[quantity], **style)
        bad = ~mp.stable
        if bad.any():
            ax.plot(x[bad], np.nan_to_num(v[bad]), "rx", label="unstable")
        if shown:
            ax.plot([m.coords[path] for m in shown], [m.value for m in shown], "kD", ms=6, label="refined minimum")
        ax.set_xlabel(describe_sweep(sc, path))
        ax.set_ylabel(_LABELS[quantity])
        ax.legend(loc="best", fontsize="small")
    elif len(mp.shape) == 2:
        p0, p1 = mp.dims
        mesh = ax.pcolormesh(mp.coords[p1], mp.coords[p0], v, shading="nearest", **style)
        ax.figure.colorbar(mesh, ax=ax, label=_LABELS[quantity])
        if (~mp.stable).any():
            ax.contourf(mp.coords[p1], mp.coords[p0], (~mp.stable).astype(float), levels=[0.5, 1.5],
                        colors="none", hatches=["xx"])
        if shown:
            ax.plot([m.coords[p1] for m in shown], [m.coords[p0] for m in shown], "kD", ms=6,
                    label="refined minimum")
            ax.legend(loc="best", fontsize="small")
        ax.set_xlabel(describe_sweep(sc, p1))
        ax.set_ylabel(describe_sweep(sc, p0))
    else:
        raise ModelError("portrait", f"margin maps draw 1-D or 2-D grids, got shape {mp.shape}")
    ax.set_title(f"{mp.name}, axis {mp.axis}: {_LABELS[quantity]}")
    return ax


def mode_damping(mp: Any, *, modes: Any = None, ax: Any = None, **style: Any) -> Any:
    """Closed-loop damping of each flexible mode along a 1-D margin portrait,
    markers coloured by the mode's class at each point.

    Parameters
    ----------
    mp : MarginPortrait
    modes : sequence of int, optional
        Mode indices (default: every mode the loop moves, whose closed-loop
        damping differs from the structural one by more than 0.1 % somewhere).
    ax : matplotlib Axes, optional
    **style
        Passed to each mode's ``plot``.

    Returns
    -------
    matplotlib Axes
    """
    from ..errors import ModelError
    from ..loop import CLASSES
    from .._sweep import describe_sweep

    mp = _portrait(mp)
    if len(mp.shape) != 1:
        raise ModelError("portrait", f"mode_damping draws a 1-D grid, got shape {mp.shape}")
    ax = axes(ax)
    path = next(iter(mp.coords))
    x = mp.coords[path]
    zeta = mp.mode_cl_damping
    if modes is None:
        moved = np.abs(zeta - mp.damping) > 1e-3 * mp.damping
        modes = [i for i in range(mp.n_modes) if moved[:, i].any()]
    seen: set[int] = set()
    for i in modes:
        ax.plot(x, zeta[:, i], lw=1.0, label=f"mode {i + 1}", **style)
        for c, name in enumerate(CLASSES):
            at = mp.mode_class[:, i] == c
            if at.any():
                ax.scatter(x[at], zeta[at, i], s=10, color=CLASS_COLOURS[name], zorder=3,
                           label=None if c in seen else name)
                seen.add(c)
    ax.axhline(0.0, color="tab:red", lw=0.8, ls="--")
    ax.set_xlabel(describe_sweep(mp.spacecraft, path))
    ax.set_ylabel("closed-loop damping ζ")
    ax.set_title(f"{mp.name}, axis {mp.axis}: closed-loop damping of the flexible modes")
    ax.legend(loc="best", fontsize="small", ncol=2)
    return ax
