"""Margins and flexible-mode classes per grid point, geo_comsat yaw (13 modes):
PD + second-order roll-off + one notch, sampled at T = 0.1 s with a 20 ms
computation delay. flexcraft's margin portrait (modal solve + loop analysis per
point, Rust, all cores) against a python-control loop measured in the same run
(per point: the sampled plant built from that point's modal model by c2d, the
loop, ``stability_margins`` and ``feedback`` poles).

Run: python benches/bench_loop.py [--points N]
"""

from __future__ import annotations

import argparse
import time

import control
import numpy as np

import flexcraft
from flexcraft.control import LinearController

T, DELAY, ZETA = 0.1, 0.02, 0.005
WINGS = "solar_panel[0].drive_angle_deg|-solar_panel[1].drive_angle_deg"


def python_control_point(model, ctl_d):
    n = model.n_modes
    a = np.zeros((2 + 2 * n, 2 + 2 * n))
    a[0, 1] = 1.0
    for i, w in enumerate(model.omega):
        a[2 + 2 * i, 3 + 2 * i] = 1.0
        a[3 + 2 * i, 2 + 2 * i] = -w * w
        a[3 + 2 * i, 3 + 2 * i] = -2 * ZETA * w
    b = np.zeros((2 + 2 * n, 1))
    b[1, 0] = 1.0 / model.inertia
    b[3::2, 0] = model.k / model.inertia
    c = np.zeros((1, 2 + 2 * n))
    c[0, 0] = 1.0
    c[0, 2::2] = 1.0
    g = control.c2d(control.ss(a, b, c, 0.0), T, "zoh")
    loop = g * ctl_d
    margins = control.stability_margins(loop, returnall=True)
    poles = control.feedback(loop, 1).poles()
    return margins, poles


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--points", type=int, default=20000)
    ap.add_argument("--reference", type=int, default=20)
    args = ap.parse_args()
    sc = flexcraft.examples.load("geo_comsat")
    m0 = flexcraft.modal_model(sc, axis="z")
    ctl = LinearController.from_bandwidth(m0.inertia, 0.02, 0.7, rolloff=(2, 0.2), notches=[(1.12, 0.05, 0.5)])
    # The reference rounds the 20 ms delay up to one period (python-control has no fractional ZOH delay).
    ctl_d = control.ss(ctl.to_control(T)) * control.tf([1.0], [1.0, 0.0], T)
    # (python-control's cost does not depend on the drive angle: the base model stands for every point.)
    t0, c0 = time.perf_counter(), time.process_time()
    for _ in range(args.reference):
        python_control_point(m0, ctl_d)
    ref = (time.perf_counter() - t0) / args.reference
    ref_cpu = (time.process_time() - c0) / args.reference
    grid = {WINGS: np.linspace(0.0, 180.0, args.points)}
    t0, c0 = time.perf_counter(), time.process_time()
    mp = flexcraft.margin_portrait(sc, grid, ctl, axis="z", damping=ZETA, sample_time=T, delay=DELAY, progress=False)
    ours = (time.perf_counter() - t0) / args.points
    ours_cpu = (time.process_time() - c0) / args.points
    print(f"python benches/bench_loop.py --points {args.points} --reference {args.reference}")
    print(f"geo_comsat yaw, {m0.n_modes} modes, PD + roll-off 2 + notch, T = {T} s, delay {DELAY} s")
    # CPU time (all threads) as well as wall time: on a shared machine the wall time
    # holds other people's work. CPU time per point is the cost per point and thread;
    # two free cores run two threads, so 10^6 points take 10^6 × that / 2.
    print(f"python-control loop: {ref * 1e6:9.1f} µs/point wall, {ref_cpu * 1e6:9.1f} CPU ({args.reference} points)")
    print(f"margin_portrait:     {ours * 1e6:9.2f} µs/point wall, {ours_cpu * 1e6:9.2f} µs CPU per point and thread "
          f"({args.points} points, stable at {int(mp.stable.sum())})")
    print(f"ratio: {ref / ours:.0f}x wall, {ref_cpu / ours_cpu:.0f}x CPU; 10^6 points: {ours_cpu * 1e6 / 2:.0f} s on "
          f"two free cores ({ours * 1e6:.0f} s of wall time at this run's rate)")


if __name__ == "__main__":
    main()
