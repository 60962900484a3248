"""The paper's double phase plane figures (Figs. 6, 7, 9) and closed-loop time histories."""

from __future__ import annotations

from typing import Any

import numpy as np

from .._inputs import finite_array
from .._validate import choice
from ..errors import ModelError
from ..phase import EquivalentProcess
from .base import axes, instance

_QUANTITIES = {
    "alpha": ("alpha", "attitude α (rad)"),
    "rate": ("rate", "rate α̇ (rad/s)"),
    "torque": ("torque", "torque Γ (N·m)"),
    "modal": ("modal", "modal amplitudes α̃_i (rad)"),
}


def double_phase_plane(dpp: Any, *, ax: Any = None, **style: Any) -> Any:
    """Fig. 6: the rigid trajectory (ᾱ, β̄) and the dominant flexure circle
    drawn about the moving rigid point, i.e. the describing point
    (ᾱ + α̃_d, β̄ + β̃_d) of the true motion; for a relay run, its switching
    lines σ = α + τω_d β = ±δ (fire) and ±(δ − h) (stop).

    Parameters
    ----------
    dpp : DoublePhasePlane
    ax : matplotlib Axes, optional
    **style
        Matplotlib line properties passed to both trajectories.

    Returns
    -------
    matplotlib Axes
        The axes drawn on.
    """
    ax = axes(ax)
    ax.plot(dpp.rigid, dpp.rigid_beta, color="C0", label="rigid mode (ᾱ, β̄)", **style)
    ax.plot(dpp.rigid + dpp.flex, dpp.rigid_beta + dpp.flex_beta, color="C3",
            label=f"with mode {dpp.dominant + 1} (ᾱ + α̃_d, β̄ + β̃_d)", **style)
    ax.plot(dpp.rigid[-1:], dpp.rigid_beta[-1:], "o", color="C0")
    _switching_lines(ax, dpp)
    ax.set_xlabel("attitude (rad)")
    ax.set_ylabel(f"scaled rate β = α̇/ω_d (rad), ω_d = {dpp.omega_d:.4g} rad/s")
    ax.set_title("Double phase plane (rigid mode and dominant flexure mode)")
    ax.grid(True, alpha=0.3)
    ax.legend()
    return ax


def _switching_lines(ax: Any, dpp: Any) -> None:
    """A relay's lines σ = α + τ α̇ = ±δ and ±(δ − h) in the (α, β = α̇/ω_d) plane."""
    from ..control import Relay, per_axis

    if not isinstance(dpp.law, Relay):
        return
    db, hy, lead = (float(per_axis(getattr(dpp.law, f), 1, f)[0]) for f in ("deadband", "hysteresis", "lead"))
    for level, style, what in ((db, "-", f"fire: σ = ±δ = ±{db:.3g} rad"),
                               (db - hy, ":", f"stop: σ = ±(δ − h) = ±{db - hy:.3g} rad")):
        if what.startswith("stop") and hy == 0:
            continue
        for sign in (1, -1):
            label = what if sign > 0 else None
            if lead > 0:  # α + τ ω_d β = ±level: slope −1/(τ ω_d)
                ax.axline((sign * level, 0.0), slope=-1.0 / (lead * dpp.omega_d), color="C2", linestyle=style,
                          linewidth=1, label=label)
            else:
                ax.axvline(sign * level, color="C2", linestyle=style, linewidth=1, label=label)


def washout_plane(dpp: Any, *, equivalent: Any = None, ax: Any = None, **style: Any) -> Any:
    """Fig. 7: the composite flexure trajectory Σα̃_i about the rigid point: a
    noisy ring of mean radius ρ̄ and width w = χ α̃_cd (eq. 20), drawn in the
    modal plane (α̃ − Σα̃_c(u), β̃) with the ring's bounds ρ̄ ± w/2.

    With ``equivalent``, also the paper's simplified ring (eq. 21): the
    dominant mode's circle (α̃_d − α̃_cd(u), β̃_d) plus the equivalent
    narrow-band process (α_r, β_r) sampled at the simulation's times, the
    last line drawn.

    Parameters
    ----------
    dpp : DoublePhasePlane
    equivalent : EquivalentProcess, optional
        From :func:`flexcraft.phase.equivalent_process` on the same model
        (its ``omega_d`` must be the plane's ω_d).
    ax : matplotlib Axes, optional
    **style
        Matplotlib line properties passed to the trajectory.

    Returns
    -------
    matplotlib Axes
        The axes drawn on.
    """
    ax = axes(ax)
    ax.plot(dpp.composite - dpp.composite_centre, dpp.composite_beta, color="C3", linewidth=0.6, label="Σ α̃_i (composite)", **style)
    th = np.linspace(0, 2 * np.pi, 361)
    r = dpp.mean_radius
    ax.plot(r * np.cos(th), r * np.sin(th), "k--", linewidth=1, label=f"mean radius ρ̄ = {r:.3g} rad")
    for edge in (r - dpp.width / 2, r + dpp.width / 2):
        ax.plot(edge * np.cos(th), edge * np.sin(th), color="0.5", linewidth=0.8)
    if instance(equivalent, "equivalent", EquivalentProcess, "an EquivalentProcess (phase.equivalent_process) or None"):
        if abs(equivalent.omega_d - dpp.omega_d) > 1e-12 * dpp.omega_d:
            raise ModelError("equivalent", f"scales β by ω_d = {equivalent.omega_d:.6g} rad/s, the plane by "
                                           f"{dpp.omega_d:.6g} rad/s: build both from the same model")
        alpha_r, beta_r = equivalent.at(dpp.t)
        ax.plot(dpp.flex - dpp.centre + alpha_r, dpp.flex_beta + beta_r, color="C0", linewidth=0.6,
                label=f"mode {dpp.dominant + 1} + equivalent process (eq. 21)", **style)
    # Equal scales by shrinking the box (not the data limits, which would widen
    # the x axis after its ticks were chosen for the box), ticks as many as the
    # box holds, their power of ten set apart: the labels never run together.
    ax.set_aspect("equal", adjustable="box")
    from matplotlib.ticker import MaxNLocator, ScalarFormatter

    for axis in (ax.xaxis, ax.yaxis):
        axis.set_major_locator(MaxNLocator(nbins="auto", steps=[1, 2, 2.5, 5, 10]))
        fmt = ScalarFormatter(useMathText=True)
        fmt.set_powerlimits((-2, 2))
        axis.set_major_formatter(fmt)
    ax.set_xlabel("α̃ − α̃_cΣ(u) (rad)")
    ax.set_ylabel("β̃ = α̃̇/ω_d (rad)")
    ax.set_title(f"Wash-out double phase plane: χ = {dpp.chi:.3g}, w = {dpp.width:.3g} rad")
    ax.grid(True, alpha=0.3)
    ax.legend()
    return ax


