"""Portraits on a Dask cluster: the grid split into blocks, each computed on a
``dask.distributed`` worker by the same Rust engine, through the same per-chunk
function, as the local backend (``portrait(..., backend="dask")``).

A *block* is a hyper-rectangle of the product grid (a range of a list of
points). The engine computes every grid point on its own from the base
description, so a block gives bit for bit the values the local backend gives at
those points; with ``order="tracked"`` a block spans the whole tracked axis, so
every tracking line is followed exactly as locally.

The spacecraft, the swept values and the options travel once per worker
(``client.scatter(..., broadcast=True)``); a task carries only its block index.
Three ways to get the results:

- gathered into numpy: ``portrait(..., backend="dask")`` returns a
  :class:`~flexcraft.Portrait` as the local backend does (with ``out="p.npz"``
  the blocks stream into the same memory-mapped ``.npz`` store);
- written straight to Zarr by the workers: ``out="p.zarr"``, for grids larger
  than memory. The run is resumable: a block is marked done only once all its
  arrays are written, and a run with the same inputs and ``out`` computes only
  the blocks not yet done. The Zarr store is an xarray dataset
  (:func:`open_dataset`); the returned portrait holds lazy dask arrays over it;
- lazily, as a dask-backed ``xarray.Dataset``: :func:`dataset` builds the task
  graph and computes nothing until asked.

Dask, distributed, xarray and zarr are optional: ``pip install
flexcraft[distributed]``. Workers writing to Zarr need a filesystem that the
client and all workers share.
"""

from __future__ import annotations

import contextlib
import gc
import json
import math
import os
import sys
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import _inputs
from ._portrait_io import ARRAYS, MARGINS, Store
from ._run_key import run_key
from .errors import FlexcraftError, ModelError
from ._progress import Progress
from .portrait import Portrait, _solve, _sweeps, load_portrait
from .spacecraft import Spacecraft

__all__ = ["client_for", "dataset", "load_zarr", "open_dataset"]

_AXES = ("x", "y", "z")
_DONE = "flexcraft_progress/done"  # a subgroup: invisible to xarray
_BLOCK_BYTES = 64 * 2**20  # results of one block, at most (default chunks)


def _require() -> Any:
    try:
        import distributed
    except ImportError as exc:
        raise ImportError("the Dask backend needs the distributed extra: pip install 'flexcraft[distributed]'") from exc
    return distributed


