"""The dynamic portrait (the paper's section 4): how ω_i, k_i and α_ci move when
structural parameters λ change, so the structure can be designed at minima of
excitability.

>>> import numpy as np, flexcraft
>>> sc = flexcraft.examples.load("geo_comsat")
>>> p = flexcraft.portrait(sc, {"solar_panel[*].drive_angle_deg": np.linspace(0, 90, 7)},
...                        axis="z", progress=False)
>>> p.shape, p.omega.shape == p.k.shape == (7, p.n_modes)
((7,), True)

The grid is computed by the Rust core in parallel, chunk by chunk with the GIL
released; Ctrl-C stops it between chunks. Every grid point is an independent
modal solution of the spacecraft with the swept values set, so the results do
not depend on the number of threads.

**Streaming to disk.** With ``out="file.npz"`` the arrays live in memory-mapped
``.npy`` files in a hidden ``.file.npz.<random>.partial`` directory beside the
target while the sweep runs; when it ends they are packed, uncompressed, into
``.file.npz.<random>.tmp`` which then replaces ``file.npz`` in one rename.
An interrupted or failed sweep removes both, so ``file.npz`` is either absent
(or the previous file) or complete, never half written. The returned portrait
reads the arrays memory-mapped from the finished file (:func:`load` with
``mmap=True``), so grids larger than memory work end to end.

**Minima and uncontrollable modes.** :meth:`Portrait.minima` finds where a
tracked mode's α_c (or k) is smallest and refines it beyond the grid (Brent's
method on the exact model). A mode with α_c ≈ 0 is not excited by the control
torque about that axis: the paper suggests designing for such minima to reduce
the number of modes the controller must handle, "with extreme caution, paying
attention to sources of external disturbance that may excite the
uncontrollable modes" (solar pressure, propellant slosh, thruster plume and
mechanism torques act elsewhere than at the hub's actuators). A mode the
actuators cannot excite, they cannot damp either.
"""

from __future__ import annotations

import json
import os
import zipfile
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import _core, _inputs, _portrait_refine, boundaries, paths
from ._display import Displayed, Report
from ._portrait_io import ARRAYS as _ARRAYS
from ._atomic import atomic_path
from ._progress import Progress
from ._portrait_io import MARGINS as _MARGINS
from ._portrait_io import Store, mmap_member, write_npz
from ._run_key import run_key
from .errors import ModelError
from .lfs import margins
from .spacecraft import Spacecraft, loads

__all__ = ["Minimum", "Portrait", "load_portrait", "portrait"]

_FORMAT = "flexcraft-portrait-1"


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


