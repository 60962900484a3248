"""Dynamic portrait: flexcraft's Rust sweep against the two numpy/scipy baselines of
issue 5, measured in this run on the same machine.

Workload: every solar wing's sun-tracking drive angle swept over [0°, 180°)
(mirror-image wings negated, so all turn alike), all three control axes, modes
in frequency order. Per point each route produces ω_i and k_i,α for α = x, y, z.

Baselines (written as a Python user would, with the same head start flexcraft
gets: elements the sweep does not touch are assembled and condensed once, and so
is each wing's massless-combination condensation T, which the drive angle does
not change):

(a) the loop: per point, numpy builds each wing's point-mass blocks
    M = Σ m GᵀG, G = [−[ρ]×, I, S], condenses them with T, assembles the
    free-floating M and K and calls ``scipy.linalg.eigh(K, M)``; the six
    rigid-body modes come first, k_i,α = J_α x_iα² from the attitude rows of the
    mass-normalised eigenvectors.
(b) vectorised numpy: the same assembly batched over a chunk of points with
    einsum, batched Cholesky M = L Lᵀ, C = L⁻¹ K L⁻ᵀ, ``numpy.linalg.eigh`` on
    the stack, back-substitution.

Both baselines are checked against flexcraft before timing (max relative
difference of ω and of the largest k printed). The 2-D workload (drive angle ×
hub yaw inertia, 500 × 500) is timed for flexcraft only: its per-point cost is
compared with the baselines' per-point cost (the baselines' cost per point does
not depend on which parameters move). Speed-up 1 → 2 threads (medians of five
alternating runs) and linearity
(10,000 vs 250,000 points) are flexcraft's own.

Fine portraits of small craft (the dense route's per-point pipeline): a line of
10,000 points and a 200 × 200 grid, frequency and tracked order, one thread, for
``geo_comsat`` (drive angles × hub yaw inertia) and ``panels_platforms``
(``benches/data/panels_platforms.toml``: four hinged panels and two platforms on
a free hub, 14 coordinates; hinge stiffnesses × the first platform's mass),
against (c) batched numpy with every point's condensed M and K assembled
beforehand for free: Cholesky M = L Lᵀ, C = L⁻¹ K L⁻ᵀ, ``numpy.linalg.eigh`` on
the whole stack, k from the attitude rows of the eigenvectors. Each fine line
is followed by the core's per-stage cost on its first points (as ``cargo bench
--bench portrait`` prints it) and the CPU time per point outside those stages:
the sweep's set-up, the rows (α_c, LFS flags and margins, dominant mode), the
tracker's labels and MAC, the hand-over to numpy and the Python side.

Run: ``python benches/bench_portrait.py`` (``--quick`` for a smaller run, ``--fine`` for
the fine portraits only, ``--repeats N`` runs of each). Each fine line prints wall and
process CPU time per point (on a shared machine CPU time is the steadier of the two).
Environment: the baselines use OpenBLAS through numpy/scipy as installed;
``OPENBLAS_CORETYPE=Haswell`` makes OpenBLAS take its AVX2 kernels on an AVX-512
machine, to time them as on a CPU without AVX-512.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import scipy.linalg

import flexcraft
from flexcraft import Spacecraft


def _skew(v: np.ndarray) -> np.ndarray:
    """(..., 3) → (..., 3, 3) cross-product matrices."""
    z = np.zeros(v.shape[:-1])
    return np.stack([np.stack([z, -v[..., 2], v[..., 1]], -1), np.stack([v[..., 2], z, -v[..., 0]], -1),
                     np.stack([-v[..., 1], v[..., 0], z], -1)], -2)


class Problem:
    """What both baselines precompute once: the constant part and each wing's data."""

    def __init__(self, sc: Spacecraft) -> None:
        d = sc.to_dict()
        self.sc = sc
        wings = d.pop("solar_panel")
        rest = flexcraft.lagrange_model(Spacecraft.from_dict(d), condensed=True)
        self.n_rest = rest.mass.shape[0]
        a0 = np.asarray(wings[0]["axis"], dtype=float)
        self.signs = [1.0 if np.dot(a0, w["axis"]) > 0 else -1.0 for w in wings]
        self.wings = [self._wing(w) for w in wings]
        n = self.n_rest + 4 * len(wings)
        self.m0, self.k0 = np.zeros((n, n)), np.zeros((n, n))
        self.m0[: self.n_rest, : self.n_rest] = rest.mass
        self.k0[: self.n_rest, : self.n_rest] = rest.stiffness
        for i, w in enumerate(self.wings):
            s = self.n_rest + 4 * i
            self.k0[s : s + 4, s : s + 4] = w["t"].T @ w["k"] @ w["t"]
        self.key = "|".join(("-" if s < 0 else "") + f"solar_panel[{i}].drive_angle_deg" for i, s in enumerate(self.signs))

    @staticmethod
    def _wing(w: dict) -> dict:
        m = np.asarray(w["masses"], float)
        r1, r2, r3, r4 = np.asarray(w["lengths"], float)
        length = r1 + r2
        rows = np.array([[r1, 0, 0, 0, 0], [length, r2, 0, 0, 0], [length, r2, r3, 0, r3], [length, r2, 0, r4, r4]])
        b = np.asarray(w["bending"], float) / np.abs([r1, r2, r3, r4])
        k = np.zeros((5, 5))
        den = 4 * b[0] + 21 * b[1]
        k[0, 0], k[0, 1], k[1, 1] = 12 * b[0] * (b[0] + b[1]) / den, -6 * b[0] * b[1] / den, 12 * b[0] * b[1] / den
        k[1, 0] = k[0, 1]
        k[2, 2], k[3, 3], k[4, 4] = 3 * b[2], 3 * b[3], w["torsion"]
        m_ee = rows.T @ (m[:, None] * rows)
        mu, v = np.linalg.eigh(m_ee)
        null, q = v[:, :1], v[:, 1:]  # one massless combination
        t = q - null @ np.linalg.solve(null.T @ k @ null, null.T @ k @ q)
        axis = np.asarray(w["axis"], float) / np.linalg.norm(w["axis"])
        n0 = np.asarray(w["normal"], float)
        n0 = (n0 - axis * (n0 @ axis)) / np.linalg.norm(n0 - axis * (n0 @ axis))
        return {"m": m, "rows": rows, "k": k, "t": t, "axis": axis, "n0": n0,
                "root": np.asarray(w["root"], float), "r": (r1, length, r3, r4)}

    def assemble(self, gammas: np.ndarray, signs: list[float]) -> np.ndarray:
        """Mass matrices (N, n, n) at drive angles ``gammas`` (deg) of wing 0."""
        n_pts = len(gammas)
        m = np.broadcast_to(self.m0, (n_pts, *self.m0.shape)).copy()
        for i, (w, s) in enumerate(zip(self.wings, signs)):
            g = np.radians(s * gammas)[:, None]
            normal = w["n0"] * np.cos(g) + np.cross(w["axis"], w["n0"]) * np.sin(g)  # (N, 3)
            across = np.cross(w["axis"], normal)
            r1, length, r3, r4 = w["r"]
            tip = w["root"] + w["axis"] * length
            rho = np.stack([np.broadcast_to(w["root"] + w["axis"] * r1, normal.shape), np.broadcast_to(tip, normal.shape),
                            tip + across * r3, tip + across * r4], 1)  # (N, 4, 3)
            blocks = np.zeros((n_pts, 4, 3, 6 + 5))
            blocks[..., :3] = -_skew(rho)
            blocks[..., 3:6] = np.eye(3)
            blocks[..., 6:] = normal[:, None, :, None] * w["rows"][None, :, None, :]
            mb = np.einsum("b,pbik,pbil->pkl", w["m"], blocks, blocks)  # (N, 11, 11)
            tt = np.zeros((11, 10))
            tt[:6, :6] = np.eye(6)
            tt[6:, 6:] = w["t"]
            mc = tt.T @ mb @ tt
            s0 = self.n_rest + 4 * i
            idx = np.r_[0:6, s0 : s0 + 4]
            m[:, idx[:, None], idx] += mc
        return m

    def modal(self, lam: np.ndarray, x: np.ndarray, m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """ω and k (…, n_modes, 3) from eigenpairs of the free-free problem."""
        j_inv = np.linalg.inv(m[..., :6, :6])[..., :3, :3]
        j_axes = 1.0 / np.diagonal(j_inv, axis1=-2, axis2=-1)
        att = x[..., :3, 6:]
        return np.sqrt(np.maximum(lam[..., 6:], 0.0)), np.swapaxes(att**2, -1, -2) * j_axes[..., None, :]


def baseline_loop(pb: Problem, gammas: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    omega, k = [], []
    for g in gammas:
        m = pb.assemble(np.array([g]), pb.signs)[0]
        lam, x = scipy.linalg.eigh(pb.k0, m)
        w, kk = pb.modal(lam, x, m)
        omega.append(w)
        k.append(kk)
    return np.array(omega), np.array(k)


def baseline_batched(pb: Problem, gammas: np.ndarray, chunk: int = 2000) -> tuple[np.ndarray, np.ndarray]:
    omega, k = [], []
    for s in range(0, len(gammas), chunk):
        m = pb.assemble(gammas[s : s + chunk], pb.signs)
        low = np.linalg.cholesky(m)
        li = np.linalg.inv(low)
        c = li @ pb.k0 @ np.swapaxes(li, -1, -2)
        lam, y = np.linalg.eigh(c)
        x = np.swapaxes(li, -1, -2) @ y
        w, kk = pb.modal(lam, x, m)
        omega.append(w)
        k.append(kk)
    return np.concatenate(omega), np.concatenate(k)


_CPU: dict[int, float] = {}
PAIRS = 5


def timed(fn, *args, **kw):
    """Wall seconds and the result; the process CPU seconds go to ``_CPU[id(out)]``."""
    t0, c0 = time.perf_counter(), time.process_time()
    out = fn(*args, **kw)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    _CPU[id(out)] = cpu
    return wall, out


def run(name: str, n_pts: int, n_loop: int, n_batch: int, grid_2d: int | None) -> None:
    sc = flexcraft.examples.load(name)
    pb = Problem(sc)
    gammas = np.linspace(0.0, 180.0, n_pts, endpoint=False)
    check = gammas[:: max(1, n_pts // 50)]
    ref = flexcraft.portrait(sc, {pb.key: check}, axis=None, progress=False)
    for label, fn in (("(a)", baseline_loop), ("(b)", baseline_batched)):
        w, kk = fn(pb, check)
        dk = np.max(np.abs(kk - ref.k)) / np.max(ref.k)
        print(f"  check {label}: max |Δω|/ω = {np.max(np.abs(w - ref.omega) / ref.omega):.1e}, max |Δk|/k_max = {dk:.1e}")
    # 1 and 2 threads alternately, PAIRS times: medians, and the spread of the
    # pairwise ratios (a neighbour's burst on the shared host hits one run of a pair).
    runs: dict[int, list[tuple[float, float]]] = {1: [], 2: []}
    for _ in range(PAIRS):
        for th in (1, 2):
            t, p = timed(flexcraft.portrait, sc, {pb.key: gammas}, axis=None, progress=False, threads=th)
            runs[th].append((t, _CPU[id(p)]))
    t1, cpu1 = np.median(runs[1], axis=0)
    t2, cpu2 = np.median(runs[2], axis=0)
    pair_ratios = [a[0] / b[0] for a, b in zip(runs[1], runs[2])]
    ta, _ = timed(baseline_loop, pb, gammas[:n_loop])
    tb, _ = timed(baseline_batched, pb, gammas[:n_batch])
    per = {"flexcraft 1 thread": t1 / n_pts, "flexcraft 2 threads": t2 / n_pts, "(a) scipy loop": ta / n_loop,
           "(b) batched numpy": tb / n_batch}
    print(f"{name}: {pb.m0.shape[0]} coordinates (condensed), {n_pts} points "
          f"(baselines timed on {n_loop} and {n_batch})")
    for label, t in per.items():
        print(f"  {label:20s} {t * 1e6:9.2f} µs/point")
    best = per["flexcraft 2 threads"]
    print(f"  ratio vs (a): {per['(a) scipy loop'] / best:6.1f}x   vs (b): {per['(b) batched numpy'] / best:5.2f}x   "
          f"1→2 threads: {t1 / t2:4.2f}x (median of {PAIRS}; pairs {min(pair_ratios):4.2f}–{max(pair_ratios):4.2f})")
    # On a shared machine wall time depends on the load; CPU time does not. Equal
    # CPU time for 1 and 2 threads means no parallel overhead: 2x on two idle cores.
    print(f"  CPU time: {cpu1 / n_pts * 1e6:.2f} µs/point with 1 thread, {cpu2 / n_pts * 1e6:.2f} with 2 "
          f"(work ratio {cpu2 / cpu1:4.2f}); wall/CPU with 1 thread {t1 / cpu1:4.2f} (1.00 on an idle core)")
    if grid_2d:
        grid = {pb.key: np.linspace(0.0, 180.0, grid_2d), "hub.inertia[2][2]": np.linspace(0.8, 1.2, grid_2d) * sc.hub.inertia[2][2]}
        t_2d, p_2d = timed(flexcraft.portrait, sc, grid, axis=None, progress=False, threads=2)
        per2, cpu_per2 = t_2d / grid_2d**2, _CPU[id(p_2d)] / grid_2d**2
        print(f"  2-D {grid_2d}x{grid_2d}: {t_2d:.2f} s, {per2 * 1e6:.2f} µs/point; "
              f"ratio vs (a): {per['(a) scipy loop'] / per2:6.1f}x   vs (b): {per['(b) batched numpy'] / per2:5.2f}x")
        # Linearity in grid points: CPU time per point of the 2-D grid over the 1-D
        # sweep's (wall time on a shared machine mostly measures the neighbours).
        print(f"  linearity, {grid_2d**2} vs {n_pts} points: CPU per point {cpu_per2 / (cpu2 / n_pts):4.2f}, "
              f"wall per point {per2 / best:4.2f}")


BENCH_CRAFT = __import__("pathlib").Path(__file__).with_name("data") / "panels_platforms.toml"


def fine_sweeps(name: str, sc: Spacecraft, two_d: bool, n: int) -> dict[str, np.ndarray]:
    """The fine workloads' sweeps: a line of the first parameter, or an n × n grid (the first fastest)."""
    d = sc.to_dict()
    if name == "geo_comsat":
        signs = ["" if np.dot(w["axis"], d["solar_panel"][0]["axis"]) > 0 else "-" for w in d["solar_panel"]]
        first = ("|".join(f"{s}solar_panel[{i}].drive_angle_deg" for i, s in enumerate(signs)), np.linspace(0.0, 180.0, n))
        second = ("hub.inertia[2][2]", np.linspace(0.8, 1.2, n) * d["hub"]["inertia"][2][2])
    else:
        c0 = d["hinged_panel"][0]["stiffness"]
        first = ("hinged_panel[*].stiffness", np.linspace(0.5, 1.5, n) * c0)
        second = ("platform[0].mass", np.linspace(0.8, 1.2, n) * d["platform"][0]["mass"])
    return dict([second, first]) if two_d else dict([first])


def baseline_prebuilt(sc: Spacecraft, points: list[dict[str, float]]) -> tuple[float, float, np.ndarray, np.ndarray]:
    """(c): wall and CPU seconds per point of the batched solve on matrices assembled beforehand (untimed), ω, k."""
    nr = 6 if sc.translation == "free" else 3
    models = [flexcraft.lagrange_model(sc.with_values(pt), condensed=True) for pt in points]
    m = np.stack([lm.mass for lm in models])
    k = np.stack([lm.stiffness for lm in models])
    t0, c0 = time.perf_counter(), time.process_time()
    li = np.linalg.inv(np.linalg.cholesky(m))
    c = li @ k @ np.swapaxes(li, -1, -2)
    lam, y = np.linalg.eigh(c)
    x = np.swapaxes(li, -1, -2) @ y
    j_axes = 1.0 / np.diagonal(np.linalg.inv(m[:, :nr, :nr])[:, :3, :3], axis1=-2, axis2=-1)
    kk = np.swapaxes(x[:, :3, nr:] ** 2, -1, -2) * j_axes[:, None, :]
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    return wall / len(points), cpu / len(points), np.sqrt(np.maximum(lam[:, nr:], 0.0)), kk


def run_fine(name: str, n_line: int, n_grid: int, n_base: int, repeats: int) -> None:
    sc = flexcraft.load(BENCH_CRAFT) if name == "panels_platforms" else flexcraft.examples.load(name)
    line = fine_sweeps(name, sc, False, n_line)
    (key, values), = line.items()
    pts = [{path.lstrip("-"): (-v if path.startswith("-") else v) for path in key.split("|")}
           for v in values[:: max(1, n_line // n_base)]]
    if "[*]" in key:  # every hinge alike
        n_h = len(sc.to_dict()["hinged_panel"])
        pts = [{f"hinged_panel[{i}].stiffness": v for i in range(n_h) for v in p.values()} for p in pts]
    per_c, cpu_c, w_c, k_c = baseline_prebuilt(sc, pts)
    ref = flexcraft.portrait(sc, {key: values[:: max(1, n_line // n_base)]}, axis=None, progress=False, threads=1)
    print(f"{name}: {ref.n_modes} modes; check (c): max |Δω|/ω = {np.max(np.abs(w_c - ref.omega) / ref.omega):.1e}, "
          f"max |Δk|/k_max = {np.max(np.abs(k_c - ref.k)) / np.max(ref.k):.1e}")
    print(f"  (c) batched numpy, matrices prebuilt  {per_c * 1e6:7.2f} µs/point (CPU {cpu_c * 1e6:6.2f})")
    for label, sweeps in ((f"line {n_line}", line), (f"grid {n_grid}x{n_grid}", fine_sweeps(name, sc, True, n_grid))):
        for order in ("frequency", "tracked"):
            times, cpus = [], []
            for _ in range(repeats):
                t, p = timed(flexcraft.portrait, sc, sweeps, axis=None, order=order, solver="dense",
                             progress=False, threads=1)
                n_pts = int(np.prod(p.omega.shape[:-1]))
                times.append(t / n_pts)
                cpus.append(_CPU[id(p)] / n_pts)
            per, cpu = float(np.median(times)), float(np.median(cpus))
            st = stages(sc, sweeps, order, n_base)
            staged = sum(st[name] for name in STAGES)
            print(f"  flexcraft {label:14s} {order:9s} 1 thread {per * 1e6:7.2f} µs/point (CPU {cpu * 1e6:6.2f})"
                  f"   vs (c) {per_c / per:5.1f}x (CPU {cpu_c / cpu:5.1f}x)")
            print(f"    stages {' '.join(f'{name} {st[name] * 1e6:5.2f}' for name in STAGES)} = {staged * 1e6:5.2f} µs; "
                  f"outside them {(cpu - staged) * 1e6:5.2f} µs/point (CPU per point less the stages; "
                  f"pipeline {st['dense']}, fallback {st['general']} of the first {n_base} points)")


STAGES = ("assembly", "reduction", "eigen", "extraction")


def stages(sc: Spacecraft, sweeps: dict[str, np.ndarray], order: str, points: int) -> dict[str, float]:
    """The core's per-point stage costs over the first ``points`` points of a fine workload (its
    chunks of 20 points, each chunk's fastest of three runs): what a point costs inside the dense
    route's four stages, to set against the CPU time per point of the whole call."""
    from flexcraft import _core, _inputs
    from flexcraft._native import Criterion
    from flexcraft._sweep import sweep_spec

    spec = sweep_spec(sc, sweeps, order=order, solver="dense")
    return _core.portrait_stages(sc.native(None), spec, Criterion.of(_inputs.axis_index(None), 1.0, 1.0), points)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="smaller workloads (about a minute)")
    ap.add_argument("--fine", action="store_true", help="only the fine portraits of small craft (dense route)")
    ap.add_argument("--repeats", type=int, default=3, help="runs per fine workload (the median is printed)")
    args = ap.parse_args()
    quick = args.quick
    if not args.fine:
        baselines(quick)
    print(f"fine portraits of small craft on the dense route (medians of {args.repeats})")
    for name in ("geo_comsat", "panels_platforms"):
        if quick:
            run_fine(name, 2000, 60, 500, args.repeats)
        else:
            run_fine(name, 10_000, 200, 2000, args.repeats)


def baselines(quick: bool) -> None:
    """The drive-angle sweeps against the loop and batched baselines (a), (b)."""
    print("flexcraft portrait bench: drive-angle sweeps, three axes, frequency order")
    if quick:
        run("geo_comsat", 2000, 300, 2000, 100)
        run("station", 100, 20, 100, None)
    else:
        run("geo_comsat", 10_000, 1000, 10_000, 500)
        run("station", 1000, 100, 1000, None)


if __name__ == "__main__":
    main()
