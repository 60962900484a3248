"""Argument checks shared by the public functions: one place for the wording."""

from __future__ import annotations

import math
import numbers
import os
from typing import Any

import numpy as np

from ._validate import choice, number, show
from .errors import ModelError
from .spacecraft import TRANSLATIONS, Spacecraft, load

#: The solver options of the modal routes (``"auto"`` picks by size).
SOLVERS = ("auto", "dense", "structured")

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
        what = "a single number" if ndim == 0 else f"{ndim}-dimensional"
        raise ModelError(name, f"must be {what}, got shape {arr.shape}")
    # (A scalar is checked without the array machinery: it is the common case.)
    if not (math.isfinite(arr) if arr.ndim == 0 else np.isfinite(arr).all()):
        raise ModelError(name, "must be finite (found NaN or inf)")
    return arr


def fraction(value: Any, name: str, *, below_one: bool = False) -> float:
    """A real number in [0, 1] (or [0, 1) with ``below_one``), or a ModelError naming ``name``."""
    interval = "[0, 1)" if below_one else "[0, 1]"
    try:
        x = number(value, name)
    except ModelError:
        if isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_)):  # NaN, ±inf, 10**400
            raise ModelError(name, f"must be in {interval}, got {show(value)}") from None
        raise
    if not (0.0 <= x < 1.0 if below_one else 0.0 <= x <= 1.0):
        raise ModelError(name, f"must be in {interval}, got {show(value)}")
    return x


def whole(value: Any, name: str, low: int = 1, high: int | None = None) -> int:
    """An integer ≥ ``low`` (and ≤ ``high``), or a ModelError naming ``name``.

    Floats (even integral ones), booleans and strings are rejected: a count of
    chunks, threads or switches is never fractional.
    """
    ok = isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_))
    if not ok or value < low or (high is not None and value > high):
        bound = f"from {low} to {high}" if high is not None else f"≥ {low}"
        raise ModelError(name, f"must be an integer {bound}, got {show(value)}")
    return int(value)


def threads(value: Any) -> int | None:
    """``None`` (all cores) or a thread count from 1 to 1024."""
    return None if value is None else whole(value, "threads", 1, 1024)


def solver(value: Any) -> str:
    """One of :data:`SOLVERS`."""
    return choice(value, "solver", SOLVERS)


def mode_indices(value: Any, name: str, n: int) -> np.ndarray:
    """0-based mode indices (one integer or an iterable of them) in 0..n-1, sorted, unique."""
    if isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_)):
        value = [value]
    if isinstance(value, (str, bytes)):
        raise ModelError(name, f"must be mode indices (0-based integers), got {value!r}")
    try:
        items = list(value)
    except TypeError:
        raise ModelError(name, f"must be an iterable of mode indices, got {value!r}") from None
    out = []
    for j, i in enumerate(items):
        if isinstance(i, (bool, np.bool_)) or not isinstance(i, (int, np.integer)):
            raise ModelError(f"{name}[{j}]", f"must be a 0-based mode index (int), got {i!r}")
        if not 0 <= int(i) < n:
            raise ModelError(f"{name}[{j}]", f"must be a mode index in 0..{n - 1}, got {int(i)}")
        out.append(int(i))
    return np.unique(np.array(out, dtype=np.int64))


def damping_ratios(value: Any, n: int) -> np.ndarray:
    """Modal damping ratios ζ in [0, 1): one for every mode, or one per mode, as (n,)."""
    if isinstance(value, (float, int)) and not isinstance(value, bool) and 0 <= value < 1:  # the common case
        return np.full(n, float(value))
    zeta = finite_array(value, "damping")
    if zeta.ndim > 1 or zeta.size not in (1, n):
        raise ModelError("damping", f"must be one ratio or one per mode ({n}), got shape {zeta.shape}")
    zeta = np.full(n, zeta.item()) if zeta.size == 1 else zeta.astype(float)
    if not ((zeta >= 0) & (zeta < 1)).all():
        raise ModelError("damping", f"modal damping ratios must be in [0, 1), got {value!r}")
    return zeta


def plane_mode(model: Any, mode: int) -> tuple[float, float]:
    """(ω_i, k_i) of mode ``mode`` of a single-axis modal model, for a double phase plane."""
    if model.axis is None:
        raise ModelError("model", "the double phase plane is per axis: use modal_model(sc, axis=...)")
    if model.n_modes == 0:
        raise ModelError("model", "has no flexible mode")
    mode = whole(mode, "mode", 0, model.n_modes - 1)
    return float(model.omega[mode]), float(model.k[mode])


def law_value(value: Any, name: str, *, low: float | None = 0.0, strict: bool = False,
           infinite: bool = False) -> np.ndarray:
    """A float or (3,) array of finite values above ``low`` (+inf too when ``infinite``)."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise ModelError(name, f"must be numeric (and within the float range), got {show(value)}") from None
    if arr.ndim > 1 or (arr.ndim == 1 and arr.shape != (3,)):
        raise ModelError(name, f"must be a scalar or a (3,) array (one value per axis), got shape {arr.shape}")
    if not np.all(np.isfinite(arr) | (infinite & (arr == np.inf))):
        raise ModelError(name, "must not be NaN (np.inf for no limit)" if infinite else "must be finite (found NaN or inf)")
    if low is not None and (np.any(arr <= low) if strict else np.any(arr < low)):
        raise ModelError(name, f"must be {'>' if strict else '≥'} {low:g}, got {show(value)}")
    return arr
