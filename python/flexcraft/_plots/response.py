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
