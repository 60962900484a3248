"""TOML text as a person would write it: one table per element, its keys in
layout order, vectors and matrices inline, floats exact (their repr)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import tomli_w


def toml_table(header: str, table: Mapping[str, Any]) -> str:
    """One TOML table, keys in layout order, vectors and matrices inline."""
    lines = [header]
    for key, value in table.items():
        if isinstance(value, list):
            lines.append(f"{key} = {toml_array(value)}")
        else:
            # tomli_w quotes strings and formats scalars exactly (repr for floats).
            lines.append(tomli_w.dumps({key: value}).rstrip("\n"))
    return "\n".join(lines) + "\n"


def toml_array(value: list[Any]) -> str:
    return "[" + ", ".join(toml_array(x) if isinstance(x, list) else repr(float(x)) for x in value) + "]"
