"""Refinement beyond the grid: accuracy against a uniform grid 100× finer, and its
cost against the grid's.

1. Accuracy. ``geo_comsat``'s yaw portrait over panel length × drive angle (both
   wings turned alike), coarse grid 11 × 19, LFS boundary refined to 1e-9 of each
   range. The uniform grid 100× finer (1001 × 1801 points) is computed where the
   comparison needs it, along every line of the coarse grid (the crossings a
   refined boundary holds lie on those lines); its boundary there is the linear
   interpolation of S between neighbouring fine points. Printed: the number of
   crossings each finds (they must agree), the largest difference in units of the
   fine grid's step, and the solves refinement took against the fine grid's points.
2. Cost. The 200 × 100 map of ``flexcraft portrait geo_comsat --axis z --sweep
   'solar_panel[*].lengths[1]=5:10:200' --sweep '<angle>=0:180:100'`` (tracked):
   medians of the grid, of refining every minimum of α_c and of refining the LFS
   boundary.

Run: ``python benches/bench_boundaries.py`` (``--quick``: one repetition).
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from timing import median_time

import flexcraft
from flexcraft import _portrait_refine

ANGLE = "solar_panel[0].drive_angle_deg|-solar_panel[1].drive_angle_deg"
LENGTH = "solar_panel[*].lengths[1]"


class _Solves:
    """Counts the core's refinement solves."""

    def __init__(self) -> None:
        self.n = 0
        self._call = _portrait_refine._call

    def __enter__(self) -> _Solves:
        def counted(*args, **kwargs):
            out = self._call(*args, **kwargs)
            self.n += out[2]
            return out

        _portrait_refine._call = counted
        return self

    def __exit__(self, *exc) -> None:
        _portrait_refine._call = self._call


def accuracy(sc: flexcraft.Spacecraft, factor: int = 100) -> None:
    lengths, angles = np.linspace(5.0, 10.0, 11), np.linspace(0.0, 180.0, 19)
    coarse = flexcraft.portrait(sc, {LENGTH: lengths, ANGLE: angles}, axis="z", progress=False)
    with _Solves() as solves:
        points = np.concatenate(coarse.boundary("lfs", tol=1e-9))
    fine_l = np.linspace(5.0, 10.0, (len(lengths) - 1) * factor + 1)
    fine_a = np.linspace(0.0, 180.0, (len(angles) - 1) * factor + 1)
    rows = flexcraft.portrait(sc, {LENGTH: lengths, ANGLE: fine_a}, axis="z", progress=False).lfs_margin
    cols = flexcraft.portrait(sc, {LENGTH: fine_l, ANGLE: angles}, axis="z", progress=False).lfs_margin.T
    worst, n_fine = 0.0, 0
    for along, fixed, values, s in ((1, lengths, fine_a, rows), (0, angles, fine_l, cols)):
        step = values[1] - values[0]
        for j, v in enumerate(fixed):
            pos = s[j] >= 0
            i = np.flatnonzero(pos[1:] != pos[:-1])
            read = values[i] + step * s[j][i] / (s[j][i] - s[j][i + 1])
            mine = np.sort(points[np.isclose(points[:, 1 - along], v, rtol=0, atol=1e-9)][:, along])
            assert len(mine) == len(read), f"{len(mine)} refined crossings, {len(read)} on the fine grid at {v}"
            n_fine += len(read)
            if len(read):
                worst = max(worst, float(np.max(np.abs(mine - read))) / step)
    total = len(fine_l) * len(fine_a)
    print(f"accuracy: {len(points)} refined crossings on an {len(lengths)} × {len(angles)} grid, "
          f"{n_fine} on the {factor}× finer one: the same; largest difference {worst:.2e} fine steps")
    print(f"  solves: grid {coarse.lfs_margin.size} + refinement {solves.n} = "
          f"{coarse.lfs_margin.size + solves.n} against {total:,} for the fine grid "
          f"({100 * (coarse.lfs_margin.size + solves.n) / total:.3f} %)")


def cost(sc: flexcraft.Spacecraft, repeat: int) -> None:
    grid = {LENGTH: np.linspace(5.0, 10.0, 200), ANGLE: np.linspace(0.0, 180.0, 100)}
    p = flexcraft.portrait(sc, grid, axis="z", order="tracked", progress=False)
    t_grid = median_time(lambda: flexcraft.portrait(sc, grid, axis="z", order="tracked", progress=False),
                         repeat=repeat, min_time=0.0)
    with _Solves() as solves:
        n_min = len(p.minima())
    n_min_solves = solves.n
    t_min = median_time(p.minima, repeat=repeat, min_time=0.0)
    with _Solves() as solves:
        n_curves = len(p.boundary("lfs"))
    t_b = median_time(lambda: p.boundary("lfs"), repeat=repeat, min_time=0.0)
    print(f"cost (200 × 100, tracked, {time.strftime('%H:%M')}): grid {t_grid:.2f} s; "
          f"{n_min} minima refined in {t_min:.2f} s ({n_min_solves} solves, {t_min / t_grid:.2f}× the grid); "
          f"LFS boundary ({n_curves} curves) in {t_b:.2f} s ({solves.n} solves, {t_b / t_grid:.2f}× the grid)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="one repetition, a 10× finer comparison")
    args = ap.parse_args()
    sc = flexcraft.examples.load("geo_comsat")
    accuracy(sc, 10 if args.quick else 100)
    cost(sc, 1 if args.quick else 5)


if __name__ == "__main__":
    main()
