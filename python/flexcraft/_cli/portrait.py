"""``flexcraft portrait FILE --sweep PATH=START:STOP:COUNT ...``: the dynamic portrait.

Also the demo's portrait section (:func:`portrait_section`): the bundled LFS
example over its solar-panel drive angle (Fig. 5 characteristics, minima) and
over drive angle × panel length (a 2-D map with the LFS boundary).
"""

from __future__ import annotations

import argparse
import os
from collections.abc import Callable
from typing import Any

import numpy as np

from ..errors import ModelError
from .._display import text_table as table
from .common import add_axes, add_file, add_json, add_translation, load_spacecraft, print_json, save_figure


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("portrait", help="dynamic portrait: ω, k, α_c over a grid of structural parameters")
    add_file(p)
    p.add_argument("--sweep", action="append", required=True, metavar="PATH=START:STOP:COUNT",
                   help="a parameter path and its values (START:STOP:COUNT, evenly spaced, or v1,v2,...); "
                        "repeat for an N-D grid, e.g. --sweep 'solar_panel[*].lengths[1]=6:12:31'; link "
                        "paths with |, negating with -: 'solar_panel[0].drive_angle_deg|-solar_panel[1].drive_angle_deg=0:180:91'")
    add_axes(p)
    p.add_argument("--order", choices=("frequency", "tracked"), default="tracked",
                   help="modes in frequency order or tracked through crossings by MAC (default tracked)")
    p.add_argument("--force", type=float, default=1.0, metavar="F",
                   help="control acceleration f = Γ/J for α_c, rad/s² (default 1)")
    p.add_argument("--out", metavar="FIG", help="write the figure (1-D: Fig. 5 characteristics; 2-D: α_c map), "
                                                "one column per control axis")
    p.add_argument("--label", action="append", default=[], metavar="PATH=TEXT",
                   help="the figure's name for a swept path (default: the path's last name and its unit); repeatable")
    p.add_argument("--save", metavar="NPZ", help="stream the results to this .npz file")
    p.add_argument("--csv", metavar="CSV", help="write a 1-D portrait as CSV")
    p.add_argument("--refine", action="append", choices=("lfs", "significance", "dominant", "minima", "modes"),
                   metavar="WHAT", help="locate beyond the grid by new solves: lfs (the LFS boundary), "
                   "significance or dominant (every mode's boundaries), minima (refine the minima of α_c), "
                   "modes (where modes cross or veer); repeat for several")
    p.add_argument("--tol", type=float, default=1e-9,
                   help="accuracy of refined boundaries, a fraction of each parameter's range (default 1e-9)")
    p.add_argument("--boundary-csv", metavar="CSV",
                   help="write the refined boundaries as CSV (quantity, mode number, axis, curve, the swept values)")
    p.add_argument("--threads", type=int, default=None, help="worker threads (default: one per core)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="run on the Dask cluster of this scheduler "
                   "(tcp://host:8786; --save P.zarr writes a resumable Zarr store; pip install 'flexcraft[distributed]')")
    p.add_argument("--workers", type=int, metavar="N", help="run on a local Dask cluster of N worker processes")
    add_translation(p)
    add_json(p)
    p.set_defaults(run=run)


def parse_sweep(text: str) -> tuple[str, np.ndarray]:
    """``PATH=START:STOP:COUNT`` or ``PATH=v1,v2,...`` → (path, values)."""
    if "=" not in text:
        raise ModelError(text, "write --sweep PATH=START:STOP:COUNT or PATH=v1,v2,...")
    path, spec = (s.strip() for s in text.rsplit("=", 1))
    try:
        if ":" in spec:
            start, stop, count = spec.split(":")
            n = int(count)
            if n < 1:
                raise ValueError
            return path, np.linspace(float(start), float(stop), n)
        return path, np.array([float(v) for v in spec.split(",")])
    except ValueError:
        raise ModelError(path, f"cannot read the values {spec!r}: START:STOP:COUNT (COUNT >= 1) or v1,v2,...") from None


