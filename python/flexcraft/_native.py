"""The option objects the native module takes beside a :class:`~flexcraft._core.Craft`
and a :class:`~flexcraft._sweep.SweepSpec`, one per group of options; the
bindings read them by attribute (``rust/py/src/convert.rs`` and the binding
files), so their attribute names are the contract. Values are checked by the
public functions that build them."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

#: Points per chunk of a native sweep, between progress reports and Ctrl-C checks.
CHUNK = 2048


@dataclass(frozen=True)
class Criterion:
    """What every portrait point reports per control axis: k, α_c = f k/ω² and the
    LFS flags of the reference time.

    Attributes
    ----------
    axes : tuple of int
        Control axes, 0, 1, 2 for x, y, z.
    f : float, rad/s²
        Control acceleration Γ_α/J_α.
    reference_time : float, s
        Reference time of the LFS criterion ω² t² ≤ 2k.
    """

    axes: tuple[int, ...]
    f: float = 1.0
    reference_time: float = 1.0

    @classmethod
    def of(cls, axis: int | None, f: float = 1.0, reference_time: float = 1.0) -> Criterion:
        """The criterion of one axis, or of all three when ``axis`` is None."""
        return cls((0, 1, 2) if axis is None else (axis,), f, reference_time)


@dataclass(frozen=True)
class Chunks:
    """How a long native sweep runs.

    Attributes
    ----------
    done : callable or None
        ``done(start, count)`` after every chunk (visiting positions).
    size : int
        Points per chunk (≥ 1).
    threads : int or None
        Worker threads (None: one per core).
    start : int
        The first visiting position (a resumed run).
    """

    done: Callable[[int, int], Any] | None = None
    size: int = CHUNK
    threads: int | None = None
    start: int = 0


@dataclass(frozen=True)
class RefineTasks:
    """A batch of refinements between grid points of a sweep (m tasks, n paths).

    Attributes
    ----------
    what : {"roots", "minima"}
        Zeros on segments, or minima on two-piece paths.
    points : (m, 2, n) or (m, 3, n) float64 ndarray
        Per task the segment (start, end), or (lo, at, hi), in the paths' units.
    quantity : str
        ``"lfs"``, ``"significance"``, ``"dominant"``, ``"omega"``, ``"k"``,
        ``"alpha_c"`` or ``"gap"``.
    ranks : (m,) int64 ndarray
        The mode: its frequency rank at the segment's start, or at ``at``.
    tol : (m,) float64 ndarray
        Tolerance in the segment's or path's parameter.
    ends : (m, 2) float64 ndarray or None
        A minimum's quantity at lo and hi, where its search starts.
    follow : {"frequency", "shapes"}
        How modes are followed along a task.
    """

    what: str
    points: np.ndarray
    quantity: str
    ranks: np.ndarray
    tol: np.ndarray
    ends: np.ndarray | None
    follow: str

    def __post_init__(self) -> None:
        # The binding reads contiguous arrays of exactly these dtypes.
        set_ = object.__setattr__
        set_(self, "points", np.ascontiguousarray(self.points, dtype=float))
        set_(self, "ranks", np.ascontiguousarray(self.ranks, dtype=np.int64))
        set_(self, "tol", np.ascontiguousarray(self.tol, dtype=float))
        if self.ends is not None:
            set_(self, "ends", np.ascontiguousarray(self.ends, dtype=float))


@dataclass(frozen=True)
class Runs:
    """How every closed-loop run of a native sweep goes.

    Attributes
    ----------
    x0 : (float, float)
        Rigid attitude (rad) and rate (rad/s) at t = 0, flexure at rest.
    t_end : float, s
    bands : tuple of float
        Settling band (rad) of every law set.
    samples : int
        Equally spaced times on which settling is judged.
    rel_tol : float
        Relative tolerance of the switching-event search.
    max_switches : int
        More switches than this is a chattering law (an error for that run).
    threads : int or None
        Worker threads (None: one per core).
    """

    x0: tuple[float, float]
    t_end: float
    bands: tuple[float, ...]
    samples: int = 2001
    rel_tol: float = 1e-12
    max_switches: int = 1_000_000
    threads: int | None = None


@dataclass(frozen=True)
class Tolerances:
    """The partial-fraction route's tolerances.

    Attributes
    ----------
    cluster_tol : float
        Roots closer than ``cluster_tol``·|ω²| (or within their error bounds)
        merge into one mode.
    precision : float
        Relative precision of the coefficients; every error bound scales with it.
    rtol : float
        Required relative accuracy of every ω_i and k_i (a ConditioningError
        beyond it).
    k_tol : float
        Absolute accuracy of any k_i, relative to g + Σ|k|.
    """

    cluster_tol: float
    precision: float
    rtol: float
    k_tol: float
