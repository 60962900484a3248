"""``flexcraft fit-panel --mass M --span L --chord C --bending-hz F --torsion-hz F``: the lumped panel (C1–C3)."""

from __future__ import annotations

import argparse
from typing import Any

from .._display import text_table as table
from ..errors import ModelError
from .common import add_json, print_json

_KNOWN = ("masses", "lengths", "bending", "torsion")
_TARGETS = (("bending", "bending_hz"), ("torsion", "torsion_hz"), ("chordwise", "chordwise_hz"),
            ("in-plane", "in_plane_hz"))


def _numbers(text: str, option: str) -> list[float]:
    try:
        return [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise ModelError(option, f"must be comma-separated numbers, got {text!r}") from None


def _fixed(args: argparse.Namespace) -> dict[str, Any]:
    """--masses/--lengths/--bending/--torsion and --fix NAME=VALUE as one mapping of held values."""
    out: dict[str, Any] = {k: _numbers(getattr(args, k), f"--{k}") for k in _KNOWN if getattr(args, k) is not None}
    for item in args.fix:
        name, sep, value = item.partition("=")
        if not sep:
            raise ModelError("--fix", f"must be NAME=VALUE (e.g. 'bending[2]=800'), got {item!r}")
        out[name.strip()] = _numbers(value, f"--fix {name.strip()}")
    return out


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("fit-panel", help="fit the paper's four-mass solar panel to a wing's mass, geometry and "
                                         "cantilevered frequencies, and print its [[solar_panel]] table")
    p.add_argument("--mass", type=float, required=True, help="wing mass m_S, kg (C1)")
    p.add_argument("--span", type=float, help="span L, m: r1 + r2 = L (within --span-tolerance)")
    p.add_argument("--chord", type=float, help="chord c, m: with --span and no --inertia, a uniform plate's "
                                               "moments m c²/12, m L²/3 (C2)")
    p.add_argument("--span-tolerance", type=float, default=0.0, help="relative band of r1 + r2 about --span, "
                                                                     "default 0 (held)")
    p.add_argument("--inertia", metavar="JA,JW[,JN]", help="moments about the root: span, chord (and normal) "
                                                          "axes, kg·m² (C2)")
    p.add_argument("--bending-hz", metavar="F1[,F2]", help="cantilevered out-of-plane bending frequencies, Hz")
    p.add_argument("--torsion-hz", metavar="F", help="cantilevered torsion frequency, Hz")
    p.add_argument("--chordwise-hz", metavar="F", help="cantilevered chordwise bending frequency, Hz")
    p.add_argument("--in-plane-hz", metavar="F", help="refused: the lumped panel has no in-plane mode")
    for key, unit in zip(_KNOWN, ("M1,M2,M3,M4 (kg)", "R1,R2,R3,R4 (m)", "B1,B2,B3,B4 (N·m²)", "C (N·m/rad)")):
        p.add_argument(f"--{key}", metavar=unit.split(" ")[0], help=f"known {key}, held: {unit}")
    p.add_argument("--fix", action="append", default=[], metavar="NAME=VALUE",
                   help="hold one entry at a value, e.g. 'lengths[2]=1.4' (SI); repeatable")
    p.add_argument("--tie", action="append", default=[], metavar="A=B",
                   help="exact relation between parameters of one kind: 'bending[1]=bending[0]', "
                        "'lengths[3]=-lengths[2]', 'masses[3]=0.5*masses[2]', or 'symmetric-tip' "
                        "(m4 = m3, r4 = -r3, B4 = B3); repeatable")
    p.add_argument("--toml", action="store_true", help="print the fitted [[solar_panel]] table to paste")
    p.add_argument("--name", help="the table's name (with --toml)")
    p.add_argument("--root", default="0,0,0", metavar="X,Y,Z", help="root point, m (with --toml), default 0,0,0")
    p.add_argument("--axis", default="0,1,0", metavar="X,Y,Z", help="span direction (with --toml), default 0,1,0")
    p.add_argument("--normal", default="1,0,0", metavar="X,Y,Z",
                   help="panel normal at drive angle 0 (with --toml), default 1,0,0")
    p.add_argument("--drive-angle-deg", type=float, default=0.0, help="drive angle, deg (with --toml), default 0")
    add_json(p)
    p.set_defaults(run=run)


def record(fit: Any) -> dict[str, Any]:
    """The JSON record of a fit: the [[solar_panel]] values, the four modes and the C1–C3 residuals."""
    return {
        "masses": fit.masses, "lengths": fit.lengths, "bending": fit.bending, "torsion": fit.torsion,
        "span": fit.span, "frequencies_hz": fit.modes.frequencies_hz, "mode_types": list(fit.modes.types),
        "mode_labels": list(fit.modes.labels()), "energy": fit.modes.energy,
        "targets": [{"type": kind, "frequency_hz": f, "mode": int(m) + 1, "residual_hz": r}
                    for (kind, f), m, r in zip(fit.targets, fit.target_modes, fit.frequency_residual_hz)],
        "inertia": fit.inertia, "mass_residual": fit.mass_residual, "inertia_residual": fit.inertia_residual,
        "free": list(fit.free), "rank": fit.rank,
    }


def run(args: argparse.Namespace) -> int:
    from ..fit import SYMMETRIC_TIP, fit_solar_panel

    targets = {kind: _numbers(getattr(args, attr), f"--{attr.replace('_', '-')}")
               for kind, attr in _TARGETS if getattr(args, attr) is not None}
    if not targets:
        raise ModelError("--bending-hz", "give at least one target: --bending-hz, --torsion-hz or --chordwise-hz")
    ties = [t for item in args.tie for t in (SYMMETRIC_TIP if item.strip() == "symmetric-tip" else (item,))]
    inertia = None if args.inertia is None else _numbers(args.inertia, "--inertia")
    fit = fit_solar_panel(args.mass, targets, span=args.span, chord=args.chord, inertia=inertia,
                          span_tolerance=args.span_tolerance, fixed=_fixed(args), ties=ties)
    toml = None
    if args.toml:
        toml = fit.to_toml(root=_numbers(args.root, "--root"), axis=_numbers(args.axis, "--axis"),
                           normal=_numbers(args.normal, "--normal"), drive_angle_deg=args.drive_angle_deg,
                           name=args.name)
    if args.json:
        print_json({**record(fit), **({"toml": toml} if toml is not None else {})})
        return 0
    print(f"lumped panel: span {fit.span:.6g} m; {len(fit.free)} free parameters, {fit.rank} determined by C1–C3")
    print(f"masses   = {[round(float(x), 6) for x in fit.masses]} kg")
    print(f"lengths  = {[round(float(x), 6) for x in fit.lengths]} m")
    print(f"bending  = {[round(float(x), 6) for x in fit.bending]} N·m²")
    print(f"torsion  = {fit.torsion:.6g} N·m/rad")
    targeted = {int(m): f for (_, f), m in zip(fit.targets, fit.target_modes)}
    rows = [[i + 1, label, f, targeted.get(i, ""), *(f"{e:.3f}" for e in fit.modes.energy[i])]
            for i, (label, f) in enumerate(zip(fit.modes.labels(), fit.modes.frequencies_hz))]
    print(table(["mode", "type", "f (Hz)", "target (Hz)", "bending", "torsion", "chordwise"], rows))
    j = [["C1 mass (kg)", args.mass, args.mass + fit.mass_residual, fit.mass_residual]]
    j += [[f"C2 {n} (kg·m²)", t, t + r, r] for n, t, r in zip(("J_a", "J_w", "J_n"), fit.inertia, fit.inertia_residual)]
    print(table(["condition", "target", "fitted", "residual"], j))
    if toml is not None:
        print()
        print(toml, end="")
    return 0
