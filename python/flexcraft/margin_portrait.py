"""The attitude loop over a portrait grid: at every point of the structural
parameters (drive angles, fuel load, deployment), the modal model of one axis
closed by the same controller, with its margins, the class of every flexible
mode and its closed-loop damping.

The grid is given as to :func:`flexcraft.portrait` (a product grid
``{path: values}`` or a list of points, linked paths ``"a|-b"``); the Rust core
solves the modes and analyses the loop at every point in parallel, chunk by
chunk with the GIL released (progress between chunks, Ctrl-C stops it). Modes
are in ascending frequency at every point (not tracked through crossings).

As for the dynamic portrait, ``out="mp.npz"`` streams the arrays to disk (a
killed run resumes; the file appears whole or not at all), ``backend="dask"``
solves the grid in blocks on a Dask cluster, and the margins' minima between
grid points are refined by new loop solves (:meth:`MarginPortrait.minima`).

>>> import numpy as np, flexcraft
>>> from flexcraft.control import LinearController
>>> sc = flexcraft.examples.load("geo_comsat")
>>> m = flexcraft.modal_model(sc, axis="z")
>>> c = LinearController.from_bandwidth(m.inertia, 0.02, 0.7, rolloff=(2, 0.2))
>>> wings = "solar_panel[0].drive_angle_deg|-solar_panel[1].drive_angle_deg"
>>> mp = flexcraft.margin_portrait(sc, {wings: np.linspace(0, 90, 4)}, c, axis="z",
...                                sample_time=0.2, progress=False)
>>> mp.stable.shape, bool(mp.stable.all())
((4,), True)
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import _inputs, _margin_dask, _margin_io, _margin_minima, _margin_solve
from ._display import Displayed, Report
from ._margin_io import ARRAYS
from ._margin_minima import MarginMinimum
from .boundaries import Field, locate
from ._loop_spec import DEFAULT_DAMPING
from .errors import ModelError
from .loop import CLASSES
from ._portrait_io import write_npz
from ._sweep import CLUSTER_TOL, sweep_spec
from .spacecraft import Spacecraft, loads

__all__ = ["MarginMinimum", "MarginPortrait", "load_margin_portrait", "margin_portrait"]

#: Quantities whose smallest value is the worst case (|·| for the gain and phase margins).
WORST = _margin_minima.MARGINS


@dataclass(frozen=True, eq=False)
class MarginPortrait(Displayed):
    """Loop margins and flexible-mode stabilisation over a parameter grid.

    Attributes
    ----------
    dims : tuple of str
        As :class:`flexcraft.Portrait`.
    coords : dict of str to ndarray
        As :class:`flexcraft.Portrait` (units as in the file).
    stable : grid-shaped bool ndarray
    gain_margin_db : grid-shaped ndarray, dB ratio
        The gain margin closest to 0 dB at each point (∞ without phase crossover).
    gain_margin_frequency : grid-shaped ndarray, rad/s
    phase_margin_deg : grid-shaped ndarray, deg
        The phase margin smallest in magnitude (∞ without gain crossover).
    phase_margin_frequency : grid-shaped ndarray, rad/s
    delay_margin : grid-shaped ndarray, s
    modulus_margin : grid-shaped ndarray, dimensionless
    modulus_frequency : grid-shaped ndarray, rad/s
    disk_margin : grid-shaped ndarray, dimensionless
    unstable_poles : grid-shaped int ndarray
        Count of unstable closed-loop poles.
    crossovers : grid-shaped int ndarray
        Count of gain crossovers.
    mode_class : grid + (n_modes,) int8 ndarray, index
        Index into ``CLASSES`` = ("gain", "phase", "unstable").
    mode_peak_gain_db : grid + (n_modes,) ndarray, dB ratio
        Loop-gain peak near each mode.
    mode_phase_deg : grid + (n_modes,) ndarray, deg
        The loop phase there.
    mode_cl_frequency : grid + (n_modes,) ndarray, rad/s
        Closed-loop natural frequency matched to each mode.
    mode_cl_damping : grid + (n_modes,) ndarray, dimensionless
        Its damping ratio.
    axis : str
    sample_time : float or None, s
    delay : float, s
    damping : (n_modes,) ndarray, dimensionless
    name : str
    spacecraft : Spacecraft
    options : dict
        The loop's options as given to :func:`margin_portrait` (controller,
        damping, sampling, lags, ...), for the new solves of :meth:`boundary`.
    """

    dims: tuple[str, ...]
    coords: dict[str, np.ndarray]
    stable: np.ndarray
    gain_margin_db: np.ndarray
    gain_margin_frequency: np.ndarray
    phase_margin_deg: np.ndarray
    phase_margin_frequency: np.ndarray
    delay_margin: np.ndarray
    modulus_margin: np.ndarray
    modulus_frequency: np.ndarray
    disk_margin: np.ndarray
    unstable_poles: np.ndarray
    crossovers: np.ndarray
    mode_class: np.ndarray
    mode_peak_gain_db: np.ndarray
    mode_phase_deg: np.ndarray
    mode_cl_frequency: np.ndarray
    mode_cl_damping: np.ndarray
    axis: str
    sample_time: float | None
    delay: float
    damping: np.ndarray
    name: str
    spacecraft: Spacecraft = field(repr=False)
    options: dict[str, Any] = field(repr=False, default_factory=dict)

    @property
    def shape(self) -> tuple[int, ...]:
        """The grid shape."""
        return tuple(self.stable.shape)

    @property
    def n_modes(self) -> int:
        return int(self.mode_class.shape[-1])

    def point(self, index: Any) -> dict[str, float]:
        """The swept values at a grid index (a tuple, or an int for a list of points)."""
        index = tuple(np.atleast_1d(index))
        if self.dims == ("point",):
            return {p: float(v[index[0]]) for p, v in self.coords.items()}
        return {p: float(self.coords[p][i]) for p, i in zip(self.dims, index)}

    def worst(self) -> dict[str, tuple[float, dict[str, float]]]:
        """The worst grid point of every margin and of every mode's closed-loop damping.

        Returns
        -------
        dict
            ``{quantity: (value, coords)}`` for the margins (the smallest; the
            gain and phase margins smallest in magnitude) and ``mode_cl_damping[i]``
            per mode (the smallest).
        """
        out: dict[str, tuple[float, dict[str, float]]] = {}
        for q in WORST:
            arr = np.asarray(getattr(self, q))
            key = np.abs(arr) if q in _margin_minima.SIGNED else arr
            i = np.unravel_index(int(np.argmin(key)), arr.shape)
            out[q] = (float(arr[i]), self.point(i))
        for m in range(self.n_modes):
            arr = np.asarray(self.mode_cl_damping[..., m])
            i = np.unravel_index(int(np.argmin(arr)), arr.shape)
            out[f"mode_cl_damping[{m}]"] = (float(arr[i]), self.point(i))
        return out

    def boundary(self, quantity: str = "stable", *, level: float = 0.0, tol: float = 1e-9) -> Any:
        """Where the loop changes between grid points, located by new loop solves.

        Parameters
        ----------
        quantity : {"stable", "gain_margin_db", "phase_margin_deg", "delay_margin", \
"modulus_margin", "disk_margin"}, default "stable"
            ``"stable"``: where the closed loop turns unstable (or stable again).
            A margin: where it crosses ``level`` (in its own unit: dB, deg, s or
            dimensionless).
        level : float, default 0.0
            The margin's threshold, e.g. ``6.0`` dB or ``30.0`` deg.
        tol : float, default 1e-9
            Tolerance on each crossing, a fraction of the parameter's range.

        Returns
        -------
        ndarray or list of ndarray
            As :meth:`flexcraft.Portrait.boundary`: the sorted parameter values
            (1-D grid), curves of (m, 2) points (2-D), or (m, N) crossing points
            on grid edges (N-D).

        Raises
        ------
        ModelError
            For an unknown quantity, a list-of-points grid, or a portrait whose
            loop options are unknown (not made by :func:`margin_portrait`).

        Notes
        -----
        A margin jumps where a crossing appears or vanishes (a mode's gain peak
        rising through 0 dB), so each crossing is located by bisection on the
        sign, which assumes no continuity: about log₂(1/tol) batched loop solves
        for all crossings together. A crossing pair within one grid step is
        missed, as for the portrait's boundaries.

        Examples
        --------
        >>> import numpy as np, flexcraft
        >>> from flexcraft.control import LinearController
        >>> sc = flexcraft.examples.load("geo_comsat")
        >>> j = flexcraft.modal_model(sc, axis="z").inertia
        >>> pd = LinearController.from_bandwidth(j, 0.05, 0.7, rolloff=(2, 0.5))
        >>> wings = "solar_panel[0].drive_angle_deg|-solar_panel[1].drive_angle_deg"
        >>> mp = flexcraft.margin_portrait(sc, {wings: np.linspace(0, 180, 19)}, pd, axis="z",
        ...                                sample_time=0.1, progress=False)
        >>> mp.boundary("stable").size
        2
        """
        if self.dims == ("point",):
            raise ModelError("boundary", "needs a product grid, not a list of points")
        if not self.options:
            raise ModelError("boundary", "needs the loop's options: make the portrait with margin_portrait()")
        if quantity == "stable":
            def signed(mp: MarginPortrait) -> np.ndarray:
                return np.where(np.asarray(mp.stable), 1.0, -1.0)
        elif quantity in WORST:
            level = float(_inputs.finite_array(level, "level", ndim=0))

            def signed(mp: MarginPortrait) -> np.ndarray:
                return np.asarray(getattr(mp, quantity), dtype=float) - level
        else:
            raise ModelError("quantity", f"must be 'stable' or one of {list(WORST)}, got {quantity!r}")

        values = signed(self)

        def roots(start: np.ndarray, end: np.ndarray, t_tol: np.ndarray, index: np.ndarray) -> np.ndarray:
            # The ends are grid points, whose values the portrait holds: the
            # neighbour differs from the start in one coordinate, one step up.
            step = np.zeros_like(index)
            step[np.arange(len(index)), np.argmax(end != start, axis=1)] = 1
            low, high = values[tuple(index.T)] >= 0.0, values[tuple((index + step).T)] >= 0.0
            return self._bisect(signed, start, end, t_tol, low, high)

        field_ = Field(quantity, values, roots)
        return locate([np.asarray(self.coords[d]) for d in self.dims], field_, tol=tol)

    def minima(self, quantity: str | Sequence[str] | None = None, *, along: str | None = None,
               periodic: bool | float | None = None, refine: bool = True, tol: float = 1e-6) -> list[MarginMinimum]:
        """Minima of the margins along a grid dim, refined between grid points.

        On every grid line along ``along``, each local minimum of a margin at a
        stable grid point whose two neighbours are stable is refined within
        those two grid steps by new loop solves (Chandrupatla's bracketing
        minimiser, all minima together, one batched solve per step). The gain
        and phase margins are minimised in magnitude, as :meth:`worst` ranks them.

        Parameters
        ----------
        quantity : str or sequence of str, optional
            Among ``gain_margin_db``, ``phase_margin_deg``, ``delay_margin``,
            ``modulus_margin``, ``disk_margin``; all by default.
        along : str, optional
            The grid dim to follow (default: the last; ``"point"`` for a list of
            points, refined on the segments between consecutive points).
        periodic : bool or float, optional
            Whether the sweep ``along`` closes on itself, so that its first point
            neighbours its last, as in :meth:`flexcraft.Portrait.minima`: ``None``
            detects an angle sweep (``*_deg``) over a full turn, ``True``
            insists, ``False`` never wraps, a number is the period in the
            sweep's unit.
        refine : bool, default True
            False: the grid minima, unrefined.
        tol : float, default 1e-6
            Accuracy of each location, a fraction of the dim's range (its
            period when periodic). A smooth minimum's value is then exact to
            about (tol × range / step)² of its curvature; a kink's to tol.

        Returns
        -------
        list of MarginMinimum
            Ordered by quantity (in the order above), then grid line, then
            position. ``abs(m.value) <= abs(m.grid_value)`` always.

        Raises
        ------
        ModelError
            A bad argument, or a portrait whose loop options are unknown.

        Notes
        -----
        A margin's minimum at a grid line's end (not periodic), or beside an
        unstable grid point, is not a minimum between grid points: the first is
        in :meth:`worst`, the second is where the margin falls to zero at the
        stability boundary (:meth:`boundary`). A margin that jumps (a crossover
        appearing between two grid points) is still bracketed: the refined
        value is the smallest the minimiser met, at worst the grid value.

        Examples
        --------
        >>> import numpy as np, flexcraft
        >>> from flexcraft.control import LinearController
        >>> sc = flexcraft.examples.load("geo_comsat")
        >>> j = flexcraft.modal_model(sc, axis="z").inertia
        >>> pd = LinearController.from_bandwidth(j, 0.05, 0.7, rolloff=(2, 0.5))
        >>> wings = "solar_panel[0].drive_angle_deg|-solar_panel[1].drive_angle_deg"
        >>> mp = flexcraft.margin_portrait(sc, {wings: np.arange(3.0, 360.0, 10.0)}, pd, axis="z",
        ...                                sample_time=0.1, progress=False)
        >>> found = mp.minima("modulus_margin")   # every 180°: the wings are symmetric
        >>> [(m.grid_index, round(m.coords[wings], 1)) for m in found]
        [((9,), 90.4), ((27,), 270.4)]
        >>> round(found[0].grid_value, 6), round(found[0].value, 6)
        (0.792424, 0.792402)
        """
        if refine and not self.options:
            raise ModelError("refine", "needs the loop's options: make the portrait with margin_portrait()")
        quantities = _margin_minima.checked_quantities(quantity)
        tol = _inputs.number(tol, "tol", "> 0")
        return _margin_minima.minima(self, quantities, along, periodic, bool(refine), tol)

    # -- persistence -----------------------------------------------------------------

    def _meta(self) -> dict[str, Any]:
        return {
            "format": _margin_io.FORMAT, "dims": list(self.dims), "paths": list(self.coords), "axis": self.axis,
            "sample_time": self.sample_time, "delay": self.delay, "damping": np.asarray(self.damping).tolist(),
            "name": self.name, "spacecraft": self.spacecraft.to_toml(),
            "options": _margin_io.options_to_json(self.options) if self.options else {},
        }

    @classmethod
    def _stored(cls, meta: dict[str, Any], coords: dict[str, np.ndarray],
                arrays: dict[str, np.ndarray]) -> MarginPortrait:
        """The margin portrait of stored metadata ``meta`` (as :meth:`_meta` writes it) and arrays."""
        options = _margin_io.options_from_json(meta["options"]) if meta["options"] else {}
        return cls(dims=tuple(meta["dims"]), coords=coords, axis=meta["axis"], sample_time=meta["sample_time"],
                   delay=float(meta["delay"]), damping=np.asarray(meta["damping"], dtype=float), name=meta["name"],
                   spacecraft=loads(meta["spacecraft"]), options=options, **arrays)

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write the margin portrait to an ``.npz`` file atomically (temporary name, then rename).

        Parameters
        ----------
        path : str or os.PathLike
            Read it back with :func:`load_margin_portrait`. The file holds the
            spacecraft and the loop's options (the controller as its fields or
            transfer function), so the loaded portrait refines as this one does.
        """
        arrays = {name: np.asarray(getattr(self, name)) for name in ARRAYS}
        arrays.update({f"coord_{i}": np.asarray(v) for i, v in enumerate(self.coords.values())})
        write_npz(os.fspath(path), arrays, self._meta())

    def _solve(self, at: np.ndarray) -> MarginPortrait:
        """The loop at the (m, N) parameter points ``at`` (a list of points)."""
        points = [dict(zip(self.coords, map(float, row))) for row in at]
        return margin_portrait(self.spacecraft, points, axis=self.axis, progress=False, **self.options)

    def _bisect(self, signed: Any, a: np.ndarray, b: np.ndarray, t_tol: np.ndarray, low: np.ndarray,
                high: np.ndarray) -> np.ndarray:
        """Sign changes of ``signed`` on the segments a → b, whose ends are ≥ 0 where
        ``low`` and ``high``, to ``t_tol`` in t ∈ [0, 1] (NaN where the ends have one
        sign): all segments bisected together."""
        bracket = low != high
        lo, hi = np.zeros(len(a)), np.ones(len(a))
        steps = int(np.ceil(np.log2(1.0 / max(float(np.min(t_tol[bracket], initial=0.5)), 1e-15))))
        for _ in range(steps if bracket.any() else 0):
            mid = 0.5 * (lo + hi)
            at = a[bracket] + mid[bracket, None] * (b[bracket] - a[bracket])
            same = np.ones(len(a), dtype=bool)
            same[bracket] = (signed(self._solve(at)) >= 0.0) == low[bracket]
            lo, hi = np.where(same, mid, lo), np.where(same, hi, mid)
        return np.where(bracket, 0.5 * (lo + hi), np.nan)

    def _report(self) -> Report:
        n = int(np.prod(self.shape))
        sampled = "continuous" if self.sample_time is None else f"T = {self.sample_time:g} s, delay {self.delay:g} s"
        title = [f"{self.name}: attitude loop about {self.axis} over {' × '.join(self.dims)} ({n} points, {sampled})",
                 f"  stable at {int(np.sum(self.stable))} of {n} points"]
        rows = []
        for q, (v, at) in self.worst().items():
            rows.append([q, v, ", ".join(f"{p} = {x:.6g}" for p, x in at.items())])
        notes = []
        for m in range(self.n_modes):
            counts = [int(np.sum(self.mode_class[..., m] == c)) for c in range(len(CLASSES))]
            notes.append(f"  mode {m + 1}: " + ", ".join(f"{name} at {k}" for name, k in zip(CLASSES, counts) if k))
        return Report(title, ["quantity", "worst", "at"], rows, notes)


