"""The margin portrait on a Dask cluster (``margin_portrait(..., backend="dask")``):
the grid in blocks (:mod:`flexcraft._blocks`), each solved on a worker by the
same engine call as the local run, gathered into the run's store."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ._blocks import Blocks, block_shape, client_of, default_points, gather, relocate, total_threads
from ._margin_io import PER_MODE, SCALARS
from ._margin_solve import Loop, solve
from ._portrait_io import Store
from ._sweep import SweepSpec
from .errors import FlexcraftError
from .spacecraft import Spacecraft

__all__ = ["run"]


@dataclass(frozen=True, eq=False)
class _Job(Blocks):
    """Everything a worker needs, shipped once per worker."""

    sc: Spacecraft
    spec: SweepSpec
    loop: Loop
    threads: int
    block: tuple[int, ...]

    @property
    def shape(self) -> tuple[int, ...]:
        return self.spec.shape

    def key(self) -> str:
        return self.loop.key(self.sc, self.spec)


def _raw_block(job: _Job, b: tuple[int, ...]) -> dict[str, np.ndarray]:
    """Block ``b``'s results, flat, with ``index`` their row-major indices in the whole grid."""
    try:
        raw = solve(job.sc, job.spec.block(job.slices(b)), job.loop, chunk=job.size(b), threads=job.threads)
    except FlexcraftError as err:
        raise relocate(err, job, b) from None
    return {"index": job.block_index(b, np.arange(job.size(b))), **raw}


def run(sc: Spacecraft, spec: SweepSpec, lp: Loop, store: Store, *, threads: int | None, progress: Any,
        client: Any, chunks: Any) -> None:
    """Every block of the grid into ``store`` (opened), computed on the cluster.

    ``chunks`` as :func:`flexcraft.portrait` takes it (default: about 8 blocks per
    worker thread); ``threads`` engine threads per task (default 1).
    """
    client = client_of(client)
    # The first point checks the options on this machine and counts the modes.
    n_modes = solve(sc, spec.first(), lp, chunk=1, threads=1)["mode_class"].shape[1]
    point_bytes = 8 * (len(SCALARS) + len(PER_MODE) * n_modes + 1)
    block = block_shape(chunks, spec.shape, spec.dims, None,
                        default_points(spec.n_points, total_threads(client), point_bytes))
    job = _Job(sc, spec, lp, 1 if threads is None else threads, block)
    gather(client, job, _raw_block, job.blocks(), progress, lambda b, raw: store.write(raw), 0,
           desc="margin portrait")
