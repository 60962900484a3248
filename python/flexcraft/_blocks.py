"""Blocks of a grid on a Dask cluster, for every kind of sweep that runs there
(the portrait, the margin portrait): the block shape from ``chunks``, the
client, and the gathering of block results with errors renumbered in the whole
grid. A block is a hyper-rectangle of the product grid (a range of a list of
points); the engine computes every point on its own, so a block's values are
bit for bit those of the local run at its points.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from ._progress import Progress
from .errors import FlexcraftError, ModelError

#: Results of one block, at most, with the default chunks (bytes).
BLOCK_BYTES = 64 * 2**20


def require() -> Any:
    """The ``distributed`` module, or an ImportError naming the extra to install."""
    try:
        import distributed
    except ImportError as exc:
        raise ImportError("the Dask backend needs the distributed extra: pip install 'flexcraft[distributed]'") from exc
    return distributed


class Blocks:
    """The block grid of a job with ``shape`` (the grid) and ``block`` (the block shape)."""

    shape: tuple[int, ...]
    block: tuple[int, ...]

    @property
    def n_blocks(self) -> tuple[int, ...]:
        return tuple(-(-n // b) for n, b in zip(self.shape, self.block))

    def blocks(self) -> list[tuple[int, ...]]:
        return list(np.ndindex(*self.n_blocks))

    def slices(self, b: tuple[int, ...]) -> tuple[slice, ...]:
        return tuple(slice(i * s, min((i + 1) * s, n)) for i, s, n in zip(b, self.block, self.shape))

    def start(self, b: tuple[int, ...]) -> int:
        """Flat row-major index of block ``b``'s first point: no point of it comes earlier."""
        return int(np.ravel_multi_index(tuple(s.start for s in self.slices(b)), self.shape))

    def size(self, b: tuple[int, ...]) -> int:
        return math.prod(s.stop - s.start for s in self.slices(b))

    def block_index(self, b: tuple[int, ...], index: np.ndarray) -> np.ndarray:
        """Flat row-major indices in the whole grid of block ``b``'s points ``index``
        (flat row-major in the block)."""
        sl = self.slices(b)
        local = np.unravel_index(index, tuple(s.stop - s.start for s in sl))
        return np.ravel_multi_index(tuple(i + s.start for i, s in zip(local, sl)), self.shape)


def relocate(err: FlexcraftError, job: Blocks, b: tuple[int, ...]) -> FlexcraftError:
    """The same error, its grid point numbered in the whole grid rather than block ``b``."""
    if err.grid_index is not None:
        err._at_point(int(job.block_index(b, np.array([err.grid_index]))[0]), err.point or {})
    return err


def default_points(n_points: int, n_threads: int, point_bytes: int) -> int:
    """Points per block by default: about 8 blocks per thread, 256 points at
    least, ``BLOCK_BYTES`` of results at most."""
    return int(np.clip(-(-n_points // (8 * max(n_threads, 1))), 256, max(BLOCK_BYTES // point_bytes, 1)))


def block_shape(chunks: Any, shape: tuple[int, ...], dims: tuple[str, ...], t_axis: int | None,
                default: int) -> tuple[int, ...]:
    """The block shape from ``chunks``: points per block (int), one size per axis
    (sequence, -1 or None for the whole axis) or ``{dim: size}``; None for
    ``default`` points per block. A tracked axis ``t_axis`` is whole in every block."""
    if chunks is None or (isinstance(chunks, (int, np.integer)) and not isinstance(chunks, bool)):
        target = default if chunks is None else int(chunks)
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


def client_of(client: Any) -> Any:
    """``client``, or the current Dask client (a ModelError if none runs)."""
    distributed = require()
    if client is not None:
        return client
    try:
        return distributed.get_client()
    except ValueError:
        raise ModelError("client", "no Dask client is running: pass client=distributed.Client(address), or start "
                                   "one first (flexcraft.distributed.client_for(workers=2))") from None


def total_threads(client: Any) -> int:
    return sum(w.get("nthreads", 1) for w in client.scheduler_info(n_workers=-1)["workers"].values()) or 1


def gather(client: Any, job: Any, task: Any, blocks: list[tuple[int, ...]], progress: Any,
           receive: Any, already: int, *, desc: str = "portrait") -> None:
    """Run ``task(job, b)`` for every block on the cluster, handing each result to
    ``receive(b, result)`` as it arrives; cancel the rest on the first failure.

    ``job`` is a :class:`Blocks` with a ``key()`` (the digest of its inputs, in
    the tasks' names); ``desc`` names the run in the progress bar and task names."""
    distributed = require()
    total = math.prod(job.shape)
    bar = Progress(progress, total, desc=desc, unit="points", long=len(blocks) > 1)
    if already:  # a resumed Zarr run starts from the chunks already written
        bar.advance(already)
    shipped = client.scatter(job, broadcast=True, hash=False)
    token = job.key()[:12]
    futures = client.map(task, [shipped] * len(blocks), blocks, pure=False,
                         key=[f"flexcraft-{desc.replace(' ', '-')}-{token}-{'.'.join(map(str, b))}" for b in blocks])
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
                point = sys.maxsize if err.grid_index is None else err.grid_index
                if first is None or point < first[0]:
                    first = (point, err)
                    client.cancel([f for f in futures if not f.done() and job.start(by_key[f.key]) > point])
                continue
            receive(b, result)  # still valid: a Zarr store keeps it for the resumed run
            bar.advance(job.size(b))
            fut.release()
        if first is not None:
            raise first[1]
    finally:
        client.cancel([fut for fut in futures if not fut.done()])
        shipped.release()
        bar.close()
