"""Plausibility of a valid spacecraft: values legal but far from any spacecraft.

A file written in millimetres, or inertias in kg·mm², passes every check of
:mod:`flexcraft._validate` (the values are finite, positive, consistent) and
yields a craft 1000 times too large with modes of 1e-5 Hz. These checks compare
the craft with what spacecraft and their structures are, and warn with a
:class:`~flexcraft.errors.PlausibilityWarning` naming the likely unit slip;
they never refuse the input.

The bounds are wide on purpose (a warning must mean something):

- overall size (the farthest element point from the hub's centre of mass)
  from :data:`SIZE_MIN` to :data:`SIZE_MAX` m, the ISS spanning about 110 m;
- total mass up to :data:`MASS_MAX` kg (the ISS: 4.2e5 kg);
- every rigid body's largest moment of inertia I at most
  :data:`INERTIA_RATIO_MAX` × m L² (m its mass, L the craft's size: a body
  inside the craft has a radius of gyration below L), the hub's at least
  :data:`INERTIA_RATIO_MIN` × m L²;
- the first flexure mode from :data:`FREQUENCY_MIN_HZ` to
  :data:`FREQUENCY_MAX_HZ` (large structures have their first modes between
  about 0.01 and 100 Hz).
"""

from __future__ import annotations

import math
import os
import sys
import warnings
from collections.abc import Iterator
from typing import Any

import numpy as np

from .errors import PlausibilityWarning

SIZE_MIN = 0.01
SIZE_MAX = 2000.0
MASS_MAX = 1e6
INERTIA_RATIO_MAX = 10.0
INERTIA_RATIO_MIN = 1e-8
FREQUENCY_MIN_HZ = 1e-3
FREQUENCY_MAX_HZ = 1e4

_PACKAGE = os.path.dirname(os.path.abspath(__file__)) + os.sep


# Plain floats and math.hypot: any legal value (1e300 included) gives a finite
# answer or inf, never a numpy overflow warning.


def _norm(v: Any) -> float:
    return math.hypot(*(float(x) for x in v))


def _along(point: Any, length: float, axis: Any) -> float:
    """|point + length · axis/|axis||, m."""
    n = _norm(axis)
    return _norm([p + length * (a / n) for p, a in zip(point, axis)])


def _reach(kind: str, el: Any) -> float:
    """Distance from the hub's centre of mass to the element's farthest point, m (a bound)."""
    if kind == "solar_panel":
        r1, r2, r3, r4 = el.lengths
        return _along(el.root, r1 + r2, el.axis) + max(abs(r3), abs(r4))
    if kind == "platform":
        return _along(el.attach, el.length, el.axis) + _norm(el.offset)
    if kind == "hinged_panel":
        return _norm([h + 2.0 * a for h, a in zip(el.hinge, el.arm)])
    if kind == "beam":
        return _along(el.root, el.length, el.axis)
    if kind == "modal_appendage":
        return _norm(el.attach) + _norm(el.center_of_mass)
    return 0.0


def _bodies(sc: Any) -> Iterator[tuple[str, float, Any]]:
    """(path, mass, inertia) of every rigid body with a given inertia."""
    counts: dict[str, int] = {}
    for kind, el in sc.elements():
        i = counts.get(kind, 0)
        counts[kind] = i + 1
        path = "hub" if kind == "hub" else f"{kind}[{i}]"
        if kind == "beam":
            if el.tip_mass > 0:
                yield f"{path}.tip_inertia", el.tip_mass, el.tip_inertia
        elif hasattr(el, "inertia"):
            yield f"{path}.inertia", el.mass, el.inertia


def _largest_moment(inertia: Any) -> float:
    """The largest principal moment, kg·m² (scaled first, so no entry overflows)."""
    a = np.asarray(inertia, dtype=float)
    top = float(np.abs(a).max())
    return float(np.linalg.eigvalsh(a / top).max()) * top if top else 0.0


def _mass(kind: str, el: Any) -> float:
    if kind == "solar_panel":
        return float(sum(el.masses))
    if kind == "beam":
        return float(el.mass_per_length * el.length + el.tip_mass)
    return float(el.mass)


def size(sc: Any) -> float:
    """The craft's overall size L: its farthest element point from the hub's centre of mass, m."""
    return max((_reach(kind, el) for kind, el in sc.elements()), default=0.0)


def concerns(sc: Any) -> list[str]:
    """What looks implausible in a valid spacecraft, each with the likely unit slip (empty if nothing)."""
    out = []
    length = size(sc)
    if length > SIZE_MAX:
        out.append(f"the craft spans {length:.3g} m from the hub's centre of mass, more than any spacecraft "
                   f"(the ISS spans about 110 m): lengths in mm instead of m? (divide them by 1000)")
    elif 0 < length < SIZE_MIN:
        out.append(f"the craft spans only {length:.3g} m, less than any spacecraft: lengths in km instead of m? "
                   f"(multiply them by 1000)")
    mass = sum(_mass(kind, el) for kind, el in sc.elements())
    if mass > MASS_MAX:
        out.append(f"the craft's mass is {mass:.3g} kg, more than any spacecraft (the ISS: 4.2e5 kg): "
                   f"masses in g instead of kg? (divide them by 1000)")
    for path, m, inertia in _bodies(sc):
        ml2 = m * length * length
        if 0 < ml2 < math.inf:
            largest = _largest_moment(inertia)
            ratio = largest / ml2
            if ratio > INERTIA_RATIO_MAX:
                out.append(f"{path}: the largest moment {largest:.3g} kg·m² "
                           f"is {ratio:.3g} × m·L² (m = {m:.3g} kg, craft size L = {length:.3g} m): no body of "
                           f"that mass inside the craft has it; inertia in kg·mm² instead of kg·m²? "
                           f"(divide by 1e6)")
            elif path == "hub.inertia" and ratio < INERTIA_RATIO_MIN:
                out.append(f"hub.inertia is only {ratio:.3g} × m·L² (craft size L = {length:.3g} m): lengths "
                           f"in mm while the inertia is in kg·m²?")
    return out


def frequency_concern(omega: np.ndarray) -> str | None:
    """What looks implausible in a craft's flexure frequencies (rad/s, ascending), or None."""
    elastic = omega[omega > 0]
    if not elastic.size:
        return None
    first = float(elastic[0]) / (2 * np.pi)
    if first < FREQUENCY_MIN_HZ:
        return (f"the first flexure mode is {first:.3g} Hz, far below any structure's (0.01 Hz and up): "
                f"lengths in mm instead of m, inertias in kg·mm² instead of kg·m², or stiffnesses too low "
                f"by 1e6 (N·mm² read as N·m²)?")
    if first > FREQUENCY_MAX_HZ:
        return (f"the first flexure mode is {first:.3g} Hz, far above any appendage's: stiffnesses in N·mm² "
                f"given as N·m² (1e6 too large), or masses in t instead of kg?")
    return None


def warn(messages: list[str], name: str) -> None:
    """One PlausibilityWarning per concern, naming the craft, attributed to the
    first caller outside flexcraft (the line that loaded or built the craft)."""
    frame, level = sys._getframe(0), 1
    while frame is not None and frame.f_code.co_filename.startswith(_PACKAGE):
        frame, level = frame.f_back, level + 1
    for text in messages:
        warnings.warn(f"{name}: {text}", PlausibilityWarning, stacklevel=level)
