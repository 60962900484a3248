"""Figures of the dynamic portrait (the paper's section 4 and Fig. 5)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, NamedTuple

import numpy as np

from .._inputs import mode_indices, whole
from ..lfs import K_THRESHOLD
from .._validate import choice
from ..errors import ModelError
from .base import axes, minima_list

_LABELS = {
    "omega": "ω_i (rad/s)",
    "k": "k_i",
    "alpha_c": "α_ci (rad)",
}
# k and α_c below this fraction of the largest value are rounding noise (modes
# not excited about the axis): they are left out of the log axes.
_FLOOR = 1e-9


# Colours of the emphasised modes (dominant first, then significant), strong and
# distinct; the other modes take other colours (tab10's rest, then Dark2), drawn thinner.
_STRONG = ("C3", "C0", "C2", "C1", "C4")
_OTHERS = ("C5", "C6", "C8", "C9", "C7", "#1b9e77", "#d95f02", "#7570b3", "#e7298a", "#66a61e", "#e6ab02",
           "#a6761d")


def _readable(path: str, unit: str | None) -> str:
    """The last name of a path, for people: ``drive_angle_deg`` → ``drive angle (deg)``."""
    last = path.split("|")[0].lstrip("-").strip().rsplit(".", 1)[-1]
    if last.endswith("_deg"):
        last = last[: -len("_deg")]
    name = last.replace("_", " ")
    return f"{name} ({unit})" if unit else name


def _x_label(result: Any, dim: str, label: Any = None) -> str:
    """A user's ``label`` (text, or {path: text}), else the path's last name and its unit."""
    if isinstance(label, str):
        return label
    if isinstance(label, Mapping) and dim in label:
        return str(label[dim])
    if dim == "point":
        return "point"
    unit = None
    if result.spacecraft is not None:
        from .._sweep import describe_sweep

        unit = describe_sweep(result.spacecraft, dim).rsplit("(", 1)[-1].rstrip(")")
    return _readable(dim, unit)


def _check_label(label: Any, paths: Any) -> Any:
    if label is None or isinstance(label, str):
        return label
    if not isinstance(label, Mapping) or not all(isinstance(k, str) and isinstance(v, str) for k, v in label.items()):
        raise ModelError("label", f"must be a text or a mapping {{path: text}}, got {label!r}")
    unknown = sorted(set(label) - set(paths))
    if unknown:
        raise ModelError("label", f"names no swept path: {unknown} (swept: {list(paths)})")
    return label


class _Mode(NamedTuple):
    """How one mode is drawn in every panel of a figure."""

    colour: str
    width: float
    alpha: float
    label: str


def _styles(result: Any, index: tuple[Any, ...], control_axis: str | None, modes: list[int]) -> dict[int, _Mode]:
    """One style per mode, the same in every panel: the modes dominant somewhere on
    the line first (thickest), then those significant somewhere, then the rest."""
    dominant = np.asarray(_values(result, "dominant", control_axis))[index]
    lfs = np.asarray(_values(result, "lfs", control_axis))[index]
    dominant = dominant[dominant >= 0]
    counts = np.bincount(dominant.ravel(), minlength=result.n_modes)
    ranked = sorted(modes, key=lambda i: (-counts[i], not lfs[:, i].any(), i))
    out, strong, other = {}, 0, 0
    for i in ranked:
        if counts[i] or lfs[:, i].any():
            what = "dominant" if counts[i] else "significant"
            out[i] = _Mode(_STRONG[strong % len(_STRONG)], 2.4 if counts[i] else 1.8, 1.0, f"mode {i + 1} ({what})")
            strong += 1
        else:
            out[i] = _Mode(_OTHERS[other % len(_OTHERS)], 1.0, 0.75, f"mode {i + 1}")
            other += 1
    return out


def _excited(result: Any, index: tuple[Any, ...], control_axis: str | None) -> list[int]:
    """Modes whose k rises above the noise floor somewhere on the line (those the k panel can draw)."""
    k = np.asarray(_values(result, "k", control_axis))[index]
    floor = _FLOOR * float(np.nanmax(np.abs(k))) if k.size else 0.0
    return [i for i in range(result.n_modes) if (k[:, i] > floor).any()]


def _outside_legend(ax: Any, handles: list[Any], *, ncol: int = 1) -> None:
    """A legend beside the axes (right), so it never covers a curve."""
    ax.legend(handles=handles, fontsize="x-small", ncol=ncol, loc="upper left", bbox_to_anchor=(1.01, 1.0),
              borderaxespad=0.0)


def _line(result: Any, at: dict[str, int] | None) -> tuple[str, np.ndarray, tuple[Any, ...]]:
    """The 1-D line to draw: its dim, its x values, and the index selecting it."""
    dims = result.dims
    if len(dims) == 1:
        x = np.asarray(result.coords[result.paths[0]]) if dims == ("point",) else np.asarray(result.coords[dims[0]])
        if dims == ("point",) and len(result.paths) > 1:
            x = np.arange(result.shape[0])
        return dims[0], x, (slice(None),)
    along = result.track or dims[-1]
    at = dict(at or {})
    missing = [d for d in dims if d != along and d not in at]
    if missing:
        raise ModelError("at", f"a {len(dims)}-D portrait: give the grid index of {missing} in at={{path: index}}")
    index = tuple(slice(None) if d == along else int(at[d]) for d in dims)
    return along, np.asarray(result.coords[along]), index


def _values(result: Any, quantity: str, control_axis: str | None) -> np.ndarray:
    arr = np.asarray(getattr(result, quantity))
    if quantity != "omega" and result.axis is None:
        if control_axis is None:
            raise ModelError("control_axis", "a three-axis portrait: give control_axis='x', 'y' or 'z'")
        arr = arr[..., "xyz".index(control_axis)]
    return arr


def _lfs_boundary(result: Any, control_axis: str | None) -> Any:
    """The refined LFS boundary: the one ``portrait(refine="lfs")`` located, else
    located now (needs the spacecraft), else None."""
    key_axis = None if result.axis is not None else control_axis
    for key, found in getattr(result, "refined", {}).items():
        if key[:4] == ("boundary", "lfs", None, key_axis):
            return found
    if result.spacecraft is None or result.dims == ("point",):
        return None
    return result.boundary("lfs", control_axis=key_axis)


def portrait_lines(
    result: Any,
    quantity: str = "omega",
    *,
    ax: Any = None,
    modes: Any = None,
    at: dict[str, int] | None = None,
    control_axis: str | None = None,
    minima: Any = None,
    legend: bool = True,
    label: Any = None,
    lfs_boundary: bool = True,
    **style: Any,
) -> Any:
    """One family of the dynamic portrait: ω_i(λ), k_i(λ) or α_ci(λ) of every mode.

    Each mode keeps one colour (tracked modes stay the same colour through
    crossings). The modes dominant somewhere on the line are drawn thickest in
    strong colours, then those LFS-significant somewhere (k ≥ π²/4 and
    ω² t_ref² ≤ 2k), then the others, thin; the stretches where a mode is
    significant are overlaid with a broad translucent band. The k panel draws
    the threshold k = π²/4; the ω panel, for each mode while its k ≥ π²/4, the
    frequency limit ω = √(2k)/t_ref of the second condition. Log axes; k and
    α_c leave out values below 1e-9 of the largest (modes not excited there).
    Legends sit beside the axes, never on the curves.

    Parameters
    ----------
    result : Portrait
    quantity : {"omega", "k", "alpha_c"}
    ax : matplotlib Axes, optional
    modes : sequence of int, optional
        0-based indices of the modes to draw (default: those excited about the
        axis somewhere on the line, i.e. that the k panel can show).
        Legends and labels name them by number, 1-based.
    at : dict of str to int, optional
        For an N-D portrait: the grid index of every dim but the tracked one.
    control_axis : {"x", "y", "z"}, optional
        For a three-axis portrait.
    minima : sequence of Minimum, optional
        Marked with a black diamond labelled with its mode number where their
        quantity is this one; hollow, on the lower edge, when the minimum lies
        below the drawn range (the mode is not excited there: α_c ≈ 0).
    legend : bool, default True
        The legend of the modes (of the thresholds and minima on the other panels).
    label : str or mapping of str to str, optional
        The x-axis label, or ``{path: label}`` (default: the path's last name
        and its unit, e.g. ``drive angle (deg)``).
    lfs_boundary : bool, default True
        On a 1-D portrait, mark the exact parameter values where the craft
        becomes or stops being an LFS (:meth:`Portrait.boundary`, refined by
        new solves unless ``portrait(refine="lfs")`` already did) with
        dash-dotted vertical lines.
    **style
        Passed to every mode's line.

    Returns
    -------
    matplotlib Axes
    """
    choice(quantity, "quantity", tuple(_LABELS))
    minima = minima_list(minima)
    label = _check_label(label, result.paths)
    ax = axes(ax)
    dim, x, index = _line(result, at)
    y = _values(result, quantity, control_axis)[index]
    lfs = _values(result, "lfs", control_axis)[index]
    modes = _excited(result, index, control_axis) if modes is None else \
        mode_indices(modes, "modes", result.n_modes).tolist()
    if not modes:
        raise ModelError("modes", "no mode to draw: none is excited about this axis on this line; pass modes=")
    look = _styles(result, index, control_axis, modes)
    log = quantity != "omega"
    floor = _FLOOR * float(np.nanmax(np.abs(y))) if log and y.size else -np.inf
    drawn = []
    for i in modes:
        yi = np.where(y[:, i] > floor, y[:, i], np.nan) if log else y[:, i]
        if np.all(np.isnan(yi)):
            continue
        s = look[i]
        drawn.append(ax.plot(x, yi, color=s.colour, linewidth=s.width, alpha=s.alpha, label=s.label,
                             zorder=3 if s.width > 1 else 2, **style)[0])
        if lfs[:, i].any():
            ax.plot(x, np.where(lfs[:, i], yi, np.nan), color=s.colour, linewidth=6.0, alpha=0.3,
                    solid_capstyle="butt", label="_nolegend_")
    marks = _thresholds(result, ax, quantity, x, index, control_axis, modes)
    # A minimum below the floor (α_c ≈ 0: the mode decouples from the axis
    # there) is drawn hollow on the floor, so it is not read as a value.
    shown = [m for m in minima if m.quantity == quantity and dim in m.coords]
    for kind, group in (("minimum (label: mode)", [m for m in shown if m.value > floor]),
                        ("minimum below the scale", [m for m in shown if not m.value > floor])):
        for j, m in enumerate(group):
            at_y = m.value if m.value > floor else floor
            marks += ax.plot([m.coords[dim]], [at_y], marker="D", markersize=6, linestyle="none", color="k",
                             markerfacecolor="k" if kind.startswith("minimum (") else "none",
                             label=kind if j == 0 else "_nolegend_", zorder=4)
            # Staggered, so the numbers of minima at nearly one place stay legible.
            ax.annotate(str(m.mode + 1), (m.coords[dim], at_y), textcoords="offset points",
                        xytext=(4, 4 + 8 * (j % 3)), fontsize=7)
    crossings = _lfs_boundary(result, control_axis) if lfs_boundary and len(result.dims) == 1 else None
    for j, x_b in enumerate([] if crossings is None else crossings):
        marks.append(ax.axvline(float(x_b), color="0.3", linestyle="-.", linewidth=1.0,
                                label="LFS boundary" if j == 0 else "_nolegend_"))
    ax.set_yscale("log")
    ax.set_xlabel(_x_label(result, dim, label))
    axis = result.axis or control_axis
    ax.set_ylabel(_LABELS[quantity] + ("" if quantity == "omega" else f", axis {axis}"))
    ax.grid(True, alpha=0.3)
    marks = [m for m in marks if not m.get_label().startswith("_")]
    if legend and quantity == "omega":
        _outside_legend(ax, drawn + marks, ncol=2 if len(drawn) > 12 else 1)
    elif legend and marks:
        _outside_legend(ax, marks)
    return ax


def _thresholds(result: Any, ax: Any, quantity: str, x: np.ndarray, index: tuple[Any, ...],
                control_axis: str | None, modes: list[int]) -> list[Any]:
    """The LFS thresholds a panel can show: k = π²/4 on k; ω = √(2k)/t_ref on ω where k ≥ π²/4."""
    if quantity == "k":
        return [ax.axhline(K_THRESHOLD, color="k", linestyle="--", linewidth=1.0, label="k = π²/4 (LFS threshold)")]
    if quantity != "omega":
        return []
    k = np.asarray(_values(result, "k", control_axis))[index]
    look = _styles(result, index, control_axis, modes)
    drawn = False
    for i in modes:
        limit = np.where(k[:, i] >= K_THRESHOLD, np.sqrt(2.0 * np.abs(k[:, i])) / result.reference_time, np.nan)
        if np.isfinite(limit).any():
            ax.plot(x, limit, color=look[i].colour, linestyle=":", linewidth=1.2, label="_nolegend_")
            drawn = True
    if not drawn:
        return []
    # One legend entry for all of them, in black: each is drawn in its mode's colour.
    return ax.plot([], [], color="k", linestyle=":", linewidth=1.2,
                   label=f"ω = √(2k)/t_ref where k ≥ π²/4 (t_ref = {result.reference_time:g} s)")


def dynamic_portrait(
    result: Any,
    *,
    ax: Any = None,
    quantities: tuple[str, ...] = ("omega", "k", "alpha_c"),
    minima: Any = None,
    **options: Any,
) -> Any:
    """The paper's Fig. 5 family of characteristics, stacked: ω_i(λ), k_i(λ), α_ci(λ).

    Parameters
    ----------
    result : Portrait
    ax : sequence of matplotlib Axes, optional
        One per quantity (default: a new figure with stacked panels sharing x).
    quantities : tuple of str, default ("omega", "k", "alpha_c")
    minima : sequence of Minimum, optional
        Marked on the panel of their quantity.
    **options
        Passed to :func:`portrait_lines` (``modes``, ``at``, ``control_axis``,
        ``label``, ``legend``, styles): every panel draws the same modes in the
        same styles, the legend of the modes beside the ω panel.

    Returns
    -------
    ndarray of matplotlib Axes
        One per quantity, top to bottom.
    """
    if isinstance(quantities, str) or not isinstance(quantities, (list, tuple)) or not quantities:
        raise ModelError("quantities", f"must be a tuple of {', '.join(map(repr, _LABELS))}, got {quantities!r}")
    for q in quantities:
        choice(q, "quantities", tuple(_LABELS))
    if ax is None:
        from matplotlib.figure import Figure

        fig = Figure(figsize=(7.5, 2.6 * len(quantities) + 0.6), layout="constrained")
        ax = fig.subplots(len(quantities), 1, sharex=True, squeeze=False)[:, 0]
        axis = result.axis or options.get("control_axis")
        fig.suptitle(f"Dynamic portrait of {result.name}" + (f", axis {axis}" if axis else ""))
    ax = np.asarray(ax, dtype=object).ravel()
    if len(ax) != len(quantities):
        raise ModelError("ax", f"give one Axes per quantity ({len(quantities)}), got {len(ax)}")
    for i, (a, q) in enumerate(zip(ax, quantities)):
        portrait_lines(result, q, ax=a, minima=minima, **options)
        if i < len(quantities) - 1:
            a.set_xlabel("")
    return ax


def portrait_map(
    result: Any,
    quantity: str = "alpha_c",
    *,
    ax: Any = None,
    mode: int | None = None,
    control_axis: str | None = None,
    lfs_boundary: bool = True,
    label: Any = None,
    **style: Any,
) -> Any:
    """A 2-D map of one quantity over a two-parameter grid, with the LFS boundary.

    Parameters
    ----------
    result : Portrait
        Over a product grid of two paths.
    quantity : {"omega", "k", "alpha_c"}, default "alpha_c"
    ax : matplotlib Axes, optional
    mode : int, optional
        0-based index of the mode to map (the title names it by number,
        1-based); by default the largest value over the modes (for α_c, that
        of the dominant mode).
    control_axis : {"x", "y", "z"}, optional
        For a three-axis portrait.
    lfs_boundary : bool, default True
        Draw the boundary of the region where the craft is an LFS: the zero
        curve of its LFS margin S, every point refined by new solves
        (:meth:`Portrait.boundary`; the one of ``portrait(refine="lfs")`` when
        it was located then), or, for a portrait without its spacecraft, the
        contour of S interpolated on the grid.
    label : mapping of str to str, optional
        ``{path: axis label}`` (default: each path's last name and its unit).
    **style
        Passed to ``pcolormesh`` (e.g. ``cmap``).

    Returns
    -------
    matplotlib Axes
    """
    if len(result.dims) != 2 or result.dims == ("point",):
        raise ModelError("result", f"portrait_map needs a 2-D product grid, got dims {result.dims}")
    choice(quantity, "quantity", tuple(_LABELS))
    mode = None if mode is None else whole(mode, "mode", 0, result.n_modes - 1)
    if isinstance(label, str):
        raise ModelError("label", "a map has two axes: give {path: text}")
    label = _check_label(label, result.paths)
    ax = axes(ax)
    v = _values(result, quantity, control_axis)
    z = v.max(axis=-1) if mode is None else v[..., mode]
    y_dim, x_dim = result.dims
    x, y = np.asarray(result.coords[x_dim]), np.asarray(result.coords[y_dim])
    mesh = ax.pcolormesh(x, y, z, shading="nearest", **style)
    what = _LABELS[quantity] + (" (largest over modes)" if mode is None else f", mode {mode + 1}")
    ax.figure.colorbar(mesh, ax=ax, label=what)
    margin = np.asarray(result.lfs_margin) if result.axis is not None else \
        np.asarray(result.lfs_margin)[..., "xyz".index(control_axis)] if control_axis else None
    if lfs_boundary and margin is not None and (margin >= 0).any() and not (margin >= 0).all():
        curves = _lfs_boundary(result, control_axis)
        if curves is None:
            ax.contour(x, y, margin, levels=[0.0], colors="w", linewidths=2.0)
            ax.contour(x, y, margin, levels=[0.0], colors="k", linewidths=0.8, linestyles="--")
        else:
            for c in curves:  # columns in dims order: (y, x)
                ax.plot(c[:, 1], c[:, 0], color="w", linewidth=2.0)
                ax.plot(c[:, 1], c[:, 0], color="k", linewidth=0.8, linestyle="--")
        ax.plot([], [], color="k", linestyle="--", label="LFS boundary")
        ax.legend(loc="lower right", bbox_to_anchor=(1.0, 1.0), fontsize="small", borderaxespad=0.2)
    ax.set_xlabel(_x_label(result, x_dim, label))
    ax.set_ylabel(_x_label(result, y_dim, label))
    title_axis = result.axis or control_axis
    ax.set_title(f"{result.name}: {_LABELS[quantity]}" + (f", axis {title_axis}" if title_axis else ""), loc="left")
    return ax
