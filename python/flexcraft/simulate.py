"""Closed-loop simulation of the modal physical model with an inserted control law.

``simulate(model, law, t_end=...)`` runs a law of :mod:`flexcraft.control` on
the model, exactly: between switches the torque is constant and the response
is the closed form of eq. 16–17; relay and PWPF switches are located on that
closed form by a search that cannot step over one (Rust core); sampled laws
switch only at their samples; the PD law is propagated exactly (Rust core)
through the refined eigen-decomposition of the closed loop, or its matrix
exponential where that would cancel, its saturation and wheel-limit arcs
ending at events found by the same search as the relay's switches.
``truth=`` flies the law designed on one model (e.g. a reduced one) on
another (the full one): the spillover check.

Long runs are safe: the core runs a relay, PWPF or PD loop in chunks of
``chunk`` segments (PD: arcs), continuing each chunk exactly where the last
stopped (the result is the same, to the bit, for any chunk size); between
chunks (and between sampled-law samples, in Python) it reports progress and
Ctrl-C raises ``KeyboardInterrupt``; nothing is written anywhere.
Memory: the output, O(n_t·(2m + 2n)) for the states at ``t_eval`` plus
O(n_seg·m) for the segment boundaries and torques; no state is stored per
segment.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np

from . import _capture, _core
from ._inputs import finite_array, whole
from ._progress import Progress
from ._simulation import Simulation
from .control import PD, PWPF, OpenLoop, Relay, Sampled
from .errors import ModelError, SolverError
from .phase import Plant, plant

__all__ = ["Simulation", "simulate"]

def simulate(
    model: Any,
    law: Any,
    *,
    t_end: float,
    t_eval: Any = None,
    x0: Any = None,
    truth: Any = None,
    damping: Any = 0.0,
    max_switches: int = 1_000_000,
    progress: Any = True,
    chunk: int = 65536,
    band: Any = None,
    min_impulse_bit: Any = None,
) -> Simulation:
    """Fly a control law on the modal physical model, exactly.

    Parameters
    ----------
    model : ModalModel
        The model the law was designed on (single-axis or three-axis).
    law : OpenLoop, Relay, PWPF, PD or Sampled
    t_end : float, s
        Duration (> 0).
    t_eval : (n_t,) array_like, s, optional
        Sorted output times in [0, t_end]; default 2001 equally spaced.
    x0 : (2,) or (2, 3) array_like, rad and rad/s, optional
        (α0, α̇0) of the rigid mode (rad, rad/s) with the flexure modes at rest
        ((2, 3) for three axes), or a full modal state [ᾱ, ᾱ̇, α̃_1, α̃̇_1, …]
        (rad, rad/s; see :meth:`phase.Plant.state_from_user`). Default: rest.
    truth : ModalModel, optional
        Fly the law on this model instead (e.g. the full model when ``model``
        is reduced); the law sees its sensor. Must have the same axes.
    damping : float or (n_modes,) array_like, default 0
        Modal damping ratios ζ_i of the model flown.
    max_switches : int, default 1_000_000
        Chattering guard of on-off laws.
    progress : bool or callable, default True
        True: a progress bar (tqdm when installed, else a line on stderr) once
        a run takes more than one chunk; a callable receives ``(t, t_end)``
        (simulated seconds reached, s) after every chunk and may raise
        ``KeyboardInterrupt`` to stop the run; False: silent.
    chunk : int, default 65536
        Constant-torque segments (relay, PWPF), arcs (PD) or samples (sampled
        law) per chunk of work, between progress reports and Ctrl-C checks.
        The result does not depend on it.
    band : float or (3,) array_like, rad, optional
        Capture band: the run has captured from the first output time after
        which |α| ≤ band on every axis to t_end (``Simulation.capture_time``).
        Default: a relay's dead band; no capture judged for other laws.
    min_impulse_bit : float, N·m·s, optional
        The thrusters' minimum impulse bit: a :class:`ClosedLoopWarning` says
        how many pulses deliver less. Default: off.

    Returns
    -------
    Simulation
        Time histories at ``t_eval`` (rad, rad/s, N·m), switching instants (s),
        firings, impulse (N·m·s), energy and work (J), capture (s) and pulses
        (N·m·s).

    Raises
    ------
    ModelError
        Bad law, horizon, times, state, band or minimum impulse bit.
    SolverError
        A switching search that does not settle, or a law that chatters.

    Warns
    -----
    ClosedLoopWarning
        A run that has not captured and diverges or limit-cycles outside its
        band (a relay without a rate term, ``lead = 0``, does), or pulses
        below ``min_impulse_bit``.

    Examples
    --------
    >>> import flexcraft
    >>> from flexcraft.control import Relay
    >>> m = flexcraft.modal_model(flexcraft.examples.load("eo_smallsat"), "x")
    >>> sim = flexcraft.simulate(m, Relay(0.05, 1e-3, hysteresis=2e-4, lead=2.0), t_end=200.0, x0=(0.01, 0.0))
    >>> sim.firings > 0, sim.outcome
    (True, 'captured')
    """
    flown = model if truth is None else truth
    if truth is not None and (truth.axis != model.axis):
        raise ModelError("truth", f"must have the same axis as the model ({model.axis!r}), got {truth.axis!r}")
    t_end = float(finite_array(t_end, "t_end", ndim=0))
    if t_end <= 0:
        raise ModelError("t_end", f"must be > 0 s, got {t_end}")
    t_eval = np.linspace(0.0, t_end, 2001) if t_eval is None else finite_array(t_eval, "t_eval", ndim=1)
    if t_eval.size and ((t_eval[1:] < t_eval[:-1]).any() or t_eval[0] < 0 or t_eval[-1] > t_end):
        raise ModelError("t_eval", f"must be sorted within [0, {t_end}] s")
    # usize in the core: 2⁶² bounds both far beyond any run.
    chunk = whole(chunk, "chunk", 1, 2**62)
    max_switches = whole(max_switches, "max_switches", 1, 2**62)
    pl = plant(flown, damping)
    state0 = pl.state_from_user(x0)
    capture_band = _capture.band_of(law, band, pl.axes)
    if min_impulse_bit is not None:
        min_impulse_bit = float(finite_array(min_impulse_bit, "min_impulse_bit", ndim=0))
        if min_impulse_bit <= 0:
            raise ModelError("min_impulse_bit", f"must be > 0 N·m·s (None: no check), got {min_impulse_bit}")
    name = getattr(flown, "name", "")
    bar = Progress(progress, t_end, desc="simulate", unit="s")
    try:
        with np.errstate(over="raise"):
            sim = _run(pl, law, state0, t_end, t_eval, max_switches, chunk, bar, name)
    except FloatingPointError:
        raise SolverError("the response overflows double precision: a torque, gain or initial state far beyond "
                          "any physical range (check the units)") from None
    finally:
        bar.close()
    capture = _capture.judge(sim.t, sim.alpha, capture_band)
    pulses = _capture.pulses(sim.bounds, sim.segment_torque) if sim.firings else np.zeros(0)
    _capture.warn(capture, pulses, min_impulse_bit, t_end)
    return replace(sim, capture_band=capture_band, capture_time=capture.time, outcome=capture.outcome,
                   growth=capture.growth, pulses=pulses, law=law, initial_state=state0, damping=pl.zeta)


def _run(pl: Plant, law: Any, state0: np.ndarray, t_end: float, t_eval: np.ndarray, max_switches: int, chunk: int,
         bar: Progress, name: str) -> Simulation:
    """Dispatch on the law's kind."""
    if isinstance(law, (Relay, PWPF, PD)):
        return _native(pl, law, state0, t_end, t_eval, max_switches, chunk, bar, name)
    if isinstance(law, OpenLoop):
        bounds, seg = _open_loop(law, pl.axes, t_end)
        switches, firings = _changes(bounds, seg), 0
    elif isinstance(law, Sampled):
        bounds, seg = _sampled(law, pl, state0, t_end, chunk, bar)
        switches, firings = _changes(bounds, seg), 0
    else:
        raise ModelError("law", f"must be OpenLoop, Relay, PWPF, PD or Sampled from flexcraft.control, "
                                f"got {type(law).__name__}")
    return assemble(pl, state0, bounds, seg, t_eval, switches, firings, name)


