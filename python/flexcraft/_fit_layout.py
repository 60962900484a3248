"""How :func:`flexcraft.fit_solar_panel` turns the panel's 13 parameters into the
optimiser's variables: held values, ties, the span, and bounds.

Everything here is in the fit's scaled units (the panel's mass, a length scale
and a frequency scale all 1), so the variables stay of order 1 whatever the
units of the data. A free parameter is the exponential of its variable (masses,
springs and r1, r2 stay positive; r3 and r4 keep their start's sign), boxed so
that no iterate can overflow. With a span given, r1 and r2 become the span l
(fixed, or boxed within the tolerance) and the root link's share ξ = r1 / l.
A tied parameter is computed as its factor times its leader, after the leader,
so a tie holds exactly.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from flexcraft import _inputs
from flexcraft.errors import ModelError

GROUPS = {"masses": range(0, 4), "lengths": range(4, 8), "bending": range(8, 12), "torsion": range(12, 13)}
NAMES = (*(f"masses[{i}]" for i in range(4)), *(f"lengths[{i}]" for i in range(4)),
         *(f"bending[{i}]" for i in range(4)), "torsion")
#: Ties that make the tip pair symmetric about the span axis (``ties=SYMMETRIC_TIP``).
SYMMETRIC_TIP = ("masses[3] = masses[2]", "lengths[3] = -lengths[2]", "bending[3] = bending[2]")

# Boxes of the free parameters, scaled units: masses are shares of the panel's,
# lengths shares of the length scale, springs of the scale m·L^k·ω².
_BOXES = {"masses": (1e-6, 1.0), "lengths": (1e-4, 10.0), "bending": (1e-9, 1e9), "torsion": (1e-9, 1e9)}
_SHARE = (1e-3, 1.0 - 1e-3)  # ξ = r1 / l
_TIE = re.compile(r"^\s*([a-z]+(?:\[\d\])?)\s*=\s*([+-])?\s*(?:([0-9.eE+-]+)\s*\*)?\s*([a-z]+(?:\[\d\])?)\s*$")


def group_of(i: int) -> str:
    return next(g for g, r in GROUPS.items() if i in r)


def _indices(name: Any, where: str) -> list[int]:
    if not isinstance(name, str):
        raise ModelError(where, f"names parameters as strings, got {name!r}")
    key = name.strip()
    if key in GROUPS:
        return list(GROUPS[key])
    if key in NAMES:
        return [NAMES.index(key)]
    raise ModelError(f"{where}: {key}", "unknown parameter; use masses, lengths, bending, torsion, "
                     "or one entry such as lengths[2]")


def values(given: Any, where: str) -> dict[int, float]:
    """``{"masses": [...], "lengths[2]": 1.3, ...}`` as {index: SI value}."""
    if not isinstance(given, Mapping):
        raise ModelError(where, f"must map parameter names to values, got {given!r}")
    out: dict[int, float] = {}
    for name, value in given.items():
        idx = _indices(name, where)
        arr = np.ravel(_inputs.finite_array(value, f"{where}.{name}"))
        if arr.size != len(idx):
            raise ModelError(f"{where}.{name}", f"must be {len(idx)} finite number(s), got {value!r}")
        out.update(zip(idx, arr.tolist()))
    return out


def held(fixed: Any, start: Mapping[int, float]) -> dict[int, float]:
    """``fixed`` as {index: SI value}: a mapping of values, or names held at ``start``."""
    if isinstance(fixed, Mapping):
        return values(fixed, "fixed")
    if not isinstance(fixed, (str, list, tuple, set, frozenset)):
        raise ModelError("fixed", f"must map parameter names to values, or list names, got {fixed!r}")
    out: dict[int, float] = {}
    for name in (fixed,) if isinstance(fixed, str) else fixed:
        for i in _indices(name, "fixed"):
            if i not in start:
                raise ModelError(f"fixed: {NAMES[i]}", "has no value to hold: give it in fixed={name: value} "
                                 "(or in initial=)")
            out[i] = start[i]
    return out


def ties(given: Any) -> dict[int, tuple[int, float]]:
    """``["bending[1] = bending[0]", "lengths[3] = -lengths[2]", "masses[3] = 0.5*masses[2]"]``
    as {follower: (leader, factor)}, checked for cycles and units."""
    if isinstance(given, str):
        given = (given,)
    if not isinstance(given, Sequence):
        raise ModelError("ties", f"must be a list of 'a = b' or 'a = f*b' strings, got {given!r}")
    out: dict[int, tuple[int, float]] = {}
    for text in given:
        match = _TIE.match(text) if isinstance(text, str) else None
        if match is None:
            raise ModelError("ties", f"{text!r} is not 'a = b', 'a = -b' or 'a = f*b' (e.g. 'bending[1] = bending[0]')")
        left, sign, factor, right = match.groups()
        try:
            f = float(factor) if factor else 1.0
        except ValueError:
            raise ModelError(f"ties: {text}", f"the factor {factor!r} is not a number") from None
        f = -f if sign == "-" else f
        (a,), (b,) = _indices(left, f"ties: {text}"), _indices(right, f"ties: {text}")
        if a == b or group_of(a) != group_of(b):
            raise ModelError(f"ties: {text}", "ties a parameter to another of the same kind (mass to mass, ...)")
        if not (np.isfinite(f) and f != 0 and (f > 0 or a in (6, 7))):
            raise ModelError(f"ties: {text}", "the factor must be finite and > 0 (< 0 only between r3 and r4)")
        if a in out:
            raise ModelError(f"ties: {text}", f"{NAMES[a]} is tied twice")
        out[a] = (b, f)
    for a in out:  # every chain ends at an untied leader
        seen = {a}
        while a in out:
            a = out[a][0]
            if a in seen:
                raise ModelError("ties", f"form a cycle through {NAMES[a]}")
            seen.add(a)
    return out


def tie_order(tied: Mapping[int, tuple[int, float]]) -> list[int]:
    """Followers ordered so that each comes after its leader."""
    order: list[int] = []
    while len(order) < len(tied):
        order += [a for a, (b, _) in tied.items() if a not in order and (b not in tied or b in order)]
    return order


@dataclass(frozen=True)
class Variables:
    """The optimiser's variables and how the 13 scaled parameters follow from them."""

    start: np.ndarray  # (13,) every parameter's start; held ones keep it
    logs: tuple[int, ...]  # parameters that are exp(variable) (times their sign)
    signs: np.ndarray
    tied: Mapping[int, tuple[int, float]]
    span: tuple[float, float] | None  # box of l, or None (no span given)
    split: str  # how r1, r2 follow from l: "share" (ξ a variable), "r1", "r2" (the other held), or "none"
    share: float  # ξ when it is not a variable
    lower: np.ndarray
    upper: np.ndarray
    z0: np.ndarray

    def parameters(self, z: np.ndarray) -> np.ndarray:
        """The 13 scaled parameters at the variables z."""
        x = self.start.copy()
        n = len(self.logs)
        x[list(self.logs)] = self.signs * np.exp(z[:n])
        k = n
        if self.span is not None:
            if self.span[0] == self.span[1]:
                l = self.span[0]
            else:
                l, k = float(np.exp(z[k])), k + 1
            if self.split == "r1":
                x[5] = l - x[4]
            elif self.split == "r2":
                x[4] = l - x[5]
            elif self.split != "none":
                xi = float(z[k]) if self.split == "share" else self.share
                x[4] = xi * l
                x[5] = l - x[4]
        for a in tie_order(self.tied):
            b, f = self.tied[a]
            x[a] = f * x[b]
        return x

    def names(self) -> tuple[str, ...]:
        """The parameters the fit varies (ties and held values excluded), in :data:`NAMES` order."""
        free = set(self.logs)
        if self.span is not None:
            moving = self.split == "share" or self.span[0] < self.span[1]
            free |= {i for i, name in ((4, "r1"), (5, "r2")) if moving and self.split not in (name, "none")}
        return tuple(NAMES[i] for i in sorted(free) if i not in self.tied)


