"""The spacecraft description: schema, validation, TOML files, flat parameters.

A spacecraft is a rigid hub carrying flexible appendages (docs/theory.rst section 1;
the file format in docs/guide/spacecraft.rst). It is read from a TOML file or a dict, validated once with messages that
name the exact offending value, and handed to the Rust core as one
:class:`FlatDescription` whose parameter layout is the :data:`LAYOUT` table.

All values are SI (kg, m, N·m, N·m², kg·m²); only keys ending in ``_deg`` are in
degrees. Values are stored exactly as given, as Python floats and tuples: axis
and normal vectors are *not* normalised here (the Rust core normalises them), so
``Spacecraft.from_dict(sc.to_dict()) == sc`` and ``loads(sc.to_toml()) == sc``
hold exactly.

Examples
--------
>>> sc = loads('''
... [hub]
... mass = 1000.0
... inertia = [[900, 0, 0], [0, 800, 0], [0, 0, 600]]
... ''')
>>> sc.name, sc.translation, sc.n_elastic
('spacecraft', 'free', 0)
>>> sc.flatten().params[:2].tolist()
[1000.0, 900.0]
"""

from __future__ import annotations

import contextvars
import dataclasses
import os
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from flexcraft import _core, _fe_sources, _modal_table, _plausibility, paths
from flexcraft._atomic import write_bytes
from flexcraft._display import Displayed, Report
from flexcraft._toml_text import toml_table
from flexcraft._layout import ARRAY_ATTRIBUTES, LAYOUT, MODES, Field
from flexcraft import _validate as v
from flexcraft.errors import ModelError

__all__ = [
    "LAYOUT",
    "MODES",
    "Beam",
    "Field",
    "FlatDescription",
    "HingedPanel",
    "Hub",
    "ModalAppendage",
    "Platform",
    "SolarPanel",
    "Spacecraft",
    "load",
    "loads",
]


TRANSLATIONS = ("free", "locked")


def _plain(value: Any) -> Any:
    """Tuples (and arrays) to lists, recursively: the file's structure."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (tuple, list)):
        return [_plain(x) for x in value]
    return value


class _Element:
    """Behaviour shared by the element dataclasses."""

    kind: ClassVar[str]
    n_elastic: ClassVar[int]

    def layout(self) -> tuple[Field, ...]:
        """The fields of :meth:`params`, in order (see :data:`LAYOUT`)."""
        return LAYOUT[self.kind]

    def params(self) -> np.ndarray:
        """The element's flat parameter block, shape ``(sum of field sizes,)``, float64."""
        return np.concatenate(
            [np.ravel(np.asarray(getattr(self, f.name), dtype=np.float64)) for f in self.layout()]
        )

    def field_offsets(self) -> dict[str, int]:
        """Start of each field inside :meth:`params`."""
        offsets, start = {}, 0
        for f in self.layout():
            offsets[f.name] = start
            start += f.size
        return offsets

    def to_dict(self) -> dict[str, Any]:
        """The element as a file table: every key, lists for vectors and matrices."""
        return {f.name: _plain(getattr(self, f.name)) for f in dataclasses.fields(self)}


@dataclass(frozen=True, kw_only=True)
class Hub(_Element):
    """The rigid centre body; its centre of mass is the origin of the body frame.

    Attributes
    ----------
    mass : float
        m0, kg, > 0.
    inertia : tuple of 3 tuples of 3 floats
        J0, kg·m², about the hub's centre of mass: symmetric, positive definite,
        principal moments satisfying I1 + I2 >= I3.
    """

    kind: ClassVar[str] = "hub"
    n_elastic: ClassVar[int] = 0
    name: ClassVar[str] = "hub"

    mass: float
    inertia: v.Matrix