def _native(pl: Plant, law: Relay | PWPF | PD, state0: np.ndarray, t_end: float, t_eval: np.ndarray,
            max_switches: int, chunk: int, bar: Progress, name: str) -> Simulation:
    """A relay, PWPF or PD run by the core, in spans of ``chunk`` segments (PD: arcs), each
    continued from the last's carry."""
    options = _core.RunOptions(max_segments=chunk, max_switches=max_switches)
    parts = []
    start: Any = state0
    taken = 0
    while True:
        raw = _core.control_run(pl.native, law, start, t_end, t_eval[taken:], options)
        parts.append(raw)
        taken += len(raw["samples"])
        start = raw["carry"]
        bar.update(min(start.t, t_end))
        if start.t >= t_end:
            break

    def joined(key: str) -> np.ndarray:
        return parts[0][key] if len(parts) == 1 else np.concatenate([p[key] for p in parts])

    # Each span starts at the last one's final bound.
    bounds = np.concatenate([parts[0]["bounds"]] + [p["bounds"][1:] for p in parts[1:]])
    seg, states, switches = joined("torques"), joined("samples"), joined("switch_time")
    final = parts[-1]["state"]
    if isinstance(law, PD):
        return _pd_simulation(pl, states, final, bounds, seg[:, 0], joined("torque"), joined("work"),
                              parts[-1]["impulse"], t_eval, switches, name)
    att_b = np.concatenate([parts[0]["attitude"]] + [p["attitude"][1:] for p in parts[1:]])
    firings = int(np.count_nonzero(joined("switch_state")))
    return _finish(pl, states, att_b, final, bounds, seg, t_eval, switches, firings, name)


