"""Tables for people: the text the CLI prints, and the same table as HTML.

A result class mixes in :class:`Displayed` and says what it shows in
``_report()``; ``print(result)`` then gives the aligned text table, IPython its
pretty form and a Jupyter notebook the HTML table, all from the same rows.
"""

from __future__ import annotations

import html
from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np


class Report(NamedTuple):
    """Lines above a table, its header and rows, lines below it, then sub-reports
    (one per axis, say), each set off by a blank line."""

    title: list[str]
    headers: list[str]
    rows: list[list[Any]]
    notes: Sequence[str] = ()
    parts: Sequence[Report] = ()


def cell(value: Any) -> str:
    """Floats in compact engineering format (6 significant digits), the rest as str."""
    if isinstance(value, (float, np.floating)):
        return f"{value:.6g}"
    return str(value)


def text_table(headers: list[str], rows: list[list[Any]]) -> str:
    """A plain aligned text table; floats in compact engineering format."""
    cells = [[cell(v) for v in r] for r in rows]
    widths = [max(len(h), *(len(r[i]) for r in cells)) if cells else len(h) for i, h in enumerate(headers)]
    lines = ["  ".join(h.rjust(w) for h, w in zip(headers, widths))]
    lines.append("  ".join("-" * w for w in widths))
    lines += ["  ".join(c.rjust(w) for c, w in zip(r, widths)) for r in cells]
    return "\n".join(lines)


def text(report: Report) -> str:
    """The report as the CLI prints it."""
    table = [text_table(report.headers, report.rows)] if report.headers else []
    return "\n".join([*report.title, *table, *report.notes, *("\n" + text(part) for part in report.parts)])


def html_report(report: Report) -> str:
    """The report as an HTML fragment (title, table with right-aligned numbers, notes)."""
    out = [f"<p><b>{html.escape(report.title[0])}</b></p>"] if report.title else []
    out += [f"<p>{html.escape(line.strip())}</p>" for line in report.title[1:]]
    if report.headers:
        head = "".join(f"<th>{html.escape(h)}</th>" for h in report.headers)
        body = "".join("<tr>" + "".join(_html_cell(v) for v in row) + "</tr>" for row in report.rows)
        out.append(f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>")
    out += [f"<p>{html.escape(line.strip())}</p>" for line in report.notes if line.strip()]
    out += [html_report(part) for part in report.parts]
    return "<div>" + "".join(out) + "</div>"


def _html_cell(value: Any) -> str:
    numeric = isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)
    return f'<td style="text-align:{"right" if numeric else "left"}">{html.escape(cell(value))}</td>'


class Displayed:
    """Mixin: ``str()``, IPython's pretty printer and Jupyter's HTML from ``_report()``."""

    def _report(self) -> Report:
        raise NotImplementedError

    def __str__(self) -> str:
        return text(self._report())

    def _repr_html_(self) -> str:
        return html_report(self._report())

    def _repr_pretty_(self, printer: Any, cycle: bool) -> None:
        printer.text(repr(self) if cycle else str(self))
