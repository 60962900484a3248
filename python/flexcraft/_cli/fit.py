"""``flexcraft fit-panel --mass M --inertia JA,JW,JN --frequencies W1,...``: the lumped panel (C1–C3)."""

from __future__ import annotations

import argparse
from typing import Any

from ..errors import ModelError
from .._display import text_table as table
from .common import add_json, print_json


def _numbers(text: str, option: str) -> list[float]:
    try:
        return [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise ModelError(option, f"must be comma-separated numbers, got {text!r}") from None


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("fit-panel", help="fit the paper's four-mass solar panel to mass, inertia and frequencies")
    p.add_argument("--mass", type=float, required=True, help="panel mass m_S, kg (C1)")
    p.add_argument("--inertia", required=True, metavar="JA,JW,JN",
                   help="moments about the root: span, chord and normal axes, kg·m² (C2)")
    p.add_argument("--frequencies", required=True, metavar="W1,W2,...",
                   help="1 to 4 lowest cantilevered frequencies, rad/s, ascending (C3)")
    p.add_argument("--fix", action="append", default=[], metavar="PARAM",
                   help="hold a parameter at its starting value: masses, lengths, bending, torsion or "
                        "one entry such as lengths[0]; repeatable")
    p.add_argument("--lengths", metavar="R1,R2,R3,R4", help="starting (or, with --fix lengths, known) lengths, m")
    add_json(p)
    p.set_defaults(run=run)


def record(fit: Any) -> dict[str, Any]:
    """The JSON record of a fit: the [[solar_panel]] values and the C1–C3 residuals."""
    return {
        "masses": fit.masses, "lengths": fit.lengths, "bending": fit.bending, "torsion": fit.torsion,
        "frequencies": fit.frequencies, "mass_residual": fit.mass_residual,
        "inertia_residual": fit.inertia_residual, "frequency_residual": fit.frequency_residual,
        "free": list(fit.free), "rank": fit.rank, "success": fit.success, "message": fit.message,
    }


def run(args: argparse.Namespace) -> int:
    from ..fit import fit_solar_panel

    inertia = _numbers(args.inertia, "--inertia")
    omega = _numbers(args.frequencies, "--frequencies")
    initial = None if args.lengths is None else {"lengths": _numbers(args.lengths, "--lengths")}
    fit = fit_solar_panel(args.mass, inertia, omega, initial=initial, fixed=args.fix)
    if args.json:
        print_json(record(fit))
        return 0 if fit.success else 1
    print(f"lumped panel fit: {'converged' if fit.success else 'NOT converged'} ({fit.message}); "
          f"{len(fit.free)} free parameters, {fit.rank} determined")
    print(f"masses   = {[round(float(x), 6) for x in fit.masses]} kg")
    print(f"lengths  = {[round(float(x), 6) for x in fit.lengths]} m")
    print(f"bending  = {[round(float(x), 6) for x in fit.bending]} N·m²")
    print(f"torsion  = {fit.torsion:.6g} N·m/rad")
    rows = [["C1 mass (kg)", args.mass, args.mass + fit.mass_residual, fit.mass_residual]]
    rows += [[f"C2 {n} (kg·m²)", j, j + r, r] for n, j, r in zip(("J_a", "J_w", "J_n"), inertia, fit.inertia_residual)]
    rows += [[f"C3 ω{i + 1} (rad/s)", w, w + r, r] for i, (w, r) in enumerate(zip(omega, fit.frequency_residual))]
    print(table(["condition", "target", "fitted", "residual"], rows))
    return 0 if fit.success else 1