@dataclass(frozen=True, eq=False)
class Portrait(Displayed):
    """The modal physical model over a parameter grid.

    Attributes
    ----------
    dims : tuple of str
        Grid axes: the swept paths (a product grid) or ``("point",)`` (a list).
    coords : dict of str to ndarray
        Values of every swept path: along its grid axis, shape ``(n_j,)``, for a
        product grid; per point, shape ``(n_points,)``, for a list of points.
    omega : grid + (n_modes,) ndarray, rad/s
        Unconstrained frequencies ω_i.
    k : grid + (n_modes,) or grid + (n_modes, 3) ndarray
        Excitability coefficients about the axis (or x, y, z).
    alpha_c : like ``k``, rad
        α_ci = f k_i/ω_i² (eq. 14).
    lfs : like ``k``, bool
        The LFS criterion per mode: k ≥ π²/4 and ω² t_ref² ≤ 2k.
    dominant : grid or grid + (3,) ndarray of int
        Mode index of the largest α_c (the dominant mode d).
    mac : grid + (n_modes,) ndarray or None
        Tracked order only: MAC of each tracked mode with its predecessor along
        the tracked axis (NaN at the first point of a line). Low values flag
        steps where the tracking fell back on frequency order.
    axis : {"x", "y", "z"} or None
    f : float, rad/s²
    reference_time : float, s
    order : {"frequency", "tracked"}
    track : str or None
        The dim along which modes are tracked.
    name : str
        The spacecraft's name.
    spacecraft : Spacecraft or None
        The base spacecraft (needed by :meth:`minima` to refine).
    translation : {"free", "locked"}
    k_margin : like ``k``
        k − π²/4 per mode (≥ 0: the k condition holds), as :func:`flexcraft.classify`.
    frequency_margin : like ``k``
        2k − ω² t_ref² per mode (≥ 0: the frequency condition holds).
    significance_margin : like ``k``
        min(k/(π²/4) − 1, 2k/(ω² t_ref²) − 1) per mode (≥ 0: significant).
    lfs_margin : grid or grid + (3,) ndarray
        The craft's LFS margin S, the largest ``significance_margin`` over the
        modes: ≥ 0 exactly where it is an LFS, continuous in the parameters
        (:func:`flexcraft.lfs.margins`); its zero set is :meth:`boundary`.
    refined : dict
        What ``portrait(..., refine=...)`` located beyond the grid, by key
        (``("boundary", quantity, mode, control_axis, tol)`` → the boundary,
        ``("minima", "alpha_c", control_axis)`` → the minima of α_c,
        ``("approaches",)`` → the crossings and veerings); not saved with the portrait
        (:meth:`boundary` and :meth:`minima` recompute it after loading).
    """

    dims: tuple[str, ...]
    coords: dict[str, np.ndarray]
    omega: np.ndarray
    k: np.ndarray
    alpha_c: np.ndarray
    lfs: np.ndarray
    dominant: np.ndarray
    mac: np.ndarray | None
    axis: str | None
    f: float
    reference_time: float
    order: str
    track: str | None
    name: str
    spacecraft: Spacecraft | None = field(repr=False)
    translation: str = "free"
    k_margin: Any = field(default=None, repr=False)
    frequency_margin: Any = field(default=None, repr=False)
    significance_margin: Any = field(default=None, repr=False)
    lfs_margin: Any = field(default=None, repr=False)
    refined: dict[Any, Any] = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        # A portrait built without its margins (a file from before they were
        # stored) derives them from ω and k.
        if self.omega is not None and self.k is not None and any(getattr(self, name) is None for name in _MARGINS):
            derived = margins(self.omega, self.k, self.reference_time, per_axis=self.axis is None)
            for name in _MARGINS:
                object.__setattr__(self, name, derived[name])

    def _report(self) -> Report:
        shape = self.shape
        axis = "three axes" if self.axis is None else f"axis {self.axis}"
        grid = f"{' × '.join(map(str, shape))} = {int(np.prod(shape))}" if len(shape) > 1 else f"{shape[0]}"
        title = [f"{self.name}: portrait over {' × '.join(self.dims)}, {grid} points, {self.n_modes} modes, "
                 f"{axis}, {self.order} order"]
        title += [f"  {path}: {float(np.min(x)):.6g} … {float(np.max(x)):.6g} ({x.size} values)"
                  for path, x in self.coords.items()]
        rows = []
        for i in range(self.n_modes):
            w = self.omega[..., i]
            # Per point: the largest α_c and whether the mode is LFS, over the axes for a three-axis portrait.
            a, lfs = (self.alpha_c[..., i], self.lfs[..., i]) if self.axis is not None else \
                (self.alpha_c[..., i, :].max(axis=-1), self.lfs[..., i, :].any(axis=-1))
            rows.append([i + 1, float(w.min()), float(w.max()), float(a.max()), f"{100 * float(lfs.mean()):.3g} %"])
        s_margin = np.asarray(self.lfs_margin)
        title.append(f"  LFS margin S: {float(s_margin.min()):.6g} … {float(s_margin.max()):.6g}")
        headers = ["mode", "ω min (rad/s)", "ω max (rad/s)", f"max α_c (rad, f={self.f:g})", "LFS at"]
        return Report(title, headers, rows)

    @property
    def shape(self) -> tuple[int, ...]:
        """The grid shape (without the mode axis)."""
        return tuple(self.omega.shape[:-1])

    @property
    def n_modes(self) -> int:
        """Number of flexure modes."""
        return int(self.omega.shape[-1])

    @property
    def paths(self) -> tuple[str, ...]:
        """The swept parameter paths, in grid order."""
        return tuple(self.coords)

    # -- persistence -----------------------------------------------------------------

    def _meta(self) -> dict[str, Any]:
        return {
            "format": _FORMAT,
            "dims": list(self.dims),
            "paths": list(self.coords),
            "axis": self.axis,
            "f": self.f,
            "reference_time": self.reference_time,
            "order": self.order,
            "track": self.track,
            "name": self.name,
            "translation": self.translation,
            "spacecraft": None if self.spacecraft is None else self.spacecraft.to_toml(),
        }

    @classmethod
    def _stored(cls, path: str, meta: dict[str, Any], coords: dict[str, Any], arrays: dict[str, Any]) -> Portrait:
        """The portrait of stored metadata ``meta`` (as :meth:`_meta` writes it) and arrays."""
        if meta.get("format") != _FORMAT:
            raise ModelError(path, f"not a flexcraft portrait (format {meta.get('format')!r})")
        sc = None if meta["spacecraft"] is None else loads(meta["spacecraft"])
        return cls(
            dims=tuple(meta["dims"]), coords=coords, axis=meta["axis"], f=float(meta["f"]),
            reference_time=float(meta["reference_time"]), order=meta["order"], track=meta["track"],
            name=meta["name"], spacecraft=sc, translation=meta["translation"], **arrays,
        )

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write the portrait to an ``.npz`` file atomically (temporary name, then rename).

        Parameters
        ----------
        path : str or os.PathLike
            Read it back with :func:`load_portrait` (or ``Portrait.load``).
        """
        arrays = {name: getattr(self, name) for name in _ARRAYS if getattr(self, name) is not None}
        arrays.update({f"coord_{i}": np.asarray(v) for i, v in enumerate(self.coords.values())})
        write_npz(os.fspath(path), arrays, self._meta())

    @staticmethod
    def load(path: str | os.PathLike[str], *, mmap: bool = False) -> Portrait:
        """Read a portrait written by :meth:`save` or by ``portrait(..., out=path)``."""
        return load_portrait(path, mmap=mmap)

    def to_xarray(self) -> Any:
        """The portrait as an ``xarray.Dataset`` (dims: the grid, ``mode``, ``axis``).

        Raises
        ------
        ImportError
            When xarray is not installed (``pip install xarray``).
        """
        try:
            import xarray as xr
        except ImportError as exc:
            raise ImportError("to_xarray() needs xarray: pip install xarray") from exc
        grid = list(self.dims)
        modes = [*grid, "mode"]
        per_axis = modes if self.axis is not None else [*modes, "axis"]
        data = {
            "omega": (modes, np.asarray(self.omega)),
            "k": (per_axis, np.asarray(self.k)),
            "alpha_c": (per_axis, np.asarray(self.alpha_c)),
            "lfs": (per_axis, np.asarray(self.lfs)),
            "dominant": (grid if self.axis is not None else [*grid, "axis"], np.asarray(self.dominant)),
            **{name: (per_axis, np.asarray(getattr(self, name))) for name in _MARGINS[:-1]},
            "lfs_margin": (grid if self.axis is not None else [*grid, "axis"], np.asarray(self.lfs_margin)),
        }
        if self.mac is not None:
            data["mac"] = (modes, np.asarray(self.mac))
        if self.dims == ("point",):
            coords: dict[str, Any] = {p: ("point", v) for p, v in self.coords.items()}
        else:
            coords = {p: np.asarray(v) for p, v in self.coords.items()}
        coords["mode"] = np.arange(self.n_modes)
        if self.axis is None:
            coords["axis"] = ["x", "y", "z"]
        attrs = {k: v for k, v in self._meta().items() if k not in ("spacecraft", "dims", "paths") and v is not None}
        return xr.Dataset(data, coords=coords, attrs=attrs)

    def to_csv(self, path: str | os.PathLike[str]) -> None:
        """Write a 1-D portrait as CSV: one row per point, the swept values, then
        ``omega_i``, ``k_i``, ``alpha_c_i``, ``lfs_i`` per mode (``k_i_x`` ... for
        the three-axis portrait).

        Raises
        ------
        ModelError
            For a grid of more than one dimension (use :meth:`save` or
            :meth:`to_xarray`).
        """
        if len(self.shape) != 1:
            raise ModelError("to_csv", f"CSV holds 1-D portraits; this grid is {self.shape}: use save() or to_xarray()")
        cols: list[tuple[str, np.ndarray]] = [(p, np.asarray(v)) for p, v in self.coords.items()]
        suffixes = [""] if self.axis is not None else ["_x", "_y", "_z"]
        for i in range(self.n_modes):
            cols.append((f"omega_{i}", self.omega[:, i]))
            for name in ("k", "alpha_c", "lfs"):
                arr = np.asarray(getattr(self, name))[:, i]
                for a, s in enumerate(suffixes):
                    col = arr if self.axis is not None else arr[:, a]
                    cols.append((f"{name}_{i}{s}", col.astype(float) if name == "lfs" else col))
        header = ",".join(c[0] for c in cols)
        table = np.column_stack([c[1] for c in cols])
        fmt = ["%.17g"] * table.shape[1]
        with atomic_path(path) as tmp:
            np.savetxt(tmp, table, delimiter=",", header=header, comments="", fmt=fmt)

    # -- refinement beyond the grid --------------------------------------------------

    def minima(
        self,
        quantity: str = "alpha_c",
        mode: int | Sequence[int] | None = None,
        *,
        control_axis: str | None = None,
        along: str | None = None,
        periodic: bool | float | None = None,
        refine: bool = True,
        rel_tol: float = 1e-9,
    ) -> list[Minimum]:
        """Minima of every mode's quantity along a grid axis, refined beyond the grid.

        Parameters
        ----------
        quantity : {"alpha_c", "k", "omega"}, default "alpha_c"
        mode : int or sequence of int, optional
            Mode(s), 0-based; all by default.
        control_axis : {"x", "y", "z"}, optional
            Required for a three-axis portrait (``axis=None``).
        along : str, optional
            The grid dim to follow: the tracked one for ``order="tracked"`` (the
            default, and the only one allowed), else the last.
        periodic : bool or float, optional
            Whether the sweep ``along`` closes on itself, so that its first
            point neighbours its last and a minimum there is found. ``None``
            (default) detects an angle sweep (``*_deg`` paths) over a full turn,
            360° with or without its endpoint (0:360:37 or 0:350:36); ``True``
            insists (an error if it does not close), ``False`` never wraps, a
            number is the period in the sweep's unit (a drive angle of a
            symmetric wing repeats after 180°).
        refine : bool, default True
            Refine each grid minimum by Brent's method on the exact model, within
            the two neighbouring grid intervals (one batch in the core for all
            lines and modes).
        rel_tol : float, default 1e-9
            A minimum ≤ ``rel_tol`` × the line's largest value of the quantity
            (over all modes) is flagged ``uncontrollable``. A true zero (the
            mode decouples from the axis: its participation changes sign)
            refines to rounding level, far below this; a shallow minimum that
            stays above it is a minimum of excitability, not a decoupling. Values below 1e-14
            of it on both sides of a grid point are rounding noise (a mode not
            excited about the axis there at all): no minimum is reported inside
            such stretches.

        Returns
        -------
        list of Minimum
            Ordered by grid line, then mode, then position.

        Raises
        ------
        ModelError
            For a bad argument.

        Notes
        -----
        In tracked order a mode is the MAC-tracked shape; in frequency order it
        is the i-th lowest frequency, a continuous branch whose minima are as
        well defined (where two branches cross exactly, k and α_c of a branch
        jump from one mode's value to the other's, and such a jump can show as
        a minimum: use ``order="tracked"`` to follow shapes through crossings).
        A minimum at α_c ≈ 0 is a mode the control torque about this axis does
        not excite; see the module documentation for the paper's caution about
        external disturbances.
        """
        if quantity not in _portrait_refine.VALUE_QUANTITIES:
            raise ModelError("quantity", f"must be one of {', '.join(_portrait_refine.VALUE_QUANTITIES)}, "
                                         f"got {quantity!r}")
        modes = list(range(self.n_modes)) if mode is None else _inputs.mode_indices(mode, "mode", self.n_modes).tolist()
        return _portrait_refine.minima(self, quantity, modes, control_axis, along, periodic, refine, rel_tol)

    def approaches(self, *, along: str | None = None, periodic: bool | float | None = None,
                   rel_tol: float = 1e-6) -> list[_portrait_refine.Approach]:
        """Where neighbouring frequency branches come closest along a grid axis:
        the crossings and veerings of modes, located beyond the grid.

        Every interior minimum (and, periodic, end minimum) of the gap
        ω_{r+1} − ω_r between branches r and r + 1 on a grid line is refined by
        Brent's method with new solves (as :meth:`minima`). A gap that closes is
        a crossing of modes that do not interact; one that stays open, a
        veering. A veering narrower than a grid step shows here as a sharp
        minimum of the gap where the tracked order (which cannot tell it from a
        crossing) may have swapped branches.

        Parameters
        ----------
        along, periodic
            As in :meth:`minima`.
        rel_tol : float, default 1e-6
            A gap ≤ ``rel_tol`` × ω_{r+1} (at the nearest grid point) counts as a crossing.

        Returns
        -------
        list of Approach
            Ordered by grid line, then branch, then position.
        """
        rel_tol = _inputs.number(rel_tol, "rel_tol", ">= 0")
        return _portrait_refine.approaches(self, along, periodic, rel_tol)

    def boundary(
        self,
        quantity: str = "lfs",
        *,
        mode: int | None = None,
        control_axis: str | None = None,
        tol: float = 1e-9,
    ) -> Any:
        """Where a signed quantity changes sign, located by new solves to ``tol``.

        Parameters
        ----------
        quantity : {"lfs", "significance", "dominant"}, default "lfs"
            ``"lfs"``: the craft's LFS margin S (``lfs_margin``), > 0 where it is
            an LFS; ``"significance"``: mode ``mode``'s ``significance_margin``;
            ``"dominant"``: where mode ``mode`` starts or stops being the
            dominant one, the zero of (α_a − α_m)/(α_a + α_m) against the
            largest α_m of the other modes.
        mode : int, optional
            The mode (0-based) of the per-mode quantities; in tracked order
            followed by shape between grid points, else by frequency rank.
        control_axis : {"x", "y", "z"}, optional
            Required for a three-axis portrait.
        tol : float, default 1e-9
            Accuracy of every crossing, a fraction of its parameter's range.

        Returns
        -------
        (m,) ndarray, list of (m, 2) ndarray, or (m, N) ndarray
            1-D portrait: the sorted parameter values of the crossings; 2-D:
            the boundary's curves, columns in the order of ``dims``; N-D: the
            crossing points on every grid edge with a sign change. See
            :mod:`flexcraft.boundaries` for the method, its cost and when it
            can miss a boundary (two crossings within one grid step).

        Raises
        ------
        ModelError
            A list-of-points portrait, a bad argument, or a portrait saved
            without its spacecraft.

        Examples
        --------
        >>> import numpy as np, flexcraft
        >>> sc = flexcraft.examples.load("geo_comsat")
        >>> wings = "solar_panel[0].drive_angle_deg|-solar_panel[1].drive_angle_deg"
        >>> p = flexcraft.portrait(sc, {wings: np.linspace(0, 180, 7)}, axis="z", progress=False)
        >>> [round(float(b), 6) for b in p.boundary("lfs")]   # the same from any grid that brackets them
        [23.818982, 157.919952]
        >>> bool(p.lfs_margin[0] > 0 > p.lfs_margin[3])   # an LFS at 0°, not at 90°
        True
        """
        if self.dims == ("point",):
            raise ModelError("boundary", "boundaries are traced over a product grid; this portrait is a list of points")
        if self.refined.get(("boundary", quantity, mode, control_axis, tol)) is not None:
            return self.refined[("boundary", quantity, mode, control_axis, tol)]
        field_ = _portrait_refine.field(self, quantity, mode, control_axis)
        return boundaries.locate([np.asarray(self.coords[d]) for d in self.dims], field_, tol=tol)

# -- running the core --------------------------------------------------------------


def _solve(sc: Spacecraft, paths_: list[str], columns: list[Any], *, points: bool, axis: str | None, f: float,
           reference_time: float, track: int | None, translation: str | None, store: Store | None = None,
           done: Any = None, chunk: int = 4096, threads: int | None = None, mac_min: float = 0.8,
           cluster_tol: float = 1e-9, solver: str = "auto", start: int = 0) -> dict[str, np.ndarray]:
    """Run the core over a grid into ``store`` (a new in-memory one by default),
    from visiting position ``start`` on, calling ``done(start, count)`` after every
    chunk; return the store's arrays, flat in grid order, with ``index`` = 0..n_points."""
    flat = sc.flatten()
    trans = _inputs.translation(translation, flat.translation)
    groups = [_target(sc, p) for p in paths_]
    ax = _inputs.axis_index(axis)
    axes = [0, 1, 2] if ax is None else [ax]
    shape = (len(columns[0]),) if points else tuple(len(c) for c in columns)
    store = Store(None, shape) if store is None else store
    _core.portrait(trans, list(flat.kinds), flat.offsets, flat.params, [g[0] for g in groups],
                   [g[1] for g in groups], list(paths_),
                   [np.asarray(c, dtype=float).tolist() for c in columns], points, axes,
                   lambda n_modes: store.allocate(n_modes, len(axes), track is not None),
                   done if done is not None else (lambda start, count: None),
                   f=f, reference_time=reference_time, track=track, mac_min=mac_min,
                   cluster_tol=cluster_tol, chunk=chunk, threads=threads, solver=solver, start=start)
    return {"index": np.arange(int(np.prod(shape))), **store.data}


