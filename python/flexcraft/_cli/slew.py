"""``flexcraft slew FILE --axis z --angle-deg 10 --torque 10``: a vibration-free on-off slew."""

from __future__ import annotations

import argparse
import os
from typing import Any

import numpy as np

from .common import add_file, add_json, add_single_axis, add_translation, load_spacecraft, print_json, save_figure


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("slew", help="plan a rest-to-rest on-off slew that leaves the significant modes at rest")
    add_file(p)
    add_single_axis(p, "slew axis")
    p.add_argument("--angle-deg", type=float, required=True, help="slew angle, degrees")
    p.add_argument("--torque", type=float, required=True, help="thrust level Γ of the jets, N·m")
    p.add_argument("--objective", choices=("time", "propellant"), default="time",
                   help="minimum duration, or minimum on-time within --t-max (default time)")
    p.add_argument("--t-max", type=float, default=None, help="duration limit, s (needed for propellant)")
    p.add_argument("--threshold", type=float, default=0.1,
                   help="modes kept (and cancelled) have α_c > threshold·α_cd (default 0.1)")
    p.add_argument("--min-pulse", type=float, default=0.0, help="minimum on-time of a pulse, s")
    p.add_argument("--starts", type=int, default=64, help="starting points of the solve (default 64)")
    p.add_argument("--period", type=float, default=None,
                   help="fly on a thruster clock of this period, s (default: exact switching instants)")
    p.add_argument("--out", default=None, help="write the slew figure (png, pdf, svg)")
    add_translation(p)
    add_json(p)
    p.set_defaults(run=run)


def figure(flight: Any, reference: Any, title: str, path: str) -> None:
    """Four panels: the flexure plane of the dominant planned mode, the rigid
    phase plane, the torque and the modal amplitudes."""
    from matplotlib.figure import Figure

    from ..plot import slew_plane, time_history

    fig = Figure(figsize=(11, 8), layout="constrained")
    grid = fig.subplots(2, 2)
    slew_plane(flight, reference=reference, ax=grid[0, 0])
    sim = flight.simulation
    w = float(flight.omega[int(flight.plan.modes[np.argmax(flight.plan.alpha_c)])]) if len(flight.plan.modes) else 1.0
    ax = grid[0, 1]
    ax.plot(sim.rigid, sim.rigid_rate / w, color="C0", label="planned")
    rs = reference.simulation
    ax.plot(rs.rigid, rs.rigid_rate / w, "--", color="0.45", label="unplanned bang-bang")
    ax.set_xlabel("rigid attitude ᾱ (rad)")
    ax.set_ylabel(f"β̄ = ᾱ̇/ω_d (rad), ω_d = {w:.4g} rad/s")
    ax.set_title("Rigid mode: parabolas of eq. 16, rest to rest")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    time_history(sim, quantity="torque", ax=grid[1, 0])
    time_history(sim, quantity="modal", ax=grid[1, 1])
    fig.suptitle(title)
    save_figure(fig, path, dpi=130)


def run(args: argparse.Namespace) -> int:
    from ..errors import ModelError
    from ..modal import modal_model
    from ..slew import bang_bang, plan_slew

    if args.out:
        folder = os.path.dirname(os.path.abspath(args.out))
        if not os.path.isdir(folder):
            raise ModelError("--out", f"directory {folder} does not exist")
    sc = load_spacecraft(args.file)
    model = modal_model(sc, args.axis, translation=args.translation)
    angle = np.radians(args.angle_deg)
    plan = plan_slew(model, angle, args.torque, threshold=args.threshold, objective=args.objective,
                     t_max=args.t_max, min_pulse=args.min_pulse, starts=args.starts)
    flight = plan.fly(model, period=args.period)
    reference = bang_bang(model, angle, args.torque).fly(model, t_end=flight.simulation.t[-1], period=args.period)
    if args.out:
        figure(flight, reference, f"{sc.name}: {args.angle_deg:g}° slew about {args.axis} with {args.torque:g} N·m jets",
               args.out)
    kept = plan.modes
    report = {
        "axis": args.axis, "angle": angle, "torque": args.torque, "objective": args.objective,
        "duration": plan.duration, "rigid_time": plan.rigid_time, "on_time": plan.on_time, "impulse": plan.impulse,
        "firings": plan.firings, "bounds": plan.bounds, "levels": plan.levels, "switch_times": plan.switch_times,
        "modes": kept, "mode_numbers": np.asarray(kept) + 1, "omega": plan.omega, "alpha_c": plan.alpha_c,
        "residual": flight.residual, "relative_residual": flight.relative_residual,
        "bang_bang_residual": reference.residual, "final_angle": flight.final_angle, "final_rate": flight.final_rate,
        **({"figure": args.out} if args.out else {}),
    }
    if args.json:
        print_json(report)
        return 0
    print(f"{sc.name}, axis {args.axis}: {args.angle_deg:g}° slew with {args.torque:g} N·m jets "
          f"(minimum {args.objective}), {len(kept)} mode(s) cancelled: {', '.join(str(i + 1) for i in kept)}")
    print(f"  duration {plan.duration:.6g} s (rigid bang-bang {plan.rigid_time:.6g} s), on-time {plan.on_time:.6g} s, "
          f"impulse {plan.impulse:.6g} N·m·s, {plan.firings} firings")
    print("  switches (s): " + ", ".join(f"{t:.6g}" for t in plan.switch_times))
    for i in kept:
        print(f"  mode {i + 1}: ω = {model.omega[i]:.4g} rad/s, residual {flight.residual[i]:.3g} rad "
              f"({flight.relative_residual[i]:.2g} α_c), bang-bang leaves {reference.residual[i]:.3g} rad")
    others = np.setdiff1d(np.arange(model.n_modes), kept)
    if others.size:
        print(f"  other modes: largest residual {flight.residual[others].max():.3g} rad")
    if args.out:
        print(f"  wrote {args.out}")
    return 0


def demo_section(sc: Any, out_dir: str, say: Any) -> dict[str, Any]:
    """A 10° yaw slew with 10 N·m jets that leaves the significant modes at rest, against the bang-bang."""
    from ..modal import modal_model
    from ..slew import bang_bang, plan_slew

    m = modal_model(sc, "z")
    angle, gamma = np.radians(10.0), 10.0
    plan = plan_slew(m, angle, gamma)
    flight = plan.fly(m)
    reference = bang_bang(m, angle, gamma).fly(m, t_end=flight.simulation.t[-1])
    path = os.path.join(out_dir, "slew_z.png")
    figure(flight, reference, f"{sc.name}: vibration-free 10° yaw slew", path)
    kept = plan.modes
    say(f"10° yaw slew with 10 N·m jets: {plan.duration:.4g} s (rigid bang-bang {plan.rigid_time:.4g} s), "
        f"{plan.firings} firings, impulse {plan.impulse:.4g} N·m·s")
    for i in kept:
        say(f"  mode {i + 1} (ω = {m.omega[i]:.4g} rad/s): residual {flight.residual[i]:.2g} rad, "
            f"bang-bang leaves {reference.residual[i]:.3g} rad")
    say(f"wrote {path}")
    return {"duration": plan.duration, "rigid_time": plan.rigid_time, "impulse": plan.impulse,
            "switch_times": plan.switch_times, "modes": kept, "residual": flight.residual[kept],
            "bang_bang_residual": reference.residual[kept], "figures": [path]}
