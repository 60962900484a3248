"""The Lagrange model A q̈ + B q = C Γ of the paper's eq. 3, as matrices."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from . import _core, _inputs
from .errors import ModelError

__all__ = ["LagrangeModel", "lagrange_model"]


@dataclass(frozen=True, eq=False)
class LagrangeModel:
    """Mass, stiffness and input matrices over the generalized coordinates.

    Coordinates: [θx, θy, θz (rad), x, y, z (m, free translation only), then each
    element's own coordinates in the file's order (hub, solar panels, platforms,
    hinged panels)], named in ``labels``.

    Attributes
    ----------
    mass : (n, n) ndarray
        A: kg·m² on angles, kg on displacements, kg·m across. Singular in raw
        coordinates: each solar panel has a massless combination.
    stiffness : (n, n) ndarray
        B: N·m/rad, N/m, N across; zero on the rigid coordinates.
    input : (n, 3) ndarray
        C: the hub torque enters the three attitude equations.
    labels : tuple of str
    n_rigid : int
        6 (free) or 3 (locked): the leading rigid coordinates.
    """

    mass: np.ndarray
    stiffness: np.ndarray
    input: np.ndarray
    labels: tuple[str, ...]
    n_rigid: int


def lagrange_model(sc: Any, *, translation: str | None = None, condensed: bool = False) -> LagrangeModel:
    """Assemble the Lagrange model of a spacecraft.

    Parameters
    ----------
    sc : Spacecraft or path
    translation : {"free", "locked"}, optional
        Override the file's setting.
    condensed : bool, default False
        Remove massless combinations by static condensation first, and put
        zero-stiffness mechanisms first within each element; the mass matrix is
        then positive definite and the element coordinates are combinations
        (labelled ``c0, c1, ...``).

    Returns
    -------
    LagrangeModel
    """
    sc = _inputs.spacecraft(sc)
    craft = sc.native(translation)
    if not isinstance(condensed, bool):
        raise ModelError("condensed", f"must be True or False, got {condensed!r}")
    raw = _core.lagrange_model(craft, condensed)
    return LagrangeModel(
        mass=raw["mass"],
        stiffness=raw["stiffness"],
        input=raw["input"],
        labels=tuple(raw["labels"]),
        n_rigid=int(raw["n_rigid"]),
    )