def load_margin_portrait(path: str | os.PathLike[str], *, mmap: bool = False) -> MarginPortrait:
    """Read a margin portrait written by :meth:`MarginPortrait.save` or
    ``margin_portrait(..., out=path)``.

    Parameters
    ----------
    path : str or os.PathLike
    mmap : bool, default False
        Memory-map the arrays instead of reading them whole (grids larger than memory).

    Returns
    -------
    MarginPortrait

    Raises
    ------
    FileNotFoundError
        When nothing is at ``path``.
    ModelError
        When ``path`` is not a flexcraft margin portrait (a dynamic portrait
        reads with :func:`flexcraft.load_portrait`).
    """
    meta, coords, arrays = _margin_io.read(os.fspath(path), mmap=mmap)
    return MarginPortrait._stored(meta, coords, arrays)


def margin_portrait(
    sc: Any,
    sweeps: Any,
    controller: Any,
    *,
    axis: str = "z",
    damping: Any = DEFAULT_DAMPING,
    sample_time: float | None = None,
    delay: float = 0.0,
    sensor_lag: float | None = None,
    actuator_lag: float | None = None,
    translation: str | None = None,
    progress: Any = True,
    out: str | os.PathLike[str] | None = None,
    chunk: int = 2048,
    threads: int | None = None,
    cluster_tol: float = CLUSTER_TOL,
    backend: str = "local",
    client: Any = None,
    chunks: Any = None,
) -> MarginPortrait:
    """The loop of :func:`flexcraft.loop_analysis` at every point of a portrait grid.

    Parameters
    ----------
    sc : Spacecraft or path
    sweeps : mapping or sequence of mappings
        The grid, exactly as for :func:`flexcraft.portrait`.
    controller : LinearController or python-control LTI
        The same controller at every point.
    axis : {"x", "y", "z"}, default "z"
    damping : float or (n_modes,) array_like, default 0.005
        ζ of the flexible modes, dimensionless (per mode in ascending frequency).
    sample_time, delay, sensor_lag, actuator_lag :
        As for :func:`flexcraft.loop_analysis`.
    translation : {"free", "locked"}, optional
    progress : bool or callable, default True
        A bar (tqdm, or a line on stderr) for more than one chunk; a callable
        receives ``(done, total)`` after every chunk.
    out : str or os.PathLike, optional
        Stream the results to this ``.npz`` file, as :func:`flexcraft.portrait`
        does: memory-mapped arrays in a hidden partial folder beside it while
        the run lasts, one rename at the end (the file is absent, the previous
        one, or complete). A killed run of the same inputs resumes from its
        last finished chunk; an interrupted one (Ctrl-C, an error) leaves
        nothing. The returned portrait reads the file memory-mapped
        (:func:`load_margin_portrait`).
    chunk : int, default 2048
        Points per chunk (between progress reports, Ctrl-C checks and, with
        ``out``, the points a resumed run can start from).
    threads : int, optional
        Worker threads (default: one per core); per task with ``backend="dask"``
        (default 1).
    cluster_tol : float, default 1e-9
        Relative ω² gap of equal-frequency clusters.
    backend : {"local", "dask"}, default "local"
        ``"dask"``: the grid in blocks on a Dask cluster, each block solved on a
        worker by the same engine call, bit for bit the local values; gathered
        into memory, or into ``out`` (not resumable: blocks arrive in any order).
    client : distributed.Client, optional
        The Dask client (default: the current one).
    chunks : int, sequence or mapping, optional
        Dask blocks of the grid, as for :func:`flexcraft.portrait`: points per
        block, one size per grid axis (-1 for the whole axis) or ``{axis: size}``.

    Returns
    -------
    MarginPortrait

    Raises
    ------
    ModelError
        A bad path, value, controller or option; a grid point the spacecraft
        rejects (the message names its values); ``out`` being written by
        another live process.
    SolverError
        A numerical failure at a grid point.
    """
    sc = _inputs.spacecraft(sc)
    spec = sweep_spec(sc, sweeps, order="frequency", cluster_tol=cluster_tol)
    lp = _margin_solve.loop(controller, axis=axis, damping=damping, sample_time=sample_time, delay=delay,
                            sensor_lag=sensor_lag, actuator_lag=actuator_lag, translation=translation)
    threads = _inputs.threads(threads)
    chunk = _inputs.whole(chunk, "chunk", 1, 2**31)
    dask = backend != "local" or client is not None or chunks is not None
    if dask and backend != "dask":
        raise ModelError("backend", "client= and chunks= are used by backend='dask' only" if backend == "local"
                         else f"must be 'local' or 'dask', got {backend!r}")
    options = {"controller": controller, "damping": damping, "sample_time": sample_time, "delay": delay,
               "sensor_lag": sensor_lag, "actuator_lag": actuator_lag, "translation": translation,
               "threads": threads if not dask else None, "cluster_tol": cluster_tol}
    if out is not None and os.fspath(out).rstrip("/").endswith(".zarr"):
        raise ModelError("out", "margin portraits stream to an .npz file (out='mp.npz'); Zarr stores are "
                                "written for dynamic portraits only")
    store = _margin_solve.store(out, sc, spec, lp)
    start = store.open(resume=not dask)
    try:
        if dask:
            _margin_dask.run(sc, spec, lp, store, threads=threads, progress=progress, client=client, chunks=chunks)
        else:
            store.fill(start, progress, desc="margin portrait", long=spec.n_points > chunk, run=lambda done:
                       _margin_solve.stream(sc, spec, lp, store, start=start, chunk=chunk, threads=threads, done=done))
        arrays = store.grid_arrays()
        n_modes = arrays["mode_class"].shape[-1]
        result = MarginPortrait(
            dims=spec.dims, coords=spec.coords, axis=str(axis), sample_time=lp.closing.sample_time, delay=lp.closing.delay,
            damping=np.broadcast_to(np.asarray(lp.damping), (n_modes,)).copy(), name=sc.name, spacecraft=sc,
            options=options, **arrays)
        if out is None:
            return result
        store.finish(result)
    except BaseException:
        store.abort()
        raise
    return load_margin_portrait(out, mmap=True)
