"""One sweep specification: what a grid over structural parameters is, parsed and
checked once, and taken as it is by every sweeping caller (the portrait and its
Dask backend, the minima refinement, the closed-loop and margin sweeps).

>>> import numpy as np, flexcraft
>>> sc = flexcraft.examples.load("geo_comsat")
>>> s = sweep_spec(sc, {"solar_panel[0].drive_angle_deg|-solar_panel[1].drive_angle_deg": np.linspace(0, 90, 4)})
>>> s.shape, s.order, s.track_dim, s.scales[0]
((4,), 'tracked', 'solar_panel[0].drive_angle_deg|-solar_panel[1].drive_angle_deg', (1.0, -1.0))
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import _inputs, paths
from .errors import ModelError
from .spacecraft import Spacecraft

#: MAC threshold of the tracking rule: shapes at least this similar are followed.
MAC_MIN = 0.8
#: Relative ω² gap below which frequencies form one cluster.
CLUSTER_TOL = 1e-9
ORDERS = ("frequency", "tracked")


@dataclass(frozen=True, eq=False)
class SweepSpec:
    """A checked grid over parameter paths, and the modal options of its solves.

    Attributes
    ----------
    paths : tuple of str
        The canonical label of every sweep, in grid order (linked paths joined
        by ``|``, a negated one written ``-path``: ``"a|-b"``).
    indices : tuple of tuple of int
        Per sweep, the flat parameter indices it sets (``Spacecraft.flatten()``).
    scales : tuple of tuple of float
        Per sweep, +1 or −1 per index (−1 sets the negated value).
    columns : tuple of (n_j,) float64 ndarray
        Values of every sweep: along its grid axis (a product grid, the last
        axis varying fastest), or per point (a list of points, equal lengths).
        Units as in the file.
    points : bool
        Whether the grid is a list of points rather than a product grid.
    track : int or None
        The grid axis along which modes are tracked by MAC (0 for a list of
        points); None for ascending frequency at every point.
    mac_min : float
        MAC threshold of the tracking rule, dimensionless.
    cluster_tol : float
        Relative ω² gap of equal-frequency clusters, dimensionless.
    solver : {"auto", "dense", "structured"}
        Eigen-solver route of every point.
    """

    paths: tuple[str, ...]
    indices: tuple[tuple[int, ...], ...]
    scales: tuple[tuple[float, ...], ...]
    columns: tuple[np.ndarray, ...]
    points: bool
    track: int | None
    mac_min: float = MAC_MIN
    cluster_tol: float = CLUSTER_TOL
    solver: str = "auto"

    @classmethod
    def empty(cls) -> SweepSpec:
        """No sweep: the base spacecraft alone (one point)."""
        return cls((), (), (), (), False, None)

    @property
    def shape(self) -> tuple[int, ...]:
        """The grid shape: ``(n_points,)`` for a list of points, else one length per sweep."""
        if self.points:
            return (len(self.columns[0]),)
        return tuple(len(c) for c in self.columns)

    @property
    def n_points(self) -> int:
        """Number of grid points."""
        return int(np.prod(self.shape))

    @property
    def dims(self) -> tuple[str, ...]:
        """Grid axes: the paths (a product grid) or ``("point",)`` (a list of points)."""
        return ("point",) if self.points else self.paths

    @property
    def coords(self) -> dict[str, np.ndarray]:
        """Values of every path, by path (a new dict of the columns)."""
        return dict(zip(self.paths, self.columns))

    @property
    def order(self) -> str:
        """``"tracked"`` (modes followed by shape along ``track``) or ``"frequency"``."""
        return "frequency" if self.track is None else "tracked"

    @property
    def track_dim(self) -> str | None:
        """The name of the tracked grid axis (``"point"`` for a list of points), or None."""
        return None if self.track is None else self.dims[self.track]

    def block(self, slices: Sequence[slice]) -> SweepSpec:
        """The sub-grid of ``slices`` (one per grid axis; the point range of a list of points)."""
        if self.points:
            return dataclasses.replace(self, columns=tuple(c[slices[0]] for c in self.columns))
        return dataclasses.replace(self, columns=tuple(c[s] for c, s in zip(self.columns, slices)))

    def first(self) -> SweepSpec:
        """The first grid point alone, as a one-point list in frequency order."""
        return dataclasses.replace(self, columns=tuple(c[:1] for c in self.columns), points=True, track=None)


def label(key: Any) -> str:
    """The canonical name of a sweep key: a path, or linked paths joined by ``|``."""
    parts = [key] if isinstance(key, str) else list(key) if isinstance(key, (tuple, list)) else None
    if not parts or not all(isinstance(p, str) for p in parts):
        raise ModelError(None, f"a sweep key is a parameter path or a tuple of paths, got {key!r}")
    return "|".join(q.strip() for p in parts for q in p.split("|"))


def target(sc: Spacecraft, name: str) -> tuple[tuple[int, ...], tuple[float, ...]]:
    """Flat indices and scales (+1, or −1 for a path written ``-path``) of the sweep ``name``."""
    indices: list[int] = []
    scales: list[float] = []
    for part in name.split("|"):
        sign = -1.0 if part.startswith("-") else 1.0
        found = paths.resolve(sc, part[1:] if sign < 0 else part)  # did-you-mean on a bad path
        indices.extend(found)
        scales.extend([sign] * len(found))
    return tuple(indices), tuple(scales)


def describe_sweep(sc: Spacecraft, name: str) -> str:
    """A sweep's label with units: ``paths.describe`` of a path, the unit of the first of linked paths."""
    first = name.split("|")[0].lstrip("-")
    if "|" not in name:
        return paths.describe(sc, name.lstrip("-"))
    return f"{name} ({paths.describe(sc, first).rsplit('(', 1)[-1]}"


