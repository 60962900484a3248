"""``flexcraft simulate FILE --axis x --law relay|pwpf|pd|open-loop``: a closed-loop run."""

from __future__ import annotations

import argparse

import numpy as np

from .common import add_file, add_json, add_single_axis, add_translation, load_spacecraft, print_json, save_figure

#: Most output samples of one run (each holds the full modal state).
MAX_SAMPLES = 10_000_000


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("simulate", help="fly a control law on the modal model (exact switching)")
    add_file(p)
    add_single_axis(p)
    p.add_argument("--law", choices=("open-loop", "relay", "pwpf", "pd"), default="open-loop")
    p.add_argument("--torque", type=float, default=0.01, help="open-loop torque or thrust level Γ_max, N·m")
    p.add_argument("--deadband", type=float, default=1e-3, help="relay dead band, rad")
    p.add_argument("--hysteresis", type=float, default=0.0, help="relay hysteresis, rad")
    p.add_argument("--lead", type=float, default=0.0, help="relay switching-line rate weight τ, s")
    p.add_argument("--min-on", type=float, default=0.0, help="relay minimum on-time, s")
    p.add_argument("--kp", type=float, default=None, help="PD/PWPF proportional gain, N·m/rad (default: J·(0.2 ω₁)²)")
    p.add_argument("--kd", type=float, default=None, help="PD/PWPF derivative gain, N·m·s/rad (default: J·0.2 ω₁·1.4)")
    p.add_argument("--torque-limit", type=float, default=np.inf, help="PD torque saturation, N·m")
    p.add_argument("--momentum-limit", type=float, default=None, help="PD wheel momentum limit, N·m·s")
    p.add_argument("--alpha0", type=float, default=0.0, help="initial attitude α0, rad")
    p.add_argument("--rate0", type=float, default=0.0, help="initial rate α̇0, rad/s")
    p.add_argument("--damping", type=float, default=0.0, help="modal damping ratio ζ of every mode")
    p.add_argument("--t-end", type=float, required=True, help="duration, s")
    p.add_argument("--samples", type=int, default=2001, help="output samples (default 2001)")
    p.add_argument("--band", type=float, default=None,
                   help="capture band, rad (default: the relay's dead band; none for other laws)")
    p.add_argument("--min-impulse-bit", type=float, default=None,
                   help="warn on thruster pulses below this impulse, N·m·s (default: off)")
    p.add_argument("--out", default=None, help="write the time histories to this figure (png, pdf, svg)")
    add_translation(p)
    add_json(p)
    p.set_defaults(run=run)


def make_law(args: argparse.Namespace, model) -> object:
    """The control law the options describe."""
    from ..control import PD, PWPF, OpenLoop, Relay

    if args.law == "open-loop":
        return OpenLoop(args.torque)
    if args.law == "relay":
        return Relay(args.torque, args.deadband, hysteresis=args.hysteresis, lead=args.lead, min_on=args.min_on)
    bandwidth = 0.2 * float(model.omega[0]) if model.n_modes else 0.1
    kp = args.kp if args.kp is not None else model.inertia * bandwidth**2
    kd = args.kd if args.kd is not None else model.inertia * 1.4 * bandwidth
    if args.law == "pwpf":
        return PWPF(args.torque, kp, kd)
    return PD(kp, kd, torque_limit=args.torque_limit, momentum_limit=args.momentum_limit)


