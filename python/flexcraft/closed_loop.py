"""Batched closed-loop sweeps: a native on-off law flown over a portrait-style grid.

``sweep_closed_loop(sc, {"solar_panel[*].lengths[1]": L, "law.deadband": db}, Relay(...),
axis="z", t_end=...)`` answers the design question of the paper's section 5 over a
grid: how much propellant (impulse), how many firings and how long to settle,
versus structural parameters and law parameters together.

The grid is the portrait's (:func:`flexcraft.portrait`, paths of
:mod:`flexcraft.paths`, a mapping gives the product grid in mapping order, a
list of mappings explicit points); keys ``"law.<field>"`` sweep a field of the
law (``law.deadband``, ``law.lead``, ``law.torque``, …). The Rust core builds
the single-axis modal model at every structural point, then runs every law
set on every point in parallel, exactly as :func:`flexcraft.simulate` does
(closed form between switches, switches located without stepping over one):
each grid point equals a standalone ``simulate()`` of the same spacecraft and
law.

Settling time: the first of ``samples`` equally spaced times of [0, t_end]
from which the sensor attitude stays within ±band (default: the relay's dead
band); NaN if it is outside at t_end.
"""

from __future__ import annotations

import dataclasses
import itertools
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import _core, _inputs
from .control import PWPF, Relay
from .errors import ModelError
from ._native import Runs
from ._progress import Progress
from ._sweep import SweepSpec, label, sweep_spec

__all__ = ["ClosedLoopSweep", "sweep_closed_loop"]

LAW = "law."
G0 = 9.80665  # m/s²


@dataclass(frozen=True, eq=False)
class ClosedLoopSweep:
    """Figures of merit of a closed-loop law over a parameter grid.

    Attributes
    ----------
    dims : tuple of str
        Grid axes, in the order of the sweeps (``("point",)`` for explicit points).
    coords : dict of str to ndarray
        Values of every swept key (structural paths and ``law.<field>``).
    impulse : grid ndarray, N·m·s
        ∫|Γ| dt over [0, t_end] (NaN where the run failed).
    firings : grid ndarray of int
        Thruster firings (−1 where the run failed).
    settling_time : grid ndarray, s
        See the module documentation (NaN: not settled by t_end, or failed).
    last_switch : grid ndarray, s
        Time of the last thruster switch (0 if none).
    modal_energy : grid + (n_modes,) ndarray, J
        Residual energy of every flexure mode at t_end.
    error : grid ndarray of str
        The error message of a failed point, ``""`` elsewhere.
    law : Relay or PWPF
        The law at the base values (before the ``law.`` sweeps).
    axis : str
    t_end : float, s
    """

    dims: tuple[str, ...]
    coords: dict[str, np.ndarray]
    impulse: np.ndarray
    firings: np.ndarray
    settling_time: np.ndarray
    last_switch: np.ndarray
    modal_energy: np.ndarray
    error: np.ndarray
    law: Any
    axis: str
    t_end: float

    @property
    def shape(self) -> tuple[int, ...]:
        """The grid shape."""
        return tuple(self.impulse.shape)

    def propellant(self, *, arm: float, isp: float) -> np.ndarray:
        """Propellant mass (kg) over the grid for thrusters at moment arm ``arm`` (m) and specific impulse ``isp`` (s)."""
        arm = float(_inputs.finite_array(arm, "arm", ndim=0))
        isp = float(_inputs.finite_array(isp, "isp", ndim=0))
        if arm <= 0 or isp <= 0:
            raise ModelError("arm" if arm <= 0 else "isp", "must be > 0")
        return self.impulse / (arm * isp * G0)


def _law_field(law: Any, key: str) -> str:
    name = key[len(LAW):]
    fields = [f.name for f in dataclasses.fields(law)]
    if name not in fields:
        raise ModelError(key, f"{type(law).__name__} has no field {name!r}; sweep one of "
                              + ", ".join(f"law.{f}" for f in fields))
    return name


