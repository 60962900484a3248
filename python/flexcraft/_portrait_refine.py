"""Refinement of a portrait beyond its grid, batched in the Rust core: the
boundaries of its signed quantities (:class:`flexcraft.boundaries.Field`) and
the minima of its modes' ω, k or α_c along a grid axis, periodic or not.

Every refinement solve goes through one core call per batch
(``_core.refine``): the parameter paths are resolved once, the tasks (all
lines, modes and crossings) run in parallel.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from . import _core, _inputs
from ._native import Criterion, RefineTasks
from ._sweep import SweepSpec, resolved
from .boundaries import Field
from .errors import FlexcraftError, ModelError

#: Quantities with a boundary: the LFS margin, and two per-mode ones.
BOUNDARY_QUANTITIES = ("lfs", "significance", "dominant")
VALUE_QUANTITIES = ("omega", "k", "alpha_c")
# Minima are located to this fraction of the swept range (in s ∈ [−1, 1], one
# grid step either side, to this × range/step); a smooth minimum is not defined
# better than about √ε of its scale anyway.
_MINIMUM_TOL = 1e-9
# Endpoints of a sweep closer than this fraction of its period are one angle.
_PERIOD_TOL = 1e-9
_FULL_TURN_DEG = 360.0


@dataclass(frozen=True)
class Minimum:
    """A minimum of one tracked mode's quantity along the tracked axis.

    Attributes
    ----------
    mode : int
        Tracked mode index.
    quantity : {"alpha_c", "k", "omega"}
    value : float
        The refined minimum (rad for α_c, dimensionless for k, rad/s for ω).
    coords : dict of str to float
        Parameter values at the minimum: the path followed refined (wrapped
        into the sweep's period when periodic), the others at their grid values.
    grid_index : tuple of int
        The grid point nearest below the refined location.
    uncontrollable : bool
        ``value`` ≤ ``rel_tol`` × the largest value of that quantity on the line:
        the mode is (nearly) not excited about the axis (α_c ≈ 0).
    refined : bool
        Whether Brent's method refined it (False if refinement was skipped).
    """

    mode: int
    quantity: str
    value: float
    coords: dict[str, float]
    grid_index: tuple[int, ...]
    uncontrollable: bool
    refined: bool


def sweep_of(p: Any) -> SweepSpec:
    """The sweep of a portrait's grid, its paths resolved on its spacecraft (which it must hold)."""
    points = p.dims == ("point",)
    return resolved(p.spacecraft, p.paths, p.coords.values(), points=points,
                    track=None if p.track is None else p.dims.index(p.track))


def core_refine(p: Any, what: str, points: np.ndarray, quantity: str, ranks: np.ndarray, tol: np.ndarray,
                axis: int, *, ends: np.ndarray | None = None,
                by_rank: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, int]:
    """``_core.refine`` on the portrait's spacecraft and swept paths: (position, value, solves).

    ``ends`` (m, 2): a minimum task's grid values at lo and hi (its search starts
    from them).

    In tracked order modes are followed by shape, except the tasks ``by_rank``
    marks (a mode whose frequency rank is the same at all the task's grid
    points: no crossing to follow within it), which follow the frequency rank
    and need no shapes.
    """
    if p.order == "tracked" and by_rank is not None and by_rank.any():
        pos, val = np.empty(len(points)), np.empty(len(points))
        solves = 0
        for mask, follow in ((by_rank, "frequency"), (~by_rank, "shapes")):
            if mask.any():
                pos[mask], val[mask], n = _call(p, what, points[mask], quantity, ranks[mask], tol[mask], axis,
                                                follow, None if ends is None else ends[mask])
                solves += n
        return pos, val, solves
    follow = "shapes" if p.order == "tracked" else "frequency"
    return _call(p, what, points, quantity, ranks, tol, axis, follow, ends)


def _call(p: Any, what: str, points: np.ndarray, quantity: str, ranks: np.ndarray, tol: np.ndarray, axis: int,
          follow: str, ends: np.ndarray | None) -> tuple[np.ndarray, np.ndarray, int]:
    sc = p.spacecraft
    if sc is None:
        raise ModelError("spacecraft", "refining needs the portrait's spacecraft (this one was saved without it)")
    tasks = RefineTasks(what, points, quantity, ranks, tol, ends, follow)
    try:
        pos, val, solves = _core.refine(sc.native(p.translation), sweep_of(p), Criterion.of(axis, p.f, p.reference_time),
                                        tasks)
    except FlexcraftError as err:
        err.add_note(f"while refining {quantity} {'zeros' if what == 'roots' else 'minima'} between the grid "
                     f"points of {' × '.join(p.dims)}: a point between two grid points failed")
        raise
    return np.asarray(pos), np.asarray(val), int(solves)


def _axis(p: Any, control_axis: str | None) -> tuple[int, Any]:
    """The core's axis index and the selector of the per-axis arrays' last axis."""
    if p.axis is not None:
        return "xyz".index(p.axis), ...
    if control_axis is None:
        raise ModelError("control_axis", "this portrait has all three axes: give control_axis='x', 'y' or 'z'")
    a = _inputs.axis_index(control_axis)
    return a, (..., a)


def _ranks(omega: np.ndarray, index: np.ndarray, modes: np.ndarray) -> np.ndarray:
    """Frequency rank of mode ``modes[i]`` at grid point ``index[i]`` (stable on ties)."""
    rows = np.asarray(omega)[tuple(np.asarray(index).T)]
    return np.argsort(np.argsort(rows, axis=-1, kind="stable"), axis=-1, kind="stable")[np.arange(len(rows)), modes]


def field(p: Any, quantity: str, mode: int | None, control_axis: str | None) -> Field:
    """The portrait's signed quantity ``quantity`` as a :class:`Field` refined by the core."""
    if quantity not in BOUNDARY_QUANTITIES:
        raise ModelError("quantity", f"must be one of {', '.join(BOUNDARY_QUANTITIES)}, got {quantity!r}")
    axis, sel = _axis(p, control_axis)
    if quantity == "lfs":
        if mode is not None:
            raise ModelError("mode", "the LFS margin is the craft's, not a mode's: leave mode out")
        values, name = np.asarray(p.lfs_margin)[sel], "LFS margin"
    else:
        if mode is None:
            raise ModelError("mode", f"the {quantity} boundary is a mode's: give mode=i (0-based)")
        mode = _inputs.whole(mode, "mode", 0, p.n_modes - 1)
        if quantity == "significance":
            values, name = np.asarray(p.significance_margin)[sel][..., mode], f"significance of mode {mode + 1}"
        else:
            values, name = dominance(p, sel, mode), f"dominance of mode {mode + 1}"

    def roots(start: np.ndarray, end: np.ndarray, tol: np.ndarray, index: np.ndarray) -> np.ndarray:
        ranks = np.zeros(len(start), dtype=np.int64) if mode is None else _ranks(p.omega, index, np.full(len(start), mode))
        return core_refine(p, "roots", np.stack([start, end], axis=1), quantity, ranks, tol, axis)[0]

    return Field(name, values, roots)


def dominance(p: Any, sel: Any, mode: int) -> np.ndarray:
    """(α_a − α_m)/(α_a + α_m) over the grid: mode a against the largest other α (0 where none is excited)."""
    omega = np.asarray(p.omega)
    k = np.asarray(p.k)[sel]
    alpha = k / (omega * omega)
    other = np.delete(alpha, mode, axis=-1).max(axis=-1, initial=0.0)
    total = alpha[..., mode] + other
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(total > 0, (alpha[..., mode] - other) / np.where(total > 0, total, 1.0), 0.0)


def period(p: Any, dim: str, periodic: Any) -> float | None:
    """The period of sweep ``dim`` if it closes on itself: ``periodic`` True/False/a
    period in the sweep's unit, or None to detect an angle sweep (``*_deg``)
    spanning a full turn (endpoint included or not)."""
    if periodic is False:
        return None
    if periodic is None or periodic is True:
        angles = all(q.strip().lstrip("-").endswith("_deg") for q in dim.split("|"))
        if not angles:
            if periodic:
                raise ModelError("periodic", f"{dim} is not an angle (*_deg): give its period, periodic=P")
            return None
        P = _FULL_TURN_DEG
    else:
        P = _inputs.number(periodic, "periodic", "> 0")
    v = np.asarray(p.coords[dim], dtype=float)
    if v.size < 3:
        return None
    span, step = abs(float(v[-1] - v[0])), abs(float(v[1] - v[0]))
    if closes(v, P) or abs(span + step - P) <= _PERIOD_TOL * P:
        return P
    if periodic is None:
        return None
    raise ModelError("periodic", f"{dim} spans {span:g} (step {step:g}): a period of {P:g} needs a sweep over "
                                 "one full period (last value = first + period, or one step short of it)")


def closes(v: np.ndarray, P: float | None) -> bool:
    """Whether a periodic sweep's values ``v`` end one period from where they start
    (its last point repeats its first)."""
    return P is not None and abs(abs(float(v[-1] - v[0])) - P) <= _PERIOD_TOL * P


def wrap(v: np.ndarray, P: float, lo: np.ndarray, hi: np.ndarray, first: np.ndarray, last: np.ndarray) -> None:
    """Put the neighbours across the wrap of a periodic sweep ``v`` one period on,
    in place: ``lo`` of the rows at its first point (``first``) one period before,
    ``hi`` of those at its last (``last``) one period after, in the sweep's
    direction (a descending sweep steps back)."""
    turn = P if v[-1] >= v[0] else -P
    lo[first] -= turn
    hi[last] += turn


def into_period(x: np.ndarray, v: np.ndarray, P: float) -> np.ndarray:
    """Values ``x`` of a periodic sweep ``v`` brought into its period from its lowest value."""
    return v.min() + np.mod(x - v.min(), P)


def minima(p: Any, quantity: str, modes: list[int], control_axis: str | None, along: str | None, periodic: Any,
           refine: bool, rel_tol: float) -> list[Any]:
    """:meth:`Portrait.minima` (see there), every candidate refined in one core batch."""
    if quantity not in (*VALUE_QUANTITIES, "gap"):
        raise ModelError("quantity", f"must be one of {', '.join(VALUE_QUANTITIES)}, got {quantity!r}")
    # The gap ω_{r+1} − ω_r belongs to frequency branches, not to tracked modes.
    by_branch = quantity == "gap" or p.order != "tracked"
    along = p.track if along is None and p.track is not None else along
    along = p.dims[-1] if along is None else str(along).strip()
    if along not in p.dims:
        raise ModelError("along", f"must be one of the grid's dims {list(p.dims)}, got {along!r}")
    if p.order == "tracked" and along != p.track:
        raise ModelError("along", f"modes are tracked along {p.track}: minima follow them there, not along {along}")
    axis, sel = (0, ...) if quantity in ("omega", "gap") and p.axis is None else _axis(p, control_axis)
    if quantity == "gap":
        q = np.diff(np.sort(np.asarray(p.omega), axis=-1), axis=-1)
    else:
        q = np.asarray(getattr(p, quantity))
        q = q if quantity == "omega" else q[sel]
    t = p.dims.index(along)
    P = None if p.dims == ("point",) else period(p, along, periodic)
    omega = np.moveaxis(np.asarray(p.omega), t, -2)
    qt = np.moveaxis(q, t, -2)  # (..., n, n_modes)
    n = qt.shape[-2]
    v = np.asarray(p.coords[along] if p.dims != ("point",) else np.arange(n), dtype=float)
    m_pts = n - 1 if closes(v, P) else n  # a closed sweep's last point repeats its first
    if P is None:
        left, right = np.roll(qt, 1, axis=-2), np.roll(qt, -1, axis=-2)
        inner = np.zeros(n, dtype=bool)
        inner[1:-1] = True
    else:
        idx = np.arange(m_pts)
        left = qt[..., (idx - 1) % m_pts, :]
        right = qt[..., (idx + 1) % m_pts, :]
        if not by_branch:
            # Across the wrap the tracked labels restart in frequency order: the
            # same mode is the one of the same frequency rank.
            left[..., 0, :] = _same_rank(qt, omega, 0, m_pts - 1)
            right[..., m_pts - 1, :] = _same_rank(qt, omega, m_pts - 1, 0)
        inner = np.ones(m_pts, dtype=bool)
        qt, omega = qt[..., :m_pts, :], omega[..., :m_pts, :]
    scale = np.nanmax(np.abs(qt), axis=(-2, -1), keepdims=True) if qt.size else np.zeros(qt.shape[:-2] + (1, 1))
    noise = 1e-14 * scale
    wanted = np.zeros(qt.shape[-1], dtype=bool)
    wanted[modes] = True
    flat = (left <= noise) & (right <= noise)  # a mode not excited there: no minimum of its own
    cand = (qt <= left) & (qt < right) & ~flat & inner[:, None] & wanted
    hits = np.argwhere(np.moveaxis(cand, -1, -2))  # (line..., mode, i): ordered by line, mode, position
    if not len(hits):
        return []
    lines, mode_of, i = hits[:, :-2], hits[:, -2], hits[:, -1]
    grid_index = np.insert(lines, t, i, axis=1) if lines.shape[1] else i[:, None]
    grid_value = qt[(*lines.T, i, mode_of)]
    line_scale = scale[(*lines.T, 0, 0)] if lines.shape[1] else np.full(len(i), float(scale.ravel()[0]))
    at = _values_at(p, grid_index)
    value, pos = grid_value.astype(float), np.zeros(len(i))
    if refine and p.spacecraft is not None:
        lo_index, hi_index = grid_index.copy(), grid_index.copy()
        lo_index[:, t], hi_index[:, t] = (i - 1) % m_pts, (i + 1) % m_pts
        lo, hi = _values_at(p, lo_index), _values_at(p, hi_index)
        if P is not None and p.dims != ("point",):
            wrap(v, P, lo[:, t], hi[:, t], i == 0, i == m_pts - 1)
        if p.dims == ("point",):
            s_tol = np.full(len(i), _MINIMUM_TOL * max(n - 1, 1))
        else:
            step = np.minimum(np.abs(hi[:, t] - at[:, t]), np.abs(at[:, t] - lo[:, t]))
            s_tol = _MINIMUM_TOL * (P if P is not None else float(np.ptp(v))) / step
        if by_branch:
            ranks, by_rank = mode_of, np.ones(len(i), dtype=bool)
        else:
            ranks = _ranks(p.omega, grid_index, mode_of)
            wrapped = (i == 0) | (i == m_pts - 1) if P is not None else np.zeros(len(i), dtype=bool)
            by_rank = ~wrapped & (_ranks(p.omega, lo_index, mode_of) == ranks) & \
                (_ranks(p.omega, hi_index, mode_of) == ranks)
        pos, value, _ = core_refine(p, "minima", np.stack([lo, at, hi], axis=1), quantity, ranks,
                                    s_tol, axis, by_rank=by_rank,
                                    ends=np.column_stack([left[(*lines.T, i, mode_of)], right[(*lines.T, i, mode_of)]]))
        at = at + np.where(pos >= 0, pos, -pos)[:, None] * np.where((pos >= 0)[:, None], hi - at, lo - at)
        if P is not None:
            at[:, t] = into_period(at[:, t], v, P)
    out = []
    for r in range(len(i)):
        coords = {path: float(at[r, j]) for j, path in enumerate(p.paths)}
        out.append(Minimum(int(mode_of[r]), quantity, float(value[r]), coords, tuple(int(x) for x in grid_index[r]),
                           bool(value[r] <= rel_tol * line_scale[r]), bool(refine and p.spacecraft is not None)))
    return out


def _same_rank(qt: np.ndarray, omega: np.ndarray, frm: int, to: int) -> np.ndarray:
    """Per line, the value at point ``to`` of the mode whose frequency rank there is
    that of each mode at point ``frm``."""
    rank_from = np.argsort(np.argsort(omega[..., frm, :], axis=-1, kind="stable"), axis=-1, kind="stable")
    by_rank_to = np.argsort(omega[..., to, :], axis=-1, kind="stable")
    return np.take_along_axis(qt[..., to, :], np.take_along_axis(by_rank_to, rank_from, axis=-1), axis=-1)


def _values_at(p: Any, index: np.ndarray) -> np.ndarray:
    """(m, n_paths) swept values at grid indices ``index`` (m, n_dims)."""
    if p.dims == ("point",):
        return np.column_stack([np.asarray(c, dtype=float)[index[:, 0]] for c in p.coords.values()])
    return np.column_stack([np.asarray(p.coords[d], dtype=float)[index[:, j]] for j, d in enumerate(p.dims)])


@dataclass(frozen=True)
class Approach:
    """Where two frequency branches come closest along a sweep: a crossing of
    modes (the gap closes) or a veering (it stays open), located beyond the grid.

    Attributes
    ----------
    modes : tuple of int
        The two frequency branches (ranks r, r + 1 in ascending frequency, 0-based).
    coords : dict of str to float
        Parameter values at the closest approach: the path followed refined.
    grid_index : tuple of int
        The grid point at the gap's grid minimum.
    gap : float, rad/s
        ω_{r+1} − ω_r there.
    relative_gap : float
        ``gap`` / ω_{r+1} (dimensionless).
    crossing : bool
        ``relative_gap`` ≤ ``rel_tol`` of :meth:`Portrait.approaches`: the modes
        cross (they do not interact). Otherwise the branches approach and part
        again: a veering when the gap is small and the mode shapes exchange
        over it (the MAC of a tracked portrait shows that), else a shallow
        minimum of the gap.
    """

    modes: tuple[int, int]
    coords: dict[str, float]
    grid_index: tuple[int, ...]
    gap: float
    relative_gap: float
    crossing: bool


def approaches(p: Any, along: str | None, periodic: Any, rel_tol: float) -> list[Approach]:
    """:meth:`Portrait.approaches` (see there): the minima of every gap between branches."""
    found = minima(p, "gap", list(range(max(p.n_modes - 1, 0))), None, along, periodic, True, 0.0)
    out = []
    for m in found:
        upper = np.sort(np.asarray(p.omega)[m.grid_index])[m.mode + 1]
        rel = m.value / upper if upper > 0 else 0.0
        out.append(Approach((m.mode, m.mode + 1), m.coords, m.grid_index, m.value, float(rel), bool(rel <= rel_tol)))
    return out
