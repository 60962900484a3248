"""Shared plumbing of every figure: the axes to draw on, units in labels."""

from __future__ import annotations

from typing import Any


def axes(ax: Any = None) -> Any:
    """The given axes, or new ones on a new figure (never pyplot's global state)."""
    if ax is not None:
        return ax
    from matplotlib.figure import Figure

    return Figure(figsize=(7.0, 4.2), layout="constrained").add_subplot()



def instance(value: Any, name: str, cls: type, what: str) -> Any:
    """``value`` if it is a ``cls`` (or None), else a ModelError naming ``name`` and ``what`` to pass."""
    from ..errors import ModelError

    if value is not None and not isinstance(value, cls):
        raise ModelError(name, f"must be {what}, got {type(value).__name__}")
    return value


def minima_list(value: Any, cls: type | None = None, source: str = "Portrait.minima()") -> list[Any]:
    """The ``minima`` of a figure: None or a sequence of ``cls`` (default
    :class:`~flexcraft.portrait.Minimum`), as ``source`` returns them."""
    from ..errors import ModelError

    if cls is None:
        from ..portrait import Minimum as cls
    items = [] if value is None else value
    if not isinstance(items, (list, tuple)) or not all(isinstance(m, cls) for m in items):
        raise ModelError("minima", f"must be a list of {cls.__name__} (from {source}), got {value!r}")
    return list(items)
