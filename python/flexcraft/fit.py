"""Fitting the paper's lumped solar panel to a real one: conditions C1–C3.

The four-mass panel (``[[solar_panel]]``; :mod:`flexcraft.lumped_panel` says
where its masses sit and what its modes are) stands for a distributed panel
when (paper, section 2)

- C1, mass: m1 + m2 + m3 + m4 = m_S;
- C2, moments of inertia about the root, in the panel frame (span a, chord
  w = a x n, normal n): J_a = m3 r3² + m4 r4², J_w = m1 r1² + (m2 + m3 + m4) l²
  (l = r1 + r2) and J_n = J_a + J_w (the masses lie in the panel's plane);
- C3, the cantilevered frequencies of the lumped panel, its root held, equal
  the panel's, **mode type by mode type**: a data sheet's first bending and
  first torsion frequencies are matched to the lumped panel's first bending and
  first torsion modes, whatever their order, each mode's type read from its
  eigenvector.

Only m1 and m2 lie on the span axis: the tip pair m3, m4 carries all of the
torsional inertia J_a, so with light tip masses |r3| and |r4| come out beyond the
half-chord (a uniform 45 kg, 9 m x 2.5 m wing with 3.5 kg at the tip wants
r3 = −r4 ≈ 2.6 m), and C_γ (in series with the tip springs 3 b3, 3 b4) sets
the torsion frequency ω_t² = k_t / J_a.

:func:`fit_solar_panel` solves C1–C3 as a bounded least-squares problem in the
panel's own scale (mass, length and frequency scales 1, so the data's units
cannot overflow it), over the parameters not held or tied; it refuses
(:class:`~flexcraft.errors.ModelError`) when a target is out of reach.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.optimize

from flexcraft import _fit_layout as layout
from flexcraft import _inputs
from flexcraft.errors import ModelError, SolverError
from flexcraft.lumped_panel import MODE_TYPES, PanelModes, modes_of, panel_inertia
from flexcraft._toml_text import toml_table
from flexcraft.spacecraft import SolarPanel

__all__ = ["SYMMETRIC_TIP", "PanelFit", "fit_solar_panel"]

SYMMETRIC_TIP = layout.SYMMETRIC_TIP

#: Powers of (mass, length, frequency) in each parameter's unit: kg, m, N·m², N·m/rad.
_POWERS = {"masses": (1, 0, 0), "lengths": (0, 1, 0), "bending": (1, 3, 2), "torsion": (1, 2, 2)}


@dataclass(frozen=True, eq=False)
class PanelFit:
    """The fitted lumped panel, its four modes and how well it meets C1–C3.

    Attributes
    ----------
    masses : (4,) ndarray, kg
    lengths : (4,) ndarray, m
        r1, r2 along the span, r3, r4 signed across it.
    bending : (4,) ndarray, N·m²
        B1..B4 (``[[solar_panel]].bending``).
    torsion : float, N·m/rad
    span : float, m
        r1 + r2.
    modes : PanelModes
        All four cantilevered modes, ascending, with their types.
    targets : tuple of (str, float)
        The frequency targets as (mode type, Hz), in the order given.
    target_modes : (r,) ndarray of int
        The mode (index into ``modes``) that meets each target.
    frequency_residual_hz : (r,) ndarray, Hz
        C3: fitted minus target.
    inertia : (3,) ndarray, kg·m²
        The target moments (J_a, J_w, J_n), given or from the uniform plate.
    mass_residual : float, kg
        C1: fitted minus target mass.
    inertia_residual : (3,) ndarray, kg·m²
        C2: fitted minus target (J_a, J_w, J_n).
    free : tuple of str
        The parameters the fit varied (``"masses[0]"``, ..., ``"torsion"``).
    rank : int
        How many combinations of them the conditions determine; the fit is
        unique near the solution when ``rank == len(free)``.
    """

    masses: np.ndarray
    lengths: np.ndarray
    bending: np.ndarray
    torsion: float
    span: float
    modes: PanelModes
    targets: tuple[tuple[str, float], ...]
    target_modes: np.ndarray
    frequency_residual_hz: np.ndarray
    inertia: np.ndarray
    mass_residual: float
    inertia_residual: np.ndarray
    free: tuple[str, ...]
    rank: int

    def solar_panel(self, *, root: Any, axis: Any, normal: Any, drive_angle_deg: float = 0.0,
                    name: str | None = None) -> SolarPanel:
        """The fitted panel as a :class:`~flexcraft.spacecraft.SolarPanel` placed on a hub.

        Parameters
        ----------
        root, axis, normal : (3,) array_like
            As ``[[solar_panel]]`` (m; directions); the fit's frame is
            (axis, axis x normal, normal).
        drive_angle_deg : float, default 0
        name : str, optional
        """
        return SolarPanel(name=name, root=tuple(root), axis=tuple(axis), normal=tuple(normal),
                          drive_angle_deg=drive_angle_deg, masses=tuple(self.masses),
                          lengths=tuple(self.lengths), bending=tuple(self.bending), torsion=self.torsion)

    def to_toml(self, *, root: Any, axis: Any, normal: Any, drive_angle_deg: float = 0.0,
                name: str | None = None) -> str:
        """The fitted panel as a ``[[solar_panel]]`` table to paste into a spacecraft file.

        Parameters are those of :meth:`solar_panel`; the values are written in
        full precision, so the file reproduces the fitted frequencies.

        Returns
        -------
        str
            The table, with a comment line giving the fitted modes.
        """
        panel = self.solar_panel(root=root, axis=axis, normal=normal, drive_angle_deg=drive_angle_deg, name=name)
        table = {k: v for k, v in panel.to_dict().items() if v is not None}
        modes = ", ".join(f"{label} {f:.4g} Hz" for label, f in zip(self.modes.labels(), self.modes.frequencies_hz))
        return f"# lumped panel, root held: {modes}\n" + toml_table("[[solar_panel]]", table)


def _targets(frequencies_hz: Any) -> list[tuple[str, float]]:
    """{"bending": [f1, f2], "torsion": f, ...} as [(type, Hz), ...], checked."""
    if not isinstance(frequencies_hz, Mapping) or not frequencies_hz:
        raise ModelError("frequencies_hz", f"must map mode types ({', '.join(MODE_TYPES)}) to frequencies in Hz, "
                         f"e.g. {{'bending': 0.45, 'torsion': 1.1}}, got {frequencies_hz!r}")
    out = []
    for kind, given in frequencies_hz.items():
        where = f"frequencies_hz.{kind}"
        if kind in ("in-plane", "in_plane", "inplane"):
            raise ModelError(where, "the lumped panel deflects only along its normal and has no in-plane mode; "
                             "leave it out (or model the wing as a [[beam]] or [[modal_appendage]])")
        if kind not in MODE_TYPES:
            raise ModelError(where, f"unknown mode type; use {', '.join(MODE_TYPES)}")
        f = np.ravel(_inputs.finite_array(given, where))
        if f.size == 0 or np.any(f <= 0) or np.any(np.diff(f) <= 0):
            raise ModelError(where, f"must be frequencies > 0 (Hz), ascending, got {given!r}")
        out += [(kind, float(x)) for x in f]
    if len(out) > 4:
        raise ModelError("frequencies_hz", f"the lumped panel has four modes; got {len(out)} targets")
    return out


def _moments(mass: float, span: float | None, chord: float | None, inertia: Any) -> np.ndarray:
    """Target (J_a, J_w, J_n): given, or a uniform plate's (m c²/12, m L²/3)."""
    if inertia is None:
        if span is None or chord is None:
            raise ModelError("inertia", "give the moments (J_a, J_w) about the root, or span and chord "
                             "(a uniform plate's moments are then used)")
        with np.errstate(all="ignore"):
            j = np.array([mass * np.float64(chord) ** 2 / 12.0, mass * np.float64(span) ** 2 / 3.0])
        for value, size, name in zip(j, (chord, span), ("chord", "span")):
            if not (np.isfinite(value) and value > 0):
                culprit = name if abs(np.log(size)) > abs(np.log(mass)) else "mass"
                raise ModelError(culprit, "gives moments of inertia outside the float range; give SI values (kg, m)")
    else:
        if chord is not None:
            raise ModelError("chord", "only sets the moments when inertia is not given: give one of them")
        j = _inputs.finite_array(inertia, "inertia")
        if j.shape not in ((2,), (3,)) or np.any(j <= 0):
            raise ModelError("inertia", f"must be 2 or 3 moments (J_a, J_w[, J_n]) > 0, kg·m², got {inertia!r}")
        with np.errstate(all="ignore"):
            total = j[0] + j[1]
        if not np.isfinite(total):
            raise ModelError("inertia", "J_a + J_w overflows; give SI values (kg·m²)")
        if j.size == 3 and abs(j[2] - total) > 1e-3 * j[2]:
            raise ModelError("inertia", f"J_n = {j[2]:g} must be J_a + J_w = {total:g} (within 0.1 %): "
                             "the lumped panel is flat")
    return np.array([j[0], j[1], j[0] + j[1]])


