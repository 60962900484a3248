"""The portrait's engine call, shared by the local backend and every Dask block:
the Rust core over a grid, chunk by chunk, into a :class:`~flexcraft._portrait_io.Store`."""

from __future__ import annotations

from typing import Any

import numpy as np

from . import _core, _inputs
from ._native import Chunks, Criterion
from ._portrait_io import Store
from ._sweep import SweepSpec
from .spacecraft import Spacecraft

__all__ = ["solve"]


def solve(sc: Spacecraft, spec: SweepSpec, *, axis: str | None, f: float, reference_time: float,
          translation: str | None, store: Store | None = None, done: Any = None, chunk: int = 4096,
          threads: int | None = None, start: int = 0) -> dict[str, np.ndarray]:
    """Run the core over ``spec``'s grid into ``store`` (a new in-memory one by default),
    from visiting position ``start`` on, calling ``done(start, count)`` after every
    chunk; return the store's arrays, flat in grid order, with ``index`` = 0..n_points."""
    criterion = Criterion.of(_inputs.axis_index(axis), f, reference_time)
    store = Store(None, spec.shape) if store is None else store
    _core.portrait(sc.native(translation), spec, criterion,
                   lambda n_modes: store.allocate(n_modes, len(criterion.axes), spec.track is not None),
                   Chunks(done, chunk, threads, start))
    return {"index": np.arange(spec.n_points), **store.data}
