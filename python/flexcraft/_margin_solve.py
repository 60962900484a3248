"""The margin portrait's engine call, shared by the local run (streamed or not)
and every Dask block: the loop of one controller closed at every point of a
grid, in the Rust core, into a :class:`~flexcraft._portrait_io.Store`."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import _core, _inputs
from ._loop_spec import Closing
from ._margin_io import ARRAYS, DTYPES
from ._native import Chunks
from ._portrait_io import Store
from ._run_key import run_key
from ._sweep import SweepSpec
from .errors import FlexcraftError, ModelError
from .spacecraft import Spacecraft

__all__ = ["Loop", "loop", "solve", "stream"]


@dataclass(frozen=True)
class Loop:
    """The checked loop options of a margin portrait, as the core takes them: the
    control axis (0, 1, 2), the structural damping (one ζ or one per mode), the
    :class:`~flexcraft._loop_spec.Closing` and the translation override."""

    axis: int
    damping: tuple[float, ...]
    closing: Closing
    translation: str | None

    def key(self, sc: Spacecraft, spec: SweepSpec) -> str:
        """The digest of every input that determines the values (names a resumable run)."""
        c = self.closing
        return run_key(sc, spec, kind="margin_portrait", axis=self.axis, damping=list(self.damping),
                       gain=float(c.gain), zeros=[[float(z.real), float(z.imag)] for z in c.zeros],
                       poles=[[float(p.real), float(p.imag)] for p in c.poles], sample_time=c.sample_time, delay=c.delay,
                       actuator_lag=c.actuator_lag, sensor_lag=c.sensor_lag, translation=self.translation)


def loop(controller: Any, *, axis: str, damping: Any, sample_time: Any, delay: Any, sensor_lag: Any,
         actuator_lag: Any, translation: str | None) -> Loop:
    """The :class:`Loop` of :func:`flexcraft.margin_portrait`'s arguments, checked."""
    ax = _inputs.axis_index(axis)
    if ax is None:
        raise ModelError("axis", "the loop is single-axis: give axis='x', 'y' or 'z'")
    closing = Closing.build(controller, sample_time=sample_time, delay=delay, sensor_lag=sensor_lag,
                            actuator_lag=actuator_lag)
    z = _inputs.finite_array(damping, "damping")
    if z.ndim > 1 or np.any(z <= 0) or np.any(z >= 1):
        raise ModelError("damping", "give one ζ or one per mode, each in (0, 1)")
    return Loop(ax, tuple(float(x) for x in np.atleast_1d(z)), closing, translation)


def solve(sc: Spacecraft, spec: SweepSpec, lp: Loop, *, chunk: int, threads: int | None,
          done: Any = None) -> dict[str, np.ndarray]:
    """The core over ``spec``'s grid: every array flat in row-major grid order
    (per-mode ones (n, n_modes)), stored dtypes; ``done(start, count)`` after each
    of the core's chunks."""
    raw = _core.loop_portrait(sc.native(lp.translation), spec, lp.axis, list(lp.damping), lp.closing,
                              Chunks(done, chunk, threads))
    return {name: np.asarray(raw[name]).astype(DTYPES[name], copy=False) for name in ARRAYS}


def stream(sc: Spacecraft, spec: SweepSpec, lp: Loop, store: Store, *, start: int, chunk: int,
           threads: int | None, done: Any) -> None:
    """The grid's points from row-major position ``start`` on into ``store``, ``chunk``
    at a time (each one core call on its points, listed), calling
    ``done(first, count)`` once a chunk is stored."""
    for first in range(start, spec.n_points, chunk):
        index = np.arange(first, min(first + chunk, spec.n_points))
        if spec.points:
            columns = tuple(c[index] for c in spec.columns)
        else:
            columns = tuple(c[i] for c, i in zip(spec.columns, np.unravel_index(index, spec.shape)))
        try:
            raw = solve(sc, dataclasses.replace(spec, columns=columns, points=True, track=None), lp,
                        chunk=len(index), threads=threads)
        except FlexcraftError as err:
            if err.grid_index is not None:  # numbered in the whole grid, not the chunk
                err._at_point(first + err.grid_index, err.point or {})
            raise
        store.write({"index": index, **raw})
        done(first, len(index))


def store(out: Any, sc: Spacecraft, spec: SweepSpec, lp: Loop) -> Store:
    """The :class:`Store` of a margin portrait's run (streamed to ``out``, or in memory)."""
    return Store(out, spec.shape, lp.key(sc, spec), dtypes=DTYPES)
