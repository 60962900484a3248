"""Boundaries of signed quantities over a parameter grid, located beyond the grid.

A boundary is the zero set of a signed quantity that is continuous in the
parameters: the LFS margin S (:func:`flexcraft.lfs.margins`), a mode's
significance margin, a mode's dominance. On a product grid it is found where
the quantity changes sign between two neighbouring grid points (a grid edge),
and every such crossing is then located by new solves between the two points
(Brent's method, in the Rust core) to ``tol`` of the parameter's range:

- 1-D grid: the sorted parameter values of the crossings;
- 2-D grid: curves, the polylines of marching squares on the grid values
  (``contourpy``, matplotlib's contour engine) whose every vertex, a crossing on
  a grid edge, is replaced by its refined location;
- N-D grid: the refined crossing points on every grid edge with a sign change.

**Plugging in a quantity.** :func:`locate` takes a :class:`Field`: the grid
values, and a function that refines zeros on segments between grid points.
:meth:`flexcraft.Portrait.boundary` builds fields from the portrait's arrays
and the core's batched root finder; a result of another kind of portrait (a
margin portrait's stability or gain margin minus a level) plugs in by building
its own :class:`Field`.

**Cost and limits.** A crossing costs one solve at each end of its edge plus
Brent's steps, superlinear for a smooth quantity: about 5–10 solves at
tol = 1e-9, growing like log(1/tol) at worst (bisection). A 2-D boundary crosses
O(n) of the n² cells of an n × n grid, so refining it costs O(n log(1/tol))
solves where a uniform grid fine enough to read it to the same tolerance would
need (1/tol)². Refinement only sees sign changes between grid points: two
crossings within one grid step (a thin sliver of LFS, a boundary grazing a grid
line) leave both ends on the same side and are missed, as is a closed curve
smaller than a cell. Where a boundary may fold back within a step, sweep a finer
grid there (a sub-range of the parameters) and refine that.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .errors import ModelError

__all__ = ["Field", "locate"]

#: ``roots(start, end, tol, index) -> t``: for m segments ``start + t (end −
#: start)`` ((m, N) arrays of parameter values) from grid point ``index`` (an
#: (m, N) array of grid indices) to its neighbour, the zero's position
#: t ∈ [0, 1] to ``tol`` (m,) in t, NaN where the ends do not bracket a sign change.
Roots = Callable[[np.ndarray, np.ndarray, np.ndarray, np.ndarray], np.ndarray]


@dataclass(frozen=True)
class Field:
    """A signed quantity over a product grid, and how to refine its zeros.

    Attributes
    ----------
    name : str
        What it is (used in messages).
    values : grid-shaped ndarray of float
        The quantity at the grid points; its boundary is where it changes sign
        (≥ 0 on one side, < 0 on the other).
    roots : callable
        ``roots(start, end, tol, index) -> t``, see :data:`Roots`.
    """

    name: str
    values: np.ndarray
    roots: Roots


def locate(coords: Sequence[np.ndarray], field: Field, *, tol: float = 1e-9) -> Any:
    """The boundary of ``field`` over the product grid of ``coords``, refined.

    Parameters
    ----------
    coords : sequence of (n_j,) ndarray
        The grid's values along each axis, each strictly monotonic.
    field : Field
    tol : float, default 1e-9
        Accuracy of every crossing, as a fraction of its parameter's range.

    Returns
    -------
    (m,) ndarray, list of (m, 2) ndarray, or (m, N) ndarray
        1-D: the sorted crossing values; 2-D: one array per curve, its columns
        in the order of ``coords``; N-D: one row per crossing point.

    Raises
    ------
    ModelError
        A grid axis that is not strictly monotonic, a bad ``tol``, or values
        that do not match the grid.

    Examples
    --------
    >>> x = np.linspace(0.0, 2.0, 5)
    >>> f = Field("x² − 2", x**2 - 2.0, lambda a, b, tol, i: (np.sqrt(2.0) - a[:, 0]) / (b[:, 0] - a[:, 0]))
    >>> [round(float(v), 8) for v in locate([x], f)]
    [1.41421356]
    """
    coords = [np.asarray(c, dtype=float) for c in coords]
    values = np.asarray(field.values, dtype=float)
    if values.shape != tuple(len(c) for c in coords):
        raise ModelError(field.name, f"values of shape {values.shape} do not fit the grid {[len(c) for c in coords]}")
    if not np.all(np.isfinite(values)):
        raise ModelError(field.name, "has non-finite values on the grid: no boundary can be traced through them")
    if not (isinstance(tol, (int, float)) and 0 < tol < 1):
        raise ModelError("tol", f"must be a fraction of the parameter's range in (0, 1), got {tol!r}")
    for j, c in enumerate(coords):
        steps = np.diff(c)
        if c.size > 1 and not (np.all(steps > 0) or np.all(steps < 0)):
            raise ModelError(f"coords[{j}]", "a boundary needs each grid axis strictly increasing or decreasing")
    positive = values >= 0.0
    if len(coords) == 2:
        return _curves(coords, values, field, tol)
    edges = [(axis, np.argwhere(_sign_change(positive, axis))) for axis in range(len(coords))]
    points = _refine_edges(coords, values, field, tol, edges)
    if len(coords) == 1:
        return np.sort(points[:, 0])
    return points


def _sign_change(positive: np.ndarray, axis: int) -> np.ndarray:
    """Where the sign differs between index i and i + 1 along ``axis`` (indexed by i)."""
    n = positive.shape[axis]
    lo, hi = np.take(positive, range(n - 1), axis=axis), np.take(positive, range(1, n), axis=axis)
    return lo != hi


def _refine_edges(coords: list[np.ndarray], values: np.ndarray, field: Field, tol: float,
                  edges: list[tuple[int, np.ndarray]]) -> np.ndarray:
    """The refined crossing on every edge: ``edges`` is [(axis, (m, N) start indices)]."""
    starts, ends, tols, linear, index = [], [], [], [], []
    for axis, idx in edges:
        if not len(idx):
            continue
        nxt = idx.copy()
        nxt[:, axis] += 1
        a = np.column_stack([c[idx[:, j]] for j, c in enumerate(coords)])
        b = np.column_stack([c[nxt[:, j]] for j, c in enumerate(coords)])
        span = float(np.ptp(coords[axis]))
        starts.append(a)
        ends.append(b)
        index.append(idx)
        tols.append(tol * span / np.abs(b[:, axis] - a[:, axis]))
        va, vb = values[tuple(idx.T)], values[tuple(nxt.T)]
        linear.append(va / (va - vb))
    if not starts:
        return np.zeros((0, len(coords)))
    a, b, t_tol, t_lin, i = (np.concatenate(x) for x in (starts, ends, tols, linear, index))
    t = np.asarray(field.roots(a, b, t_tol, i), dtype=float)
    lost = ~np.isfinite(t)
    if lost.any():
        warnings.warn(f"{field.name}: {int(lost.sum())} of {len(t)} crossings were not reproduced by new solves "
                      "(the sign at a grid point is at rounding level, or a followed mode changed identity): "
                      "their linear interpolation is kept", UserWarning, stacklevel=3)
        t = np.where(lost, t_lin, t)
    return a + t[:, None] * (b - a)


def _curves(coords: list[np.ndarray], values: np.ndarray, field: Field, tol: float) -> list[np.ndarray]:
    """Marching squares on the grid values, every vertex refined on its grid edge."""
    from contourpy import LineType, contour_generator

    y, x = coords
    if len(x) < 2 or len(y) < 2:
        # A grid line, not a surface: its crossings are points on its edges.
        axis = 0 if len(y) > 1 else 1
        pts = _refine_edges(coords, values, field, tol, [(axis, np.argwhere(_sign_change(values >= 0.0, axis)))])
        return [p[None, :] for p in pts]
    # contourpy wants increasing axes: contour the grid in increasing order, index back.
    fy, fx = np.argsort(y), np.argsort(x)
    gen = contour_generator(x[fx], y[fy], values[np.ix_(fy, fx)], line_type=LineType.Separate)
    lines = [ln for ln in gen.lines(0.0) if len(ln)]
    if not lines:
        return []
    verts = np.concatenate(lines)
    # Each vertex lies on a grid edge: its fractional indices are integral along one axis.
    fi = np.interp(verts[:, 1], y[fy], np.arange(len(y)))
    fj = np.interp(verts[:, 0], x[fx], np.arange(len(x)))
    on_row = np.abs(fi - np.round(fi)) <= np.abs(fj - np.round(fj))  # y fixed: an edge along x
    i0 = np.where(on_row, np.round(fi), np.floor(fi)).astype(int).clip(0, len(y) - 1)
    j0 = np.where(on_row, np.floor(fj), np.round(fj)).astype(int).clip(0, len(x) - 1)
    i0 = np.where(~on_row & (i0 == len(y) - 1), i0 - 1, i0)
    j0 = np.where(on_row & (j0 == len(x) - 1), j0 - 1, j0)
    # Back to the caller's indices: an edge (i, i + 1) in sorted order is an edge of the original grid.
    ia, ib = fy[i0], fy[np.where(on_row, i0, i0 + 1)]
    ja, jb = fx[j0], fx[np.where(on_row, j0 + 1, j0)]
    start = np.column_stack([np.minimum(ia, ib), np.minimum(ja, jb)])
    axis = np.where(on_row, 1, 0)
    keys, inverse = np.unique(np.column_stack([start, axis]), axis=0, return_inverse=True)
    edges = [(ax, keys[keys[:, 2] == ax, :2]) for ax in (0, 1)]
    refined = _refine_edges(coords, values, field, tol, edges)
    order = np.concatenate([np.flatnonzero(keys[:, 2] == ax) for ax in (0, 1)])
    at = np.empty_like(refined)
    at[order] = refined
    points = at[inverse.ravel()]
    out, k = [], 0
    for ln in lines:
        out.append(points[k:k + len(ln)])
        k += len(ln)
    return out
