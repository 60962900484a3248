"""Shared plumbing of every figure: the axes to draw on, units in labels."""

from __future__ import annotations

from typing import Any


def axes(ax: Any = None) -> Any:
    """The given axes, or new ones on a new figure (never pyplot's global state)."""
    if ax is not None:
        return ax
    from matplotlib.figure import Figure

    return Figure(figsize=(7.0, 4.2), layout="constrained").add_subplot()

