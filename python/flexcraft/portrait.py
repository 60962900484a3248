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

import os
from collections.abc import Sequence
from typing import Any

import numpy as np

from . import _core, _inputs, _portrait_refine, distributed
from ._portrait_io import Store
from ._portrait_refine import Minimum
from ._portrait_result import Portrait, computed, load_portrait
from ._portrait_solve import solve
from ._run_key import run_key
from ._sweep import CLUSTER_TOL, MAC_MIN, sweep_spec
from .errors import ModelError

__all__ = ["Minimum", "Portrait", "load_portrait", "portrait"]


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
    mac_min: float = MAC_MIN,
    cluster_tol: float = CLUSTER_TOL,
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
        Eigen-solver route of every point: ``"auto"`` takes the structured
        (secular-equation) or the dense one, whichever a cost model measured on
        both predicts faster for this craft and sweep (``_core.route_costs``;
        docs/performance.md).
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
    spec = sweep_spec(sc, sweeps, order=order, track=track, mac_min=mac_min, cluster_tol=cluster_tol, solver=solver)
    _inputs.axis_index(axis)
    wanted = _refinements(refine, spec.points)
    f = float(_inputs.finite_array(f, "f", ndim=0))
    reference_time = _inputs.number(reference_time, "reference_time", "> 0")
    threads = _inputs.threads(threads)
    if backend != "local" or client is not None or chunks is not None:
        return _refined(distributed.run(sc, spec, axis=axis, f=f, reference_time=reference_time,
                                        translation=translation, threads=threads, progress=progress, out=out,
                                        backend=backend, client=client, chunks=chunks), wanted, tol)
    if chunk is None:
        # About a second per chunk (progress, Ctrl-C): the dense route costs
        # ~n³, the structured one ~n^1.4 per point and continues each worker's
        # grid line across chunks, but restarts the others' at every chunk. The
        # route as the core predicts it (its swept elements aside: sizing only).
        n = sc.n_elastic
        dense_cost, structured_cost = _core.route_costs(sc.native(translation))
        structured = spec.solver == "structured" or (spec.solver == "auto" and structured_cost < dense_cost)
        chunk = int(np.clip(4e6 / (n**1.5 + 1) if structured else 2e6 / (n**2 + 1), 32, 4096))
    chunk = _inputs.whole(chunk, "chunk", 1, 2**31)
    total = spec.n_points
    key = run_key(sc, spec, axis=axis, f=f, reference_time=reference_time, translation=translation)
    store = Store(out, spec.shape, key, line=1 if spec.track is None else spec.shape[spec.track])
    start = store.open()
    try:
        store.fill(start, progress, desc="portrait", long=total > chunk, run=lambda done: solve(
            sc, spec, axis=axis, f=f, reference_time=reference_time, translation=translation, store=store,
            done=done, chunk=chunk, threads=threads, start=start))
        result = computed(sc, spec, store.arrays(axis), axis=axis, f=f, reference_time=reference_time,
                          translation=translation)
        if out is not None:
            store.finish(result)
            result = load_portrait(out, mmap=True)
    except BaseException:
        store.abort()
        raise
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
