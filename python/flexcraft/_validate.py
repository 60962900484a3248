"""Validation of spacecraft values (private to :mod:`flexcraft.spacecraft`).

The helpers take the raw value as the user gave it (a TOML value, a Python
number, a list, a numpy array) and the path naming it, and returns the value
normalised to Python floats and tuples, or raises
:class:`~flexcraft.errors.ModelError` whose message names that path and says
what is expected. Messages echo the value as written, so ``-3`` in a file is
reported as ``-3``, not ``-3.0``. :data:`RULES` applies them to each element
kind, in file order so the first error reported is the first in the file.
"""

from __future__ import annotations

import difflib
import math
import numbers
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from flexcraft import _core
from flexcraft.errors import ModelError

# Relative tolerances of the physical checks; see the functions using them.
# INERTIA_RTOL and PERPENDICULAR_RTOL are the Rust core's own, so whatever
# passes here also passes there.
INERTIA_RTOL: float = _core.INERTIA_RTOL
PERPENDICULAR_RTOL: float = _core.PERPENDICULAR_RTOL
# A hinge moment below this fraction of the panel's inertia scale is rounding noise.
HINGE_RTOL = 1e-12

_CHECKS = {
    "> 0": (lambda x: x > 0, "must be > 0"),
    ">= 0": (lambda x: x >= 0, "must be >= 0"),
    "!= 0": (lambda x: x != 0, "must be nonzero"),
}

Vector = tuple[float, ...]
Matrix = tuple[Vector, ...]


def show(value: Any) -> str:
    """Render a raw value for a message, the way it reads in a TOML file."""
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, str):
        return repr(value)
    if isinstance(value, numbers.Integral):
        digits = str(int(value))
        # An integer too large for a float would fill the message with digits.
        return digits if len(digits) <= 20 else f"an integer of {len(digits.lstrip('-'))} digits"
    if isinstance(value, numbers.Real):
        return repr(float(value))
    if isinstance(value, np.ndarray):
        return show(value.tolist())
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(show(v) for v in value) + "]"
    if isinstance(value, Mapping):
        return "a table"
    return f"a {type(value).__name__}"


def did_you_mean(word: str, candidates: Iterable[str]) -> str:
    """Suggest the closest candidate to ``word``, or list them all when none is close."""
    candidates = sorted(candidates)
    close = difflib.get_close_matches(word, candidates, n=1)
    if close:
        return f"did you mean {close[0]!r}?"
    return "expected one of: " + ", ".join(repr(c) for c in candidates)


def join(path: str, key: str) -> str:
    """Path of ``key`` inside the table at ``path`` (``""`` is the top level)."""
    return f"{path}.{key}" if path else key


def table(value: Any, path: str, what: str) -> Mapping[str, Any]:
    """Check that ``value`` is a table; ``what`` shows how to write one, e.g. ``[hub]``."""
    if not isinstance(value, Mapping):
        raise ModelError(path, f"must be a table ({what}), got {show(value)}")
    for key in value:
        if not isinstance(key, str):
            raise ModelError(path, f"keys must be strings, got {show(key)}")
    return value


def check_keys(
    value: Mapping[str, Any], path: str, allowed: Sequence[str], required: Sequence[str]
) -> None:
    """Reject keys outside ``allowed`` (with a suggestion) and missing ``required`` keys."""
    for key in value:
        if key not in allowed:
            raise ModelError(join(path, key), f"unknown key; {did_you_mean(key, allowed)}")
    for key in required:
        if key not in value:
            raise ModelError(join(path, key), "required key missing")


def string(value: Any, path: str) -> str:
    """A non-empty string."""
    if not isinstance(value, str) or not value.strip():
        raise ModelError(path, f"must be a non-empty string, got {show(value)}")
    return value


def element_name(value: Any, path: str) -> str:
    """An element name usable in parameter paths such as ``solar_panel[wing+y]``.

    Names that look like an index (``"1"``) or the wildcard (``"*"``) would make
    paths ambiguous, so they are rejected.
    """
    name = string(value, path)
    if name == "*" or name.strip().isdigit():
        raise ModelError(
            path,
            f"{name!r} reads as an index in parameter paths; "
            "use a name with at least one letter",
        )
    return name