def _minima(p: Any) -> list[tuple[str, Any]]:
    """(control axis, Minimum) of every tracked mode's α_c minimum (any order's when
    ``--refine minima`` located them), on each axis the portrait has."""
    refined = [(p.axis or key[2], m) for key, found in p.refined.items() if key[0] == "minima" for m in found]
    if refined:
        return refined
    if p.order != "tracked":
        return []
    if p.axis is not None:
        return [(p.axis, m) for m in p.minima("alpha_c")]
    return [(a, m) for a in "xyz" for m in p.minima("alpha_c", control_axis=a)]


def minimum_record(axis: str, m: Any) -> dict[str, Any]:
    """The JSON record of a minimum: ``mode_index`` (0-based, into the arrays) and ``mode_number`` (1-based)."""
    return {"axis": axis, "mode_index": m.mode, "mode_number": m.mode + 1, "quantity": m.quantity,
            "value": m.value, "coords": m.coords, "uncontrollable": m.uncontrollable}


def _boundaries(p: Any) -> list[dict[str, Any]]:
    """The refined boundaries of ``p.refined``, one record per quantity, mode and axis:
    ``points`` (m, N) for 1-D and N-D grids, ``curves`` (list of (m, 2)) for 2-D."""
    out = []
    for key, found in p.refined.items():
        if key[0] != "boundary":
            continue
        _, what, mode, axis, tol = key
        record: dict[str, Any] = {"quantity": what, "mode_index": mode, "mode_number": None if mode is None else mode + 1,
                                  "axis": axis or p.axis, "tol": tol}
        if isinstance(found, list):
            record["curves"] = found
        else:
            record["points"] = found.reshape(len(found), -1)
        out.append(record)
    return out


def _write_boundaries(records: list[dict[str, Any]], paths: tuple[str, ...], path: str) -> None:
    """The boundaries as CSV rows: quantity, mode number, axis, curve (0 for points), the swept values."""
    import csv
    import tempfile

    folder = os.path.dirname(os.path.abspath(path))
    with tempfile.NamedTemporaryFile("w", newline="", dir=folder, suffix=".tmp", delete=False) as fh:
        w = csv.writer(fh)
        w.writerow(["quantity", "mode", "axis", "curve", *paths])
        for r in records:
            curves = r["curves"] if "curves" in r else [r["points"]]
            for c, curve in enumerate(curves):
                for row in curve:
                    w.writerow([r["quantity"], "" if r["mode_number"] is None else r["mode_number"], r["axis"], c,
                                *(repr(float(v)) for v in row)])
    os.replace(fh.name, path)


def _print_boundaries(records: list[dict[str, Any]], paths: tuple[str, ...]) -> None:
    for r in records:
        what = r["quantity"] + ("" if r["mode_number"] is None else f" of mode {r['mode_number']}")
        head = f"\n{what} boundary (axis {r['axis']}, tol {r['tol']:g} of each range)"
        if "curves" in r:
            n = sum(len(c) for c in r["curves"])
            print(f"{head}: {len(r['curves'])} curve(s), {n} points (--boundary-csv or --json for all of them)")
            rows = [[i, *c[0], *c[-1]] for i, c in enumerate(r["curves"])]
            print(table(["curve", *(f"{q} (start)" for q in paths), *(f"{q} (end)" for q in paths)], rows))
        else:
            print(f"{head}: {len(r['points'])} crossing(s)")
            if len(r["points"]):
                print(table(list(paths), [list(row) for row in r["points"]]))


def _print_approaches(approaches: list[Any], paths: tuple[str, ...]) -> None:
    if approaches:
        print("\nclosest approaches of neighbouring frequency branches (minima of their gap)")
        rows = [[f"{a.modes[0] + 1}, {a.modes[1] + 1}", *a.coords.values(), a.gap, a.relative_gap,
                 "crossing" if a.crossing else "approach"] for a in approaches]
        print(table(["branches", *paths, "gap (rad/s)", "gap / ω", "kind"], rows))


