"""Exact propagation and closed-loop runs against numpy and solve_ivp, measured in one run.

1. 1000 modes × 10,000 intervals of piecewise-constant torque: flexcraft (Rust,
   closed form) vs the same closed form vectorised over modes in numpy.
2. A 10-mode relay closed loop: flexcraft (exact switching) vs solve_ivp
   (DOP853 with terminal events, restarted at every switch), at the accuracy
   flexcraft reaches (switch times to 1e-8 s).

Medians of repeated calls; the closed loop's two sides are timed in alternation
(rounds of 101 flexcraft calls and one solve_ivp run) so that both see the same
load of a shared machine. Run: python benches/bench_phase.py
"""

from __future__ import annotations

import time

import numpy as np
from scipy.integrate import solve_ivp

from flexcraft.control import Relay
from flexcraft.modal import ModalModel
from flexcraft.phase import propagate
from flexcraft.simulate import simulate


def model(n, seed=0):
    rng = np.random.default_rng(seed)
    omega = np.sort(rng.uniform(0.2, 20.0, n))
    k = rng.uniform(0.01, 1.0, n)
    return ModalModel(axis="x", omega=omega, k=k, inertia=500.0, participation=np.sqrt(k / 500), mechanism_k=np.zeros(0),
                      mechanism_participation=np.zeros(0), clusters=(), translation="free", name="bench")


def median(fn, repeat=5):
    """Median wall time (s) of ``repeat`` calls, and the last result."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times)), out


def interleaved(fast, slow, rounds=3, per_round=101):
    """Medians of ``fast`` and ``slow`` measured in alternation: each round times
    ``per_round`` calls of ``fast`` (after one warm-up call) then one of ``slow``,
    so that both see the same load of a shared machine. Returns the two medians
    (s) and the last results."""
    fast()
    t_fast, t_slow = [], []
    for _ in range(rounds):
        for _ in range(per_round):
            t0 = time.perf_counter()
            out_fast = fast()
            t_fast.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        out_slow = slow()
        t_slow.append(time.perf_counter() - t0)
    return float(np.median(t_fast)), out_fast, float(np.median(t_slow)), out_slow


def numpy_closed_form(m, torque, dt):
    w, c = m.omega, np.sqrt(m.k / m.inertia)
    x = np.zeros_like(w)
    v = np.zeros_like(w)
    th, om = 0.0, 0.0
    att = np.empty(len(dt) + 1)
    att[0] = 0.0
    for j, (tq, h) in enumerate(zip(torque, dt)):
        s = c * tq / w**2
        cs, sn = np.cos(w * h), np.sin(w * h)
        y = x - s
        x, v = s + y * cs + v / w * sn, v * cs - w * y * sn
        th, om = th + om * h + 0.5 * tq / m.inertia * h * h, om + tq / m.inertia * h
        att[j + 1] = th + c @ x
    return att


def relay_ivp(m, law, x0, t_end):
    """Reference closed loop by solve_ivp with events, restarted at each switch."""
    w, k, j = m.omega, m.k, m.inertia
    y = np.zeros(2 + 2 * len(w))
    y[:2] = x0
    t, u, switches = 0.0, 0, []
    db, hy, tau, gam = law.deadband, law.hysteresis, law.lead, law.torque

    def sigma(_t, s):
        return s[0] + s[2::2].sum() + tau * (s[1] + s[3::2].sum())

    s0 = sigma(0.0, y)
    if abs(s0) > db:  # outside the dead band at the start: fire at once
        u = -int(np.sign(s0))
        switches.append(0.0)

    while t < t_end:
        f = u * gam / j

        def rhs(_t, s, f=f):
            ds = np.empty_like(s)
            ds[0], ds[1] = s[1], f
            ds[2::2] = s[3::2]
            ds[3::2] = k * f - w**2 * s[2::2]
            return ds

        if u == 0:
            evs = [lambda t_, s: sigma(t_, s) - db, lambda t_, s: sigma(t_, s) + db]
            nxt = [-1, 1]
        else:
            evs = [lambda t_, s, u=u: sigma(t_, s) + u * (db - hy)]
            nxt = [0]
        for e in evs:
            e.terminal = True
        sol = solve_ivp(rhs, (t, t_end), y, method="DOP853", rtol=1e-12, atol=1e-15, events=evs)
        y = sol.y[:, -1]
        hit = [i for i, te in enumerate(sol.t_events) if len(te)]
        if not hit:
            break
        i = hit[0]
        t = float(sol.t_events[i][0])
        y = sol.y_events[i][0]
        u = nxt[i]
        switches.append(t)
    return np.array(switches)


def main():
    m = model(1000)
    rng = np.random.default_rng(1)
    n = 10_000
    torque = rng.choice([-1.0, 0.0, 1.0], n)
    dt = np.full(n, 0.05)
    t_rust, p = median(lambda: propagate(m, torque, dt), repeat=11)
    t_np, att = median(lambda: numpy_closed_form(m, torque, dt), repeat=3)
    err = np.max(np.abs(p.alpha - att)) / np.max(np.abs(att))
    print(f"1000 modes × 10000 intervals: flexcraft {t_rust * 1e3:.1f} ms, numpy {t_np * 1e3:.1f} ms, "
          f"ratio {t_np / t_rust:.1f}× (max rel. difference {err:.1e})")

    m10 = model(10, seed=2)
    m10 = ModalModel(**{**m10.__dict__, "omega": m10.omega / 4, "k": m10.k / 4, "participation": np.sqrt(m10.k / 4 / 500)})
    law = Relay(5.0, 2e-3, hysteresis=5e-4, lead=2.0)
    t_end = 100.0
    t_fc, sim, t_ivp, sw = interleaved(lambda: simulate(m10, law, t_end=t_end, t_eval=np.array([0.0, t_end]), x0=(0.02, 0.0)),
                                       lambda: relay_ivp(m10, law, (0.02, 0.0), t_end))
    n_cmp = min(len(sw), len(sim.switch_times))
    dev = np.max(np.abs(sw[:n_cmp] - sim.switch_times[:n_cmp])) if n_cmp else np.nan
    print(f"10-mode relay, {t_end:g} s, {len(sim.switch_times)} switches: flexcraft {t_fc * 1e3:.2f} ms, "
          f"solve_ivp {t_ivp * 1e3:.0f} ms, ratio {t_ivp / t_fc:.0f}× (switch times agree to {dev:.1e} s "
          f"over the first {n_cmp})")


if __name__ == "__main__":
    main()
