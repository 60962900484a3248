"""Minima of a margin portrait's margins between its grid points.

On every grid line along one dim, a margin's local minima at stable grid points
whose two neighbours are stable too are refined between those neighbours by
Chandrupatla's bracketing minimiser (golden sections and parabolic steps,
``scipy.optimize.elementwise.find_minimum``), every line's minima iterated
together: each step is one batched loop solve of the points where they stand
(:meth:`MarginPortrait._solve`). A minimum beside an unstable grid point is not
refined: the margin falls to zero at the stability boundary there, which
:meth:`MarginPortrait.boundary` locates.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import elementwise

from ._portrait_refine import _values_at, closes, into_period, period, wrap
from .errors import FlexcraftError, ModelError, SolverError

#: The margins with minima, in their report order; the first two are minimised
#: in magnitude (a gain or phase margin of either sign is as close to losing
#: the loop as its magnitude says).
MARGINS = ("gain_margin_db", "phase_margin_deg", "delay_margin", "modulus_margin", "disk_margin")
SIGNED = ("gain_margin_db", "phase_margin_deg")
# Most bracketing steps per minimum (each is one batched solve of all those left).
_MAX_STEPS = 100


@dataclass(frozen=True)
class MarginMinimum:
    """A minimum of one margin along a grid line of a margin portrait.

    Attributes
    ----------
    quantity : str
        The margin (one of ``gain_margin_db``, ``phase_margin_deg``,
        ``delay_margin``, ``modulus_margin``, ``disk_margin``).
    value : float, dB, deg, s or dimensionless
        The margin at ``coords``, in its unit (by ``quantity``;
        signed for the gain and phase margins, whose magnitude is minimised).
    coords : dict of str to float
        Parameter values at the minimum: the dim followed refined (wrapped into
        the sweep's period when periodic), the others at their grid values.
    grid_index : tuple of int
        The grid point of the grid minimum the refinement started from.
    grid_value : float, dB, deg, s or dimensionless
        The margin there, in the unit of ``value``; ``abs(value) <= abs(grid_value)``.
    stable : bool
        Whether the loop is stable at ``coords`` (False: it turns unstable
        between the grid points, and the margin there is no margin).
    refined : bool
        Whether the minimum was refined beyond the grid (False: ``coords`` and
        ``value`` are the grid point's).
    """

    quantity: str
    value: float
    coords: dict[str, float]
    grid_index: tuple[int, ...]
    grid_value: float
    stable: bool
    refined: bool


def _key(mp: Any, quantity: str) -> np.ndarray:
    """What is minimised: the margin, in magnitude for the signed ones."""
    v = np.asarray(getattr(mp, quantity), dtype=float)
    return np.abs(v) if quantity in SIGNED else v


def minima(mp: Any, quantities: list[str], along: str | None, periodic: Any, refine: bool,
           tol: float) -> list[MarginMinimum]:
    """:meth:`MarginPortrait.minima` (see there)."""
    along = mp.dims[-1] if along is None else str(along).strip()
    if along not in mp.dims:
        raise ModelError("along", f"must be one of the grid's dims {list(mp.dims)}, got {along!r}")
    points = mp.dims == ("point",)
    t = mp.dims.index(along)
    P = None if points else period(mp, along, periodic)
    stable = np.moveaxis(np.asarray(mp.stable, dtype=bool), t, -1)
    n = stable.shape[-1]
    v = np.arange(n, dtype=float) if points else np.asarray(mp.coords[along], dtype=float)
    m_pts = n - 1 if closes(v, P) else n  # the last repeats the first
    idx = np.arange(m_pts)
    if P is None:
        lo_i, hi_i, inner = np.clip(idx - 1, 0, None), np.clip(idx + 1, None, n - 1), (idx > 0) & (idx < n - 1)
    else:
        lo_i, hi_i, inner = (idx - 1) % m_pts, (idx + 1) % m_pts, np.ones(m_pts, dtype=bool)
    st = stable[..., :m_pts]
    out = []
    for quantity in quantities:
        q = np.moveaxis(_key(mp, quantity), t, -1)[..., :m_pts]
        left, right = q[..., lo_i], q[..., hi_i]
        cand = (st & stable[..., lo_i] & stable[..., hi_i] & np.isfinite(q) & (q <= left) & (q < right) & inner)
        hits = np.argwhere(cand)  # (line..., i): ordered by line, then position
        if not len(hits):
            continue
        i = hits[:, -1]
        grid_index = np.insert(hits[:, :-1], t, i, axis=1)
        lo_index, hi_index = grid_index.copy(), grid_index.copy()
        lo_index[:, t], hi_index[:, t] = lo_i[i], hi_i[i]
        at, lo, hi = _values_at(mp, grid_index), _values_at(mp, lo_index), _values_at(mp, hi_index)
        if P is not None:
            wrap(v, P, lo[:, t], hi[:, t], i == 0, i == m_pts - 1)
        raw = np.asarray(getattr(mp, quantity), dtype=float)[tuple(grid_index.T)]
        value, where, is_stable = raw, at, np.ones(len(i), dtype=bool)
        if refine:
            # s: the distance along the dim from the grid point, a fraction of
            # its range (its period when periodic; a list of points: in steps
            # of the list, n − 1 of them), negative toward lo.
            span = P if P is not None else float(np.ptp(v))
            if points:
                d_lo = d_hi = np.full(len(i), 1.0 / span)
            else:
                d_lo, d_hi = np.abs(at[:, t] - lo[:, t]) / span, np.abs(hi[:, t] - at[:, t]) / span
            where, value, is_stable = _refine(mp, quantity, (lo, at, hi), (d_lo, d_hi), q[tuple(hits.T)], tol)
            if P is not None:
                where[:, t] = into_period(where[:, t], v, P)
        for r in range(len(i)):
            out.append(MarginMinimum(
                quantity, float(value[r]), {p: float(where[r, j]) for j, p in enumerate(mp.coords)},
                tuple(int(x) for x in grid_index[r]), float(raw[r]), bool(is_stable[r]), bool(refine)))
    return out


def _refine(mp: Any, quantity: str, bracket: tuple[np.ndarray, np.ndarray, np.ndarray],
            steps: tuple[np.ndarray, np.ndarray], start: np.ndarray,
            tol: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The minima bracketed by the parameter points (lo, at, hi) (m, n_paths each),
    at distances ``steps`` = (d_lo, d_hi) from ``at`` (fractions of the range),
    all together, to ``tol``: their locations (m, n_paths), margins and stability there."""
    lo, at, hi = bracket
    d_lo, d_hi = steps

    def location(s: np.ndarray, task: np.ndarray) -> np.ndarray:
        up = (s >= 0)[:, None]
        frac = np.where(s >= 0, s / d_hi[task], -s / d_lo[task])[:, None]
        return at[task] + frac * np.where(up, hi[task] - at[task], lo[task] - at[task])

    # arctan of the margin over its grid value: the same minimiser, bounded
    # where a margin is infinite (no crossover) between the grid points.
    scale = np.where(start > 0, start, 1.0)

    def f(s: np.ndarray, task: np.ndarray) -> np.ndarray:
        shape = s.shape
        s, task = s.ravel(), task.ravel().astype(np.int64)
        try:
            key = _key(mp._solve(location(s, task)), quantity)
        except FlexcraftError as err:
            err.add_note(f"while refining {quantity} minima between the grid points of {' × '.join(mp.dims)}: "
                         "a point between two grid points failed")
            raise
        return np.arctan(key / scale[task]).reshape(shape)

    task = np.arange(len(at))
    res = elementwise.find_minimum(f, (-d_lo, np.zeros(len(at)), d_hi), args=(task,),
                                   tolerances={"xatol": tol, "xrtol": 0.0, "fatol": 0.0, "frtol": 0.0},
                                   maxiter=_MAX_STEPS)
    bad = ~np.isin(res.status, (0, -2))  # -2: the step limit, at a best point all the same
    if bad.any():
        r = int(np.argmax(bad))
        raise SolverError(f"refining the {quantity} minimum from grid point {dict(zip(mp.coords, at[r]))}: "
                          f"the minimiser stopped with status {int(res.status[r])}")
    where = location(np.asarray(res.x, dtype=float), task)
    found = mp._solve(where)
    return where, np.asarray(getattr(found, quantity), dtype=float), np.asarray(found.stable, dtype=bool)


def checked_quantities(quantity: Any) -> list[str]:
    """``quantity`` of :meth:`MarginPortrait.minima` as a list of margins."""
    wanted = list(MARGINS) if quantity is None else [quantity] if isinstance(quantity, str) else list(quantity)
    for q in wanted:
        if q not in MARGINS:
            raise ModelError("quantity", f"must be one or more of {', '.join(MARGINS)}, got {q!r}")
    return wanted