def _figure(p: Any, path: str, minima: list[tuple[str, Any]], labels: dict[str, str]) -> None:
    """1-D: the stacked ω, k, α_c panels; 2-D: the α_c map; one column per control axis."""
    from matplotlib.figure import Figure

    from .. import plot

    if len(p.shape) not in (1, 2):
        raise ModelError("--out", f"figures show 1-D or 2-D grids; this one is {p.shape}: use --save")
    axes = [p.axis] if p.axis is not None else list("xyz")
    control = {a: (None if p.axis is not None else a) for a in axes}
    if len(p.shape) == 1:
        fig = Figure(figsize=(7.5 * len(axes), 8.4), layout="constrained")
        grid = fig.subplots(3, len(axes), sharex=True, squeeze=False)
        for j, a in enumerate(axes):
            plot.dynamic_portrait(p, ax=grid[:, j], minima=[m for b, m in minima if b == a],
                                  control_axis=control[a], label=labels)
            grid[0, j].set_title(f"axis {a}")
        fig.suptitle(f"Dynamic portrait of {p.name}")
    else:
        fig = Figure(figsize=(6.5 * len(axes), 4.8), layout="constrained")
        for ax, a in zip(fig.subplots(1, len(axes), squeeze=False)[0], axes):
            plot.portrait_map(p, "alpha_c", ax=ax, control_axis=control[a], label=labels)
    save_figure(fig, path, dpi=130)


def _labels(args: argparse.Namespace) -> dict[str, str]:
    """``--label PATH=TEXT`` options as {path: text}."""
    out = {}
    for text in args.label:
        if "=" not in text:
            raise ModelError("--label", f"write --label PATH=TEXT, got {text!r}")
        path, label = (s.strip() for s in text.split("=", 1))
        out[path] = label
    return out


def run(args: argparse.Namespace) -> int:
    from ..portrait import portrait

    sc = load_spacecraft(args.file)
    sweeps = dict(parse_sweep(s) for s in args.sweep)
    if len(sweeps) != len(args.sweep):
        raise ModelError("--sweep", "each path may be swept once")
    labels = _labels(args)
    unknown = sorted(set(labels) - set(sweeps))
    if unknown:
        raise ModelError("--label", f"names no swept path: {', '.join(unknown)} (swept: {', '.join(sweeps)})")
    axis = None if args.axis == "all" else args.axis
    options = dict(axis=axis, f=args.force, order=args.order, out=args.save, translation=args.translation,
                   threads=args.threads, progress=not args.json, refine=args.refine, tol=args.tol)
    if args.scheduler is not None or args.workers is not None:
        from ..distributed import client_for, load_zarr

        with client_for(scheduler=args.scheduler, workers=args.workers) as client:
            p = portrait(sc, sweeps, backend="dask", client=client, **options)
        if args.save and args.save.rstrip("/").endswith(".zarr"):
            p = load_zarr(args.save, lazy=False)  # the report below reads every array
    else:
        p = portrait(sc, sweeps, **options)
    minima = _minima(p)
    if args.out:
        _figure(p, args.out, minima, labels)
    if args.csv:
        p.to_csv(args.csv)
    boundaries = _boundaries(p)
    if args.boundary_csv:
        if not boundaries:
            raise ModelError("--boundary-csv", "give --refine lfs (or significance, dominant) to locate boundaries")
        _write_boundaries(boundaries, p.paths, args.boundary_csv)
    approaches = p.refined.get(("approaches",), [])
    if args.json:
        print_json({
            "name": p.name, "axis": p.axis, "order": p.order, "dims": list(p.dims), "shape": list(p.shape),
            "coords": {k: v for k, v in p.coords.items()},
            "omega": p.omega, "k": p.k, "alpha_c": p.alpha_c, "lfs": p.lfs, "dominant": p.dominant,
            "lfs_margin": p.lfs_margin,
            "minima": [minimum_record(a, m) for a, m in minima],
            "boundaries": boundaries,
            "approaches": [{"mode_indices": list(a.modes), "mode_numbers": [a.modes[0] + 1, a.modes[1] + 1],
                            "coords": a.coords, "gap": a.gap, "relative_gap": a.relative_gap,
                            "crossing": a.crossing} for a in approaches],
        })
        return 0
    print(f"{p.name}: portrait over {' × '.join(map(str, p.shape))} points ({', '.join(p.dims)}), "
          f"{p.n_modes} modes, axis {p.axis or 'x, y, z'}, {p.order} order")
    lfs_any = np.asarray(p.lfs).any(axis=tuple(range(len(p.shape), np.ndim(p.lfs))))
    print(f"LFS at {int(lfs_any.sum())} of {lfs_any.size} grid points")
    if minima:
        rows = [[a, m.mode + 1, *m.coords.values(), m.value, "yes" if m.uncontrollable else ""] for a, m in minima]
        print("\nminima of α_c (tracked modes, numbered from 1 in frequency order at the sweep's first point)")
        print(table(["axis", "mode", *p.paths, "α_c (rad)", "uncontrollable"], rows))
    _print_boundaries(boundaries, p.paths)
    _print_approaches(approaches, p.paths)
    for what, path in (("figure", args.out), ("results", args.save), ("CSV", args.csv),
                       ("boundaries", args.boundary_csv)):
        if path:
            print(f"wrote {what} {path}")
    return 0