#: Most hold periods one run takes (a period of 1e-300 s would allocate for ever).
MAX_HOLDS = 10**7


def _hold_starts(period: float, t_end: float) -> np.ndarray:
    """Start times 0, T, 2T, … < t_end of the held intervals, at most MAX_HOLDS of them."""
    if t_end / period > MAX_HOLDS:
        raise ModelError("period", f"t_end/period = {t_end / period:.3g} hold periods, more than {MAX_HOLDS:.0e}: "
                                   "lengthen the period or shorten t_end")
    return np.arange(0.0, t_end, period)


def _changes(bounds: np.ndarray, seg: np.ndarray) -> np.ndarray:
    """Times where the held torque changes value."""
    if len(seg) < 2:
        return np.zeros(0)
    changed = np.any(seg[1:] != seg[:-1], axis=1)
    return bounds[1:-1][changed]


def _open_loop(law: OpenLoop, m: int, t_end: float) -> tuple[np.ndarray, np.ndarray]:
    tq = law.torque
    if not callable(tq) and (np.ndim(tq) == 0 or (np.shape(tq) == (3,) and law.period is None)):
        value = _torque_value(tq, m, "torque")
        return np.array([0.0, t_end]), value[None, :]
    starts = _hold_starts(float(law.period), t_end)  # type: ignore[arg-type]
    if callable(tq):
        values = np.array([_torque_value(tq(float(t)), m, f"torque({t:g})") for t in starts])
    else:
        samples = np.asarray(tq, dtype=float).reshape(len(np.asarray(tq)), -1)
        if samples.shape[1] != m:
            raise ModelError("torque", f"samples must have {m} column(s) for this model, got {samples.shape[1]}")
        values = np.zeros((len(starts), m))
        n = min(len(starts), len(samples))
        values[:n] = samples[:n]
    bounds = np.append(starts, t_end)
    return bounds, values


def _torque_value(value: Any, m: int, name: str) -> np.ndarray:
    arr = finite_array(value, name)
    if arr.ndim == 0:
        if m != 1:
            raise ModelError(name, "the three-axis model needs a (3,) torque, N·m")
        return arr.reshape(1)
    if arr.shape != (m,):
        raise ModelError(name, f"must be {'a float' if m == 1 else '(3,)'} N·m, got shape {arr.shape}")
    return arr


def _sampled(law: Sampled, pl: Plant, state0: np.ndarray, t_end: float, chunk: int,
             bar: Progress) -> tuple[np.ndarray, np.ndarray]:
    period = float(law.period)
    starts = _hold_starts(period, t_end)
    bounds = np.append(starts, t_end)
    values = np.zeros((len(starts), pl.axes))
    state = state0
    for j, t in enumerate(starts):
        if j and j % chunk == 0:
            bar.update(float(t))
        att, rate = pl.sensor(state[None, :])
        meas = np.array([att[0, 0], rate[0, 0]]) if pl.axes == 1 else np.vstack([att[0], rate[0]])
        values[j] = _torque_value(law.fn(float(t), meas), pl.axes, f"fn({t:g}, ...)")
        h = bounds[j + 1] - bounds[j]
        state = _core.phase_propagate(pl.native, state, values[j : j + 1], np.array([h]))["state"]
    return bounds, values