def variables(start: np.ndarray, hold: Mapping[int, float], tied: Mapping[int, tuple[int, float]],
              span: tuple[float, float] | None) -> Variables:
    """Lay out the variables: ``start`` (13,) scaled, held values already in it,
    ``span`` the box (low, high) of r1 + r2 or None."""
    free = [i for i in range(13) if i not in hold and i not in tied]
    lower: list[float] = []
    upper: list[float] = []
    z0: list[float] = []
    split, share = "none", 0.5
    if span is not None:
        split, share = _span_split(start, hold, tied, span)
        free = [i for i in free if i not in (4, 5)]
    for i in free:
        lo, hi = _BOXES[group_of(i)]
        lower.append(np.log(lo))
        upper.append(np.log(hi))
        z0.append(np.log(abs(start[i])))
    if span is not None:
        if split in ("r1", "r2") and span[0] < span[1]:  # r2 = l − r1 (or r1 = l − r2) stays > 0
            span = (max(span[0], 1.001 * start[4 if split == "r1" else 5]), span[1])
        if span[0] < span[1]:
            lower.append(np.log(span[0]))
            upper.append(np.log(span[1]))
            z0.append(np.log(np.clip(start[4] + start[5], *span)))
        if split == "share":
            lower.append(_SHARE[0])
            upper.append(_SHARE[1])
            z0.append(start[4] / (start[4] + start[5]))
    lo_arr, hi_arr = np.array(lower), np.array(upper)
    # Strictly inside the box: the trust region starts there.
    inner = np.clip(np.array(z0), lo_arr + 1e-9 * (hi_arr - lo_arr), hi_arr - 1e-9 * (hi_arr - lo_arr))
    return Variables(start=start, logs=tuple(free), signs=np.where(start[free] < 0, -1.0, 1.0), tied=tied,
                     span=span, split=split, share=share, lower=lo_arr, upper=hi_arr, z0=inner)


def _span_split(start: np.ndarray, hold: Mapping[int, float], tied: Mapping[int, tuple[int, float]],
                span: tuple[float, float]) -> tuple[str, float]:
    """How r1 and r2 follow from the span l: both held, one held, tied to each other, or free."""
    for i in (4, 5):
        if i in tied and tied[i][0] not in (4, 5):
            raise ModelError(f"ties: {NAMES[i]}", "with a span given, r1 and r2 may be tied only to each other")
    if 4 in hold and 5 in hold:
        l = hold[4] + hold[5]
        if not span[0] * (1 - 1e-12) <= l <= span[1] * (1 + 1e-12):
            raise ModelError("span", "the held lengths[0] + lengths[1] lie outside span ± span_tolerance")
        return "none", 0.5
    for i, other, name in ((4, 5, "r1"), (5, 4, "r2")):
        if i in hold:
            if other in tied:
                raise ModelError(f"ties: {NAMES[other]}", f"with a span and {NAMES[i]} held, it is set by the span")
            if hold[i] * (1.001 if span[0] < span[1] else 1.0) >= span[1]:
                raise ModelError(f"fixed.{NAMES[i]}", "must be shorter than the span (+ span_tolerance)")
            return name, 0.5
    if 4 in tied:  # r1 = f r2
        return "fixed-share", tied[4][1] / (1.0 + tied[4][1])
    if 5 in tied:  # r2 = f r1
        return "fixed-share", 1.0 / (1.0 + tied[5][1])
    return "share", 0.5
