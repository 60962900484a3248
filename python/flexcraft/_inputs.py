"""Argument checks shared by the public functions: one place for the wording."""

from __future__ import annotations

import math
import os
from typing import Any

import numpy as np

from .errors import ModelError
from .spacecraft import TRANSLATIONS, Spacecraft, load

AXES = ("x", "y", "z")


def spacecraft(sc: Any) -> Spacecraft:
    """Accept a :class:`Spacecraft` or the path of a spacecraft file."""
    if isinstance(sc, Spacecraft):
        return sc
    if isinstance(sc, (str, os.PathLike)):
        return load(sc)
    raise ModelError("sc", f"expected a Spacecraft or a file path, got {type(sc).__name__}")


def axis_index(axis: Any) -> int | None:
    """Map ``"x"``, ``"y"``, ``"z"`` to 0, 1, 2 and ``None`` to ``None``."""
    if axis is None:
        return None
    if isinstance(axis, str) and axis.lower() in AXES:
        return AXES.index(axis.lower())
    raise ModelError("axis", f"must be 'x', 'y', 'z' or None, got {axis!r}")


def translation(value: Any, default: str) -> str:
    """A translation override, or the spacecraft's own setting."""
    if value is None:
        return default
    if value not in TRANSLATIONS:
        raise ModelError("translation", f"must be 'free' or 'locked', got {value!r}")
    return str(value)


def finite_array(value: Any, name: str, *, ndim: int | None = None) -> np.ndarray:
    """A float64 array of finite values, or a ModelError naming ``name``."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise ModelError(name, f"must be numeric (and within the float range), got {value!r}") from None
    if ndim is not None and arr.ndim != ndim:
        raise ModelError(name, f"must be {ndim}-dimensional, got shape {arr.shape}")
    # (A scalar is checked without the array machinery: it is the common case.)
    if not (math.isfinite(arr) if arr.ndim == 0 else np.isfinite(arr).all()):
        raise ModelError(name, "must be finite (found NaN or inf)")
    return arr