#: Shares of the panel's mass (m1..m4) of the starts tried after the first one
#: misses: the fit can stall in a local minimum, mostly where modes of two types
#: lie close or a chordwise mode lies below the second bending one.
_OTHER_STARTS = ((0.8, 0.1, 0.05, 0.05), (0.5, 0.3, 0.1, 0.1), (0.3, 0.3, 0.2, 0.2))


def _start(j: np.ndarray, omega: list[tuple[str, float]], given: dict[int, float],
           shares: tuple[float, ...] | None) -> np.ndarray:
    """A start in scaled units (mass 1, span or uniform-plate span 1, lowest target 1):
    masses (``shares``, or those C1 and C2 ask of the lengths) and lengths that
    meet C1 and C2 as far as held values allow, springs scaled to the targets."""
    x = np.empty(13)
    # Lengths first, then the masses C1 and C2 ask of them: with r1 = ξ l,
    # J_w = m1 ξ² l² + (1 − m1) l²; ξ² = J_w / 2 (l = 1) leaves m1 < 1.
    xi = np.sqrt(0.5 * min(j[1], 0.99))
    x[4:6] = [given.get(4, xi), given.get(5, 1.0 - xi)]
    l = x[4] + x[5]
    m1 = float(np.clip((1.0 - j[1] / l**2) / (1.0 - (x[4] / l) ** 2), 0.05, 0.95))
    split = shares if shares is not None else (m1, (1.0 - m1) / 2, (1.0 - m1) / 4, (1.0 - m1) / 4)
    x[:4] = [given.get(i, split[i]) for i in range(4)]
    r3 = np.sqrt(j[0] / (x[2] + x[3]))
    x[6:8] = [given.get(6, r3), given.get(7, -r3)]
    first = {kind: w for kind, w in reversed(omega)}
    w_b = first.get("bending", first.get("torsion", first.get("chordwise", 1.0)) / 2.5)
    w_t = first.get("torsion", 2.5 * w_b)
    w_c = first.get("chordwise", 4.0 * max(w_b, w_t))
    j_a = x[6] ** 2 * x[2] + x[7] ** 2 * x[3]
    c = 1.1 * j_a * w_t**2
    x[8:13] = [(w_b / 3.516) ** 2] * 2 + [10.0 * c / 6.0 * abs(x[6]), 10.0 * c / 6.0 * abs(x[7]), c]
    want = {"bending": (w_b, [8, 9]), "torsion": (w_t, [10, 11, 12]), "chordwise": (w_c, [10, 11])}
    for _ in range(3):  # each group of springs to its kind's first mode
        modes = modes_of(x)
        for kind, (w, springs) in want.items():
            have = [om for t, om in zip(modes.types, modes.omega) if t == kind]
            if have and have[0] > 0:
                x[springs] *= (w / have[0]) ** 2
    for i, value in given.items():
        x[i] = value
    return x