def assemble(
    pl: Plant,
    state0: np.ndarray,
    bounds: np.ndarray,
    seg: np.ndarray,
    t_eval: np.ndarray,
    switches: np.ndarray,
    firings: int,
    name: str,
) -> Simulation:
    """The :class:`Simulation` of a piecewise-constant torque history."""
    seg = np.ascontiguousarray(seg, dtype=float).reshape(len(bounds) - 1, pl.axes)
    # One pass of the closed forms over the segments for the output times and the
    # segment boundaries together (merged in time order, then split).
    times = np.concatenate([t_eval, bounds])
    order = np.argsort(times, kind="stable")
    sampled = np.empty((len(times), 2 * pl.axes + 2 * pl.n))
    sampled[order] = _core.phase_sample(pl.native, state0, bounds, seg, times[order])
    states, at_bounds = sampled[: len(t_eval)], sampled[len(t_eval) :]
    att_b, _ = pl.sensor(at_bounds)
    return _finish(pl, states, att_b, at_bounds[-1], bounds, seg, t_eval, switches, firings, name)


def _finish(pl: Plant, states: np.ndarray, att_b: np.ndarray, final: np.ndarray, bounds: np.ndarray, seg: np.ndarray,
            t_eval: np.ndarray, switches: np.ndarray, firings: int, name: str) -> Simulation:
    """The :class:`Simulation` from the states at t_eval (n_t, 2m + 2n), the sensor
    attitude at the segment bounds (n_seg + 1, m) and the final state.

    The sensor, modal deflections, energy, torque held, work (∫Γ·α̇ dt, exact per
    segment: Γ_k·Δα) and impulse come from one pass of the core."""
    m = pl.axes
    out = _core.phase_outputs(pl.native, states, (bounds, seg, att_b, t_eval))
    eta, deta = final[2 * m :: 2], final[2 * m + 1 :: 2]
    one = m == 1
    sq = (lambda a: a[:, 0]) if one else (lambda a: a)
    modal, modal_rate = (out["modal"][:, :, 0], out["modal_rate"][:, :, 0]) if one else (out["modal"], out["modal_rate"])
    return Simulation(
        t=t_eval,
        alpha=sq(out["alpha"]),
        rate=sq(out["rate"]),
        torque=sq(out["torque"]),
        rigid=sq(states[:, :m]),
        rigid_rate=sq(states[:, m : 2 * m]),
        modal=modal,
        modal_rate=modal_rate,
        switch_times=np.asarray(switches, dtype=float),
        firings=firings,
        impulse=float(out["impulse"][0]) if one else out["impulse"],
        bounds=bounds,
        segment_torque=sq(seg),
        energy=out["energy"],
        work=out["work"],
        modal_energy=0.5 * (deta**2 + (pl.omega * eta) ** 2),
        model_name=name,
        state=final,
    )


def _pd_simulation(pl: Plant, states: np.ndarray, final: np.ndarray, bounds: np.ndarray, seg: np.ndarray,
                   torque: np.ndarray, work: np.ndarray, impulse: float, t_eval: np.ndarray, switches: np.ndarray,
                   name: str) -> Simulation:
    """The :class:`Simulation` of a PD run: the core's states, torque and work (exact per
    arc) at t_eval, its arc bounds and the torque of its saturated arcs."""
    out = _core.phase_outputs(pl.native, states)
    eta, deta = final[2::2], final[3::2]
    return Simulation(
        t=t_eval, alpha=out["alpha"][:, 0], rate=out["rate"][:, 0], torque=torque, rigid=states[:, 0],
        rigid_rate=states[:, 1], modal=out["modal"][:, :, 0], modal_rate=out["modal_rate"][:, :, 0],
        switch_times=switches, firings=0, impulse=float(impulse), bounds=bounds, segment_torque=seg,
        energy=out["energy"], work=work, modal_energy=0.5 * (deta**2 + (pl.omega * eta) ** 2), model_name=name,
        state=final,
    )
