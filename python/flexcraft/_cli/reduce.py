"""``flexcraft reduce FILE --axis x``: the modes the control design must keep (eq. 15)."""

from __future__ import annotations

import argparse
from typing import Any

from ..errors import ModelError
from .common import add_file, add_json, add_single_axis, add_translation, load_spacecraft, print_json, save_figure


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("reduce", help="model-order reduction by excitability α_c (eq. 15) or by frequency")
    add_file(p)
    add_single_axis(p)
    p.add_argument("--threshold", type=float, default=0.1,
                   help="keep modes with α_c > threshold·α_cd (default 0.1, the paper's)")
    p.add_argument("--method", choices=("excitability", "frequency"), default="excitability",
                   help="rank by α_c (default) or keep the lowest frequencies")
    p.add_argument("--modes", type=int, default=None, metavar="N",
                   help="--method frequency: number of modes kept (default: as many as excitability keeps)")
    p.add_argument("--keep", type=int, action="append", default=[], metavar="MODE",
                   help="force a mode to be kept, by its number in the table (1 = lowest ω); repeatable")
    p.add_argument("--force", type=float, default=1.0, metavar="F",
                   help="control acceleration f = Γ/J of the error measures, rad/s² (default 1)")
    p.add_argument("--horizon", type=float, default=None, metavar="T",
                   help="end of the worst-case error interval, s (default 10 periods of mode 1)")
    p.add_argument("--plot", metavar="PATH", help="write the mode ranking and full-vs-reduced step response")
    add_translation(p)
    add_json(p)
    p.set_defaults(run=run)


def record(r: Any) -> dict[str, Any]:
    """The JSON record of a reduction: mode indices 0-based into the full model's arrays,
    ``kept_mode_numbers`` and ``dominant_mode_number`` 1-based as tables show them."""
    return {
        "axis": r.full.axis,
        "method": r.method,
        "threshold": r.threshold,
        "threshold_value": r.threshold_value,
        "f": r.f,
        "dominant": r.dominant,
        "dominant_mode_number": None if r.dominant is None else r.dominant + 1,
        "omega": r.full.omega,
        "k": r.full.k,
        "alpha_c": r.alpha_c,
        "kept": r.kept,
        "kept_mode_numbers": r.kept + 1,
        "dropped": r.dropped,
        "forced": r.forced,
        "horizon": r.horizon,
        "static_error": r.static_error,
        "worst_error": r.worst_error,
        "worst_time": r.worst_time,
        "error_bound": r.error_bound,
        "chi": r.chi,
        "chi_reduced": r.chi_reduced,
    }


def run(args: argparse.Namespace) -> int:
    from ..modal import modal_model
    from ..reduction import reduce

    sc = load_spacecraft(args.file)
    model = modal_model(sc, args.axis, translation=args.translation)
    for j, mode in enumerate(args.keep):
        if not 1 <= mode <= model.n_modes:
            raise ModelError(f"--keep[{j}]", f"must be a mode number in 1..{model.n_modes}, got {mode}")
    r = reduce(model, threshold=args.threshold, method=args.method, n_modes=args.modes,
               keep=[m - 1 for m in args.keep], f=args.force, horizon=args.horizon)
    if args.plot:
        _figure(r, args.plot)
    if args.json:
        out = {"name": sc.name, **record(r)}
        if args.plot:
            out["figures"] = [args.plot]
        print_json(out)
        return 0
    print(r)
    if args.plot:
        print(f"\nwrote {args.plot}")
    return 0


def _figure(r: Any, path: str) -> None:
    from matplotlib.figure import Figure

    from ..plot import mode_ranking, reduction_response

    fig = Figure(figsize=(13.0, 4.8), layout="constrained")
    left, right = fig.subplots(1, 2)
    mode_ranking(r, ax=left)
    reduction_response(r, ax=right)
    save_figure(fig, path, dpi=130)
