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
import dataclasses
import gc
import json
import os
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import _inputs
from ._blocks import Blocks, block_shape, client_of, default_points, gather, relocate, require, total_threads
from ._portrait_io import MARGINS, Store
from ._portrait_result import Portrait, computed, load_portrait, load_zarr
from ._portrait_solve import solve
from ._portrait_zarr import AXES, DONE, open_dataset
from ._run_key import run_key
from ._sweep import CLUSTER_TOL, MAC_MIN, SweepSpec, sweep_spec
from .errors import FlexcraftError, ModelError
from .spacecraft import Spacecraft

__all__ = ["client_for", "dataset", "load_zarr", "open_dataset"]

@dataclass(frozen=True, eq=False)
class _Job(Blocks):
    """Everything a worker needs, shipped once per worker."""

    sc: Spacecraft
    spec: SweepSpec
    axis: str | None
    f: float
    reference_time: float
    translation: str | None
    threads: int
    block: tuple[int, ...]
    out: str | None = None

    @property
    def shape(self) -> tuple[int, ...]:
        return self.spec.shape

    def solve(self, spec: SweepSpec) -> dict[str, np.ndarray]:
        """The local backend's chunk function on the grid of ``spec``, as one engine chunk."""
        return solve(self.sc, spec, axis=self.axis, f=self.f, reference_time=self.reference_time,
                     translation=self.translation, chunk=max(spec.n_points, 1), threads=self.threads)

    def key(self) -> str:
        """A digest of every input that determines the values (not the block shape)."""
        return run_key(self.sc, self.spec, axis=self.axis, f=self.f, reference_time=self.reference_time,
                       translation=self.translation)

    def portrait(self, arrays: Mapping[str, Any]) -> Portrait:
        """A :class:`Portrait` of these inputs holding ``arrays``."""
        return computed(self.sc, self.spec, arrays, axis=self.axis, f=self.f, reference_time=self.reference_time,
                        translation=self.translation)


# -- one block, on a worker -------------------------------------------------------------


def _raw_block(job: _Job, b: tuple[int, ...]) -> dict[str, np.ndarray]:
    """The engine's results for block ``b``: per point in visiting order, ``index`` the
    flat row-major index in the whole grid."""
    sl = job.slices(b)
    try:
        raw = job.solve(job.spec.block(sl))
    except FlexcraftError as err:
        raise relocate(err, job, b) from None
    raw["index"] = job.block_index(b, raw["index"])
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
    return {k: v for k, v in store.arrays(job.axis).items() if v is not None}


def _zarr_block(job: _Job, b: tuple[int, ...]) -> int:
    """Compute block ``b`` and write it into the Zarr store, then mark it done."""
    import zarr

    arrays = _block_arrays(job, b)
    sl = job.slices(b)
    for name, arr in arrays.items():
        zarr.open_array(store=job.out, path=name, mode="r+")[sl] = arr
    zarr.open_array(store=job.out, path=DONE, mode="r+")[b] = True
    return int(arrays["omega"][..., 0].size)


# -- planning ---------------------------------------------------------------------------


def _point_bytes(n_modes: int, n_axes: int, tracked: bool) -> int:
    """Result bytes per grid point (omega, k, alpha_c, lfs, dominant, mac, index, the margins)."""
    return 8 * n_modes * (1 + 5 * n_axes + tracked) + n_modes * n_axes + 16 * n_axes + 8


def _plan(sc: Spacecraft, spec: SweepSpec, *, axis: str | None, f: float, reference_time: float,
          translation: str | None, threads: int | None, chunks: Any, n_threads: int,
          out: str | None) -> tuple[_Job, int]:
    """The job and the number of modes, found (and every option checked) at the first grid point."""
    job = _Job(sc, spec, axis, float(f), float(reference_time), translation, 1 if threads is None else threads,
               (1,) * len(spec.shape), out)
    n_modes = int(job.solve(spec.first())["omega"].shape[1])
    per_point = _point_bytes(n_modes, 1 if axis else 3, spec.track is not None)
    block = block_shape(chunks, spec.shape, spec.dims, spec.track, default_points(spec.n_points, n_threads, per_point))
    return dataclasses.replace(job, block=block), n_modes


# -- Zarr -------------------------------------------------------------------------------


def _variables(job: _Job, n_modes: int) -> dict[str, tuple[list[str], tuple[int, ...], Any]]:
    """Name → (dims, shape, dtype) of the Zarr arrays, as :meth:`Portrait.to_xarray` names them."""
    grid, shape = list(job.spec.dims), job.shape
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
    if job.spec.track is not None:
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
    coords = _coords(job.spec)
    coords["mode"] = np.arange(n_modes)  # the axis labels are set on reading: zarr has no stable string type
    meta = job.portrait({})._meta()
    attrs = {"flexcraft": json.dumps(meta), "flexcraft_key": job.key(), "flexcraft_block": list(job.block)}
    xr.Dataset(data, coords=coords, attrs=attrs).to_zarr(job.out, compute=False, consolidated=False, mode="w-")
    group = zarr.open_group(job.out, mode="r+")
    group.create_array(DONE, shape=job.n_blocks, chunks=(1,) * len(job.block), dtype=bool, fill_value=False)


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
    job = dataclasses.replace(job, block=block)
    return job, np.asarray(zarr.open_array(store=job.out, path=DONE, mode="r")[...], dtype=bool)


