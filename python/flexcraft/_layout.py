"""The flat parameter layout of every element kind: the one table from which
:meth:`flexcraft.spacecraft.Spacecraft.flatten`, :mod:`flexcraft.paths` and the
Rust core's decoding (checked against ``_core.layout()``) all derive."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

class Field(NamedTuple):
    """One numeric field of an element's flat parameter block.

    Attributes
    ----------
    name : str
        The file key, e.g. ``"masses"``.
    shape : tuple of int
        ``()`` for a scalar, ``(n,)`` for a vector, ``(3, 3)`` for a matrix
        (flattened row-major).
    unit : str
        SI unit, ``"deg"`` for ``*_deg`` keys, ``"dimensionless"`` for directions.
    symmetric : bool
        A symmetric matrix (an inertia): entry [i][j] moves together with [j][i].
    """

    name: str
    shape: tuple[int, ...]
    unit: str
    symmetric: bool = False

    @property
    def size(self) -> int:
        """Number of flat parameters the field occupies."""
        return int(np.prod(self.shape, dtype=np.int64))


_INERTIA = Field("inertia", (3, 3), "kg·m²", symmetric=True)

#: A dimension of a :data:`LAYOUT` shape that stands for the element's mode
#: count m (``modal_appendage``); :meth:`ModalAppendage.layout` gives the
#: element's actual shapes.
MODES = 0

#: The flat parameter layout of every element kind, in the order the Rust core
#: decodes it. Both :meth:`Spacecraft.flatten` and :mod:`flexcraft.paths` derive
#: from this table; it is the only place the layout is written.
LAYOUT: dict[str, tuple[Field, ...]] = {
    "hub": (Field("mass", (), "kg"), _INERTIA),
    "solar_panel": (
        Field("root", (3,), "m"),
        Field("axis", (3,), "dimensionless"),
        Field("normal", (3,), "dimensionless"),
        Field("drive_angle_deg", (), "deg"),
        Field("masses", (4,), "kg"),
        Field("lengths", (4,), "m"),
        Field("bending", (4,), "N·m²"),
        Field("torsion", (), "N·m/rad"),
    ),
    "platform": (
        Field("attach", (3,), "m"),
        Field("axis", (3,), "dimensionless"),
        Field("length", (), "m"),
        Field("bending", (), "N·m²"),
        Field("torsion", (), "N·m²"),
        Field("mass", (), "kg"),
        _INERTIA,
        Field("offset", (3,), "m"),
    ),
    "hinged_panel": (
        Field("hinge", (3,), "m"),
        Field("hinge_axis", (3,), "dimensionless"),
        Field("arm", (3,), "m"),
        Field("mass", (), "kg"),
        _INERTIA,
        Field("stiffness", (), "N·m/rad"),
    ),
    "beam": (
        Field("root", (3,), "m"),
        Field("axis", (3,), "dimensionless"),
        Field("normal", (3,), "dimensionless"),
        Field("length", (), "m"),
        Field("mass_per_length", (), "kg/m"),
        Field("bending", (), "N·m²"),
        Field("bending_2", (), "N·m²"),
        Field("torsion", (), "N·m²"),
        Field("torsion_inertia", (), "kg·m"),
        Field("tip_mass", (), "kg"),
        Field("tip_inertia", (3, 3), "kg·m²", symmetric=True),
        Field("elements", (), "count"),
    ),
    "modal_appendage": (
        Field("attach", (3,), "m"),
        Field("orientation", (3, 3), "dimensionless"),
        Field("mass", (), "kg"),
        Field("center_of_mass", (3,), "m"),
        _INERTIA,
        Field("frequencies_hz", (MODES,), "Hz"),
        Field("participation", (6, MODES), "kg^½ (rows Tx, Ty, Tz), kg^½·m (rows Rx, Ry, Rz)"),
    ),
}


#: Kinds that come as arrays of tables, in canonical order (after the hub):
#: file key -> Spacecraft attribute.
ARRAY_ATTRIBUTES: dict[str, str] = {
    "solar_panel": "solar_panels",
    "platform": "platforms",
    "hinged_panel": "hinged_panels",
    "beam": "beams",
    "modal_appendage": "modal_appendages",
}
