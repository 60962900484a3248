"""Cost per modal solution (one portrait grid point) against the elastic size n:
the structured solver (hybrid coordinates + secular equation), the dense Rust
route and ``scipy.linalg.eigh(K, M)`` on the condensed Lagrange model, all
measured in this run. Prints µs per point, the ratios and the growth exponent
fitted over n = 50, 100, 200, 400 (cost ∝ n^p).

Three structured columns: one ``modal`` call (which solves every element's
constrained modes afresh); one point of a coarse portrait sweeping the hub mass
(16 points over ±5 %, elements cached, as in any sweep that leaves them alone),
next to the dense route in the same portrait; and one point of a fine portrait
(1024 points over ±5 %, the high-resolution line the structured route is for:
each point's roots start from the line's previous points). Everything runs on
one thread: BLAS is pinned to one (set before numpy loads), as the Rust routes
are per point. The ratios of the last two columns are scipy's and the dense
Rust route's cost per point over the fine portrait's.

The craft: a hub with n/4 different solar panels (four condensed coordinates
each) around it, so no constrained frequency repeats and the secular equation
has n roots (the same craft as ``benches/structured.rs``).

The structured route's kernels are printed first (``_core.STRUCTURED_KERNELS``):
``avx512`` or ``avx2`` where the CPU has them, else ``portable``; run with
``FLEXCRAFT_KERNELS=avx2`` or ``FLEXCRAFT_KERNELS=portable`` to time a slower
route on a faster machine.

Run: ``python benches/bench_structured.py``.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402  (after the thread pinning)
import scipy.linalg  # noqa: E402

import flexcraft  # noqa: E402
from flexcraft import _core  # noqa: E402
from timing import median_time  # noqa: E402

COARSE_POINTS = 16
FINE_POINTS = 1024


def sweep_point(sc: flexcraft.Spacecraft, solver: str, points: int = COARSE_POINTS) -> float:
    """Seconds per grid point of a one-thread portrait over the hub mass (±5 %)."""
    masses = np.linspace(1900.0, 2100.0, points)
    return median_time(lambda: flexcraft.portrait(sc, {"hub.mass": masses}, axis=None, progress=False,
                                                  solver=solver, threads=1), repeat=3, min_time=0.0) / points


def craft(n_panels: int) -> flexcraft.Spacecraft:
    """Hub with ``n_panels`` distinct solar panels (4 condensed coordinates each)."""
    panels = []
    for i in range(n_panels):
        a = 2 * np.pi * (i + 0.37 * (i % 3)) / n_panels
        c, s = float(np.cos(a)), float(np.sin(a))
        f = 1.0 + 0.3 * ((i * 7919) % 101) / 101
        panels.append({
            "name": f"p{i}", "root": [c, s, 0.1 * (i % 5)], "axis": [c, s, 0.0], "normal": [0.0, 0.0, 1.0],
            "drive_angle_deg": 10.0 * (i % 7), "masses": [20 * f, 18.0, 9 / f, 8.0],
            "lengths": [2.5 * f, 2.4, 1.0, -0.9 * f], "bending": [2000.0, 1800 * f, 500.0, 450.0],
            "torsion": 300 / f,
        })
    return flexcraft.Spacecraft.from_dict({
        "spacecraft": {"name": f"bench{n_panels}", "translation": "free"},
        "hub": {"mass": 2000.0, "inertia": [[3000.0, 0, 0], [0, 2500.0, 0], [0, 0, 2000.0]]},
        "solar_panel": panels,
    })


def main() -> None:
    sizes = [50, 100, 200, 400]
    rows = []
    print(f"structured kernels: {_core.STRUCTURED_KERNELS}")
    print(f"{'n':>4s} {'structured µs':>14s} {'dense Rust µs':>14s} {'scipy eigh µs':>14s} "
          f"{'dense/struct':>12s} {'scipy/struct':>12s} {'sweep struct':>12s} {'sweep dense':>12s} "
          f"{'scipy/sweep':>11s} {'fine sweep':>10s} {'scipy/fine':>10s} {'dense/fine':>10s}")
    for n in sizes:
        sc = craft(n // 4)
        flat = sc.flatten()
        args = (flat.translation, list(flat.kinds), flat.offsets, flat.params, 1e-9)
        lag = flexcraft.lagrange_model(sc, condensed=True)
        s = _core.structured_modal(*args, "structured", False)
        d = _core.modal(*args)
        assert np.allclose(s["omega"], d["omega"], rtol=1e-10, atol=0), "routes disagree"
        t_s = median_time(lambda: _core.structured_modal(*args, "structured", False))
        t_d = median_time(lambda: _core.modal(*args))
        t_p = median_time(lambda: scipy.linalg.eigh(lag.stiffness, lag.mass))
        w_s, w_d = sweep_point(sc, "structured"), sweep_point(sc, "dense")
        w_f = sweep_point(sc, "structured", FINE_POINTS)
        rows.append((n, t_s, t_d, t_p, w_s, w_d, w_f))
        print(f"{n:4d} {t_s * 1e6:14.0f} {t_d * 1e6:14.0f} {t_p * 1e6:14.0f} {t_d / t_s:12.2f} {t_p / t_s:12.2f} "
              f"{w_s * 1e6:12.0f} {w_d * 1e6:12.0f} {t_p / w_s:11.2f} {w_f * 1e6:10.0f} {t_p / w_f:10.2f} "
              f"{t_d / w_f:10.2f}")
    logn = np.log([r[0] for r in rows])
    for label, col in (("structured", 1), ("dense Rust", 2), ("scipy eigh", 3), ("sweep struct", 4),
                       ("sweep dense", 5), ("fine sweep", 6)):
        p = np.polyfit(logn, np.log([r[col] for r in rows]), 1)[0]
        print(f"growth exponent {label:10s}: {p:.2f}")


if __name__ == "__main__":
    main()
