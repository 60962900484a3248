"""Unit systems of finite-element output, and the conversion of a modal table to SI.

A Nastran model carries no units: lengths, masses and times are whatever the
analyst used, consistently. The systems here are named ``length-mass-time``
after the length and *mass* units (``"mm-t-s"`` is the tonne of the
mm–N–s system); English systems are named after the force unit, whose
consistent mass is lbf·s²/in (the "slinch") or lbf·s²/ft (the slug). Times are
seconds in every system, so frequencies need no conversion.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from flexcraft import _validate as v
from flexcraft.errors import ModelError

_LBF = 0.45359237 * 9.80665  # N

#: Name -> (metres per length unit, kilograms per mass unit).
UNIT_SYSTEMS: dict[str, tuple[float, float]] = {
    "m-kg-s": (1.0, 1.0),
    "mm-kg-s": (1e-3, 1.0),
    "mm-t-s": (1e-3, 1e3),
    "mm-N-s": (1e-3, 1e3),
    "cm-g-s": (1e-2, 1e-3),
    "in-lbf-s": (0.0254, _LBF / 0.0254),
    "ft-lbf-s": (0.3048, _LBF / 0.3048),
}


def unit_system(value: Any, path: str) -> tuple[float, float]:
    """(length, mass) factors to SI of the unit system named ``value``."""
    if not isinstance(value, str) or value not in UNIT_SYSTEMS:
        raise ModelError(
            path,
            f"unknown unit system {v.show(value)}: one of {', '.join(UNIT_SYSTEMS)} "
            f"(length-mass-time; {v.did_you_mean(str(value), UNIT_SYSTEMS)})",
        )
    return UNIT_SYSTEMS[value]


def rigid_mass_to_si(m_bb: np.ndarray, length: float, mass: float) -> np.ndarray:
    """A 6 × 6 rigid mass matrix over (T, R) from file units to kg, kg·m, kg·m²."""
    scale = np.array([1.0, 1.0, 1.0, length, length, length])
    return mass * m_bb * np.outer(scale, scale)


def participation_to_si(gamma: np.ndarray, length: float, mass: float) -> np.ndarray:
    """Participation factors (6 × m) to kg^½ (rows T) and kg^½·m (rows R).

    The modal coordinates of mass-normalised modes carry √mass · length, so the
    translation rows scale with √mass and the rotation rows with √mass · length.
    """
    scale = np.sqrt(mass) * np.array([1.0, 1.0, 1.0, length, length, length])
    return gamma * scale[:, None]
