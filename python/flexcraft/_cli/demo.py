"""``flexcraft demo``: the main job on a bundled example, end to end.

The demo is a sequence of sections; each prints what it found and writes its
figures into the output directory. Sections are listed in ``SECTIONS``.
"""

from __future__ import annotations

import argparse
import os
from collections.abc import Callable
from typing import Any

import numpy as np

from .classify import lfs_section
from .portrait import portrait_section
from .._display import text_table as table
from .common import add_json, print_json, save_figure


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("demo", help="run the main job on a bundled example and write its figures")
    p.add_argument("--example", default="geo_comsat", help="bundled example to use (default geo_comsat)")
    p.add_argument("--out-dir", default="flexcraft-demo", help="directory for the figures (default ./flexcraft-demo)")
    add_json(p)
    p.set_defaults(run=run)


# The modal table lists every mode up to _ALL_ROWS of them, else the _TOP_ROWS most excited.
_ALL_ROWS, _TOP_ROWS = 15, 10


def modal_section(sc: Any, out_dir: str, say: Callable[[str], None]) -> dict[str, Any]:
    """Modal table of every axis and the Fig. 8-style step response of the hub."""
    from .. import plot
    from ..modal import modal_model

    report: dict[str, Any] = {}
    for axis in "xyz":
        m = modal_model(sc, axis)
        rows = m._mode_rows()
        if m.n_modes <= _ALL_ROWS:
            say(f"\naxis {axis}: J = {m.inertia:.6g} kg·m², {m.n_modes} modes")
        else:
            # The most excited modes, in mode order: a long table hides what matters.
            top = np.sort(np.argsort(-m.alpha_c(), kind="stable")[:_TOP_ROWS])
            rows = [rows[i] for i in top]
            say(f"\naxis {axis}: J = {m.inertia:.6g} kg·m², {m.n_modes} modes; the {_TOP_ROWS} with the largest "
                f"α_c (`flexcraft modes {sc.name} --axis {axis}` lists all)")
        say(table(["mode", "ω (rad/s)", "f (Hz)", "k", "α_c (rad, f=1)"], rows))
        report[axis] = {"inertia": m.inertia, "omega": m.omega, "k": m.k}
    m = modal_model(sc, "z")
    d = int(np.argmax(m.alpha_c()))
    t = np.linspace(0.0, 3 * 2 * np.pi / m.omega[d], 1500)
    # A pair of 10 N thrusters on a 1 m arm: the torque of a typical yaw slew.
    ax = plot.step_response(m.step_response(t, torque=10.0))
    ax.set_title(f"{sc.name}: hub attitude about z after a 10 N·m step torque")
    path = os.path.join(out_dir, "step_response_z.png")
    save_figure(ax.figure, path, dpi=130)
    say(f"\nwrote {path}")
    report["figures"] = [path]
    return report


from .simulate import demo_section as _simulate_demo_section  # noqa: E402
from .slew import demo_section as _slew_demo_section  # noqa: E402

# (title, function) in order; later issues add theirs here.
SECTIONS: list[tuple[str, Callable[..., dict[str, Any]]]] = [
    ("modal physical model", modal_section),
    ("LFS definition and model reduction", lfs_section),
    ("dynamic portrait", portrait_section),
    ("double phase plane and gas-jet control", _simulate_demo_section),
    ("vibration-free gas-jet slew", _slew_demo_section),
]


def run(args: argparse.Namespace) -> int:
    from .. import examples

    sc = examples.load(args.example)
    os.makedirs(args.out_dir, exist_ok=True)
    quiet = args.json
    say = (lambda s: None) if quiet else print
    say(f"flexcraft demo: {sc.name} ({examples.describe(args.example)})")
    report: dict[str, Any] = {"example": args.example, "name": sc.name}
    for title, section in SECTIONS:
        say(f"\n== {title} ==")
        report[title] = section(sc, args.out_dir, say)
    if quiet:
        print_json(report)
    return 0
