"""Cost per solution of the dense and structured routes against the craft's
structure, and the cost model ``solver="auto"`` chooses by.

Two workloads, both routes, one thread:

* a point of a fine portrait line: the hub mass swept over ±5 % (every element
  cached, the structured roots continued along the line); the process CPU time
  of a 450-point portrait less that of a 50-point one, over 400 (the call's
  fixed cost drops out);
* one modal solution (``_core.structured_modal``, every element's constrained
  modes solved, cold roots).

Each is the fastest of ``--repeats`` runs: the host is shared, and CPU time and
the minimum are what its load disturbs least. The craft: the bundled examples,
``benches/data/panels_platforms.toml``, and built ones with many small
appendages (solar panels) or few large ones (beams of many elements, modal
appendages of many modes).

Printed per craft: n (raw elastic coordinates), G (elements with elastic
coordinates), Σ n_e³, each route's measured µs and the model's prediction
(``_core.route_costs``), for both workloads. ``--fit`` refits the model's
constants (least squares on the relative error); they live in
``rust/core/src/structured/route_cost.rs``.

Run: ``python benches/bench_crossover.py [--repeats 3] [--fit]``.
"""

from __future__ import annotations

import argparse
import os
import pathlib
import time

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402  (after the thread pinning)

import flexcraft  # noqa: E402
from bench_structured import craft as panels  # noqa: E402  (hubs with distinct solar panels)
from flexcraft import _core  # noqa: E402

DATA = pathlib.Path(__file__).parent / "data"
FEW, MANY = 50, 450
HUB = {"mass": 2000.0, "inertia": [[3000.0, 0, 0], [0, 2500.0, 0], [0, 0, 2000.0]]}


def beams(n_beams: int, elements: int) -> flexcraft.Spacecraft:
    """Hub with ``n_beams`` distinct cantilevered beams of ``elements`` elements each."""
    out = []
    for i in range(n_beams):
        a = 2 * np.pi * i / n_beams
        c, s = float(np.cos(a)), float(np.sin(a))
        f = 1.0 + 0.2 * i / n_beams
        out.append({"name": f"b{i}", "root": [0.8 * c, 0.8 * s, 0.0], "axis": [c, s, 0.0], "normal": [0.0, 0.0, 1.0],
                    "length": 3.0 * f, "mass_per_length": 0.4, "bending": 900.0 * f, "bending_2": 700.0,
                    "tip_mass": 1.2, "elements": elements})
    return flexcraft.Spacecraft.from_dict({"spacecraft": {"name": f"beams{n_beams}x{elements}", "translation": "free"},
                                           "hub": HUB, "beam": out})


def modal(n_apps: int, modes: int) -> flexcraft.Spacecraft:
    """Hub with ``n_apps`` modal appendages of ``modes`` distinct modes each."""
    rng = np.random.default_rng(7)
    out = []
    for i in range(n_apps):
        freqs = np.sort(0.5 + 20 * rng.random(modes))
        # Γ = 0.8 L Q (L Lᵀ the rigid mass about the attachment, Q with
        # orthonormal rows): the modes claim 64 % of the appendage's mass.
        com = np.array([0.0, 0.0, 3.5])
        cx = np.array([[0, -com[2], com[1]], [com[2], 0, -com[0]], [-com[1], com[0], 0]])
        m_bb = np.block([[40.0 * np.eye(3), -40.0 * cx], [40.0 * cx, np.diag([55.0, 55.0, 20.0]) - 40.0 * cx @ cx]])
        q = np.linalg.qr(rng.normal(size=(modes, 6)))[0].T
        gamma = 0.8 * np.linalg.cholesky(m_bb) @ q
        out.append({"name": f"m{i}", "attach": [0.0, 0.0, 0.9 + 0.1 * i], "mass": 40.0,
                    "center_of_mass": [0.0, 0.0, 3.5], "inertia": [[55.0, 0, 0], [0, 55.0, 0], [0, 0, 20.0]],
                    "frequencies_hz": freqs.tolist(), "participation": gamma.tolist()})
    return flexcraft.Spacecraft.from_dict({"spacecraft": {"name": f"modal{n_apps}x{modes}", "translation": "free"},
                                           "hub": HUB, "modal_appendage": out})