def lfs_phase(model: Any, f: float = 1.0, *, mode: int = 0, ax: Any = None, **style: Any) -> Any:
    """Fig. 9: the rigid parabola α̇² = 2fα (eq. 26) and the first mode's
    ellipse α̇²/ω² + (α − α_c)² = α_c² (eq. 27), in (α, α̇/ω), with their
    crossing α* = 2f(k − 1)/ω² (eq. 28) and the focus F = f/2.

    Parameters
    ----------
    model : ModalModel
        A single-axis model.
    f : float, rad/s²
        Control acceleration Γ/J.
    mode : int, default 0
        The flexure mode (0: the lowest).
    ax : matplotlib Axes, optional
    **style
        Matplotlib line properties passed to the ellipse and the parabola.

    Returns
    -------
    matplotlib Axes
        The axes drawn on.
    """
    from .._inputs import plane_mode
    from ..phase import alpha_star

    f = float(finite_array(f, "f", ndim=0))
    w, k = plane_mode(model, mode)
    ac = f * k / w**2
    if not np.isfinite(2 * abs(f) * max(2.2 * abs(ac), abs(f))):  # the parabola's α̇² = 2fα at its far end
        raise ModelError("f", f"is too large to draw: {f!r} rad/s² (α̃_c = {ac:.3g} rad)")
    ax = axes(ax)
    th = np.linspace(0, 2 * np.pi, 361)
    ax.plot(ac + ac * np.cos(th), ac * np.sin(th), color="C3", label=f"mode {mode + 1}: ellipse (27)", **style)
    amax = max(2.2 * ac, f)
    a = np.linspace(0, amax, 400)
    beta = np.sqrt(2 * f * a) / w
    ax.plot(a, beta, color="C0", label="rigid: parabola (26)", **style)
    ax.plot(a, -beta, color="C0", **style)
    ax.plot([f / 2], [0], "s", color="C0", label=f"F = f/2 = {f / 2:.3g}")
    if k > 1:
        s = alpha_star(model, f, mode=mode)
        ax.plot([s, s], [np.sqrt(2 * f * s) / w, -np.sqrt(2 * f * s) / w], "ko", label=f"α* = {s:.3g} rad (28)")
    ax.set_xlabel("attitude α (rad)")
    ax.set_ylabel("α̇/ω (rad)")
    ax.set_title(f"LFS test: k = {k:.3g} (π²/4 = 2.47), ω² = {w**2:.3g} vs 2k = {2 * k:.3g}")
    ax.grid(True, alpha=0.3)
    ax.legend()
    return ax


def time_history(sim: Any, *, quantity: str = "alpha", ax: Any = None, **style: Any) -> Any:
    """A closed-loop time history: ``"alpha"``, ``"rate"``, ``"torque"`` or ``"modal"``.

    Switching instants are marked on the torque plot.

    Parameters
    ----------
    sim : Simulation
    quantity : {"alpha", "rate", "torque", "modal"}
    ax : matplotlib Axes, optional
    **style
        Matplotlib line properties passed to every curve.

    Returns
    -------
    matplotlib Axes
        The axes drawn on.

    Raises
    ------
    ModelError
        An unknown ``quantity``.
    """
    choice(quantity, "quantity", tuple(sorted(_QUANTITIES)))
    ax = axes(ax)
    field, label = _QUANTITIES[quantity]
    y = getattr(sim, field)
    if quantity == "modal":
        for i in range(y.shape[1]):
            ax.plot(sim.t, y[:, i], label=f"mode {i + 1}", **style)
        if y.shape[1]:
            ax.legend(fontsize="small", ncols=2)
    elif quantity == "torque":
        ax.step(sim.t, y, where="post", color="C2", **style)
    else:
        ax.plot(sim.t, y, color="k", **style)
    ax.set_xlabel("time t (s)")
    ax.set_ylabel(label)
    ax.grid(True, alpha=0.3)
    return ax