def _split(sc: Any, sweeps: Any, law: Any) -> tuple[SweepSpec, list[str], list[np.ndarray], list[str]]:
    """The structural sweep, the law's (fields, columns), and every key in order."""
    if isinstance(sweeps, Mapping):
        keys = [label(k) for k in sweeps]
        if not keys:
            raise ModelError("sweeps", "give at least one parameter path or law.<field> to sweep")
        repeated = next((k for i, k in enumerate(keys) if k in keys[:i]), None)
        if repeated is not None:
            raise ModelError(repeated, "is swept twice")
        items = dict(zip(keys, sweeps.values()))
        struct = {k: v for k, v in items.items() if not k.startswith(LAW)}
        law_keys = [k for k in keys if k.startswith(LAW)]
        fields = [_law_field(law, k) for k in law_keys]
        cols = [_inputs.finite_array(items[k], k, ndim=1) for k in law_keys]
        for k, c in zip(law_keys, cols):
            if c.size == 0:
                raise ModelError(k, "needs at least one value")
        spec = sweep_spec(sc, struct, order="frequency") if struct else SweepSpec.empty()
        return spec, fields, cols, keys
    if any(label(k).startswith(LAW) for s in (sweeps if isinstance(sweeps, (list, tuple)) else []) for k in s):
        raise ModelError("sweeps", "law parameters are swept on a product grid: give a mapping {key: values}")
    spec = sweep_spec(sc, sweeps, order="frequency")
    return spec, [], [], list(spec.paths)