def _assign(modes: PanelModes, kinds: list[str]) -> np.ndarray:
    """The mode meeting each target (of these kinds): the largest energy shares of
    its kind, then within a kind the targets in ascending order on the modes in
    ascending order."""
    cols = [MODE_TYPES.index(kind) for kind in kinds]
    _, chosen = scipy.optimize.linear_sum_assignment(-modes.energy[:, cols].T)
    for kind in MODE_TYPES:
        rows = [i for i, t in enumerate(kinds) if t == kind]
        chosen[rows] = np.sort(chosen[rows])
    return chosen


def _scales(mass: float, span: float | None, j_si: np.ndarray,
            targets: list[tuple[str, float]]) -> tuple[np.ndarray, float, float]:
    """Each parameter's unit (13,) in the fit's scale, the length scale (m) and the
    frequency scale (rad/s): the panel's mass, its span (or a uniform plate's of
    that J_w) and the lowest target, worked out in logarithms so that no data
    can overflow them."""
    hz = np.array([f for _, f in targets])
    if hz.max() > 1e4 * hz.min():
        raise ModelError("frequencies_hz", f"spread over more than four decades ({hz.min():g} to {hz.max():g} Hz): "
                         "check the units")
    log_m, log_w = np.log(mass), np.log(2 * np.pi * hz.min())
    log_l = np.log(span) if span is not None else 0.5 * (np.log(3.0) + np.log(j_si[1]) - log_m)
    log_unit = np.array([np.dot(_POWERS[layout.group_of(i)], (log_m, log_l, log_w)) for i in range(13)])
    if np.abs(log_unit).max() > np.log(1e290):
        culprit = max([("mass", log_m), ("span" if span is not None else "inertia", log_l), ("frequencies_hz", log_w)],
                      key=lambda item: abs(item[1]))[0]
        raise ModelError(culprit, f"the panel's scales overflow floats (m = {mass:g} kg, L = {np.exp(log_l):g} m, "
                         f"ω = {np.exp(log_w):g} rad/s, springs ~ m·L³·ω²): give SI values (kg, m, Hz)")
    return np.exp(log_unit), float(np.exp(log_l)), float(np.exp(log_w))