def choice(value: Any, path: str, options: Sequence[str]) -> str:
    """One of ``options``."""
    if value not in options or not isinstance(value, str):
        allowed = " or ".join(repr(o) for o in options)
        raise ModelError(path, f"must be {allowed}, got {show(value)}")
    return value


def number(value: Any, path: str, check: str | None = None) -> float:
    """A finite real number (ints accepted, booleans and strings rejected).

    Parameters
    ----------
    value : object
        The raw value.
    path : str
        Its path, for messages.
    check : {"> 0", ">= 0", "!= 0"} or None
        Sign condition the value must meet.
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise ModelError(path, f"must be a finite real number, got {show(value)}")
    try:
        x = float(value)
    except OverflowError:  # an integer beyond the float range
        x = math.inf
    if not math.isfinite(x):
        raise ModelError(path, f"must be finite, got {show(value)}")
    if check is not None:
        ok, requirement = _CHECKS[check]
        if not ok(x):
            raise ModelError(path, f"{requirement}, got {show(value)}")
    return x


def _sequence(value: Any, path: str, n: int, what: str) -> list[Any]:
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if not isinstance(value, (list, tuple)) or len(value) != n:
        raise ModelError(path, f"must be {what}, got {show(value)}")
    return list(value)


def vector(
    value: Any,
    path: str,
    n: int,
    check: str | Sequence[str | None] | None = None,
    *,
    nonzero: bool = False,
) -> Vector:
    """A list of ``n`` finite numbers.

    Parameters
    ----------
    check : str, sequence of (str or None), or None
        Sign condition for every component, or one per component (see :func:`number`).
    nonzero : bool
        Reject the zero vector (directions).
    """
    items = _sequence(value, path, n, f"a list of {n} numbers")
    checks = check if isinstance(check, (list, tuple)) else [check] * n
    out = tuple(number(v, f"{path}[{i}]", c) for i, (v, c) in enumerate(zip(items, checks)))
    if nonzero and not any(out):
        raise ModelError(path, f"must be a nonzero vector, got {show(value)}")
    return out


def matrix3(value: Any, path: str) -> Matrix:
    """A 3x3 matrix given as a list of 3 rows of 3 finite numbers."""
    what = "a 3x3 matrix (a list of 3 rows of 3 numbers)"
    rows = _sequence(value, path, 3, what)
    if not all(isinstance(row, (list, tuple, np.ndarray)) for row in rows):
        # e.g. a vector of principal moments where the full matrix is expected
        raise ModelError(path, f"must be {what}, got {show(value)}")
    return tuple(vector(row, f"{path}[{i}]", 3) for i, row in enumerate(rows))


def _moments(lam: np.ndarray) -> str:
    return "[" + ", ".join(f"{x:.6g}" for x in lam) + "]"


def inertia(value: Any, path: str, *, definite: bool) -> Matrix:
    """A physically realizable inertia matrix (kg·m²).

    Symmetric, positive definite (``definite=True``, a rigid hub) or
    semi-definite (a tip body may be a point mass), and with principal moments
    obeying the triangle inequality ``I1 + I2 >= I3``, which every real mass
    distribution does; each to ``INERTIA_RTOL`` times the largest entry. The
    matrix is returned as given, not symmetrised.
    """
    rows = matrix3(value, path)
    a = np.array(rows)
    tol = INERTIA_RTOL * float(np.max(np.abs(a)))
    asym = np.abs(a - a.T)
    i, j = np.unravel_index(np.argmax(asym), asym.shape)
    if asym[i, j] > tol:
        raise ModelError(
            path, f"not symmetric: [{i}][{j}] = {rows[i][j]!r} but [{j}][{i}] = {rows[j][i]!r}"
        )
    lam = np.linalg.eigvalsh(0.5 * (a + a.T))
    if definite and lam[0] <= tol:
        raise ModelError(
            path,
            "must be positive definite (a rigid body has three positive principal "
            f"moments), got principal moments {_moments(lam)}",
        )
    if not definite and lam[0] < -tol:
        raise ModelError(
            path, f"must be positive semi-definite, got principal moments {_moments(lam)}"
        )
    if lam[0] + lam[1] < lam[2] - tol:
        raise ModelError(
            path,
            f"principal moments {_moments(lam)} violate the triangle inequality "
            "I1 + I2 >= I3: no mass distribution has this inertia",
        )
    return rows


def perpendicular(axis: Vector, normal: Vector, path: str) -> None:
    """Check ``|axis·normal| <= PERPENDICULAR_RTOL |axis||normal|`` (reported at ``path``)."""
    a, n = np.array(axis), np.array(normal)
    # The cosine from vectors scaled by their largest entry: 1e300 components cannot overflow.
    a1, n1 = a / np.abs(a).max(), n / np.abs(n).max()
    cos = float(a1 @ n1) / float(np.linalg.norm(a1) * np.linalg.norm(n1))
    if abs(cos) > PERPENDICULAR_RTOL:
        with np.errstate(over="ignore"):
            dot = float(a @ n)
        raise ModelError(
            path,
            f"must be perpendicular to axis, got axis·normal = {dot:.6g} "
            f"(axis {show(axis)}, normal {show(normal)})",
        )


def hinge_moment(mass: float, hinge_axis: Vector, arm: Vector, inertia_cm: Matrix, path: str) -> None:
    """Reject a hinged panel with no mass moment of inertia about its hinge.

    The moment is ``m |h x d|^2 + h^T I h`` (``h`` the unit hinge axis, ``d`` the
    arm); when it vanishes the hinge coordinate moves no mass at all.
    """
    h = np.array(hinge_axis) / np.abs(hinge_axis).max()  # no overflow for 1e300 components
    h = h / np.linalg.norm(h)
    d, j = np.array(arm), np.array(inertia_cm)
    # Products of values near the float limit overflow to inf (the core then
    # rejects the element as out of any physical range), without a warning.
    with np.errstate(over="ignore", invalid="ignore"):
        about_hinge = mass * float(np.cross(h, d) @ np.cross(h, d)) + float(h @ j @ h)
        # Relative to the panel's whole inertia scale, so rounding in a parallel arm passes as zero.
        scale = mass * float(d @ d) + float(np.trace(j))
    if about_hinge <= HINGE_RTOL * scale:
        raise ModelError(
            path,
            "the panel has no mass moment about its hinge (arm is zero or parallel to "
            "hinge_axis, and inertia has no moment about hinge_axis); move the centre of "
            "mass off the hinge line or give inertia a moment about hinge_axis",
        )


# -- the rules of each element kind (docs/guide/spacecraft.rst) ---------------------------


def hub(el: Any, path: str) -> dict[str, Any]:
    """Validated, normalised fields (all but ``name``) of the hub ``el`` at ``path``."""
    return {
        "mass": number(el.mass, f"{path}.mass", "> 0"),
        "inertia": inertia(el.inertia, f"{path}.inertia", definite=True),
    }


def solar_panel(el: Any, path: str) -> dict[str, Any]:
    """Validated, normalised fields (all but ``name``) of the solar panel ``el`` at ``path``."""
    root = vector(el.root, f"{path}.root", 3)
    axis = vector(el.axis, f"{path}.axis", 3, nonzero=True)
    normal = vector(el.normal, f"{path}.normal", 3, nonzero=True)
    perpendicular(axis, normal, f"{path}.normal")
    bending = vector(el.bending, f"{path}.bending", 4, ">= 0")
    torsion = number(el.torsion, f"{path}.torsion", ">= 0")
    if torsion == 0 and bending[2] == 0 and bending[3] == 0:
        # q3 = q4 = -γ̃ moves no mass; with these three zero it has no stiffness
        # either, and the massless combination cannot be condensed out.
        raise ModelError(
            f"{path}.torsion",
            "is 0 and so are bending[2] and bending[3]: the panel's twist "
            "combination (q3 = q4 = -γ, which moves no mass) would have no "
            "stiffness either; give torsion > 0 or bending[2] or bending[3] > 0",
        )
    return {
        "root": root,
        "axis": axis,
        "normal": normal,
        "drive_angle_deg": number(el.drive_angle_deg, f"{path}.drive_angle_deg"),
        "masses": vector(el.masses, f"{path}.masses", 4, "> 0"),
        "lengths": vector(el.lengths, f"{path}.lengths", 4, ("> 0", "> 0", "!= 0", "!= 0")),
        "bending": bending,
        "torsion": torsion,
    }


def platform(el: Any, path: str) -> dict[str, Any]:
    """Validated, normalised fields (all but ``name``) of the platform ``el`` at ``path``."""
    return {
        "attach": vector(el.attach, f"{path}.attach", 3),
        "axis": vector(el.axis, f"{path}.axis", 3, nonzero=True),
        "length": number(el.length, f"{path}.length", "> 0"),
        "bending": number(el.bending, f"{path}.bending", ">= 0"),
        "torsion": number(el.torsion, f"{path}.torsion", ">= 0"),
        "mass": number(el.mass, f"{path}.mass", "> 0"),
        "inertia": inertia(el.inertia, f"{path}.inertia", definite=False),
        "offset": vector(el.offset, f"{path}.offset", 3),
    }


def hinged_panel(el: Any, path: str) -> dict[str, Any]:
    """Validated, normalised fields (all but ``name``) of the hinged panel ``el`` at ``path``."""
    hinge_axis = vector(el.hinge_axis, f"{path}.hinge_axis", 3, nonzero=True)
    arm = vector(el.arm, f"{path}.arm", 3)
    mass = number(el.mass, f"{path}.mass", "> 0")
    inertia_cm = inertia(el.inertia, f"{path}.inertia", definite=False)
    hinge_moment(mass, hinge_axis, arm, inertia_cm, f"{path}.arm")
    return {
        "hinge": vector(el.hinge, f"{path}.hinge", 3),
        "hinge_axis": hinge_axis,
        "arm": arm,
        "mass": mass,
        "inertia": inertia_cm,
        "stiffness": number(el.stiffness, f"{path}.stiffness", ">= 0"),
    }


def count(value: Any, path: str, low: int, high: int) -> int:
    """A whole number in ``low..high`` (an integral float such as ``10.0`` is accepted)."""
    x = number(value, path)
    if x != int(x) or not low <= x <= high:
        raise ModelError(path, f"must be a whole number from {low} to {high}, got {show(value)}")
    return int(x)


#: Largest number of finite elements of one beam (the Rust core's own limit).
BEAM_MAX_ELEMENTS: int = _core.BEAM_MAX_ELEMENTS


def beam(el: Any, path: str) -> dict[str, Any]:
    """Validated, normalised fields (all but ``name``) of the beam ``el`` at ``path``."""
    root = vector(el.root, f"{path}.root", 3)
    axis = vector(el.axis, f"{path}.axis", 3, nonzero=True)
    normal = vector(el.normal, f"{path}.normal", 3, nonzero=True)
    perpendicular(axis, normal, f"{path}.normal")
    return {
        "root": root,
        "axis": axis,
        "normal": normal,
        "length": number(el.length, f"{path}.length", "> 0"),
        "mass_per_length": number(el.mass_per_length, f"{path}.mass_per_length", "> 0"),
        "bending": number(el.bending, f"{path}.bending", "> 0"),
        "bending_2": number(el.bending_2, f"{path}.bending_2", ">= 0"),
        "torsion": number(el.torsion, f"{path}.torsion", ">= 0"),
        "torsion_inertia": number(el.torsion_inertia, f"{path}.torsion_inertia", ">= 0"),
        "tip_mass": number(el.tip_mass, f"{path}.tip_mass", ">= 0"),
        "tip_inertia": inertia(el.tip_inertia, f"{path}.tip_inertia", definite=False),
        "elements": count(el.elements, f"{path}.elements", 1, BEAM_MAX_ELEMENTS),
    }


# Tolerances of the Rust core's modal_appendage checks (ORIENTATION_TOL, RESIDUAL_TOL).
ORIENTATION_TOL = 1e-6
RESIDUAL_TOL = 1e-6


def rotation(value: Any, path: str) -> Matrix:
    """A rotation matrix: orthonormal rows to ``ORIENTATION_TOL``, determinant +1."""
    rows = matrix3(value, path)
    c = np.array(rows)
    if np.max(np.abs(c @ c.T - np.eye(3))) > ORIENTATION_TOL or np.linalg.det(c) <= 0:
        raise ModelError(
            path,
            "must be a rotation matrix (orthonormal rows, determinant +1): its rows are "
            f"the appendage's x, y, z axes in the body frame, got {show(value)}",
        )
    return rows


def residual_mass(mass: float, com: Vector, inertia_cm: Matrix, participation: np.ndarray, path: str) -> None:
    """Reject participation factors whose effective mass exceeds the rigid mass.

    The rigid mass matrix about the attachment point over (Tx, Ty, Tz, Rx, Ry,
    Rz) minus Γ Γᵀ must be positive semi-definite, compared in the scaling of
    its diagonal (so kg and kg·m² weigh alike), as the Rust core checks it.
    """
    cx = np.array([[0, -com[2], com[1]], [com[2], 0, -com[0]], [-com[1], com[0], 0]])
    m_bb = np.block([[mass * np.eye(3), -mass * cx], [mass * cx, np.array(inertia_cm) - mass * cx @ cx]])
    res = m_bb - participation @ participation.T
    d = np.maximum(np.diag(m_bb), 1e-12 * np.max(np.diag(m_bb)))
    scaled = res / np.sqrt(np.outer(d, d))
    lam, vecs = np.linalg.eigh(0.5 * (scaled + scaled.T))
    if lam[0] < -RESIDUAL_TOL:
        worst = ("Tx", "Ty", "Tz", "Rx", "Ry", "Rz")[int(np.argmax(np.abs(vecs[:, 0])))]
        raise ModelError(
            f"{path}.participation",
            f"the modes' effective mass exceeds the appendage's rigid mass (mostly along {worst}, "
            f"by {-lam[0]:.3e} of it): check that the factors are about the attachment point, in "
            "the appendage frame, for mass-normalised modes, and that mass, center_of_mass and "
            "inertia describe the same appendage",
        )


def modal_appendage(el: Any, path: str) -> dict[str, Any]:
    """Validated, normalised fields (all but ``name``) of the modal appendage ``el`` at ``path``."""
    attach = vector(el.attach, f"{path}.attach", 3)
    orientation = rotation(el.orientation, f"{path}.orientation")
    mass = number(el.mass, f"{path}.mass", "> 0")
    com = vector(el.center_of_mass, f"{path}.center_of_mass", 3)
    inertia_cm = inertia(el.inertia, f"{path}.inertia", definite=False)
    freqs = el.frequencies_hz
    if isinstance(freqs, np.ndarray):
        freqs = freqs.tolist()
    if not isinstance(freqs, (list, tuple)) or not freqs:
        raise ModelError(f"{path}.frequencies_hz", f"must be a non-empty list of frequencies (Hz), got {show(freqs)}")
    m = len(freqs)
    frequencies = vector(freqs, f"{path}.frequencies_hz", m, "> 0")
    what = f"6 rows (Tx, Ty, Tz, Rx, Ry, Rz) of {m} numbers, one per mode"
    rows = _sequence(el.participation, f"{path}.participation", 6, what)
    participation = tuple(vector(r, f"{path}.participation[{i}]", m) for i, r in enumerate(rows))
    residual_mass(mass, com, inertia_cm, np.array(participation), path)
    return {
        "attach": attach,
        "orientation": orientation,
        "mass": mass,
        "center_of_mass": com,
        "inertia": inertia_cm,
        "frequencies_hz": frequencies,
        "participation": participation,
    }


#: Element kind -> its rules.
RULES = {
    "hub": hub,
    "solar_panel": solar_panel,
    "platform": platform,
    "hinged_panel": hinged_panel,
    "beam": beam,
    "modal_appendage": modal_appendage,
}
