"""The vibration-free slew in the double phase plane: the flexure point of a mode
circles the centres α_c·u(t) and is brought back to the origin at the last switch."""

from __future__ import annotations

from typing import Any

import numpy as np

from .._inputs import whole
from ..slew import SlewFlight
from .base import axes, instance


def _mode(flight: Any, mode: int | None) -> int:
    plan = flight.plan
    if mode is not None:
        return whole(mode, "mode", 0, flight.simulation.modal.shape[1] - 1)
    if len(plan.modes):
        return int(plan.modes[int(np.argmax(plan.alpha_c))])
    return int(np.argmax(flight.alpha_c))


def slew_plane(flight: Any, *, reference: Any = None, mode: int | None = None, ax: Any = None, **style: Any) -> Any:
    """The flexure plane (α̃_d, β̃_d = α̃̇_d/ω_d) of one mode during a slew.

    Arcs are circles about α_cd·u (u = +1, 0, −1 while the jets accelerate,
    coast and brake, eq. 17); the switches (dots) are timed so that the
    planned trajectory ends at rest at the origin. A ``reference`` flight (the
    unplanned bang-bang, say) is drawn dashed, with the circle of the
    vibration it leaves.

    Parameters
    ----------
    flight : SlewFlight
        From :meth:`SlewPlan.fly`.
    reference : SlewFlight, optional
        Another flight of the same model to compare with.
    mode : int, optional
        Mode index of the flown model (default: the planned mode of largest α_c).
    ax : matplotlib Axes, optional
    **style
        Passed to the planned trajectory.

    Returns
    -------
    matplotlib Axes
    """
    instance(reference, "reference", SlewFlight, "a SlewFlight (fly_slew of another plan) or None")
    ax = axes(ax)
    d = _mode(flight, mode)
    sim = flight.simulation
    w = float(flight.omega[d])
    ac = float(flight.alpha_c[d])
    ax.plot(sim.modal[:, d], sim.modal_rate[:, d] / w, color="C3", label="planned slew", **style)
    sw = flight.plan.switch_times
    ax.plot(np.interp(sw, sim.t, sim.modal[:, d]), np.interp(sw, sim.t, sim.modal_rate[:, d]) / w, "o",
            color="C3", markersize=4, label=f"switches ({len(sw)})")
    if reference is not None:
        rs = reference.simulation
        ax.plot(rs.modal[:, d], rs.modal_rate[:, d] / w, "--", color="0.45", linewidth=0.9,
                label="unplanned bang-bang" if reference.plan.objective == "rigid" else f"{reference.plan.objective} slew")
        r = float(reference.residual[d])
        th = np.linspace(0, 2 * np.pi, 241)
        ax.plot(r * np.cos(th), r * np.sin(th), ":", color="0.45", linewidth=0.9,
                label=f"its residual {r:.3g} rad")
    ax.plot([-ac, 0.0, ac], [0.0, 0.0, 0.0], "k+", markersize=9, label="centres α_c·u, u = −1, 0, +1")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel(f"α̃_{d + 1} (rad)")
    ax.set_ylabel(f"β̃_{d + 1} = α̃̇/ω (rad), ω = {w:.4g} rad/s")
    res = float(flight.residual[d])
    ax.set_title(f"Slew in the flexure plane of mode {d + 1}: residual {res:.2g} rad ({res / ac:.1g} α_c)"
                 if ac > 0 else f"Slew in the flexure plane of mode {d + 1}")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    return ax