def _label(key: Any) -> str:
    """The canonical name of a sweep key: a path, or linked paths joined by ``|``."""
    parts = [key] if isinstance(key, str) else list(key) if isinstance(key, (tuple, list)) else None
    if not parts or not all(isinstance(p, str) for p in parts):
        raise ModelError(None, f"a sweep key is a parameter path or a tuple of paths, got {key!r}")
    return "|".join(q.strip() for p in parts for q in p.split("|"))


def _target(sc: Spacecraft, label: str) -> tuple[list[int], list[float]]:
    """Flat indices and scales (+1, or −1 for a path written ``-path``) of a sweep."""
    indices: list[int] = []
    scales: list[float] = []
    for part in label.split("|"):
        sign = -1.0 if part.startswith("-") else 1.0
        found = paths.resolve(sc, part[1:] if sign < 0 else part)  # did-you-mean on a bad path
        indices.extend(found)
        scales.extend([sign] * len(found))
    return indices, scales


def describe_sweep(sc: Spacecraft, label: str) -> str:
    """A label with units: ``paths.describe`` of a path, the unit of the first of linked paths."""
    first = label.split("|")[0].lstrip("-")
    if "|" not in label:
        return paths.describe(sc, label.lstrip("-"))
    return f"{label} ({paths.describe(sc, first).rsplit('(', 1)[-1]}"


