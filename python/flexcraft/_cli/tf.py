"""``flexcraft tf FILE --axis x``: the polynomials C(s), D(s) and W(s) of one axis
(``flexcraft modes --from-tf`` goes back from the coefficients)."""

from __future__ import annotations

import argparse

from .common import add_file, add_json, add_single_axis, add_translation, load_spacecraft, print_json


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "tf",
        help="transfer function W(s) = D(s)/(s² C(s)) of one axis (paper eq. 8), coefficients highest power first",
    )
    add_file(p)
    add_single_axis(p)
    p.add_argument(
        "--input",
        choices=("acceleration", "torque"),
        default="acceleration",
        help="W = α/f with f = Γ/J (default, the paper's) or α/Γ in rad/(N·m)",
    )
    p.add_argument("--k-min", type=float, default=None, metavar="K",
                   help="leave out modes with k <= K (they cancel from W)")
    add_translation(p)
    add_json(p)
    p.set_defaults(run=run)


def record(tf) -> dict:
    """The JSON record of a TransferFunction; valid input of ``modes --from-tf``."""
    return {
        "name": tf.name,
        "axis": tf.axis,
        "input": tf.input,
        "inertia": tf.inertia,
        "num": tf.num,
        "den": tf.den,
        "c": tf.c,
        "d": tf.d,
        "rigid_gain": tf.rigid_gain,
        "omega": tf.omega,
        "k": tf.k,
    }


def _poly(coeffs, var: str) -> str:
    deg = len(coeffs) - 1
    terms = [f"{c:.10g} {var}^{deg - i}" if deg - i else f"{c:.10g}" for i, c in enumerate(coeffs) if c != 0]
    return " + ".join(terms) if terms else "0"


def run(args: argparse.Namespace) -> int:
    from ..modal import modal_model
    from ..transfer import transfer_function

    sc = load_spacecraft(args.file)
    model = modal_model(sc, args.axis, translation=args.translation)
    tf = transfer_function(model, input=args.input, k_min=args.k_min)
    if args.json:
        print_json(record(tf))
        return 0
    what = "α/f (f = Γ/J)" if tf.input == "acceleration" else "α/Γ"
    print(f"{sc.name}, axis {tf.axis}: W(s) = {what} = D(s)/(s² C(s)), {tf.omega.size} modes, J = {tf.inertia:.6g} kg·m²")
    print(f"C(s) = {_poly(tf.c, 's²')}")
    print(f"D(s) = {_poly(tf.d, 's²')}")
    print(f"num  = {list(map(float, tf.num))}")
    print(f"den  = {list(map(float, tf.den))}")
    return 0