def fit_solar_panel(mass: float, frequencies_hz: Any, *, span: float | None = None, chord: float | None = None,
                    inertia: Any = None, span_tolerance: float = 0.0, fixed: Any = (), ties: Any = (),
                    initial: Any = None, tol: float = 1e-6) -> PanelFit:
    """Fit the lumped four-mass panel to a wing's mass, geometry and frequencies (C1–C3).

    Parameters
    ----------
    mass : float
        m_S, kg, > 0 (C1).
    frequencies_hz : mapping
        Cantilevered (root held) frequencies by mode type, Hz:
        ``{"bending": 0.45, "torsion": 1.1}``; types ``"bending"`` (out of
        plane, up to the lumped panel's two), ``"torsion"``,
        ``"chordwise"``; a list for several of a type, ascending; four in all
        at most. The lumped panel has no in-plane mode: asking for one is
        refused.
    span : float, optional
        The wing's span L, m: r1 + r2 is held to ``span`` (within
        ``span_tolerance``). Without it, r1 and r2 are free.
    chord : float, optional
        The wing's chord c, m: with ``span`` and no ``inertia``, the moments
        are a uniform plate's, J_a = m c²/12, J_w = m L²/3 (C2).
    inertia : (2,) or (3,) array_like, optional
        (J_a, J_w[, J_n]), kg·m², about the root: J_a about the span axis,
        J_w about the chord axis, J_n = J_a + J_w (checked) about the normal.
    span_tolerance : float, default 0
        relative: r1 + r2 stays within span·(1 ± span_tolerance), in [0, 0.5].
    fixed : mapping or sequence of str, default ()
        Known values, held: ``{"masses": [30, 5, 5, 5], "lengths[2]": 1.4}``
        (SI), or names held at their ``initial`` value. Names: ``"masses"``,
        ``"lengths"``, ``"bending"``, ``"torsion"`` or one entry such as
        ``"bending[2]"``.
    ties : sequence of str, default ()
        Exact relations ``"a = b"``, ``"a = -b"`` or ``"a = f*b"`` between
        parameters of one kind, e.g. ``"bending[1] = bending[0]"``;
        :data:`SYMMETRIC_TIP` ties m4 = m3, r4 = −r3, B4 = B3. With a span, r1
        and r2 may be tied only to each other.
    initial : mapping, optional
        Starting values, by the names of ``fixed`` (SI). The default start
        meets C1 and C2 (r3 = −r4; for a uniform plate m1 = 0.8 m at
        r1 = 0.41 L, m2 = 0.1 m and m3 = m4 = 0.05 m), its springs scaled to
        the targets; three other mass splits follow if it stalls. The search
        is local: a panel far from uniform (B2 many times below B1, say) may
        need springs near the answer here.
    tol : float, default 1e-6
        Every condition must hold to this relative accuracy.

    Returns
    -------
    PanelFit

    Raises
    ------
    ModelError
        For bad input, naming it; for data the lumped panel cannot meet
        (J_w ≥ m L², a span outside the tolerance of held lengths); and when
        the fit misses a condition by more than ``tol`` or meets a target with
        a mode of another type, naming the target, what was reached, and what
        to free.
    SolverError
        If the optimiser fails outright.

    Examples
    --------
    A 45 kg wing, 9 m by 2.5 m, bending at 0.45 Hz and torsion at 1.1 Hz
    (cantilevered), its tip symmetric and B2 = B1:

    >>> fit = fit_solar_panel(45.0, {"bending": 0.45, "torsion": 1.1}, span=9.0, chord=2.5,
    ...                       ties=[*SYMMETRIC_TIP, "bending[1] = bending[0]"])
    >>> fit.modes.labels()
    ('bending 1', 'torsion 1', 'bending 2', 'chordwise 1')
    >>> [round(float(f), 4) for f in fit.modes.frequencies_hz[:2]], round(fit.span, 9)
    ([0.45, 1.1], 9.0)
    """
    mass = _inputs.number(mass, "mass", "> 0")
    tol = _inputs.number(tol, "tol", "> 0")
    targets = _targets(frequencies_hz)
    if span is not None:
        span = _inputs.number(span, "span", "> 0")
    if chord is not None:
        chord = _inputs.number(chord, "chord", "> 0")
    span_tolerance = _inputs.number(span_tolerance, "span_tolerance", ">= 0")
    if span_tolerance > 0.5:
        raise ModelError("span_tolerance", f"must be in [0, 0.5] (relative), got {span_tolerance!r}")
    j_si = _moments(mass, span, chord, inertia)

    unit, length, omega0 = _scales(mass, span, j_si, targets)
    j = np.exp(np.log(j_si) - np.log(mass) - 2 * np.log(length))
    if not 1e-10 <= j[0] <= 50.0 or j[1] < 1e-10:
        raise ModelError("inertia", f"(J_a, J_w) = ({j_si[0]:g}, {j_si[1]:g}) kg·m² is ({j[0]:.3g}, {j[1]:.3g}) "
                         f"times m·L² ({mass:g} kg, {length:g} m): no flat panel has that; check the units")
    if span is not None and j[1] >= (1 + span_tolerance) ** 2:
        raise ModelError("inertia", f"J_w = {j_si[1]:g} kg·m² needs a span beyond {span:g} m (even with all the "
                         f"mass at the tip, J_w ≤ m L²); check span, mass and J_w, or widen span_tolerance")
    omega = [(kind, 2 * np.pi * f / omega0) for kind, f in targets]

    def scaled(d: dict[int, float], where: str) -> dict[int, float]:
        with np.errstate(all="ignore"):
            out = {i: v / unit[i] for i, v in d.items()}
        for i, v in out.items():
            group = layout.group_of(i)
            top = 1.0 if group == "masses" else 1e12
            if not (1e-12 <= abs(v) <= top and (v > 0 or i in (6, 7))):
                raise ModelError(f"{where}.{layout.NAMES[i]}", f"{d[i]!r} is outside the panel's range: must be > 0 "
                                 f"(r3, r4 nonzero) and 1e-12 to {top:g} times {unit[i]:.4g} "
                                 f"(the panel's mass, length or spring scale); check the units")
        return out

    start_given = scaled(layout.values(initial, "initial") if initial is not None else {}, "initial")
    hold = scaled(layout.held(fixed, {i: v * unit[i] for i, v in start_given.items()}), "fixed")
    tied = layout.ties(ties)
    for a in tied:
        if a in hold:
            raise ModelError(f"ties: {layout.NAMES[a]}", "is held by fixed: tie it or hold it, not both")
    box = None if span is None else (1.0 - span_tolerance, 1.0 + span_tolerance)
    kinds = [kind for kind, _ in omega]
    w_target = np.array([w for _, w in omega])

    def residuals(var: layout.Variables, z: np.ndarray) -> np.ndarray:
        x = var.parameters(z)
        try:
            modes = modes_of(x)
        except ModelError:  # a trial step to a panel the element rejects (r1 + r2 split at 0)
            return np.full(3 + len(omega), 1e3)
        pick = _assign(modes, kinds)
        jm = panel_inertia(x[:4], x[4:8])
        res = np.concatenate([[x[:4].sum() - 1.0], jm[:2] / j[:2] - 1.0, modes.omega[pick] / w_target - 1.0])
        # Bounded variables cannot overflow; this guards what the bounds cannot.
        return res if np.all(np.isfinite(res)) else np.full(res.size, 1e3)

    misses: list[tuple[float, ModelError]] = []
    for shares in (None, *_OTHER_STARTS):
        x0 = _start(j, omega, {**start_given, **hold}, shares)
        for a in layout.tie_order(tied):
            x0[a] = tied[a][1] * x0[tied[a][0]]
        var = layout.variables(x0, hold, tied, box)
        if var.z0.size == 0:
            raise ModelError("fixed", "holds (or ties) every parameter: nothing to fit")
        try:
            with np.errstate(all="ignore"):
                sol = scipy.optimize.least_squares(functools.partial(residuals, var), var.z0, bounds=(var.lower, var.upper),
                                                   method="trf", x_scale=1.0, xtol=1e-15, ftol=1e-15, gtol=1e-15,
                                                   max_nfev=400)
        except ValueError as err:
            raise SolverError(f"fit_solar_panel: the optimiser failed: {err}") from err
        x = var.parameters(sol.x)
        modes = modes_of(x)
        pick = _assign(modes, kinds)
        rel = residuals(var, sol.x)
        try:
            _refuse_misses(rel, modes, pick, targets, tol)
            break
        except ModelError as err:
            misses.append((float(np.max(np.abs(rel))), err))
    else:
        raise min(misses, key=lambda miss: miss[0])[1]
    s = np.linalg.svd(sol.jac, compute_uv=False)
    rank = int(np.sum(s > 1e-8 * s[0])) if s.size and s[0] > 0 else 0
    with np.errstate(all="ignore"):
        si = x * unit
    for a in layout.tie_order(tied):  # exact in SI too
        si[a] = tied[a][1] * si[tied[a][0]]
    if not np.all(np.isfinite(si)):
        raise ModelError("mass", "the fitted panel's values overflow in SI units; give SI values (kg, m, Hz)")
    hz = modes.frequencies_hz * omega0
    si_modes = PanelModes(omega=modes.omega * omega0, frequencies_hz=hz, types=modes.types, energy=modes.energy,
                          shapes=modes.shapes / np.sqrt(mass))
    jm = panel_inertia(si[:4], si[4:8])
    return PanelFit(
        masses=si[:4], lengths=si[4:8], bending=si[8:12], torsion=float(si[12]), span=float(si[4] + si[5]),
        modes=si_modes, targets=tuple(targets), target_modes=pick,
        frequency_residual_hz=hz[pick] - np.array([f for _, f in targets]), inertia=j_si,
        mass_residual=float(si[:4].sum() - mass), inertia_residual=jm - j_si, free=var.names(), rank=rank,
    )