@dataclass(frozen=True, kw_only=True)
class SolarPanel(_Element):
    """A rotating solar panel, the paper's type-1 appendage (Fig. 2): five coordinates.

    Point masses m1 at ``root + r1·a``, m2 at the tip ``root + (r1 + r2)·a``, m3
    and m4 at ``tip + r3·w`` and ``tip + r4·w`` with ``w = a x n``; deflections
    along the normal ``n``, which is ``normal`` rotated by ``drive_angle_deg``
    about ``axis``.

    Attributes
    ----------
    name : str or None
        Defaults to ``"solar_panel[i]"`` inside a :class:`Spacecraft`.
    root : tuple of 3 floats
        Root point, m.
    axis : tuple of 3 floats
        Span direction a, nonzero, not normalised (the Rust core normalises it).
    normal : tuple of 3 floats
        Panel normal n0 at drive angle 0, nonzero, perpendicular to ``axis``, not
        normalised.
    drive_angle_deg : float
        Drive angle γ̄, deg, any finite value (periodic). Default 0.
    masses : tuple of 4 floats
        m1..m4, kg, each > 0.
    lengths : tuple of 4 floats
        r1, r2 (m, > 0) along the span; r3, r4 (m, nonzero) signed along w, so
        opposite signs put m3 and m4 on opposite sides of the span axis.
    bending : tuple of 4 floats
        B1..B4, N·m², each >= 0 (spring constants b_i = B_i / |r_i|).
    torsion : float
        C_γ, N·m/rad, >= 0; it may be 0 only if bending[2] or bending[3] is not.
    """

    kind: ClassVar[str] = "solar_panel"
    n_elastic: ClassVar[int] = 5

    name: str | None = None
    root: v.Vector
    axis: v.Vector
    normal: v.Vector
    drive_angle_deg: float = 0.0
    masses: v.Vector
    lengths: v.Vector
    bending: v.Vector
    torsion: float



@dataclass(frozen=True, kw_only=True)
class Platform(_Element):
    """A rigid tip body on a massless elastic link (type 2, e.g. an antenna).

    Coordinates (q_x, q_y, φ_x, φ_y, φ_z) at the link tip.

    Attributes
    ----------
    name : str or None
        Defaults to ``"platform[i]"`` inside a :class:`Spacecraft`.
    attach : tuple of 3 floats
        Root of the link on the hub, m.
    axis : tuple of 3 floats
        Link direction e_z, nonzero, not normalised (the Rust core normalises it).
    length : float
        L, m, > 0.
    bending : float
        EI, N·m², >= 0.
    torsion : float
        GJ, N·m², >= 0 (the torsional stiffness is GJ / L).
    mass : float
        Tip body mass, kg, > 0.
    inertia : tuple of 3 tuples of 3 floats
        Tip body inertia about its centre of mass, kg·m²: symmetric, positive
        semi-definite (a point mass is allowed), triangle inequality.
    offset : tuple of 3 floats
        Link tip to the tip body's centre of mass, m. Default (0, 0, 0).
    """

    kind: ClassVar[str] = "platform"
    n_elastic: ClassVar[int] = 5

    name: str | None = None
    attach: v.Vector
    axis: v.Vector
    length: float
    bending: float
    torsion: float
    mass: float
    inertia: v.Matrix
    offset: v.Vector = (0.0, 0.0, 0.0)



@dataclass(frozen=True, kw_only=True)
class HingedPanel(_Element):
    """A rigid panel on a torsion-spring hinge: one coordinate β (S = h x d, R = h).

    Attributes
    ----------
    name : str or None
        Defaults to ``"hinged_panel[i]"`` inside a :class:`Spacecraft`.
    hinge : tuple of 3 floats
        A point on the hinge line, m.
    hinge_axis : tuple of 3 floats
        Hinge direction h, nonzero, not normalised (the Rust core normalises it).
    arm : tuple of 3 floats
        Hinge point to the panel's centre of mass d, m.
    mass : float
        kg, > 0.
    inertia : tuple of 3 tuples of 3 floats
        About the panel's centre of mass, kg·m²: symmetric, positive
        semi-definite, triangle inequality. The panel must have a mass moment
        about its hinge: ``m |h x d|^2 + h^T I h > 0``.
    stiffness : float
        Hinge spring c, N·m/rad, >= 0.
    """

    kind: ClassVar[str] = "hinged_panel"
    n_elastic: ClassVar[int] = 1

    name: str | None = None
    hinge: v.Vector
    hinge_axis: v.Vector
    arm: v.Vector
    mass: float
    inertia: v.Matrix
    stiffness: float



