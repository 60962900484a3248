"""Time responses of the modal model."""

from __future__ import annotations

from typing import Any

import numpy as np

from .base import axes


def step_response(result: Any, *, ax: Any = None, **style: Any) -> Any:
    """Hub attitude after a step: rigid ᾱ(t), flexible α̃(t) and total α(t).

    The paper's Fig. 8 compares the first two; the total is what the attitude
    sensor sees.

    Parameters
    ----------
    result : StepResponse
        From :meth:`ModalModel.step_response` of a single-axis model.
    ax : matplotlib Axes, optional
    **style
        Passed to every line (e.g. ``linewidth``).

    Returns
    -------
    matplotlib Axes
    """
    ax = axes(ax)
    if np.ndim(result.rigid) != 1:
        raise ValueError("step_response plots a single-axis StepResponse; pick one with modal_model(sc, axis=...)")
    ax.plot(result.t, result.rigid, label="rigid ᾱ(t)", color="C0", **style)
    ax.plot(result.t, result.flexible, label="flexible α̃(t)", color="C3", **style)
    ax.plot(result.t, result.total, label="total α(t)", color="k", linestyle="--", **style)
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("hub attitude (rad)")
    ax.set_title("Step response of the hub attitude")
    ax.grid(True, alpha=0.3)
    ax.legend()
    return ax


def closed_loop_history(sim: Any, *, ax: Any = None, title: str | None = None, **style: Any) -> Any:
    """A closed-loop run on three panels sharing the time axis: the attitude α
    with the capture band (a relay's dead band) and the capture instant, the
    rate α̇, and the exact torque history with the firing count and impulse.

    Parameters
    ----------
    sim : Simulation
        From :func:`flexcraft.simulate` (single- or three-axis).
    ax : sequence of three matplotlib Axes, optional
        Where to draw (attitude, rate, torque); default three stacked axes on
        a new figure.
    title : str, optional
        Default: the model, whether and when the run captured, the firings and
        the impulse.
    **style
        Passed to the attitude and rate lines.

    Returns
    -------
    (3,) ndarray of matplotlib Axes
        Attitude, rate and torque panels.
    """
    from matplotlib.figure import Figure

    if ax is None:
        panels = Figure(figsize=(8.0, 7.5), layout="constrained").subplots(3, 1, sharex=True)
    else:
        panels = np.asarray(ax, dtype=object).ravel()
        if panels.size != 3:
            from ..errors import ModelError

            raise ModelError("ax", f"must be three Axes (attitude, rate, torque), got {panels.size}")
    att, rate, torque = panels
    labels = ["x", "y", "z"] if np.ndim(sim.alpha) == 2 else [None]
    alpha, omega = np.reshape(sim.alpha, (len(sim.t), -1)), np.reshape(sim.rate, (len(sim.t), -1))
    for j, name in enumerate(labels):
        color = f"C{j}" if name else "k"
        att.plot(sim.t, alpha[:, j], color=color, label=f"α_{name}" if name else "α", **style)
        rate.plot(sim.t, omega[:, j], color=color, label=f"α̇_{name}" if name else "α̇", **style)
    if sim.capture_band is not None:
        for band in np.unique(sim.capture_band):
            for sign in (1, -1):
                att.axhline(sign * band, color="C3", linestyle="--", linewidth=1,
                            label=f"dead band ±{band:.3g} rad" if sign > 0 else None)
    if sim.capture_time is not None:
        att.axvline(sim.capture_time, color="C2", linewidth=1, label=f"captured at {sim.capture_time:.4g} s")
    seg = np.reshape(sim.segment_torque, (len(sim.bounds) - 1, -1))
    for j, name in enumerate(labels):
        # On-off laws: the exact constant-torque segments (no pulse falls between samples).
        if sim.firings:
            torque.stairs(seg[:, j], sim.bounds, color=f"C{j}" if name else "C2", baseline=None,
                          label=f"Γ_{name}" if name else "Γ")
        else:
            torque.plot(sim.t, np.reshape(sim.torque, (len(sim.t), -1))[:, j], color=f"C{j}" if name else "C2",
                        label=f"Γ_{name}" if name else "Γ")
    torque.plot([], [], " ", label=f"{sim.firings} firings, {np.sum(sim.impulse):.4g} N·m·s")
    att.set_ylabel("attitude α (rad)")
    rate.set_ylabel("rate α̇ (rad/s)")
    torque.set_ylabel("torque Γ (N·m)")
    torque.set_xlabel("time t (s)")
    for p in panels:
        p.grid(True, alpha=0.3)
        p.legend(fontsize="small", loc="upper right")
    att.set_title(title if title is not None else f"{sim.model_name or 'closed loop'}: {sim._capture_line()}")
    return panels
