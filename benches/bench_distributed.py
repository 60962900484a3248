"""The Dask backend against the local one on the same two cores.

Workload: the bundled ``eo_smallsat`` (3 flexure modes, ~9 µs a point on one
core: the cheapest points flexcraft computes, hence the hardest case for a
scheduler's overhead) over hinge stiffness × boom mass, 1000 × 1000 = 10⁶
points, yaw axis, frequency order.

- local: ``portrait(..., threads=2)``: the Rust engine on both cores.
- dask: ``portrait(..., backend="dask")`` on a ``LocalCluster`` of two worker
  processes with one thread each (one engine thread per task), default chunks,
  results gathered into numpy on the client; also written to Zarr.
- overhead per chunk: the same 40,000-point grid in 8 … 640 chunks; the slope
  of wall time against the number of chunks is the cluster's cost of one more
  chunk (two workers take chunks in parallel: one worker spends about twice
  that). For scale: an empty Dask task on the same cluster.

Every timing is the median of ``--repeat`` runs (cluster start excluded; the
first run of each kind is a warm-up). Run: ``python benches/bench_distributed.py``
(``--quick`` for 250,000 points).
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import tempfile
import time

import numpy as np

import flexcraft
from flexcraft import distributed as fd

PATHS = ("hinged_panel[*].stiffness", "hinged_panel[2].mass")


def sweeps(n: int) -> dict[str, np.ndarray]:
    return {PATHS[0]: np.linspace(5000.0, 10000.0, n), PATHS[1]: np.linspace(0.5, 1.2, n)}


def median_time(fn, repeat: int) -> float:
    return median_times([fn], repeat)[0]


def median_times(fns, repeat: int) -> list[float]:
    """Medians of ``repeat`` runs of each function, the runs interleaved (a, b, a, b, ...)
    so that a change of load on the shared machine hits all of them alike."""
    for fn in fns:
        fn()
    times: list[list[float]] = [[] for _ in fns]
    for _ in range(repeat):
        for fn, out in zip(fns, times):
            t = time.perf_counter()
            fn()
            out.append(time.perf_counter() - t)
    return [statistics.median(t) for t in times]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="500 × 500 points instead of 1000 × 1000")
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    import distributed

    sc = flexcraft.examples.load("eo_smallsat")
    side = 500 if args.quick else 1000
    grid = sweeps(side)
    with fd.client_for(workers=2) as client:
        tmp = tempfile.mkdtemp()

        def to_zarr() -> None:
            shutil.rmtree(f"{tmp}/p.zarr", ignore_errors=True)
            flexcraft.portrait(sc, grid, axis="z", backend="dask", client=client, progress=False, out=f"{tmp}/p.zarr")

        local, dask, zarr_time = median_times([
            lambda: flexcraft.portrait(sc, grid, axis="z", threads=2, progress=False),
            lambda: flexcraft.portrait(sc, grid, axis="z", backend="dask", client=client, progress=False),
            to_zarr,
        ], args.repeat)
        shutil.rmtree(tmp, ignore_errors=True)
        check = flexcraft.portrait(sc, grid, axis="z", backend="dask", client=client, progress=False)
        same = np.array_equal(check.omega, flexcraft.portrait(sc, grid, axis="z", progress=False).omega)
        n = side * side
        print(f"eo_smallsat, {n:,} points ({side} × {side}), axis z, 2 cores; "
              f"load average {os.getloadavg()[0]:.1f} (the machine is shared)")
        print(f"  local backend, 2 threads          {local:7.3f} s  {local / n * 1e6:6.2f} µs/point")
        print(f"  dask, 2 workers × 1 thread        {dask:7.3f} s  ratio dask/local {dask / local:.3f}"
              f"  (identical values: {same})")
        print(f"  dask, written to Zarr             {zarr_time:7.3f} s  ratio zarr/local {zarr_time / local:.3f}")

        small = sweeps(200)
        counts = [8, 40, 160, 640]
        walls = []
        for c in counts:
            points = 200 * 200 // c
            walls.append(median_time(lambda p=points: flexcraft.portrait(sc, small, axis="z", backend="dask",
                                                                          client=client, chunks=p, progress=False),
                                     args.repeat))
        slope = float(np.polyfit(counts, walls, 1)[0])
        empty = median_time(lambda: distributed.wait(client.map(lambda i: i, range(1000), pure=False)),
                            args.repeat) * 1e3 / 1000
        print("overhead per chunk (40,000 points in N chunks)")
        for c, w in zip(counts, walls):
            print(f"  {c:4d} chunks                       {w:7.3f} s")
        print(f"  slope: {slope * 1e3:.2f} ms of wall time per chunk on the 2-worker cluster "
              f"(≈ {2 * slope * 1e3:.2f} ms of one worker)")
        print(f"  an empty Dask task: {empty:.3f} ms of wall time per task (1000 tasks, 2 workers)")


if __name__ == "__main__":
    main()
