"""``flexcraft classify FILE``: is this spacecraft a Large Flexible Spacecraft?

Also the demo's LFS section (:func:`lfs_section`): classification of every axis
and the reduction of the most flexible one, with the review figures.
"""

from __future__ import annotations

import argparse
import os
from collections.abc import Callable
from typing import Any

from .common import add_axes, add_file, add_json, add_translation, load_spacecraft, print_json, save_figure

# The demo's step torque, N·m (as the modal section's: a pair of 10 N thrusters on a 1 m arm).
_DEMO_TORQUE = 10.0


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("classify", help="LFS definition: significant modes of each axis (k >= π²/4, ω² t² <= 2k)")
    add_file(p)
    add_axes(p)
    p.add_argument("--reference-time", type=float, default=1.0, metavar="T",
                   help="t_ref of the condition ω² t_ref² <= 2k, s (default 1, the paper's)")
    p.add_argument("--plot", metavar="PATH", help="write the classification chart (one panel per axis)")
    add_translation(p)
    add_json(p)
    p.set_defaults(run=run)


def record(c: Any) -> dict[str, Any]:
    """The JSON record of one axis: per-mode arrays in ascending ω, ``dominant`` their
    0-based index and ``dominant_mode_number`` the 1-based number tables show."""
    return {
        "axis": c.axis,
        "is_lfs": c.is_lfs,
        "dominant": c.dominant,
        "dominant_mode_number": None if c.dominant is None else c.dominant + 1,
        "reference_time": c.reference_time,
        "omega": c.omega,
        "k": c.k,
        "alpha_c": c.alpha_c,
        "significant": c.significant,
        "k_condition": c.k_condition,
        "frequency_condition": c.frequency_condition,
        "k_margin": c.k_margin,
        "frequency_margin": c.frequency_margin,
        "mechanism_k": c.mechanism_k,
        "rigid_gain": c.rigid_gain,
    }


def run(args: argparse.Namespace) -> int:
    from ..lfs import classify, classify_spacecraft
    from ..modal import modal_model

    sc = load_spacecraft(args.file)
    if args.axis == "all":
        reports = list(classify_spacecraft(sc, reference_time=args.reference_time, translation=args.translation))
    else:
        model = modal_model(sc, args.axis, translation=args.translation)
        reports = [classify(model, reference_time=args.reference_time)]
    if args.plot:
        _chart(reports, args.plot)
    if args.json:
        if len(reports) == 1:
            out = {"name": sc.name, **record(reports[0])}
        else:
            out = {"name": sc.name, "reference_time": args.reference_time, "is_lfs": any(c.is_lfs for c in reports),
                   "lfs_axes": [c.axis for c in reports if c.is_lfs], "axes": [record(c) for c in reports]}
        if args.plot:
            out["figures"] = [args.plot]
        print_json(out)
        return 0
    verdict = any(c.is_lfs for c in reports)
    print(f"{sc.name}: {'a Large Flexible Spacecraft' if verdict else 'not an LFS'} "
          f"(t_ref = {args.reference_time:g} s)")
    for c in reports:
        print(f"\n{c}")
    if args.plot:
        print(f"\nwrote {args.plot}")
    return 0


def _chart(reports: list[Any], path: str) -> None:
    from matplotlib.figure import Figure

    from ..plot import classification_chart

    fig = Figure(figsize=(6.5 * len(reports), 4.8), layout="constrained")
    for ax, c in zip(fig.subplots(1, len(reports), squeeze=False)[0], reports):
        classification_chart(c, ax=ax)
    save_figure(fig, path, dpi=130)


def lfs_section(sc: Any, out_dir: str, say: Callable[[str], None]) -> dict[str, Any]:
    """Demo: classify every axis, reduce the axis with the largest α̃_cd, write the figures.

    The reduction is shown both ways (excitability, eq. 15, and frequency
    truncation at the same order) with their error measures for a 10 N·m step
    torque.
    """
    from .. import plot
    from ..lfs import classify_spacecraft
    from ..modal import modal_model
    from ..reduction import reduce
    from .reduce import record as reduction_record

    report = classify_spacecraft(sc)
    say(f"{sc.name}: {'LFS on axes ' + ', '.join(report.lfs_axes) if report.is_lfs else 'not an LFS'}")
    figures = []
    for c in report.axes:
        say(f"\n{c}")
        ax = plot.classification_chart(c)
        figures.append(_save(ax, out_dir, f"classification_{c.axis}.png"))
    excited = [c for c in report.axes if c.dominant is not None]
    out: dict[str, Any] = {"is_lfs": report.is_lfs, "lfs_axes": list(report.lfs_axes),
                           "axes": [record(c) for c in report.axes]}
    if excited:
        c = max(excited, key=lambda c: c.alpha_c[c.dominant])
        model = modal_model(sc, c.axis)
        f = _DEMO_TORQUE / model.inertia
        figures.append(_save(plot.rigid_vs_flexible(c, f=f), out_dir, f"rigid_vs_flexible_{c.axis}.png"))
        by_alpha = reduce(model, f=f)
        by_freq = reduce(model, method="frequency", f=f)
        for r in (by_alpha, by_freq):
            say(f"\naxis {c.axis}, {r.method} reduction: keeps modes {[int(i) + 1 for i in r.kept]} of {r.full.n_modes}; "
                f"static deflection left out {r.static_error:.3g} rad, worst step error {r.worst_error:.3g} rad "
                f"over {r.horizon:.3g} s (bound {r.error_bound:.3g}), χ = {r.chi:.3g} → {r.chi_reduced:.3g} "
                f"({_DEMO_TORQUE:g} N·m step, f = {f:.3g} rad/s²)")
            figures.append(_save(plot.mode_ranking(r), out_dir, f"mode_ranking_{c.axis}_{r.method}.png"))
            figures.append(_save(plot.reduction_response(r), out_dir, f"reduction_{c.axis}_{r.method}.png"))
        out["reduction"] = {"axis": c.axis, "excitability": reduction_record(by_alpha),
                            "frequency": reduction_record(by_freq)}
    for path in figures:
        say(f"wrote {path}")
    out["figures"] = figures
    return out


def _save(ax: Any, out_dir: str, name: str) -> str:
    path = os.path.join(out_dir, name)
    save_figure(ax.figure, path, dpi=130)
    return path