@dataclass(frozen=True, kw_only=True)
class Beam(_Element):
    """A cantilevered Euler–Bernoulli beam (a boom, a mast): Hermite finite elements.

    Clamped to the hub at ``root``, running along ``axis`` for ``length``.
    Coordinates per node (``elements`` nodes after the root): deflection along
    ``normal`` and its slope, then (when ``bending_2 > 0``) deflection along
    ``axis x normal`` and its slope, then (when ``torsion > 0``) the twist.

    Attributes
    ----------
    name : str or None
        Defaults to ``"beam[i]"`` inside a :class:`Spacecraft`.
    root : tuple of 3 floats
        Clamped root point, m.
    axis : tuple of 3 floats
        Beam direction a, nonzero, not normalised.
    normal : tuple of 3 floats
        Bending direction n, nonzero, perpendicular to ``axis``.
    length : float
        L, m, > 0.
    mass_per_length : float
        μ, kg/m, > 0.
    bending : float
        EI for deflection along n, N·m², > 0.
    bending_2 : float
        EI for deflection along a x n, N·m², >= 0; 0 (default) keeps that plane rigid.
    torsion : float
        GJ, N·m², >= 0; 0 (default) keeps the beam rigid in torsion.
    torsion_inertia : float
        Polar mass moment per length about the axis, kg·m, >= 0. Default 0.
    tip_mass : float
        Tip body mass, kg, >= 0. Default 0.
    tip_inertia : tuple of 3 tuples of 3 floats
        Tip body inertia about its centre of mass at the tip, kg·m²:
        symmetric, positive semi-definite. Default zero.
    elements : int
        Number of finite elements, 1 to 2000. Default 10. Frequencies converge
        as elements⁻⁴.
    """

    kind: ClassVar[str] = "beam"

    name: str | None = None
    root: v.Vector
    axis: v.Vector
    normal: v.Vector
    length: float
    mass_per_length: float
    bending: float
    bending_2: float = 0.0
    torsion: float = 0.0
    torsion_inertia: float = 0.0
    tip_mass: float = 0.0
    tip_inertia: v.Matrix = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    elements: int = 10

    @property
    def n_elastic(self) -> int:  # type: ignore[override]
        """Raw coordinates: 2 per element and bending plane, 1 per element in torsion."""
        planes = 1 + (self.bending_2 > 0)
        return self.elements * (2 * planes + (self.torsion > 0))


@dataclass(frozen=True, kw_only=True)
class ModalAppendage(_Element):
    """An appendage given by its cantilevered modes, as an FE tool exports them.

    Hybrid coordinates: one per mode, on top of the rigid motion of the
    attachment point; the inertia the kept modes leave out moves rigidly with
    the hub. ``frequencies_hz`` and ``participation`` may instead come from a
    CSV or JSON table (``modes_file`` in a spacecraft file, or
    :func:`flexcraft.read_modes`), and all five of ``mass`` to ``participation``
    from Nastran output (``craig_bampton`` or ``meffmass``, or
    :func:`flexcraft.read_craig_bampton` and :func:`flexcraft.read_meffmass`).

    Attributes
    ----------
    name : str or None
        Defaults to ``"modal_appendage[i]"`` inside a :class:`Spacecraft`.
    attach : tuple of 3 floats
        Attachment point P on the hub, m.
    orientation : tuple of 3 tuples of 3 floats
        Rotation matrix whose rows are the appendage frame's x, y, z axes in the
        body frame. Default identity.
    mass : float
        Appendage mass, kg, > 0.
    center_of_mass : tuple of 3 floats
        P to the appendage's centre of mass, appendage frame, m.
    inertia : tuple of 3 tuples of 3 floats
        About the appendage's centre of mass, appendage frame, kg·m²: symmetric,
        positive semi-definite.
    frequencies_hz : tuple of m floats
        Cantilevered (root-fixed) frequencies, Hz, each > 0.
    participation : tuple of 6 tuples of m floats
        Modal participation factors Φᵀ M D of the mass-normalised modes about P
        in the appendage frame, rows Tx, Ty, Tz (kg^½) and Rx, Ry, Rz (kg^½·m),
        one column per mode. Their effective mass may not exceed the rigid mass.
    """

    kind: ClassVar[str] = "modal_appendage"

    name: str | None = None
    attach: v.Vector
    orientation: v.Matrix = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    mass: float
    center_of_mass: v.Vector
    inertia: v.Matrix
    frequencies_hz: v.Vector
    participation: v.Matrix

    @property
    def n_elastic(self) -> int:  # type: ignore[override]
        """One coordinate per mode."""
        return len(self.frequencies_hz)

    def layout(self) -> tuple[Field, ...]:
        """:data:`LAYOUT` with :data:`MODES` replaced by this element's mode count."""
        m = len(self.frequencies_hz)
        return tuple(
            f._replace(shape=tuple(m if d == MODES else d for d in f.shape)) for f in LAYOUT[self.kind]
        )