def sweep_closed_loop(
    sc: Any,
    sweeps: Any,
    law: Any,
    *,
    axis: str,
    t_end: float,
    x0: Any = None,
    damping: float = 0.0,
    band: float | None = None,
    samples: int = 2001,
    translation: str | None = None,
    max_switches: int = 1_000_000,
    threads: int | None = None,
    progress: Any = True,
    chunk: int = 256,
) -> ClosedLoopSweep:
    """Fly a native on-off law over a grid of structural and law parameters.

    Parameters
    ----------
    sc : Spacecraft or path
    sweeps : mapping of str to (n,) array_like, or sequence of mappings
        As :func:`flexcraft.portrait` (product grid in mapping order, or explicit
        points), plus keys ``"law.<field>"`` sweeping a field of ``law`` (mapping only).
    law : Relay or PWPF
        The law at its base values (scalar parameters).
    axis : {"x", "y", "z"}
        Control axis (the single-axis modal model at every point).
    t_end : float, s
        Duration of every run (> 0).
    x0 : (2,) array_like, optional
        Initial rigid attitude and rate (rad, rad/s), flexure modes at rest. Default rest.
    damping : float, default 0
        Modal damping ratio ζ of every mode.
    band : float, rad, optional
        Settling band. Default: the relay's dead band (required for PWPF).
    samples : int, default 2001
        Sample times of the settling test.
    translation : {"free", "locked"}, optional
        Override the file's setting.
    max_switches : int, default 1_000_000
        Chattering guard of every run.
    threads : int, optional
        Worker threads (default one per core).
    progress : bool or callable, default True
        True: a progress bar (tqdm when installed, else a line on stderr) once
        the sweep takes more than one chunk; a callable receives
        ``(done, total)`` runs after every chunk and may raise
        ``KeyboardInterrupt`` to stop; False: silent.
    chunk : int, default 256
        Runs (grid points × law sets) per chunk of the core's work, between
        progress reports and Ctrl-C checks; the result does not depend on it.
        Memory: the figures of merit of the grid, O(n_runs·n_modes), and one
        chunk's plants.

    Returns
    -------
    ClosedLoopSweep

    Raises
    ------
    ModelError
        A bad path (with a did-you-mean), law field, value or option.

    Examples
    --------
    >>> import numpy as np, flexcraft
    >>> from flexcraft.control import Relay
    >>> sc = flexcraft.examples.load("eo_smallsat")
    >>> res = flexcraft.sweep_closed_loop(sc, {"law.deadband": [1e-3, 2e-3]},
    ...     Relay(0.05, 1e-3, hysteresis=2e-4, lead=2.0), axis="x", t_end=100.0, x0=(0.01, 0.0))
    >>> res.shape, bool(np.all(res.firings > 0))
    ((2,), True)
    """
    sc = _inputs.spacecraft(sc)
    if not isinstance(law, (Relay, PWPF)):
        raise ModelError("law", f"must be a native on-off law (Relay or PWPF), got {type(law).__name__}")
    ax = _inputs.axis_index(axis)
    if ax is None:
        raise ModelError("axis", "closed-loop sweeps run the single-axis model: give 'x', 'y' or 'z'")
    t_end = float(_inputs.finite_array(t_end, "t_end", ndim=0))
    if t_end <= 0:
        raise ModelError("t_end", f"must be > 0 s, got {t_end}")
    start = np.zeros(2) if x0 is None else _inputs.finite_array(x0, "x0", ndim=1)
    if start.shape != (2,):
        raise ModelError("x0", f"must be (α0, α̇0) in rad and rad/s, got shape {start.shape}")
    damping = float(_inputs.finite_array(damping, "damping", ndim=0))
    if not 0 <= damping < 1:
        raise ModelError("damping", f"must be in [0, 1), got {damping}")
    # usize in the core; samples are stored per run, so they are bounded by memory first.
    samples = _inputs.whole(samples, "samples", 2, 2**31)
    max_switches = _inputs.whole(max_switches, "max_switches", 1, 2**62)
    threads = _inputs.threads(threads)
    spec, fields, law_cols, keys = _split(sc, sweeps, law)
    laws, bands = [], []
    for values in itertools.product(*law_cols):
        one = dataclasses.replace(law, **dict(zip(fields, map(float, values))))
        laws.append(one)
        if band is not None:
            bands.append(float(_inputs.finite_array(band, "band", ndim=0)))
        elif isinstance(one, Relay):
            bands.append(float(one.deadband))
        else:
            raise ModelError("band", "give the settling band (rad) for a PWPF law")
    if bands and bands[0] <= 0:
        raise ModelError("band", f"must be > 0 rad, got {bands[0]}")
    chunk = _inputs.whole(chunk, "chunk")
    craft = sc.native(translation)
    # The structural grid as explicit points (the core's row-major order), so that it
    # runs in chunks: every run is independent, so the chunks give the same numbers.
    pts = np.array(list(itertools.product(*spec.columns)) if not spec.points else list(zip(*spec.columns)),
                   dtype=float)
    n_pts = len(pts) if spec.paths else 1
    per = max(1, chunk // len(laws)) if n_pts > 1 else n_pts
    law_per = len(laws) if n_pts > 1 else chunk
    bar = Progress(progress, n_pts * len(laws), desc="closed-loop sweep", unit="runs")
    parts: dict[str, list[Any]] = {}
    try:
        for lo in range(0, n_pts, per):
            rows: dict[str, list[Any]] = {}
            for l0 in range(0, len(laws), law_per):
                block = dataclasses.replace(spec, columns=tuple(pts[lo : lo + per, j] for j in range(len(spec.paths))),
                                            points=True, track=None)
                runs = Runs((float(start[0]), float(start[1])), t_end, tuple(bands[l0 : l0 + law_per]), samples,
                            max_switches=max_switches, threads=threads)
                raw = _core.control_sweep(craft, block, ax, damping, laws[l0 : l0 + law_per], runs)
                for k, v in raw.items():
                    rows.setdefault(k, []).append(np.array(v, dtype=object) if k == "error" else v)
                bar.update(min(lo + per, n_pts) * len(laws) if n_pts > 1 else min(l0 + law_per, len(laws)))
            for k, v in rows.items():  # law sets on axis 0
                parts.setdefault(k, []).append(np.concatenate(v, axis=0))
    finally:
        bar.close()
    raw = {k: np.concatenate(v, axis=1) for k, v in parts.items()}  # grid points on axis 1
    law_shape = tuple(len(c) for c in law_cols)
    # The core's order is (law grid, structural grid); the sweeps' order interleaves them.
    core_dims = [f"{LAW}{f}" for f in fields] + list(spec.dims)
    dims = ("point",) if spec.points else tuple(keys)
    perm = [core_dims.index(d) for d in dims]

    def arrange(a: Any) -> np.ndarray:
        a = np.asarray(a)
        a = a.reshape(law_shape + spec.shape + a.shape[2:])
        return np.transpose(a, perm + list(range(len(perm), a.ndim)))

    coords = spec.coords
    coords.update({f"{LAW}{f}": c for f, c in zip(fields, law_cols)})
    return ClosedLoopSweep(
        dims=dims, coords={k: coords[k] for k in keys},
        impulse=arrange(raw["impulse"]), firings=arrange(raw["firings"]),
        settling_time=arrange(raw["settling"]), last_switch=arrange(raw["last_switch"]),
        modal_energy=arrange(raw["modal_energy"]), error=arrange(np.array(raw["error"], dtype=object)),
        law=law, axis=_inputs.AXES[ax], t_end=t_end,
    )
