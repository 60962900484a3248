"""Modal model of each bundled example: flexcraft against scipy.linalg.eigh.

Both run in this process on the same matrices: the baseline solves the
generalized eigenproblem K φ = ω² M of the condensed Lagrange model (what a
Python user would write after assembling M and K), flexcraft computes the whole
modal physical model (condensation, hub-free eigenproblem, excitability) from
the flat description. Prints medians and the ratio.

Run: ``python benches/bench_modal.py``.
"""

from __future__ import annotations


import scipy.linalg

import flexcraft
from timing import median_time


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