# -- running ----------------------------------------------------------------------------


def run(sc: Spacecraft, spec: SweepSpec, *, axis: str | None, f: float, reference_time: float,
        translation: str | None, threads: int | None, progress: Any, out: Any, backend: str, client: Any,
        chunks: Any) -> Portrait:
    """The Dask backend of :func:`flexcraft.portrait` (validated arguments, see there)."""
    if backend != "dask":
        if backend == "local":
            raise ModelError("backend", "client= and chunks= are used by backend='dask' only")
        raise ModelError("backend", f"must be 'local' or 'dask', got {backend!r}")
    client = client_of(client)
    out = None if out is None else os.fspath(out)
    zarr_out = out if out is not None and out.rstrip("/").endswith(".zarr") else None
    job, n_modes = _plan(sc, spec, axis=axis, f=f, reference_time=reference_time, translation=translation,
                         threads=threads, chunks=chunks, n_threads=total_threads(client), out=zarr_out)
    if zarr_out is not None:
        job, done = _zarr_resume(job, chunks, n_modes)
        gather(client, job, _zarr_block, [b for b in job.blocks() if not done[b]], progress,
               lambda b, n: None, int(sum(job.size(b) for b in job.blocks() if done[b])))
        return load_zarr(zarr_out)
    store = Store(out, job.shape, job.key())
    store.open(resume=False)
    try:
        gather(client, job, _raw_block, job.blocks(), progress, lambda b, raw: store.write(raw), 0)
        result = job.portrait(store.arrays(axis))
        if out is not None:
            store.finish(result)
            return load_portrait(out, mmap=True)
        return result
    except BaseException:
        store.abort()
        raise


def dataset(sc: Any, sweeps: Any, *, axis: str | None = "x", f: float = 1.0, order: str = "tracked",
            track: str | None = None, reference_time: float = 1.0, translation: str | None = None,
            mac_min: float = MAC_MIN, cluster_tol: float = CLUSTER_TOL, chunks: Any = None, threads: int | None = None,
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
    spec = sweep_spec(sc, sweeps, order=order, track=track, mac_min=mac_min, cluster_tol=cluster_tol, solver=solver)
    _inputs.axis_index(axis)
    f = float(_inputs.finite_array(f, "f", ndim=0))
    job, n_modes = _plan(sc, spec, axis=axis, f=f, reference_time=reference_time, translation=translation,
                         threads=threads, chunks=chunks, n_threads=os.cpu_count() or 1, out=None)
    shipped = dask.delayed(job, pure=True)
    blocks = {b: dask.delayed(_block_arrays, pure=True)(shipped, b) for b in job.blocks()}
    data = {}
    for name, (dims, shape, dtype) in _variables(job, n_modes).items():
        tail = shape[len(job.block):]

        def piece(b: tuple[int, ...], name: str = name, dtype: Any = dtype, tail: tuple[int, ...] = tail) -> Any:
            block_shape = tuple(s.stop - s.start for s in job.slices(b)) + tail
            return da.from_delayed(blocks[b][name], shape=block_shape, dtype=dtype)

        data[name] = (dims, da.block(_nested((*job.n_blocks, *(1 for _ in tail)), piece, len(job.block))))
    coords = _coords(spec)
    coords["mode"] = np.arange(n_modes)
    if axis is None:
        coords["axis"] = list(AXES)
    return xr.Dataset(data, coords=coords, attrs={"flexcraft": json.dumps(job.portrait({})._meta())})


def _nested(n_blocks: tuple[int, ...], piece: Any, n_grid: int, prefix: tuple[int, ...] = ()) -> Any:
    """Nested lists of ``piece(b)`` over the block grid (the first ``n_grid`` entries of
    ``n_blocks``; the others are 1, one level per trailing axis), for ``dask.array.block``."""
    d = len(prefix)
    if d == len(n_blocks):
        return piece(prefix[:n_grid])
    return [_nested(n_blocks, piece, n_grid, (*prefix, i)) for i in range(n_blocks[d])]


def _coords(spec: SweepSpec) -> dict[str, Any]:
    """The grid's coordinates as xarray takes them: a list of points along ``"point"``."""
    return {p: ("point", c) for p, c in spec.coords.items()} if spec.points else spec.coords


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
    distributed = require()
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