def _sweeps(sc: Spacecraft, sweeps: Any) -> tuple[list[str], list[np.ndarray], bool]:
    """Paths, value columns and whether the grid is a list of points."""
    if isinstance(sweeps, Mapping):
        items = list(sweeps.items())
        points = False
    elif isinstance(sweeps, Sequence) and not isinstance(sweeps, str) and sweeps and all(
        isinstance(s, Mapping) for s in sweeps
    ):
        keys = list(sweeps[0])
        for i, s in enumerate(sweeps):
            if [_label(k) for k in s] != [_label(k) for k in keys]:
                raise ModelError(f"sweeps[{i}]", f"every point must set the same paths {keys}, got {list(s)}")
        items = [(k, [s[k] for s in sweeps]) for k in keys]
        points = True
    else:
        raise ModelError("sweeps", "give a mapping {path: values} (a product grid) or a list of {path: value} points")
    if not items:
        raise ModelError("sweeps", "give at least one parameter path to sweep")
    paths_, columns = [], []
    for key, values in items:
        label = _label(key)
        _target(sc, label)  # checks the paths up front, with a did-you-mean
        arr = _inputs.finite_array(values, label, ndim=1)
        if arr.size == 0:
            raise ModelError(label, "needs at least one value")
        if label in paths_:
            raise ModelError(label, "is swept twice")
        paths_.append(label)
        columns.append(arr)
    return paths_, columns, points


