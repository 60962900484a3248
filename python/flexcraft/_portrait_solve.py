"""The portrait's engine call, shared by the local backend and every Dask block:
the Rust core over a grid, chunk by chunk, into a :class:`~flexcraft._portrait_io.Store`."""

from __future__ import annotations

from typing import Any

import numpy as np

from . import _core, _inputs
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
    flat = sc.flatten()
    ax = _inputs.axis_index(axis)
    axes = [0, 1, 2] if ax is None else [ax]
    store = Store(None, spec.shape) if store is None else store
    _core.portrait(_inputs.translation(translation, flat.translation), list(flat.kinds), flat.offsets, flat.params,
                   [list(i) for i in spec.indices], [list(s) for s in spec.scales], list(spec.paths),
                   [c.tolist() for c in spec.columns], spec.points, axes,
                   lambda n_modes: store.allocate(n_modes, len(axes), spec.track is not None),
                   done if done is not None else (lambda start, count: None),
                   f=f, reference_time=reference_time, track=spec.track, mac_min=spec.mac_min,
                   cluster_tol=spec.cluster_tol, chunk=chunk, threads=threads, solver=spec.solver, start=start)
    return {"index": np.arange(spec.n_points), **store.data}