def crafts() -> list[flexcraft.Spacecraft]:
    """Every craft measured: examples, the panels-and-platforms bench craft, built families."""
    out = [flexcraft.examples.load(name) for name in ("eo_smallsat", "geo_comsat", "station")]
    out.append(flexcraft.load(DATA / "panels_platforms.toml"))
    out += [panels(p) for p in (2, 4, 8, 12, 16, 20, 24, 32)]
    out += [beams(1, e) for e in (4, 8, 16, 24, 32)]
    out += [beams(g, e) for g, e in ((4, 4), (8, 4), (4, 8), (16, 2))]
    out += [modal(1, m) for m in (20, 50, 100, 150)]
    out += [modal(g, m) for g, m in ((4, 10), (8, 10), (4, 25), (10, 12))]
    return out


def fastest(fn, repeats: int) -> float:
    """Fastest process CPU seconds of ``fn()`` over ``repeats`` runs."""
    best = np.inf
    for _ in range(repeats):
        t0 = time.process_time()
        fn()
        best = min(best, time.process_time() - t0)
    return best


def point_cost(sc: flexcraft.Spacecraft, solver: str, repeats: int) -> float:
    """CPU seconds per point of a fine hub-mass line, the call's fixed cost removed."""
    m = sc.hub.mass

    def run(points: int) -> float:
        masses = np.linspace(0.95 * m, 1.05 * m, points)
        return fastest(lambda: flexcraft.portrait(sc, {"hub.mass": masses}, axis=None, progress=False,
                                                  solver=solver, threads=1), repeats)

    return max(run(MANY) - run(FEW), 0.0) / (MANY - FEW)


def modal_cost(sc: flexcraft.Spacecraft, solver: str, repeats: int) -> float:
    """CPU seconds of one modal solution (shapes skipped)."""
    craft, calls = sc.native(), 20 if sc.n_elastic < 50 else 3
    return fastest(lambda: [_core.structured_modal(craft, 1e-9, solver, False) for _ in range(calls)], repeats) / calls


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--fit", action="store_true", help="refit the model's constants from these measurements")
    args = ap.parse_args()
    print(f"structured kernels: {_core.STRUCTURED_KERNELS}; µs, measured / model")
    print(f"{'craft':<17s} {'n':>4s} {'G':>3s} {'Σn_e³':>7s} | {'portrait point: dense':>22s} {'structured':>15s} "
          f"{'auto':>5s} | {'modal call: dense':>18s} {'structured':>15s} {'auto':>5s}")
    rows = []
    for sc in crafts():
        sizes = [el.n_elastic for _, el in sc.elements() if el.n_elastic]
        n, cubes = sum(sizes), sum(s**3 for s in sizes)
        measured = [point_cost(sc, r, args.repeats) for r in ("dense", "structured")]
        measured += [modal_cost(sc, r, args.repeats) for r in ("dense", "structured")]
        model = [*_core.route_costs(sc.native()), *_core.route_costs(sc.native(), sweep=False)]
        rows.append((n, cubes, *measured))
        cells = [f"{m * 1e6:9.1f} / {p * 1e6:<9.1f}" for m, p in zip(measured, model)]
        auto = ["dense" if model[i] <= model[i + 1] else "struc" for i in (0, 2)]
        print(f"{sc.name:<17s} {n:4d} {len(sizes):3d} {cubes:7d} | {cells[0]:>22s} {cells[1]:>15s} {auto[0]:>5s} | "
              f"{cells[2]:>18s} {cells[3]:>15s} {auto[1]:>5s}")
    if args.fit:
        fit(np.array(rows))


def fit(rows: np.ndarray) -> None:
    """Least squares on the relative error of each of the model's terms."""
    n, cubes, dense, structured, _, structured_cold = rows.T
    one = np.ones_like(n)
    for name, terms, y in (("DENSE (n³, n², 1)", [n**3, n**2, one], dense),
                           ("STRUCTURED_CONTINUED (n², n, 1)", [n**2, n, one], structured),
                           ("STRUCTURED_COLD (n², n, 1), FRESH_ELEMENT (Σn_e³)", [n**2, n, one, cubes],
                            structured_cold)):
        t = np.column_stack(terms)
        coef = np.linalg.lstsq(t / y[:, None], one, rcond=None)[0]
        err = np.abs(t @ coef / y - 1)
        print(f"{name}: {', '.join(f'{c:.3g}' for c in coef)} (relative error median {np.median(err):.2f}, "
              f"max {np.max(err):.2f})")


if __name__ == "__main__":
    main()
