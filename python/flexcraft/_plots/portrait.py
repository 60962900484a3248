"""Figures of the dynamic portrait (the paper's section 4 and Fig. 5)."""

from __future__ import annotations

from typing import Any

import numpy as np

from .._inputs import mode_indices, whole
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


def _colour(i: int) -> Any:
    from matplotlib import colormaps

    return colormaps["tab20"](i % 20)


def _x_label(result: Any, dim: str) -> str:
    if dim == "point":
        return "point"
    if result.spacecraft is not None:
        from ..portrait import describe_sweep

        return describe_sweep(result.spacecraft, dim)
    return dim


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
    **style: Any,
) -> Any:
    """One family of the dynamic portrait: ω_i(λ), k_i(λ) or α_ci(λ) of every mode.

    Each mode keeps one colour (tracked modes stay the same colour through
    crossings); stretches where the mode is LFS-significant (k ≥ π²/4 and
    ω² t_ref² ≤ 2k) are drawn thick. Log axes; k and α_c leave out values below
    1e-9 of the largest (modes not excited there).

    Parameters
    ----------
    result : Portrait
    quantity : {"omega", "k", "alpha_c"}
    ax : matplotlib Axes, optional
    modes : sequence of int, optional
        Modes to draw (default: all).
    at : dict of str to int, optional
        For an N-D portrait: the grid index of every dim but the tracked one.
    control_axis : {"x", "y", "z"}, optional
        For a three-axis portrait.
    minima : sequence of Minimum, optional
        Marked with a black diamond where their quantity is this one; hollow,
        on the lower edge, when the minimum lies below the drawn range (the
        mode is not excited there: α_c ≈ 0).
    legend : bool, default True
    **style
        Passed to every line.

    Returns
    -------
    matplotlib Axes
    """
    choice(quantity, "quantity", tuple(_LABELS))
    minima = minima_list(minima)
    ax = axes(ax)
    dim, x, index = _line(result, at)
    y = _values(result, quantity, control_axis)[index]
    lfs = _values(result, "lfs", control_axis)[index]
    modes = range(result.n_modes) if modes is None else mode_indices(modes, "modes", result.n_modes).tolist()
    if not modes:
        raise ModelError("modes", "must name at least one mode to draw")
    log = quantity != "omega"
    floor = _FLOOR * float(np.nanmax(np.abs(y))) if log and y.size else -np.inf
    for i in modes:
        yi = np.where(y[:, i] > floor, y[:, i], np.nan) if log else y[:, i]
        if np.all(np.isnan(yi)):
            continue
        colour = _colour(i)
        ax.plot(x, yi, color=colour, label=f"mode {i + 1}", **style)
        if lfs[:, i].any():
            ax.plot(x, np.where(lfs[:, i], yi, np.nan), color=colour, linewidth=4.5, alpha=0.5, solid_capstyle="butt")
    # A minimum below the floor (α_c ≈ 0: the mode decouples from the axis
    # there) is drawn hollow on the floor, so it is not read as a value.
    shown = [m for m in minima if m.quantity == quantity and dim in m.coords]
    for kind, group in (("minimum", [m for m in shown if m.value > floor]),
                        ("minimum below the scale", [m for m in shown if not m.value > floor])):
        for j, m in enumerate(group):
            ax.plot([m.coords[dim]], [m.value if m.value > floor else floor], marker="D", markersize=6,
                    linestyle="none", color="k", markerfacecolor="k" if kind == "minimum" else "none",
                    label=kind if j == 0 else "_nolegend_")
    ax.set_yscale("log")
    ax.set_xlabel(_x_label(result, dim))
    axis = result.axis or control_axis
    ax.set_ylabel(_LABELS[quantity] + ("" if quantity == "omega" else f", axis {axis}"))
    ax.grid(True, alpha=0.3)
    if legend and quantity == "omega":
        ax.legend(fontsize="x-small", ncol=2)
    elif shown:
        marks = [ln for ln in ax.get_lines() if ln.get_label().startswith("minimum")]
        ax.legend(handles=marks, fontsize="x-small")
    return ax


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
        Passed to :func:`portrait_lines` (``modes``, ``at``, ``control_axis``, styles).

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
        portrait_lines(result, q, ax=a, minima=minima, legend=i == 0, **options)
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
        The mode to map; by default the largest value over the modes (for α_c,
        that of the dominant mode).
    control_axis : {"x", "y", "z"}, optional
        For a three-axis portrait.
    lfs_boundary : bool, default True
        Draw the boundary of the region where some mode is LFS-significant.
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
    ax = axes(ax)
    v = _values(result, quantity, control_axis)
    z = v.max(axis=-1) if mode is None else v[..., mode]
    y_dim, x_dim = result.dims
    x, y = np.asarray(result.coords[x_dim]), np.asarray(result.coords[y_dim])
    mesh = ax.pcolormesh(x, y, z, shading="nearest", **style)
    what = _LABELS[quantity] + (" (largest over modes)" if mode is None else f", mode {mode}")
    ax.figure.colorbar(mesh, ax=ax, label=what)
    lfs = _values(result, "lfs", control_axis).any(axis=-1)
    if lfs_boundary and lfs.any() and not lfs.all():
        ax.contour(x, y, lfs.astype(float), levels=[0.5], colors="w", linewidths=2.0)
        ax.contour(x, y, lfs.astype(float), levels=[0.5], colors="k", linewidths=0.8, linestyles="--")
        ax.plot([], [], color="k", linestyle="--", label="LFS boundary")
        ax.legend(loc="upper right", fontsize="small")
    ax.set_xlabel(_x_label(result, x_dim))
    ax.set_ylabel(_x_label(result, y_dim))
    title_axis = result.axis or control_axis
    ax.set_title(f"{result.name}: {_LABELS[quantity]}" + (f", axis {title_axis}" if title_axis else ""))
    return ax