def _items(sweeps: Any) -> tuple[list[tuple[Any, Any]], bool]:
    """(key, values) of every sweep and whether the grid is a list of points."""
    if isinstance(sweeps, Mapping):
        return list(sweeps.items()), False
    if isinstance(sweeps, Sequence) and not isinstance(sweeps, str) and sweeps and all(
        isinstance(s, Mapping) for s in sweeps
    ):
        keys = list(sweeps[0])
        for i, s in enumerate(sweeps):
            if [label(k) for k in s] != [label(k) for k in keys]:
                raise ModelError(f"sweeps[{i}]", f"every point must set the same paths {keys}, got {list(s)}")
        return [(k, [s[k] for s in sweeps]) for k in keys], True
    raise ModelError("sweeps", "give a mapping {path: values} (a product grid) or a list of {path: value} points")


def resolved(sc: Spacecraft, names: Iterable[str], columns: Iterable[Any], *, points: bool, track: int | None = None,
             mac_min: float = MAC_MIN, cluster_tol: float = CLUSTER_TOL, solver: str = "auto") -> SweepSpec:
    """The spec of canonical ``names`` and their value ``columns`` (as a stored
    portrait holds them), the paths resolved on ``sc``."""
    names = tuple(names)
    targets = [target(sc, n) for n in names]
    return SweepSpec(names, tuple(t[0] for t in targets), tuple(t[1] for t in targets),
                     tuple(np.asarray(c, dtype=float) for c in columns), points, track, mac_min, cluster_tol, solver)


def sweep_spec(sc: Spacecraft, sweeps: Any, *, order: str = "tracked", track: str | None = None,
               mac_min: float = MAC_MIN, cluster_tol: float = CLUSTER_TOL, solver: str = "auto") -> SweepSpec:
    """Parse and check a grid as :func:`flexcraft.portrait` takes it.

    Parameters
    ----------
    sc : Spacecraft
        The paths are resolved on it.
    sweeps : mapping of str to (n,) array_like, or sequence of mappings
        ``{path: values}`` (a product grid in mapping order, the last path
        fastest) or a list of ``{path: value}`` points; a key ``"a|-b"`` (or
        the tuple ``("a", "-b")``) links paths on one axis.
    order : {"tracked", "frequency"}, default "tracked"
    track : str, optional
        The swept path modes are tracked along (default the last; the list
        order for a list of points). Only with ``order="tracked"``.
    mac_min : float, default MAC_MIN
        In [0, 1].
    cluster_tol : float, default CLUSTER_TOL
        In [0, 1).
    solver : {"auto", "dense", "structured"}, default "auto"

    Returns
    -------
    SweepSpec

    Raises
    ------
    ModelError
        A bad path (with a did-you-mean), key, value list or option.
    """
    items, points = _items(sweeps)
    if not items:
        raise ModelError("sweeps", "give at least one parameter path to sweep")
    names: list[str] = []
    targets: list[tuple[tuple[int, ...], tuple[float, ...]]] = []
    columns: list[np.ndarray] = []
    for key, values in items:
        name = label(key)
        targets.append(target(sc, name))  # the paths checked before the values, with a did-you-mean
        arr = _inputs.finite_array(values, name, ndim=1)
        if arr.size == 0:
            raise ModelError(name, "needs at least one value")
        if name in names:
            raise ModelError(name, "is swept twice")
        names.append(name)
        columns.append(arr)
    if order not in ORDERS:
        raise ModelError("order", f"must be 'frequency' or 'tracked', got {order!r}")
    t_axis = None
    if order == "tracked":
        dim = names[-1] if track is None else str(track).strip()
        if not points and dim not in names:
            raise ModelError("track", f"must be one of the swept paths {names}, got {track!r}")
        t_axis = 0 if points else names.index(dim)
    elif track is not None:
        raise ModelError("track", "only used with order='tracked'")
    return SweepSpec(tuple(names), tuple(t[0] for t in targets), tuple(t[1] for t in targets), tuple(columns),
                     points, t_axis, _inputs.fraction(mac_min, "mac_min"),
                     _inputs.fraction(cluster_tol, "cluster_tol", below_one=True), _inputs.solver(solver))