def run(args: argparse.Namespace) -> int:
    from ..errors import ModelError
    from ..modal import modal_model
    from ..simulate import simulate

    if not 2 <= args.samples <= MAX_SAMPLES:
        raise ModelError("--samples", f"must be from 2 to {MAX_SAMPLES:.0e}, got {args.samples}")
    if not 0 < args.t_end < float("inf"):  # before linspace, which would warn on inf
        raise ModelError("--t-end", f"must be a finite time > 0 s, got {args.t_end}")
    sc = load_spacecraft(args.file)
    model = modal_model(sc, args.axis, translation=args.translation)
    law = make_law(args, model)
    sim = simulate(model, law, t_end=args.t_end, t_eval=np.linspace(0.0, args.t_end, args.samples),
                   x0=(args.alpha0, args.rate0), damping=args.damping, band=args.band,
                   min_impulse_bit=args.min_impulse_bit)
    if args.out:
        from matplotlib.figure import Figure

        from ..plot import closed_loop_history, time_history

        fig = Figure(figsize=(8, 9.5), layout="constrained")
        panels = fig.subplots(4, 1, sharex=True)
        closed_loop_history(sim, ax=panels[:3],
                            title=f"{sc.name}, axis {args.axis}, {args.law}: {sim._capture_line()}")
        time_history(sim, quantity="modal", ax=panels[3])
        panels[2].set_xlabel("")
        save_figure(fig, args.out, dpi=130)
    totals = {"firings": sim.firings, "impulse": sim.impulse, "pointing": sim.pointing(),
              "modal_energy": sim.modal_energy, "capture_time": sim.capture_time, "outcome": sim.outcome,
              "capture_band": sim.capture_band, "pulses": sim.pulses}
    if args.json:
        print_json({"axis": args.axis, "law": args.law, "t": sim.t, "alpha": sim.alpha, "rate": sim.rate,
                    "torque": sim.torque, "switch_times": sim.switch_times, **totals,
                    **({"figure": args.out} if args.out else {})})
        return 0
    print(f"{sc.name}, axis {args.axis}: {args.law} for {args.t_end:g} s ({model.n_modes} modes)")
    print(f"  switches {sim.switch_times.size}, firings {sim.firings}, impulse {sim.impulse:.6g} N·m·s")
    print(f"  |α| max {totals['pointing']['max']:.6g} rad, rms {totals['pointing']['rms']:.6g} rad")
    print(f"  residual flexible energy {np.sum(sim.modal_energy):.6g} J")
    print(f"  {sim._capture_line()}")
    if args.out:
        print(f"  wrote {args.out}")
    return 0


def demo_section(sc, out_dir: str, say) -> dict:
    """Gas-jet attitude capture about z with a relay, in the double phase plane (Figs. 6, 7, 9)."""
    import os

    from .. import plot
    from ..control import Relay
    from ..modal import modal_model
    from ..phase import alpha_star, double_phase_plane
    from ..simulate import simulate

    m = modal_model(sc, "z")
    # 10 N·m of thrust (two 10 N jets on a 0.5 m arm each), 0.05 rad initial error.
    # The rate term (lead) is what takes energy out: half the dominant period
    # captures geo_comsat in 43 s (lead 0 never does; see the simulation guide).
    gamma, f = 10.0, 10.0 / m.inertia
    period = 2 * np.pi / float(m.omega[int(np.argmax(m.alpha_c()))])
    law = Relay(gamma, 2e-3, hysteresis=5e-4, lead=0.5 * period, min_on=0.05)
    t_end = 20 * period
    sim = simulate(m, law, t_end=t_end, t_eval=np.linspace(0, t_end, 8001), x0=(0.05, 0.0))
    dpp = double_phase_plane(sim, m)
    figures = []
    for name, draw in (("double_phase_plane_z.png", lambda: plot.double_phase_plane(dpp)),
                       ("washout_plane_z.png", lambda: plot.washout_plane(dpp)),
                       ("lfs_phase_z.png", lambda: plot.lfs_phase(m, f))):
        ax = draw()
        path = os.path.join(out_dir, name)
        save_figure(ax.figure, path, dpi=130)
        figures.append(path)
    hist = os.path.join(out_dir, "relay_time_history_z.png")
    panels = plot.closed_loop_history(sim, title=f"{sc.name}: relay about z, {sim._capture_line()}")
    save_figure(panels[0].figure, hist, dpi=130)
    figures.append(hist)
    say(f"relay capture about z: {sim._capture_line()}; {sim.firings} firings, impulse {sim.impulse:.4g} N·m·s, "
        f"|α| ≤ {sim.pointing(after=t_end / 2)['max']:.3g} rad over the second half")
    say(f"dominant mode {dpp.dominant + 1}: ω_d = {dpp.omega_d:.4g} rad/s, χ = {dpp.chi:.3g}, ring width "
        f"w = {dpp.width:.3g} rad, α* = {alpha_star(m, f):.3g} rad")
    for p in figures:
        say(f"wrote {p}")
    return {"firings": sim.firings, "impulse": sim.impulse, "capture_time": sim.capture_time, "outcome": sim.outcome,
            "chi": dpp.chi, "width": dpp.width, "mean_radius": dpp.mean_radius, "figures": figures}
