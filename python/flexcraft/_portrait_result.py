"""The dynamic portrait's result: :class:`Portrait`, its figures of merit over the
grid, how it is stored and read back (:func:`load_portrait`, for ``.npz`` files
and Zarr stores alike), and its refinement beyond the grid (minima, crossings,
boundaries: :mod:`flexcraft._portrait_refine`)."""

from __future__ import annotations

import json
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import _inputs, _portrait_refine, _portrait_zarr, boundaries
from ._atomic import atomic_path
from ._display import Displayed, Report
from ._portrait_io import ARRAYS, MARGINS, read_npz, write_npz
from ._portrait_refine import Approach, Minimum
from ._sweep import SweepSpec
from .errors import ModelError
from .lfs import margins
from .spacecraft import Spacecraft, loads

__all__ = ["Portrait", "computed", "load_portrait", "load_zarr"]

_FORMAT = "flexcraft-portrait-1"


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
        if self.omega is not None and self.k is not None and any(getattr(self, name) is None for name in MARGINS):
            derived = margins(self.omega, self.k, self.reference_time, per_axis=self.axis is None)
            for name in MARGINS:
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
            raise ModelError(path, f"not a flexcraft portrait (format {meta.get('format')!r}); a margin portrait "
                                   "reads with flexcraft.load_margin_portrait")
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
        arrays = {name: getattr(self, name) for name in ARRAYS if getattr(self, name) is not None}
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
            **{name: (per_axis, np.asarray(getattr(self, name))) for name in MARGINS[:-1]},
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
                   rel_tol: float = 1e-6) -> list[Approach]:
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


def computed(sc: Spacecraft, spec: SweepSpec, arrays: Mapping[str, Any], *, axis: str | None, f: float,
             reference_time: float, translation: str | None) -> Portrait:
    """The portrait of a run over ``spec`` on ``sc`` with the checked options, holding ``arrays``
    (as :meth:`flexcraft._portrait_io.Store.arrays` returns them; a missing name is None)."""
    return Portrait(
        dims=spec.dims, coords=spec.coords, axis=axis, f=f, reference_time=reference_time, order=spec.order,
        track=spec.track_dim, name=sc.name, spacecraft=sc,
        translation=_inputs.translation(translation, sc.translation), **{name: arrays.get(name) for name in ARRAYS},
    )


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
            return load_zarr(path, lazy=mmap)
        except ImportError as exc:  # pragma: no cover - the test extra has them
            raise ModelError(path, f"reading a Zarr portrait needs the distributed extra "
                                   f"(pip install 'flexcraft[distributed]'): {exc}") from None
    meta, arrays, coords = read_npz(path, ARRAYS, mmap=mmap, not_zip="not a flexcraft portrait: expected an .npz "
                                    "file written by Portrait.save or portrait(out=...), or a Zarr store folder")
    if meta is None:
        raise ModelError(path, "not a flexcraft portrait (no meta)")
    return Portrait._stored(path, meta, coords, arrays)



def load_zarr(path: str | os.PathLike[str], *, lazy: bool = True) -> Portrait:
    """A Zarr portrait as a :class:`~flexcraft.Portrait`.

    Parameters
    ----------
    path : str or os.PathLike
        A finished store (see :func:`flexcraft.distributed.open_dataset`).
    lazy : bool, default True
        Hold dask arrays over the store (read on demand, for grids larger than
        memory) instead of numpy arrays read whole.

    Returns
    -------
    Portrait

    Raises
    ------
    ModelError
        As :func:`flexcraft.distributed.open_dataset`.
    """
    ds = _portrait_zarr.open_dataset(path)
    meta = json.loads(ds.attrs["flexcraft"])
    arrays = {name: (ds[name].data if lazy else ds[name].values) if name in ds else None for name in ARRAYS}
    coords = {p: np.asarray(ds[p].values) for p in meta["paths"]}
    return Portrait._stored(os.fspath(path), meta, coords, arrays)
