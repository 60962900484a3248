"""``flexcraft effective-mass FILE``: each modal appendage's effective mass table.

What pyyeti's ``cbcheck`` prints for a Craig–Bampton model: the fixed-base
frequencies, the percent of the rigid mass each mode carries per direction
about the attachment point, the totals (the mass the modes capture), and the
free-free frequencies of the appendage alone; as text, HTML or JSON.
"""

from __future__ import annotations

import argparse
import html

from .._atomic import write_bytes
from ..errors import ModelError
from .._display import html_report, text
from .common import add_file, add_json, load_spacecraft, print_json


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("effective-mass", help="modal effective mass table of each modal appendage (as cbcheck)")
    add_file(p)
    p.add_argument("--html", metavar="PATH", help="also write the tables as an HTML page")
    add_json(p)
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from ..effective_mass import effective_mass

    sc = load_spacecraft(args.file)
    if not sc.modal_appendages:
        raise ModelError(args.file, "has no [[modal_appendage]]: the effective mass table is theirs")
    tables = [effective_mass(a) for a in sc.modal_appendages]
    if args.html:
        body = "".join(html_report(t._report()) for t in tables)
        page = (f"<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{html.escape(sc.name)}: modal "
                f"effective mass</title></head><body>{body}</body></html>\n")
        write_bytes(args.html, page.encode("utf-8"))
    if args.json:
        print_json({"name": sc.name, "appendages": [t.to_dict() for t in tables]})
        return 0
    print("\n\n".join(text(t._report()) for t in tables))
    return 0