def _refuse_misses(rel: np.ndarray, modes: PanelModes, pick: np.ndarray, targets: list[tuple[str, float]],
                   tol: float) -> None:
    """A ModelError naming the condition missed worst, or a target met by a mode of another type."""
    remedy = "free more parameters (fewer held values or ties), widen span_tolerance, or check the data"
    counts = dict.fromkeys(MODE_TYPES, 0)
    where = ["mass", "inertia (J_a)", "inertia (J_w)"]
    for kind, _ in targets:
        where.append(f"frequencies_hz.{kind}[{counts[kind]}]")
        counts[kind] += 1
    worst = int(np.argmax(np.abs(rel)))
    if abs(rel[worst]) > tol:
        if worst < 3:
            raise ModelError(where[worst], f"not met: off by {rel[worst]:+.3g} (relative) with every other "
                             f"condition in place; {remedy}")
        n = worst - 3
        f, mode = targets[n][1], pick[n]
        raise ModelError(where[worst], f"{f:g} Hz not met: the best fit reaches {f * (1 + rel[worst]):.6g} Hz "
                         f"(mode {mode + 1}, {modes.types[mode]}); {remedy}")
    for n, ((kind, f), mode) in enumerate(zip(targets, pick)):
        if modes.types[mode] != kind:
            share = modes.energy[mode, MODE_TYPES.index(kind)]
            raise ModelError(where[3 + n], f"{f:g} Hz is met only by mode {mode + 1}, which is "
                             f"{modes.types[mode]} ({share:.0%} {kind}); {remedy}")