def portrait_section(sc: Any, out_dir: str, say: Callable[[str], None]) -> dict[str, Any]:
    """Demo: the yaw portrait over the solar-panel drive angle, and drive angle × panel length."""
    from .. import plot
    from ..portrait import portrait

    if not sc.solar_panels:
        say("this example has no solar panel: no portrait over the drive angle")
        return {}
    # Sun tracking turns every wing the same way about the first wing's span axis:
    # a wing whose span axis points the other way has the negated drive angle.
    axis0 = np.asarray(sc.solar_panels[0].axis)
    angle = "|".join(("-" if np.dot(axis0, w.axis) < 0 else "") + f"solar_panel[{i}].drive_angle_deg"
                     for i, w in enumerate(sc.solar_panels))
    length = "solar_panel[*].lengths[1]"
    r2 = sc.solar_panels[0].lengths[1]
    p = portrait(sc, {angle: np.linspace(0.0, 180.0, 181)}, axis="z", order="tracked", progress=False)
    minima = p.minima("alpha_c")
    zero = [m for m in minima if m.uncontrollable]
    say(f"yaw portrait over the drive angle ({angle}): {p.n_modes} tracked modes, 181 angles")
    say(f"LFS at {int(p.lfs.any(axis=-1).sum())} of 181 angles; "
        f"{len(zero)} uncontrollable minima (α_c ≈ 0), {len(minima) - len(zero)} other minima")
    rows = [[m.mode + 1, m.coords[angle], m.value] for m in zero]
    if rows:
        say(table(["mode", "drive angle (deg)", "α_c (rad)"], rows))
    figures = [os.path.join(out_dir, "portrait_drive_angle_z.png"), os.path.join(out_dir, "portrait_map_z.png")]
    axes = plot.dynamic_portrait(p, minima=minima, label={angle: "solar-array drive angle (deg)"})
    save_figure(axes[0].figure, figures[0], dpi=110)
    grid = {length: np.linspace(0.5 * r2, 1.5 * r2, 41), angle: np.linspace(0.0, 180.0, 61)}
    p2 = portrait(sc, grid, axis="z", order="frequency", progress=False, refine="lfs")
    ax = plot.portrait_map(p2, "alpha_c", label={angle: "solar-array drive angle (deg)",
                                                 length: "outer wing length r₂ (m)"})
    save_figure(ax.figure, figures[1], dpi=110)
    lfs = p2.lfs.any(axis=-1)
    say(f"drive angle × {length}: LFS at {int(lfs.sum())} of {lfs.size} grid points")
    for f in figures:
        say(f"wrote {f}")
    return {
        "paths": [angle, length],
        "uncontrollable": [{"mode_index": m.mode, "mode_number": m.mode + 1, "drive_angle_deg": m.coords[angle],
                            "alpha_c": m.value} for m in zero],
        "lfs_fraction_2d": float(lfs.mean()),
        "figures": figures,
    }