def portrait(
    sc: Any,
    sweeps: Any,
    *,
    axis: str | None = "x",
    f: float = 1.0,
    order: str = "tracked",
    track: str | None = None,
    reference_time: float = 1.0,
    progress: Any = True,
    out: str | os.PathLike[str] | None = None,
    translation: str | None = None,
    mac_min: float = 0.8,
    cluster_tol: float = 1e-9,
    chunk: int | None = None,
    threads: int | None = None,
    solver: str = "auto",
    backend: str = "local",
    client: Any = None,
    chunks: Any = None,
    refine: str | Sequence[str] | None = None,
    tol: float = 1e-9,
) -> Portrait:
    """Compute the dynamic portrait of a spacecraft over a parameter grid.

    Parameters
    ----------
    sc : Spacecraft or path
    sweeps : mapping of str to (n,) array_like, or sequence of mappings
        ``{path: values}`` gives the product grid of the value lists, in mapping
        order (the last path varies fastest); a list of ``{path: value}`` gives
        explicit points. Paths as in :mod:`flexcraft.paths`
        (``"solar_panel[*].lengths[1]"`` sets every panel alike). Units as in
        the file (m, kg, N·m², degrees for ``*_deg``). Linked parameters share
        one grid axis: a key ``"a|b"`` (or the tuple ``("a", "b")``) sets both,
        and ``"a|-b"`` sets b to the negated value, e.g.
        ``"solar_panel[0].drive_angle_deg|-solar_panel[1].drive_angle_deg"``
        turns two mirror-image wings (span axes ±y) the same way about +y, as a
        sun-tracking drive does.
    axis : {"x", "y", "z"} or None, default "x"
        Control axis of k, α_c, LFS flags and dominant mode; ``None`` for all three.
    f : float, default 1.0
        Control acceleration Γ_α/J_α in α_c = f k/ω² (rad/s²).
    order : {"tracked", "frequency"}, default "tracked"
        Modes tracked through crossings and veerings by MAC
        (:mod:`flexcraft_core::portrait::tracking` documents the rule: shapes
        with MAC ≥ ``mac_min`` are followed, others keep frequency order), as
        :meth:`Portrait.minima` needs; or in ascending frequency at every
        point, which needs no eigenvectors (about 1.3× faster on geo_comsat,
        5× on the 104-mode station) when no minima are wanted.
    track : str, optional
        The swept path along which modes are tracked (default: the last; for a
        list of points, the list order).
    reference_time : float, default 1.0
        t_ref of the LFS criterion ω² t_ref² ≤ 2k (s).
    progress : bool or callable, default True
        A tqdm bar (or a line on stderr without tqdm) for sweeps of more than one
        chunk; a callable receives ``(done, total)`` after every chunk.
    out : str or os.PathLike, optional
        Stream the results to this ``.npz`` file (see the module documentation);
        the returned portrait reads it memory-mapped.
    translation : {"free", "locked"}, optional
        Override the file's setting.
    mac_min : float, default 0.8
        MAC threshold of the tracking rule.
    cluster_tol : float, default 1e-9
        Relative ω² gap of equal-frequency clusters.
    chunk : int, optional
        Points per chunk (between progress reports and Ctrl-C checks); by
        default about a second of work. Each worker thread visits one
        contiguous segment of a chunk, and on the structured route starts each
        point's roots from the previous points of its grid line (the same
        answer, faster on fine grids).
    threads : int, optional
        Worker threads (default: one per core, or ``RAYON_NUM_THREADS``).
    solver : {"auto", "dense", "structured"}, default "auto"
        Eigen-solver route of every point: the structured (secular-equation)
        solver from 90 raw elastic coordinates up (``structured.AUTO_THRESHOLD``,
        where it becomes the faster one), the dense one below.
    backend : {"local", "dask"}, default "local"
        ``"dask"`` computes the grid in chunks on a Dask cluster
        (:mod:`flexcraft.distributed`; ``out="p.zarr"`` writes a resumable Zarr
        store there). ``threads`` is then per task (default 1).
    client : distributed.Client, optional
        The Dask client (default: the current one).
    chunks : int, sequence or mapping, optional
        Dask chunks of the grid: points per chunk, one size per grid axis (-1
        for the whole axis) or ``{axis: size}`` (see :mod:`flexcraft.distributed`).
    refine : str or sequence of str, optional
        Locate beyond the grid, with new solves only where they matter:
        ``"lfs"`` (the LFS boundary, in the cells it crosses), ``"significance"``
        and ``"dominant"`` (the boundaries of every mode whose significance or
        dominance changes on the grid), ``"minima"`` (the minima of α_c,
        :meth:`Portrait.minima`), ``"modes"`` (where modes cross or veer,
        :meth:`Portrait.approaches`). The results are in ``Portrait.refined`` and
        returned by :meth:`Portrait.boundary` and the figures. Three-axis
        portraits refine every axis.
    tol : float, default 1e-9
        Accuracy of the refined boundaries, a fraction of each parameter's range.

    Returns
    -------
    Portrait

    Raises
    ------
    ModelError
        A bad path (with a did-you-mean), value or option; a grid point whose
        values the spacecraft rejects (the message names the point).
    SolverError
        A numerical failure at a grid point.

    Examples
    --------
    >>> import numpy as np, flexcraft
    >>> sc = flexcraft.examples.load("geo_comsat")
    >>> wings = "solar_panel[0].drive_angle_deg|-solar_panel[1].drive_angle_deg"
    >>> p = portrait(sc, {wings: np.linspace(0, 180, 19)}, axis="z", order="tracked", progress=False)
    >>> [round(m.coords[wings]) for m in p.minima() if m.uncontrollable and m.mode == 1]
    [90]
    """
    sc = _inputs.spacecraft(sc)
    paths_, columns, points = _sweeps(sc, sweeps)
    _inputs.axis_index(axis)
    wanted = _refinements(refine, points)
    if order not in ("frequency", "tracked"):
        raise ModelError("order", f"must be 'frequency' or 'tracked', got {order!r}")
    dims = ("point",) if points else tuple(paths_)
    t_axis = None
    if order == "tracked":
        if points:
            t_axis, track_dim = 0, "point"
        else:
            track_dim = paths_[-1] if track is None else str(track).strip()
            if track_dim not in paths_:
                raise ModelError("track", f"must be one of the swept paths {paths_}, got {track!r}")
            t_axis = paths_.index(track_dim)
    elif track is not None:
        raise ModelError("track", "only used with order='tracked'")
    f = float(_inputs.finite_array(f, "f", ndim=0))
    reference_time = _inputs.number(reference_time, "reference_time", "> 0")
    mac_min = _inputs.fraction(mac_min, "mac_min")
    cluster_tol = _inputs.fraction(cluster_tol, "cluster_tol", below_one=True)
    solver, threads = _inputs.solver(solver), _inputs.threads(threads)
    shape = (len(columns[0]),) if points else tuple(len(c) for c in columns)
    total = int(np.prod(shape))
    # -- backend hook: the Dask backend lives in flexcraft.distributed ------------------
    if backend != "local" or client is not None or chunks is not None:
        from . import distributed

        return _refined(distributed.run(sc, paths_, columns, points=points, t_axis=t_axis, order=order, axis=axis,
                                        f=f, reference_time=reference_time, translation=translation,
                                        mac_min=mac_min, cluster_tol=cluster_tol, solver=solver, threads=threads,
                                        progress=progress, out=out, backend=backend, client=client,
                                        chunks=chunks), wanted, tol)
    # -- end of the backend hook ---------------------------------------------------------
    if chunk is None:
        # About a second per chunk (progress, Ctrl-C): the dense route costs
        # ~n³, the structured one ~n^1.4 per point and continues each worker's
        # grid line across chunks, but restarts the others' at every chunk.
        n = sc.n_elastic
        structured = solver == "structured" or (solver == "auto" and n >= _core.STRUCTURED_FROM)
        chunk = int(np.clip(4e6 / (n**1.5 + 1) if structured else 2e6 / (n**2 + 1), 32, 4096))
    chunk = _inputs.whole(chunk, "chunk", 1, 2**31)
    key = run_key(sc, paths_, columns, points=points, t_axis=t_axis, order=order, axis=axis, f=f,
                  reference_time=reference_time, translation=translation, mac_min=mac_min, cluster_tol=cluster_tol,
                  solver=solver)
    store = Store(out, shape, key, line=1 if t_axis is None else shape[t_axis])
    start = store.open()
    bar = Progress(progress, total, desc="portrait", unit="points", long=total > chunk)
    try:
        if start:
            bar.advance(start)

        def done(first: int, count: int) -> None:
            store.mark(first + count)
            bar.advance(count)

        _solve(sc, paths_, columns, points=points, axis=axis, f=f, reference_time=reference_time,
               track=t_axis, translation=translation, store=store, done=done, chunk=chunk, threads=threads,
               mac_min=mac_min, cluster_tol=cluster_tol, solver=solver, start=start)
        store.add_margins(reference_time)
        coords = {p: np.asarray(c) for p, c in zip(paths_, columns)}
        result = Portrait(
            dims=dims, coords=coords, axis=axis, f=f, reference_time=reference_time, order=order,
            track=None if t_axis is None else dims[t_axis], name=sc.name, spacecraft=sc,
            translation=_inputs.translation(translation, sc.translation), **store.arrays(axis),
        )
        if out is not None:
            store.finish(result)
            result = load_portrait(out, mmap=True)
    except BaseException:
        store.abort()
        raise
    finally:
        bar.close()
    return _refined(result, wanted, tol)


