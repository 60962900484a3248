"""``flexcraft modes FILE``: the modal physical model as a table or JSON."""

from __future__ import annotations

import argparse

from ..errors import ModelError
from .._display import text, text_table
from .common import add_axes, add_json, add_translation, load_spacecraft, print_json


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("modes", help="unconstrained frequencies and excitability coefficients")
    p.add_argument("file", metavar="FILE", nargs="?",
                   help="spacecraft TOML file, or the name of a bundled example (omit with --from-tf)")
    p.add_argument("--from-tf", metavar="JSON", default=None,
                   help='modes of a transfer function {"num": [...], "den": [...]} in s, highest power first '
                        "(e.g. the output of `flexcraft tf FILE --json`), by partial fractions")
    add_axes(p)
    p.add_argument("--force", type=float, default=1.0, metavar="F",
                   help="control acceleration f = Γ/J for α_c, rad/s² (default 1)")
    add_translation(p)
    add_json(p)
    p.set_defaults(run=run)


def axis_record(model, f: float) -> dict:
    """The JSON record of one single-axis model (docs/guide/cli.rst)."""
    return {
        "axis": model.axis,
        "inertia": model.inertia,
        "omega": model.omega,
        "k": model.k,
        "alpha_c": model.alpha_c(f),
        "mechanism_k": model.mechanism_k,
        "translation": model.translation,
    }


def run(args: argparse.Namespace) -> int:
    from ..modal import modal_model

    if args.from_tf is not None:
        return _run_from_tf(args)
    if args.file is None:
        raise ModelError("FILE", "give a spacecraft file or example name, or --from-tf JSON")
    sc = load_spacecraft(args.file)
    axes = ("x", "y", "z") if args.axis == "all" else (args.axis,)
    models = [modal_model(sc, a, translation=args.translation) for a in axes]
    if args.json:
        records = [axis_record(m, args.force) for m in models]
        print_json(records[0] if len(records) == 1 else {"name": sc.name, "axes": records})
        return 0
    print(f"{sc.name}: {models[0].n_modes} flexure modes, translation {models[0].translation}")
    for m in models:
        print(f"\n{text(m._report(args.force))}")
    return 0


def _run_from_tf(args: argparse.Namespace) -> int:
    """``flexcraft modes --from-tf FILE.json``: modes of given coefficients."""
    from ..transfer import load_transfer_function, modal_from_transfer_function

    model = modal_from_transfer_function(**load_transfer_function(args.from_tf))
    f = args.force
    if args.json:
        print_json({
            **axis_record(model, f),
            "omega_error": model.omega_error,
            "k_error": model.k_error,
            "condition": model.condition,
            "merged": [list(m) for m in model.merged],
            "method": model.method,
        })
        return 0
    print(f"{model.name}: {model.n_modes} flexure modes by partial fractions, rigid gain g = {model.rigid_gain:.6g}")
    rows = [
        [i + 1, w, k, model.alpha_c(f)[i], ew, ek]
        for i, (w, k, ew, ek) in enumerate(zip(model.omega, model.k, model.omega_error, model.k_error))
    ]
    print(text_table(["mode", "ω (rad/s)", "k", f"α_c (rad, f={f:g})", "δω/ω bound", "δk bound"], rows))
    for at, mult, spread in model.merged:
        print(f"merged: modes {at + 1}..{at + mult} are one root of multiplicity {mult} (spread {spread:.1e})")
    return 0