@dataclass(frozen=True, eq=False)
class _Job:
    """Everything a worker needs, shipped once per worker."""

    sc: Spacecraft
    paths: list[str]
    columns: list[np.ndarray]
    points: bool
    t_axis: int | None
    order: str
    axis: str | None
    f: float
    reference_time: float
    translation: str | None
    mac_min: float
    cluster_tol: float
    solver: str
    threads: int
    block: tuple[int, ...]
    out: str | None = None

    @property
    def shape(self) -> tuple[int, ...]:
        return (len(self.columns[0]),) if self.points else tuple(len(c) for c in self.columns)

    @property
    def dims(self) -> tuple[str, ...]:
        return ("point",) if self.points else tuple(self.paths)

    @property
    def n_blocks(self) -> tuple[int, ...]:
        return tuple(-(-n // b) for n, b in zip(self.shape, self.block))

    def blocks(self) -> list[tuple[int, ...]]:
        return list(np.ndindex(*self.n_blocks))

    def slices(self, b: tuple[int, ...]) -> tuple[slice, ...]:
        return tuple(slice(i * s, min((i + 1) * s, n)) for i, s, n in zip(b, self.block, self.shape))

    def solve(self, columns: list[np.ndarray], *, points: bool, track: int | None) -> dict[str, np.ndarray]:
        """The local backend's chunk function on the given value lists, as one engine chunk."""
        n = len(columns[0]) if points else math.prod(len(c) for c in columns)
        return _solve(self.sc, self.paths, columns, points=points, axis=self.axis, f=self.f,
                      reference_time=self.reference_time, track=track, translation=self.translation,
                      chunk=max(n, 1), threads=self.threads, mac_min=self.mac_min,
                      cluster_tol=self.cluster_tol, solver=self.solver)

    def key(self) -> str:
        """A digest of every input that determines the values (not the block shape)."""
        return run_key(self.sc, self.paths, self.columns, points=self.points, t_axis=self.t_axis, order=self.order,
                       axis=self.axis, f=self.f, reference_time=self.reference_time, translation=self.translation,
                       mac_min=self.mac_min, cluster_tol=self.cluster_tol, solver=self.solver)

    def portrait(self, arrays: Mapping[str, Any]) -> Portrait:
        """A :class:`Portrait` of these inputs holding ``arrays``."""
        dims = self.dims
        return Portrait(
            dims=dims, coords={p: np.asarray(c) for p, c in zip(self.paths, self.columns)}, axis=self.axis,
            f=self.f, reference_time=self.reference_time, order=self.order,
            track=None if self.t_axis is None else dims[self.t_axis], name=self.sc.name, spacecraft=self.sc,
            translation=_inputs.translation(self.translation, self.sc.translation),
            **{name: arrays.get(name) for name in ARRAYS},
        )


# -- one block, on a worker -------------------------------------------------------------


def _relocate(err: FlexcraftError, job: _Job, b: tuple[int, ...]) -> FlexcraftError:
    """The same error, its grid point numbered in the whole grid rather than the block."""
    if err.grid_index is not None:
        shape = tuple(s.stop - s.start for s in job.slices(b))
        local = np.array(np.unravel_index(err.grid_index, shape))
        starts = np.array([s.start for s in job.slices(b)])
        err._at_point(int(np.ravel_multi_index(tuple(local + starts), job.shape)), err.point or {})
    return err


def _raw_block(job: _Job, b: tuple[int, ...]) -> dict[str, np.ndarray]:
    """The engine's results for block ``b``: per point in visiting order, ``index`` the
    flat row-major index in the whole grid."""
    sl = job.slices(b)
    columns = [c[sl[0]] for c in job.columns] if job.points else [c[s] for c, s in zip(job.columns, sl)]
    try:
        raw = job.solve(columns, points=job.points, track=job.t_axis)
    except FlexcraftError as err:
        raise _relocate(err, job, b) from None
    shape = tuple(s.stop - s.start for s in sl)
    local = np.unravel_index(raw["index"], shape)
    raw["index"] = np.ravel_multi_index(tuple(i + s.start for i, s in zip(local, sl)), job.shape)
    raw.setdefault("mac", None)  # as the engine hands it to the local backend's store
    return raw


def _block_arrays(job: _Job, b: tuple[int, ...]) -> dict[str, np.ndarray]:
    """Block ``b`` as portrait arrays: block shape + per-point shape, single axes squeezed."""
    raw = _raw_block(job, b)
    sl = job.slices(b)
    store = Store(None, tuple(s.stop - s.start for s in sl))
    idx = np.unravel_index(raw["index"], job.shape)
    local = np.ravel_multi_index(tuple(i - s.start for i, s in zip(idx, sl)), store.shape)
    store.write({**raw, "index": local})
    store.add_margins(job.reference_time)
    return {k: v for k, v in store.arrays(job.axis).items() if v is not None}


def _zarr_block(job: _Job, b: tuple[int, ...]) -> int:
    """Compute block ``b`` and write it into the Zarr store, then mark it done."""
    import zarr

    arrays = _block_arrays(job, b)
    sl = job.slices(b)
    for name, arr in arrays.items():
        zarr.open_array(store=job.out, path=name, mode="r+")[sl] = arr
    zarr.open_array(store=job.out, path=_DONE, mode="r+")[b] = True
    return int(arrays["omega"][..., 0].size)


# -- planning ---------------------------------------------------------------------------


def _point_bytes(n_modes: int, n_axes: int, tracked: bool) -> int:
    """Result bytes per grid point (omega, k, alpha_c, lfs, dominant, mac, index, the margins)."""
    return 8 * n_modes * (1 + 5 * n_axes + tracked) + n_modes * n_axes + 16 * n_axes + 8


def _block_shape(chunks: Any, shape: tuple[int, ...], dims: tuple[str, ...], t_axis: int | None,
                 default_points: int) -> tuple[int, ...]:
    """The block shape from ``chunks``: points per block (int), one size per axis
    (sequence, -1 or None for the whole axis) or ``{dim: size}``; None for the default."""
    if chunks is None or (isinstance(chunks, (int, np.integer)) and not isinstance(chunks, bool)):
        target = default_points if chunks is None else int(chunks)
        if target < 1:
            raise ModelError("chunks", f"must be >= 1 points per chunk, got {chunks}")
        block = list(shape)
        room = target if t_axis is None else max(1, target // shape[t_axis])
        for d in reversed(range(len(shape))):
            if d == t_axis:
                continue
            block[d] = min(shape[d], room)
            room = max(1, room // block[d])
        return tuple(block)
    if isinstance(chunks, Mapping):
        unknown = [k for k in chunks if k not in dims]
        if unknown:
            raise ModelError("chunks", f"{unknown[0]!r} is not a grid axis; the axes are {list(dims)}")
        sizes = [chunks.get(d) for d in dims]
    elif isinstance(chunks, Sequence) and not isinstance(chunks, str):
        sizes = list(chunks)
        if len(sizes) != len(shape):
            raise ModelError("chunks", f"give one size per grid axis {list(dims)}, got {len(sizes)}")
    else:
        raise ModelError("chunks", f"give points per chunk (int), one size per axis or {{axis: size}}, got {chunks!r}")
    block = []
    for d, (s, n) in enumerate(zip(sizes, shape)):
        if s is None or (isinstance(s, (int, np.integer)) and s == -1):
            block.append(n)
        elif isinstance(s, (int, np.integer)) and not isinstance(s, bool) and s >= 1:
            block.append(min(int(s), n))
        else:
            raise ModelError(f"chunks[{dims[d]!r}]", f"must be an int >= 1, or -1 for the whole axis, got {s!r}")
    if t_axis is not None and block[t_axis] != shape[t_axis]:
        raise ModelError(f"chunks[{dims[t_axis]!r}]", f"modes are tracked along this axis: a chunk must hold its "
                         f"whole length {shape[t_axis]}; give -1 for it")
    return tuple(block)


def _plan(sc: Spacecraft, paths_: list[str], columns: list[np.ndarray], *, points: bool, t_axis: int | None,
          order: str, axis: str | None, f: float, reference_time: float, translation: str | None,
          mac_min: float, cluster_tol: float, solver: str, threads: int | None, chunks: Any,
          n_threads: int, out: str | None) -> tuple[_Job, int]:
    """The job and the number of modes, found (and every option checked) at the first grid point."""
    threads = 1 if threads is None else threads
    job = _Job(sc, list(paths_), [np.asarray(c, dtype=float) for c in columns], points, t_axis, order, axis,
               float(f), float(reference_time), translation, float(mac_min), float(cluster_tol), solver,
               threads, (1,) * len(columns), out)
    probe = job.solve([c[:1] for c in job.columns], points=True, track=None)
    n_modes = int(probe["omega"].shape[1])
    total = math.prod(job.shape)
    per_point = _point_bytes(n_modes, 1 if axis else 3, t_axis is not None)
    default = int(np.clip(-(-total // (8 * max(n_threads, 1))), 256, max(_BLOCK_BYTES // per_point, 1)))
    block = _block_shape(chunks, job.shape, job.dims, t_axis, default)
    return _Job(**{**job.__dict__, "block": block}), n_modes


# -- Zarr -------------------------------------------------------------------------------


def _variables(job: _Job, n_modes: int) -> dict[str, tuple[list[str], tuple[int, ...], Any]]:
    """Name → (dims, shape, dtype) of the Zarr arrays, as :meth:`Portrait.to_xarray` names them."""
    grid, shape = list(job.dims), job.shape
    modes, per = [*grid, "mode"], ([] if job.axis else ["axis"])
    out = {
        "omega": (modes, (*shape, n_modes), np.float64),
        "k": ([*modes, *per], (*shape, n_modes, *([3] * len(per))), np.float64),
        "alpha_c": ([*modes, *per], (*shape, n_modes, *([3] * len(per))), np.float64),
        "lfs": ([*modes, *per], (*shape, n_modes, *([3] * len(per))), np.bool_),
        "dominant": ([*grid, *per], (*shape, *([3] * len(per))), np.int64),
        **{name: ([*modes, *per], (*shape, n_modes, *([3] * len(per))), np.float64) for name in MARGINS[:-1]},
        "lfs_margin": ([*grid, *per], (*shape, *([3] * len(per))), np.float64),
    }
    if job.t_axis is not None:
        out["mac"] = (modes, (*shape, n_modes), np.float64)
    return out


def _zarr_create(job: _Job, n_modes: int) -> None:
    import dask.array as da
    import xarray as xr
    import zarr

    data = {}
    for name, (dims, shape, dtype) in _variables(job, n_modes).items():
        chunks = job.block + shape[len(job.block):]
        data[name] = (dims, da.zeros(shape, chunks=chunks, dtype=dtype))
    if job.points:
        coords: dict[str, Any] = {p: ("point", c) for p, c in zip(job.paths, job.columns)}
    else:
        coords = dict(zip(job.paths, job.columns))
    coords["mode"] = np.arange(n_modes)  # the axis labels are set on reading: zarr has no stable string type
    meta = job.portrait({})._meta()
    attrs = {"flexcraft": json.dumps(meta), "flexcraft_key": job.key(), "flexcraft_block": list(job.block)}
    xr.Dataset(data, coords=coords, attrs=attrs).to_zarr(job.out, compute=False, consolidated=False, mode="w-")
    group = zarr.open_group(job.out, mode="r+")
    group.create_array(_DONE, shape=job.n_blocks, chunks=(1,) * len(job.block), dtype=bool, fill_value=False)


def _zarr_resume(job: _Job, chunks: Any, n_modes: int) -> tuple[_Job, np.ndarray]:
    """Open (or create) the store at ``job.out``; the job with the store's block shape and
    the done marker of every block."""
    import zarr

    assert job.out is not None
    if not os.path.exists(job.out):
        if not os.path.isdir(os.path.dirname(os.path.abspath(job.out))):
            raise FileNotFoundError(2, "No such directory", os.path.dirname(os.path.abspath(job.out)))
        _zarr_create(job, n_modes)
        return job, np.zeros(job.n_blocks, dtype=bool)
    try:
        attrs = dict(zarr.open_group(job.out, mode="r").attrs)
    except (OSError, ValueError) as exc:
        raise ModelError(job.out, f"exists and is not a flexcraft Zarr portrait ({exc}); remove it or choose "
                                  "another path") from None
    if "flexcraft_key" not in attrs:
        raise ModelError(job.out, "exists and is not a flexcraft Zarr portrait; remove it or choose another path")
    if attrs["flexcraft_key"] != job.key():
        raise ModelError(job.out, "holds a portrait of another spacecraft, grid or options: remove it to start "
                                  "afresh, or choose another path")
    block = tuple(attrs["flexcraft_block"])
    if chunks is not None and block != job.block:
        raise ModelError("chunks", f"{job.out} was started with chunks {block}, not {job.block}: resume with "
                                   "chunks=None (or the same chunks)")
    job = _Job(**{**job.__dict__, "block": block})
    return job, np.asarray(zarr.open_array(store=job.out, path=_DONE, mode="r")[...], dtype=bool)


def open_dataset(path: str | os.PathLike[str]) -> Any:
    """A Zarr portrait as a lazy, dask-backed ``xarray.Dataset``.

    Parameters
    ----------
    path : str or os.PathLike
        A store written by ``portrait(..., backend="dask", out="p.zarr")``.

    Returns
    -------
    xarray.Dataset
        Variables ``omega`` (rad/s), ``k`` (dimensionless), ``alpha_c`` (rad),
        ``lfs``, ``dominant`` (and ``mac`` when tracked) over the grid dims,
        ``mode`` (and ``axis``); attribute ``flexcraft`` holds the portrait's
        metadata as JSON.

    Raises
    ------
    ModelError
        When the store is not a flexcraft portrait, or the run that writes it
        has not finished (run the same ``portrait`` call again to resume it).
    """
    import xarray as xr
    import zarr

    path = os.fspath(path)
    attrs = dict(zarr.open_group(path, mode="r").attrs)
    if "flexcraft_key" not in attrs:
        raise ModelError(path, "not a flexcraft Zarr portrait")
    done = np.asarray(zarr.open_array(store=path, path=_DONE, mode="r")[...])
    if not done.all():
        raise ModelError(path, f"unfinished: {int(done.sum())} of {done.size} chunks written; run the same "
                               "portrait(..., out=path) call again to resume it")
    ds = xr.open_zarr(path, consolidated=False)
    return ds.assign_coords(axis=list(_AXES)) if "axis" in ds.dims else ds


def load_zarr(path: str | os.PathLike[str], *, lazy: bool = True) -> Portrait:
    """A Zarr portrait as a :class:`~flexcraft.Portrait`.

    Parameters
    ----------
    path : str or os.PathLike
        A finished store (see :func:`open_dataset`).
    lazy : bool, default True
        Hold dask arrays over the store (read on demand, for grids larger than
        memory) instead of numpy arrays read whole.

    Returns
    -------
    Portrait

    Raises
    ------
    ModelError
        As :func:`open_dataset`.
    """
    ds = open_dataset(path)
    meta = json.loads(ds.attrs["flexcraft"])
    arrays = {name: (ds[name].data if lazy else ds[name].values) if name in ds else None for name in ARRAYS}
    coords = {p: np.asarray(ds[p].values) for p in meta["paths"]}
    return Portrait._stored(os.fspath(path), meta, coords, arrays)


# -- running ----------------------------------------------------------------------------


def _client(client: Any) -> Any:
    distributed = _require()
    if client is not None:
        return client
    try:
        return distributed.get_client()
    except ValueError:
        raise ModelError("client", "no Dask client is running: pass client=distributed.Client(address), or start "
                                   "one first (flexcraft.distributed.client_for(workers=2))") from None


def _total_threads(client: Any) -> int:
    return sum(w.get("nthreads", 1) for w in client.scheduler_info(n_workers=-1)["workers"].values()) or 1


def run(sc: Spacecraft, paths_: list[str], columns: list[np.ndarray], *, points: bool, t_axis: int | None,
        order: str, axis: str | None, f: float, reference_time: float, translation: str | None, mac_min: float,
        cluster_tol: float, solver: str, threads: int | None, progress: Any, out: Any, backend: str,
        client: Any, chunks: Any) -> Portrait:
    """The Dask backend of :func:`flexcraft.portrait` (validated arguments, see there)."""
    if backend != "dask":
        if backend == "local":
            raise ModelError("backend", "client= and chunks= are used by backend='dask' only")
        raise ModelError("backend", f"must be 'local' or 'dask', got {backend!r}")
    client = _client(client)
    out = None if out is None else os.fspath(out)
    zarr_out = out if out is not None and out.rstrip("/").endswith(".zarr") else None
    job, n_modes = _plan(sc, paths_, columns, points=points, t_axis=t_axis, order=order, axis=axis, f=f,
                         reference_time=reference_time, translation=translation, mac_min=mac_min,
                         cluster_tol=cluster_tol, solver=solver, threads=threads, chunks=chunks,
                         n_threads=_total_threads(client), out=zarr_out)
    if zarr_out is not None:
        job, done = _zarr_resume(job, chunks, n_modes)
        _gather(client, job, _zarr_block, [b for b in job.blocks() if not done[b]], progress,
                lambda b, n: None, int(sum(_size(job, b) for b in job.blocks() if done[b])))
        return load_zarr(zarr_out)
    store = Store(out, job.shape, job.key())
    store.open(resume=False)
    try:
        _gather(client, job, _raw_block, job.blocks(), progress, lambda b, raw: store.write(raw), 0)
        store.add_margins(job.reference_time)
        result = job.portrait(store.arrays(axis))
        if out is not None:
            store.finish(result)
            return load_portrait(out, mmap=True)
        return result
    except BaseException:
        store.abort()
        raise


def _failing_point(err: FlexcraftError) -> int:
    """The whole-grid point an engine error names (the largest index if none)."""
    return sys.maxsize if err.grid_index is None else err.grid_index


def _start(job: _Job, b: tuple[int, ...]) -> int:
    """Flat row-major index of block ``b``'s first point: no point of it comes earlier."""
    return int(np.ravel_multi_index(tuple(s.start for s in job.slices(b)), job.shape))


def _size(job: _Job, b: tuple[int, ...]) -> int:
    return math.prod(s.stop - s.start for s in job.slices(b))


def _gather(client: Any, job: _Job, task: Any, blocks: list[tuple[int, ...]], progress: Any,
            receive: Any, already: int) -> None:
    """Run ``task(job, b)`` for every block on the cluster, handing each result to
    ``receive(b, result)`` as it arrives; cancel the rest on the first failure."""
    distributed = _require()
    total = math.prod(job.shape)
    bar = Progress(progress, total, desc="portrait", unit="points", long=len(blocks) > 1)
    if already:  # a resumed Zarr run starts from the chunks already written
        bar.advance(already)
    shipped = client.scatter(job, broadcast=True, hash=False)
    token = job.key()[:12]
    futures = client.map(task, [shipped] * len(blocks), blocks, pure=False,
                         key=[f"flexcraft-portrait-{token}-{'.'.join(map(str, b))}" for b in blocks])
    by_key = dict(zip((fut.key for fut in futures), blocks))
    # On failure, report the error at the lowest grid point, as the local backend
    # does: blocks that start beyond it are cancelled, the others still run.
    first: tuple[int, FlexcraftError] | None = None
    try:
        for fut in distributed.as_completed(futures):
            b = by_key[fut.key]
            if fut.cancelled():  # started beyond an earlier failure: not needed
                continue
            try:
                result = fut.result()
            except FlexcraftError as err:
                point = _failing_point(err)
                if first is None or point < first[0]:
                    first = (point, err)
                    client.cancel([f for f in futures if not f.done() and _start(job, by_key[f.key]) > point])
                continue
            receive(b, result)  # still valid: a Zarr store keeps it for the resumed run
            bar.advance(_size(job, b))
            fut.release()
        if first is not None:
            raise first[1]
    finally:
        client.cancel([fut for fut in futures if not fut.done()])
        shipped.release()
        bar.close()


def dataset(sc: Any, sweeps: Any, *, axis: str | None = "x", f: float = 1.0, order: str = "tracked",
            track: str | None = None, reference_time: float = 1.0, translation: str | None = None,
            mac_min: float = 0.8, cluster_tol: float = 1e-9, chunks: Any = None, threads: int | None = None,
            solver: str = "auto") -> Any:
    """The portrait as a lazy, dask-backed ``xarray.Dataset``: nothing is computed
    until the dataset (or a part of it) is.

    Parameters
    ----------
    sc, sweeps, axis, f, order, track, reference_time, translation, mac_min, cluster_tol, solver
        As :func:`flexcraft.portrait` (f in rad/s², reference_time in s; mac_min
        and cluster_tol dimensionless).
    chunks : int, sequence or mapping, optional
        Points per block (int), one size per grid axis (sequence; -1 for the
        whole axis) or ``{axis: size}``. Default: about 8 blocks per core of
        this machine, 256 points at least, 64 MiB of results at most. With
        ``order="tracked"`` the tracked axis is whole in every block.
    threads : int, optional
        Engine threads per task (default 1: Dask runs one task per worker thread).

    Returns
    -------
    xarray.Dataset
        As :func:`open_dataset`, with dask arrays chunked by block; the first
        grid point is computed at once, to check the options and count the modes.

    Raises
    ------
    ModelError
        As :func:`flexcraft.portrait`, or for bad ``chunks``.
    """
    import dask
    import dask.array as da
    import xarray as xr

    sc = _inputs.spacecraft(sc)
    paths_, columns, points = _sweeps(sc, sweeps)
    _inputs.axis_index(axis)
    t_axis = _track_axis(paths_, points, order, track)
    f = float(_inputs.finite_array(f, "f", ndim=0))
    job, n_modes = _plan(sc, paths_, columns, points=points, t_axis=t_axis, order=order, axis=axis, f=f,
                         reference_time=reference_time, translation=translation, mac_min=mac_min,
                         cluster_tol=cluster_tol, solver=solver, threads=threads, chunks=chunks,
                         n_threads=os.cpu_count() or 1, out=None)
    shipped = dask.delayed(job, pure=True)
    blocks = {b: dask.delayed(_block_arrays, pure=True)(shipped, b) for b in job.blocks()}
    data = {}
    for name, (dims, shape, dtype) in _variables(job, n_modes).items():
        tail = shape[len(job.block):]

        def piece(b: tuple[int, ...], name: str = name, dtype: Any = dtype, tail: tuple[int, ...] = tail) -> Any:
            block_shape = tuple(s.stop - s.start for s in job.slices(b)) + tail
            return da.from_delayed(blocks[b][name], shape=block_shape, dtype=dtype)

        data[name] = (dims, da.block(_nested((*job.n_blocks, *(1 for _ in tail)), piece, len(job.block))))
    if points:
        coords: dict[str, Any] = {p: ("point", c) for p, c in zip(job.paths, job.columns)}
    else:
        coords = dict(zip(job.paths, job.columns))
    coords["mode"] = np.arange(n_modes)
    if axis is None:
        coords["axis"] = list(_AXES)
    return xr.Dataset(data, coords=coords, attrs={"flexcraft": json.dumps(job.portrait({})._meta())})


def _nested(n_blocks: tuple[int, ...], piece: Any, n_grid: int, prefix: tuple[int, ...] = ()) -> Any:
    """Nested lists of ``piece(b)`` over the block grid (the first ``n_grid`` entries of
    ``n_blocks``; the others are 1, one level per trailing axis), for ``dask.array.block``."""
    d = len(prefix)
    if d == len(n_blocks):
        return piece(prefix[:n_grid])
    return [_nested(n_blocks, piece, n_grid, (*prefix, i)) for i in range(n_blocks[d])]


def _track_axis(paths_: list[str], points: bool, order: str, track: str | None) -> int | None:
    """The tracked grid axis, checked as :func:`flexcraft.portrait` checks it."""
    if order not in ("frequency", "tracked"):
        raise ModelError("order", f"must be 'frequency' or 'tracked', got {order!r}")
    if order == "frequency":
        if track is not None:
            raise ModelError("track", "only used with order='tracked'")
        return None
    if points:
        return 0
    dim = paths_[-1] if track is None else str(track).strip()
    if dim not in paths_:
        raise ModelError("track", f"must be one of the swept paths {paths_}, got {track!r}")
    return paths_.index(dim)


#: Seconds to wait for a scheduler to answer before giving up.
SCHEDULER_TIMEOUT = 10
#: Most worker processes of a local cluster (``client_for(workers=...)``).
MAX_LOCAL_WORKERS = 256


@contextlib.contextmanager
def client_for(*, scheduler: str | None = None, workers: int | None = None) -> Iterator[Any]:
    """A Dask client for the duration of a ``with`` block.

    Parameters
    ----------
    scheduler : str, optional
        Address of a running ``dask scheduler`` (``tcp://host:8786``).
    workers : int, optional
        Otherwise, the number of worker processes of a local cluster started here
        (one thread each); closed at the end of the block.

    Yields
    ------
    distributed.Client

    Raises
    ------
    ModelError
        When both or neither are given, ``workers`` is not an integer from 1
        to ``MAX_LOCAL_WORKERS``, or no scheduler
        answers at ``scheduler`` within ``SCHEDULER_TIMEOUT`` seconds.
    """
    distributed = _require()
    if (scheduler is None) == (workers is None):
        raise ModelError("scheduler", "give a scheduler address or a number of local workers (one of the two)")
    if scheduler is not None:
        try:
            client = distributed.Client(scheduler, timeout=f"{SCHEDULER_TIMEOUT}s")
        except (ValueError, OSError) as err:  # a malformed address; no scheduler there
            failure = str(err)
        else:
            failure = None
        if failure is not None:
            # The half-built Client closes itself when collected; left to a later
            # collection, that can fall inside the next Client's start and
            # deadlock on distributed's loop lock (a test run hung there).
            gc.collect()
            raise ModelError("scheduler", f"cannot connect to {scheduler!r} ({failure}); give the address of a "
                                          "running `dask scheduler`, such as tcp://host:8786")
        with client:
            yield client
        return
    assert workers is not None
    # Each worker is a process of its own: more than a few per core only costs memory.
    workers = _inputs.whole(workers, "workers", 1, MAX_LOCAL_WORKERS)
    with distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        yield client
