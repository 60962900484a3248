"""Read ``|x|`` in docstrings as an absolute value, not a substitution.

The docstrings are written to read well in ``help()`` and use bars for
absolute values and norms (``|σ|``, ``Σ|k|``); reStructuredText would take
``|...|`` for a substitution reference and fail. This extension escapes bars
in docstring lines after numpydoc has rendered them, except inside inline
literals (````a|b````), where a bar is already literal, and on table rows.
"""

from __future__ import annotations

import re
from typing import Any

_LITERAL = re.compile(r"(``.+?``)")
_TABLE_ROW = re.compile(r"^\s*[+|][-=+|]*\s*$|^\s*\|.*\|\s*$")


def escape_bars(line: str) -> str:
    """``line`` with every bar outside inline literals escaped.

    Parameters
    ----------
    line : str

    Returns
    -------
    str
    """
    if "|" not in line or _TABLE_ROW.match(line):
        return line
    parts = _LITERAL.split(line)
    return "".join(p if p.startswith("``") else re.sub(r"(?<!\\)\|", r"\\|", p) for p in parts)


def _process(app: Any, what: str, name: str, obj: Any, options: Any, lines: list[str]) -> None:
    lines[:] = [escape_bars(line) for line in lines]


def setup(app: Any) -> dict[str, Any]:
    # After numpydoc (priority 500 by default), which rewrites the lines first.
    app.connect("autodoc-process-docstring", _process, priority=900)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