_CLASSES: dict[str, type[_Element]] = {
    "solar_panel": SolarPanel,
    "platform": Platform,
    "hinged_panel": HingedPanel,
    "beam": Beam,
    "modal_appendage": ModalAppendage,
}
#: Kinds that come as arrays of tables, in canonical order (after the hub):
#: file key -> (Spacecraft attribute, element class).
ARRAY_KINDS: dict[str, tuple[str, type[_Element]]] = {
    kind: (attribute, _CLASSES[kind]) for kind, attribute in ARRAY_ATTRIBUTES.items()
}

_TOP_KEYS = ("spacecraft", "hub", *ARRAY_KINDS)
_META_KEYS = ("name", "translation")


@dataclass(frozen=True, eq=False)
class FlatDescription:
    """The spacecraft as one flat, typed description for the Rust core.

    Attributes
    ----------
    translation : {"free", "locked"}
        Whether the hub translates (free-floating craft) or is pinned.
    kinds : tuple of str
        Element kind per element, canonical order, ``"hub"`` first.
    offsets : (n_elements + 1,) ndarray of int64
        Element j's parameters are ``params[offsets[j]:offsets[j + 1]]``.
    params : (offsets[-1],) ndarray of float64
        Every element's block laid out as in :data:`LAYOUT` (matrices row-major).
    names : tuple of str
        Element names, as ``kinds``.

    The arrays are read-only.
    """

    translation: str
    kinds: tuple[str, ...]
    offsets: np.ndarray
    params: np.ndarray
    names: tuple[str, ...]

    def block(self, j: int) -> np.ndarray:
        """Element ``j``'s parameters, shape ``(offsets[j + 1] - offsets[j],)``."""
        return self.params[self.offsets[j] : self.offsets[j + 1]]


