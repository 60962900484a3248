"""Modal model of each bundled example: flexcraft against scipy.linalg.eigh.

Both run in this process on the same matrices: the baseline solves the
generalized eigenproblem K φ = ω² M of the condensed Lagrange model (what a
Python user would write after assembling M and K), flexcraft computes the whole
modal physical model (condensation, hub-free eigenproblem, excitability) from
the flat description. Prints medians and the ratio.

Run: ``python benches/bench_modal.py``.
"""

from __future__ import annotations

import statistics
import time

import scipy.linalg

import flexcraft


def median_time(fn, *, repeat: int = 7, min_time: float = 0.2) -> float:
    """Median seconds per call over ``repeat`` batches of at least ``min_time``."""
    fn()
    n = 1
    while True:
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        if time.perf_counter() - t0 >= min_time / repeat:
            break
        n *= 2
    samples = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        samples.append((time.perf_counter() - t0) / n)
    return statistics.median(samples)


def main() -> None:
    print(f"{'example':12s} {'coords':>6s} {'flexcraft µs':>13s} {'scipy eigh µs':>14s} {'ratio':>6s}")
    for name in flexcraft.examples.names():
        sc = flexcraft.examples.load(name)
        lag = flexcraft.lagrange_model(sc, condensed=True)
        t_fc = median_time(lambda: flexcraft.modal_model(sc, None))
        t_sp = median_time(lambda: scipy.linalg.eigh(lag.stiffness, lag.mass))
        print(f"{name:12s} {lag.mass.shape[0]:6d} {t_fc * 1e6:13.1f} {t_sp * 1e6:14.1f} {t_sp / t_fc:6.2f}")


if __name__ == "__main__":
    main()