_REFINEMENTS = ("lfs", "significance", "dominant", "minima", "modes")


def _refinements(refine: Any, points: bool) -> tuple[str, ...]:
    """The checked ``refine=`` argument of :func:`portrait`, as a tuple."""
    if refine is None:
        return ()
    wanted = (refine,) if isinstance(refine, str) else tuple(refine)
    for r in wanted:
        if r not in _REFINEMENTS:
            raise ModelError("refine", f"must be one or more of {', '.join(_REFINEMENTS)}, got {r!r}")
    if points and set(wanted) - {"minima"}:
        raise ModelError("refine", "boundaries are traced over a product grid; this sweep is a list of points")
    return wanted


def _refined(p: Portrait, wanted: tuple[str, ...], tol: float) -> Portrait:
    """``p`` with the refinements ``wanted`` located into ``p.refined``."""
    for control_axis in ([None] if p.axis is not None else list("xyz")):
        sel = (...,) if control_axis is None else (..., "xyz".index(control_axis))
        for what in wanted:
            if what == "modes":
                if control_axis in (None, "x"):  # the frequencies are the same for every axis
                    p.refined[("approaches",)] = p.approaches()
                continue
            if what == "minima":
                found = p.minima("alpha_c", control_axis=control_axis)
                p.refined[("minima", "alpha_c", control_axis)] = found
                continue
            if what == "lfs":
                modes: list[int | None] = [None]
            else:
                values = np.asarray(p.significance_margin)[sel] if what == "significance" else None
                modes = [m for m in range(p.n_modes) if _changes_sign(
                    values[..., m] if values is not None else _portrait_refine.dominance(p, sel, m))]
            for m in modes:
                key = ("boundary", what, m, control_axis, tol)
                p.refined[key] = p.boundary(what, mode=m, control_axis=control_axis, tol=tol)
    return p