@dataclass(frozen=True, kw_only=True)
class Spacecraft(Displayed):
    """A validated spacecraft: a hub and its appendages.

    Construction validates and normalises every value (ints and arrays become
    floats and tuples, missing element names become ``"kind[i]"``), raising
    :class:`~flexcraft.errors.ModelError` with the offending path; element
    dataclasses alone are not validated until they are part of a spacecraft.
    Legal values unlike any spacecraft (a file in mm, inertias in kg·mm²) give
    a :class:`~flexcraft.errors.PlausibilityWarning` naming the likely unit
    slip (:mod:`flexcraft._plausibility` lists the checks); copies made by
    :meth:`with_values` are not checked again.

    Attributes
    ----------
    name : str
        Default ``"spacecraft"``.
    translation : {"free", "locked"}
        ``"free"`` (default) keeps the hub translation (free-floating craft);
        ``"locked"`` pins the hub at its centre of mass.
    hub : Hub
    solar_panels : tuple of SolarPanel
    platforms : tuple of Platform
    hinged_panels : tuple of HingedPanel
    beams : tuple of Beam
    modal_appendages : tuple of ModalAppendage
    """

    name: str = "spacecraft"
    translation: str = "free"
    hub: Hub
    solar_panels: tuple[SolarPanel, ...] = ()
    platforms: tuple[Platform, ...] = ()
    hinged_panels: tuple[HingedPanel, ...] = ()
    beams: tuple[Beam, ...] = ()
    modal_appendages: tuple[ModalAppendage, ...] = ()

    def __post_init__(self) -> None:
        # Frozen: normalised values are written with object.__setattr__, once, here.
        set_ = object.__setattr__
        set_(self, "name", v.string(self.name, "spacecraft.name"))
        set_(self, "translation", v.choice(self.translation, "spacecraft.translation", TRANSLATIONS))
        if not isinstance(self.hub, Hub):
            raise ModelError("hub", f"must be a Hub, got {v.show(self.hub)}")
        set_(self, "hub", Hub(**v.RULES["hub"](self.hub, "hub")))
        used = {"hub": "the hub"}
        for kind, (attr, cls) in ARRAY_KINDS.items():
            items = getattr(self, attr)
            if not isinstance(items, (list, tuple)):
                raise ModelError(kind, f"must be a sequence of {cls.__name__}, got {v.show(items)}")
            set_(self, attr, tuple(_checked(cls, el, f"{kind}[{i}]", used) for i, el in enumerate(items)))
        # Copies made by with_values (sweeps, fits) were judged as their original.
        if _CHECK_PLAUSIBILITY.get():
            _plausibility.warn(_plausibility.concerns(self), self.name)
            self.__dict__["_check_frequencies"] = True

    # -- construction from and conversion to files ---------------------------------

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], *, directory: str | os.PathLike[str] | None = None) -> Spacecraft:
        """Build a spacecraft from a dict in the file's structure (docs/guide/spacecraft.rst).

        Parameters
        ----------
        d : mapping
            ``{"spacecraft": {...}, "hub": {...}, "solar_panel": [{...}, ...], ...}``;
            numbers may be ints, floats or numpy scalars, vectors lists, tuples or
            arrays.
        directory : path, optional
            Where a ``modal_appendage``'s relative ``modes_file`` is looked for
            (the spacecraft file's directory; default the working directory).

        Returns
        -------
        Spacecraft

        Raises
        ------
        ModelError
            On an unknown or missing key, a wrong type or shape, or a value that
            is not physical; the message names the path, e.g.
            ``solar_panel[1].masses[2]: must be > 0, got -3``.
        """
        if not isinstance(d, Mapping):
            raise ModelError(None, f"a spacecraft description must be a table, got {v.show(d)}")
        v.check_keys(d, "", _TOP_KEYS, ())
        meta = v.table(d.get("spacecraft", {}), "spacecraft", "[spacecraft]")
        v.check_keys(meta, "spacecraft", _META_KEYS, ())
        if "hub" not in d:
            raise ModelError("hub", "required table missing: add a [hub] table with mass and inertia")
        elements: dict[str, Any] = {"hub": _from_table(Hub, d["hub"], "hub", "[hub]")}
        for kind, (attr, element_cls) in ARRAY_KINDS.items():
            tables = d.get(kind, [])
            if isinstance(tables, np.ndarray) or not isinstance(tables, (list, tuple)):
                raise ModelError(kind, f"must be an array of tables ([[{kind}]]), got {v.show(tables)}")
            if kind == "modal_appendage":
                tables = [_modal_table.with_modes_file(_fe_sources.with_fe_source(t, f"{kind}[{i}]", directory),
                                                       f"{kind}[{i}]", directory) for i, t in enumerate(tables)]
            elements[attr] = tuple(
                _from_table(element_cls, t, f"{kind}[{i}]", f"[[{kind}]]") for i, t in enumerate(tables)
            )
        return cls(**meta, **elements)

    def to_dict(self) -> dict[str, Any]:
        """The spacecraft in the file's structure: plain floats, lists and strings.

        Every key is written, defaults included; element kinds with no element
        are omitted. ``Spacecraft.from_dict(sc.to_dict()) == sc``.
        """
        out: dict[str, Any] = {
            "spacecraft": {"name": self.name, "translation": self.translation},
            "hub": self.hub.to_dict(),
        }
        for kind, (attr, _) in ARRAY_KINDS.items():
            if getattr(self, attr):
                out[kind] = [el.to_dict() for el in getattr(self, attr)]
        return out

    def to_toml(self) -> str:
        """The spacecraft file as TOML text; ``loads(sc.to_toml()) == sc`` exactly."""
        chunks = [toml_table("[spacecraft]", self.to_dict()["spacecraft"])]
        for kind, el in self.elements():
            chunks.append(toml_table(f"[{kind}]" if kind == "hub" else f"[[{kind}]]", el.to_dict()))
        return "\n".join(chunks)

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write the TOML file atomically.

        The text goes to a temporary file in the same directory, which then
        replaces ``path``: an interrupted write leaves either the old file or
        the new one, never half of one.

        Parameters
        ----------
        path : str or os.PathLike
        """
        write_bytes(path, self.to_toml().encode("utf-8"))

    # -- structure -----------------------------------------------------------------

    def elements(self) -> list[tuple[str, _Element]]:
        """``(kind, element)`` pairs in canonical order.

        The hub first, then solar panels, platforms, hinged panels, beams and
        modal appendages, each in file order. This is the order of :meth:`flatten`.
        """
        out: list[tuple[str, _Element]] = [("hub", self.hub)]
        for kind, (attr, _) in ARRAY_KINDS.items():
            out.extend((kind, el) for el in getattr(self, attr))
        return out

    @property
    def n_elastic(self) -> int:
        """Raw elastic coordinate count, before massless combinations are condensed.

        5 per solar panel, 5 per platform, 1 per hinged panel, 2 per beam
        element and bending plane (+1 in torsion), 1 per modal appendage mode.
        """
        return sum(el.n_elastic for _, el in self.elements())

    def _report(self) -> Report:
        def mass(el: _Element) -> float:
            if isinstance(el, SolarPanel):
                return sum(el.masses)
            if isinstance(el, Beam):
                return el.mass_per_length * el.length + el.tip_mass
            return el.mass  # type: ignore[attr-defined]

        parts = self.elements()
        title = [f"{self.name}: {len(parts) - 1} appendages, {self.n_elastic} elastic coordinates, "
                 f"{sum(mass(el) for _, el in parts):.6g} kg, translation {self.translation}"]
        rows = [[getattr(el, "name", "hub"), kind, mass(el), el.n_elastic] for kind, el in parts]
        return Report(title, ["element", "kind", "mass (kg)", "coordinates"], rows)

    def flatten(self) -> FlatDescription:
        """The flat description the Rust core is built from (:meth:`native`), laid out as :data:`LAYOUT`.

        Computed once per (immutable) spacecraft; the arrays are read-only.
        """
        cached = self.__dict__.get("_flat")
        if cached is not None:
            return cached
        flat = self._flatten()
        # Frozen dataclass: cache through __dict__, as functools.cached_property does.
        self.__dict__["_flat"] = flat
        return flat

    def native(self, translation: str | None = None) -> _core.Craft:
        """The Rust core's checked description of this spacecraft, as every native call takes it.

        Built once from :meth:`flatten` and cached, like it, on the (immutable)
        spacecraft; the other translation shares its parameters.

        Parameters
        ----------
        translation : {"free", "locked"}, optional
            Overrides the spacecraft's own :attr:`translation`.

        Returns
        -------
        flexcraft._core.Craft

        Raises
        ------
        ModelError
            For a translation other than "free" or "locked".
        """
        trans = self.translation if translation is None else v.choice(translation, "translation", TRANSLATIONS)
        crafts = self.__dict__.setdefault("_native", {})
        if trans not in crafts:
            if self.translation not in crafts:
                flat = self.flatten()
                crafts[self.translation] = _core.Craft(flat.translation, list(flat.kinds), flat.offsets, flat.params)
            crafts[trans] = crafts[self.translation].with_translation(trans)
        return crafts[trans]

    def _flatten(self) -> FlatDescription:
        pairs = self.elements()
        blocks = [el.params() for _, el in pairs]
        offsets = np.zeros(len(blocks) + 1, dtype=np.int64)
        offsets[1:] = np.cumsum([b.size for b in blocks])
        params = np.concatenate(blocks)
        offsets.flags.writeable = False
        params.flags.writeable = False
        return FlatDescription(
            translation=self.translation,
            kinds=tuple(kind for kind, _ in pairs),
            offsets=offsets,
            params=params,
            names=tuple(el.name for _, el in pairs),
        )

    def with_values(self, values: Mapping[str, Any]) -> Spacecraft:
        """A modified, re-validated copy.

        Parameters
        ----------
        values : mapping of str to value
            Parameter path (see :mod:`flexcraft.paths`) to new value. A path may
            address one number (``"solar_panel[*].lengths[0]"``, ``"hub.inertia[0][1]"``,
            which also sets ``[1][0]``) or a whole field (``"hub.inertia"``,
            ``"platform[0].offset"``, ``"solar_panel[0].name"``,
            ``"spacecraft.translation"``).

        Returns
        -------
        Spacecraft

        Raises
        ------
        ModelError
            For a bad path, or a value the spacecraft rejects.

        Examples
        --------
        >>> sc = loads("[hub]\\nmass = 10\\ninertia = [[3, 0, 0], [0, 3, 0], [0, 0, 3]]")
        >>> sc.with_values({"hub.mass": 12.5, "hub.inertia[0][1]": 0.5}).hub.inertia[1]
        (0.5, 3.0, 0.0)
        """
        d = self.to_dict()
        for path, value in values.items():
            paths.assign(d, paths.locate(self, path), _plain(value))
        token = _CHECK_PLAUSIBILITY.set(False)
        try:
            return Spacecraft.from_dict(d)
        finally:
            _CHECK_PLAUSIBILITY.reset(token)


#: False while :meth:`Spacecraft.with_values` builds a copy: only a craft a user
#: builds is checked for plausibility (a sweep would repeat the warning per point).
_CHECK_PLAUSIBILITY = contextvars.ContextVar("check_plausibility", default=True)


def _checked(cls: type[_Element], el: Any, path: str, used: dict[str, str]) -> _Element:
    """Validate an array element at ``path``, naming it and checking its name is unique."""
    if not isinstance(el, cls):
        raise ModelError(path, f"must be a {cls.__name__}, got {v.show(el)}")
    name = path if el.name is None else v.element_name(el.name, f"{path}.name")
    if name in used:
        raise ModelError(f"{path}.name", f"duplicate name {name!r} (also {used[name]})")
    used[name] = path
    return cls(name=name, **v.RULES[cls.kind](el, path))


def _from_table(cls: type[_Element], raw: Any, path: str, how: str) -> _Element:
    """An unvalidated element from a file table, after checking its keys."""
    fields = dataclasses.fields(cls)
    required = [f.name for f in fields if f.default is dataclasses.MISSING]
    table = v.table(raw, path, how)
    v.check_keys(table, path, [f.name for f in fields], required)
    return cls(**table)


def _parse_toml(text: str, source: str | None) -> Spacecraft:
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise ModelError(source, f"invalid TOML: {err}") from err
    return Spacecraft.from_dict(data, directory=None if source is None else os.path.dirname(source))


def loads(text: str) -> Spacecraft:
    """Read a spacecraft from TOML text.

    Parameters
    ----------
    text : str
        A spacecraft file's contents (the format of :func:`load`).

    Returns
    -------
    Spacecraft

    Raises
    ------
    ModelError
        On a TOML syntax error (with tomllib's line and column) or an invalid
        spacecraft.
    """
    return _parse_toml(text, None)


def load(path: str | os.PathLike[str]) -> Spacecraft:
    """Read and validate a spacecraft TOML file.

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    Spacecraft

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    ModelError
        On a TOML syntax error (the path is the file name) or an invalid spacecraft.
    """
    name = os.fspath(path)
    with open(name, "rb") as f:
        raw = f.read()
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as err:
        raise ModelError(name, f"not UTF-8 text, as TOML requires: {err}") from err
    return _parse_toml(text, name)
