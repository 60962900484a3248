"""``flexcraft examples``: list the bundled spacecraft."""

from __future__ import annotations

import argparse

from .common import add_json, print_json


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("examples", help="list the bundled example spacecraft")
    add_json(p)
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from .. import examples

    names = examples.names()
    if args.json:
        print_json({"examples": [{"name": n, "path": str(examples.path(n)), "description": examples.describe(n)} for n in names]})
        return 0
    for n in names:
        print(f"{n:14s} {examples.describe(n)}")
    return 0