def _changes_sign(values: np.ndarray) -> bool:
    positive = np.asarray(values) >= 0
    return bool(positive.any() and not positive.all())


def load_portrait(path: str | os.PathLike[str], *, mmap: bool = False) -> Portrait:
    """Read a stored portrait: an ``.npz`` file written by :meth:`Portrait.save`
    or ``portrait(out="p.npz")``, or a Zarr store written by
    ``portrait(..., backend="dask", out="p.zarr")``.

    Parameters
    ----------
    path : str or os.PathLike
    mmap : bool, default False
        Read the arrays on demand instead of whole (for grids larger than
        memory): memory-mapped ``.npz`` members, dask arrays over a Zarr store.

    Returns
    -------
    Portrait

    Raises
    ------
    FileNotFoundError
        When nothing is at ``path``.
    ModelError
        When ``path`` is neither a flexcraft ``.npz`` portrait nor a finished
        flexcraft Zarr store (or the store needs the ``distributed`` extra).
    """
    path = os.fspath(path)
    if os.path.isdir(path):
        if not any(os.path.exists(os.path.join(path, m)) for m in ("zarr.json", ".zgroup")):
            raise ModelError(path, "is a folder but not a Zarr store: expected a portrait .npz file or a "
                                   "portrait(..., backend='dask', out='p.zarr') store")
        try:
            from . import distributed
        except ImportError as exc:  # pragma: no cover - the test extra has them
            raise ModelError(path, f"reading a Zarr portrait needs the distributed extra "
                                   f"(pip install 'flexcraft[distributed]'): {exc}") from None
        return distributed.load_zarr(path, lazy=mmap)
    if not os.path.exists(path):
        raise FileNotFoundError(2, "No such file or directory", path)
    if not zipfile.is_zipfile(path):
        raise ModelError(path, "not a flexcraft portrait: expected an .npz file written by Portrait.save or "
                               "portrait(out=...), or a Zarr store folder")
    with zipfile.ZipFile(path) as z:
        members = {os.path.splitext(i.filename)[0]: i for i in z.infolist()}
        if "meta" not in members:
            raise ModelError(path, "not a flexcraft portrait (no meta)")
        meta = json.loads(str(np.load(z.open(members["meta"]), allow_pickle=False)))

        def read(name: str) -> np.ndarray:
            info = members[name]
            if mmap and info.compress_type == zipfile.ZIP_STORED:
                return mmap_member(path, z, info)
            return np.load(z.open(info), allow_pickle=False)

        arrays = {name: read(name) if name in members else None for name in _ARRAYS}
        coords = {p: read(f"coord_{i}") for i, p in enumerate(meta.get("paths", []))}
    return Portrait._stored(path, meta, coords, arrays)
