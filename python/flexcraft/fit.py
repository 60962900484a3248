"""Fitting the paper's lumped solar panel to a real one: conditions C1–C3.

The four-mass panel (DESIGN.md section 3, ``[[solar_panel]]``) stands for a
distributed panel when (paper, section 2)

- C1, mass: m1 + m2 + m3 + m4 = m_S;
- C2, moments of inertia about the root, in the panel frame (span a, chord
  w = a x n, normal n): J_a = m3 r3² + m4 r4², J_w = m1 r1² + (m2 + m3 + m4) l²,
  J_n = J_a + J_w (l = r1 + r2; point masses in the panel's plane);
- C3, the cantilevered ("fundamental") frequencies of the lumped panel, its
  root held, equal the panel's Ω_i0.

:func:`fit_solar_panel` solves these as a least-squares problem over the
parameters not held fixed, in logarithms (so masses, lengths and stiffnesses
stay positive; r3 and r4 keep the signs of the starting point), with every
residual relative. Thirteen parameters meet at most eight conditions (seven
independent, J_n being J_a + J_w): hold some fixed (e.g. the lengths, from the
panel's geometry) to make the answer unique; :attr:`PanelFit.rank` tells how
many parameter combinations the conditions determine.

The cantilevered frequencies are those of the Rust core's own element (hub
held, the panel's massless combination condensed), so a fitted panel behaves
in :func:`flexcraft.modal_model` exactly as fitted.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg
import scipy.optimize

from flexcraft import _inputs
from flexcraft.errors import ModelError, SolverError
from flexcraft.lagrange import lagrange_model
from flexcraft.spacecraft import Hub, SolarPanel, Spacecraft

__all__ = ["PanelFit", "fit_solar_panel", "panel_frequencies", "panel_inertia"]

_NAMES = (
    *(f"masses[{i}]" for i in range(4)),
    *(f"lengths[{i}]" for i in range(4)),
    *(f"bending[{i}]" for i in range(4)),
    "torsion",
)
_GROUPS = {"masses": range(0, 4), "lengths": range(4, 8), "bending": range(8, 12), "torsion": range(12, 13)}


@dataclass(frozen=True, eq=False)
class PanelFit:
    """The fitted lumped panel and how well it meets C1–C3.

    Attributes
    ----------
    masses : (4,) ndarray, kg
    lengths : (4,) ndarray, m
        r1, r2 along the span, r3, r4 signed across it.
    bending : (4,) ndarray, N·m²
        B1..B4 (``[[solar_panel]].bending``).
    torsion : float, N·m/rad
    frequencies : (4,) ndarray, rad/s
        All cantilevered frequencies of the fitted panel, ascending.
    mass_residual : float, kg
        C1: fitted minus target mass.
    inertia_residual : (3,) ndarray, kg·m²
        C2: fitted minus target (J_a, J_w, J_n).
    frequency_residual : (r,) ndarray, rad/s
        C3: fitted minus target, for the r frequencies given.
    relative_residuals : (4 + r,) ndarray
        The weighted, relative residuals that were minimised.
    free : tuple of str
        The fitted parameters (``"masses[0]"``, ..., ``"torsion"``).
    rank : int
        Number of free-parameter combinations the conditions determine (rank
        of the Jacobian at the solution); the fit is unique near the solution
        when ``rank == len(free)``.
    success : bool
        The optimiser converged and every residual is below ``tol``.
    message : str
    """

    masses: np.ndarray
    lengths: np.ndarray
    bending: np.ndarray
    torsion: float
    frequencies: np.ndarray
    mass_residual: float
    inertia_residual: np.ndarray
    frequency_residual: np.ndarray
    relative_residuals: np.ndarray
    free: tuple[str, ...]
    rank: int
    success: bool
    message: str

    def solar_panel(self, *, root: Any, axis: Any, normal: Any, drive_angle_deg: float = 0.0,
                    name: str | None = None) -> SolarPanel:
        """The fitted panel as a :class:`~flexcraft.spacecraft.SolarPanel` placed on a hub.

        Parameters
        ----------
        root, axis, normal : (3,) array_like
            As ``[[solar_panel]]``; the fit's frame is (axis, axis x normal, normal).
        drive_angle_deg : float, default 0
        name : str, optional
        """
        return SolarPanel(name=name, root=tuple(root), axis=tuple(axis), normal=tuple(normal),
                          drive_angle_deg=drive_angle_deg, masses=tuple(self.masses),
                          lengths=tuple(self.lengths), bending=tuple(self.bending), torsion=self.torsion)


def panel_inertia(masses: Any, lengths: Any) -> np.ndarray:
    """Moments of inertia (J_a, J_w, J_n) of the lumped panel about its root, kg·m².

    Parameters
    ----------
    masses : (4,) array_like, kg
    lengths : (4,) array_like, m

    Returns
    -------
    (3,) ndarray
        About the span axis a, the chord axis w = a x n and the normal n.
    """
    m1, m2, m3, m4 = np.asarray(masses, dtype=float)
    r1, r2, r3, r4 = np.asarray(lengths, dtype=float)
    l = r1 + r2
    j_a = m3 * r3**2 + m4 * r4**2
    j_w = m1 * r1**2 + (m2 + m3 + m4) * l**2
    return np.array([j_a, j_w, j_a + j_w])


_HUB = Hub(mass=1.0, inertia=((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)))


def panel_frequencies(masses: Any, lengths: Any, bending: Any, torsion: float) -> np.ndarray:
    """Cantilevered frequencies of the lumped panel (root held), rad/s, ascending.

    Parameters
    ----------
    masses : (4,) array_like, kg
    lengths : (4,) array_like, m
    bending : (4,) array_like, N·m²
    torsion : float, N·m/rad

    Returns
    -------
    (n,) ndarray
        n = 4: the panel's massless combination is condensed; a zero-stiffness
        combination gives a 0. Fewer when a mass is negligible (below 1e-10 of
        the others) and its coordinate is condensed too.

    Raises
    ------
    ModelError
        For parameters a ``[[solar_panel]]`` rejects.
    """
    panel = SolarPanel(root=(0.0, 0.0, 0.0), axis=(1.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0),
                       masses=tuple(masses), lengths=tuple(lengths), bending=tuple(bending), torsion=torsion)
    lm = lagrange_model(Spacecraft(hub=_HUB, solar_panels=(panel,)), translation="locked", condensed=True)
    n = lm.n_rigid
    lam = scipy.linalg.eigh(lm.stiffness[n:, n:], lm.mass[n:, n:], eigvals_only=True)
    return np.sqrt(np.clip(lam, 0.0, None))


def _fixed_indices(fixed: Any) -> set[int]:
    out: set[int] = set()
    if not isinstance(fixed, (str, list, tuple, set, frozenset)):
        raise ModelError("fixed", f"must be a parameter name or a list of them, got {fixed!r}")
    for item in (fixed,) if isinstance(fixed, str) else fixed:
        if not isinstance(item, str):
            raise ModelError("fixed", f"names parameters as strings, got {item!r}")
        name = item.strip()
        if name in _GROUPS:
            out.update(_GROUPS[name])
        elif name in _NAMES:
            out.add(_NAMES.index(name))
        else:
            raise ModelError(f"fixed: {name}", "unknown parameter; use masses, lengths, bending, torsion, "
                             "or one entry such as lengths[2]")
    return out


def _initial(mass: float, inertia: np.ndarray, omega: np.ndarray, given: Any) -> np.ndarray:
    """The starting point: a uniform plate of the target mass and inertia (r3 = −r4),
    overridden by the user's entries, with the stiffnesses the user did not give
    scaled so that the first frequency is Ω_1."""
    span = np.sqrt(3.0 * inertia[1] / mass)  # a uniform panel: J_w = m L²/3
    chord = np.sqrt(3.0 * inertia[0] / mass)  # J_a = m c²/3 for a chord of ±c
    x = np.array([mass / 4] * 4 + [span / 2, span / 2, chord, -chord] + [1.0] * 5)
    if given is not None and not isinstance(given, Mapping):
        raise ModelError("initial", f"must map masses, lengths, bending, torsion to values, got {given!r}")
    given = {} if given is None else dict(given)
    for key, sl in (("masses", slice(0, 4)), ("lengths", slice(4, 8)), ("bending", slice(8, 12)),
                    ("torsion", slice(12, 13))):
        if key in given:
            value = np.ravel(_inputs.finite_array(given.pop(key), f"initial.{key}"))
            if value.shape != x[sl].shape:
                raise ModelError(f"initial.{key}", f"must be {x[sl].size} finite numbers, got {value.tolist()}")
            x[sl] = value
        elif key in ("bending", "torsion"):
            x[sl] = np.nan  # scaled below
    if given:
        raise ModelError(f"initial.{next(iter(given))}", "unknown key; expected masses, lengths, bending, torsion")
    unset = np.isnan(x)
    if unset.any():
        trial = np.where(unset, 1.0, x)
        w1 = panel_frequencies(trial[:4], trial[4:8], trial[8:12], trial[12])[0]
        x[unset] = (omega[0] / w1) ** 2 if w1 > 0 else 1.0
    return x


def fit_solar_panel(mass: float, inertia: Any, frequencies: Any, *, initial: Any = None, fixed: Any = (),
                    weights: Any = None, tol: float = 1e-6) -> PanelFit:
    """Fit the lumped four-mass panel to a panel's mass, inertia and frequencies (C1–C3).

    Parameters
    ----------
    mass : float
        m_S, kg, > 0.
    inertia : (3,) array_like
        Moments about the root (J_a about the span axis, J_w about the chord
        axis, J_n about the normal), kg·m², > 0.
    frequencies : (r,) array_like
        The r lowest cantilevered frequencies Ω_i0, rad/s, ascending, 1 <= r <= 4.
    initial : mapping, optional
        Starting values for any of ``"masses"``, ``"lengths"``, ``"bending"``
        and ``"torsion"``; held parameters keep them. The rest start from a
        uniform panel of the given mass and inertia (r3 = −r4), stiffnesses not
        given scaled to Ω_1.
    fixed : sequence of str, default ()
        Parameters held at ``initial``: ``"lengths"``, ``"masses[0]"``, ...
    weights : (4 + r,) array_like, optional
        Weights of the relative residuals (C1, C2 × 3, C3 × r); default ones.
    tol : float, default 1e-6
        A residual (relative) above this makes ``success`` false.

    Returns
    -------
    PanelFit

    Raises
    ------
    ModelError
        For a non-physical target, unknown fixed names or a malformed
        ``initial``.
    SolverError
        If the optimiser fails outright.

    Examples
    --------
    A 60 kg panel (J_a = 20, J_w = 400 kg·m²) with cantilevered modes at
    1, 4, 7 and 12 rad/s, its masses and lengths left free:

    >>> fit = fit_solar_panel(60.0, [20.0, 400.0, 420.0], [1.0, 4.0, 7.0, 12.0])
    >>> fit.success, bool(abs(fit.frequency_residual).max() < 1e-5)
    (True, True)
    """
    mass = _inputs.number(mass, "mass", "> 0")
    tol = _inputs.number(tol, "tol", "> 0")
    target_j = _inputs.finite_array(inertia, "inertia")
    if target_j.shape != (3,) or np.any(target_j <= 0):
        raise ModelError("inertia", f"must be 3 moments (J_a, J_w, J_n) > 0, kg·m², got {inertia!r}")
    omega = _inputs.finite_array(frequencies, "frequencies")
    if omega.ndim != 1 or not 1 <= omega.size <= 4 or np.any(omega <= 0):
        raise ModelError("frequencies", f"must be 1 to 4 frequencies > 0, rad/s, got {frequencies!r}")
    if np.any(np.diff(omega) <= 0):
        raise ModelError("frequencies", "must be strictly ascending")
    r = omega.size
    w = np.ones(4 + r) if weights is None else _inputs.finite_array(weights, "weights")
    if w.shape != (4 + r,) or np.any(w < 0):
        raise ModelError("weights", f"must be {4 + r} non-negative numbers (C1, C2 x 3, C3 x {r})")
    x0 = _initial(mass, target_j, omega, initial)
    held = _fixed_indices(fixed)
    free = [i for i in range(13) if i not in held]
    if not free:
        raise ModelError("fixed", "holds every parameter: nothing to fit")
    signs = np.where(x0 < 0, -1.0, 1.0)
    positive = np.concatenate([x0[:6] > 0, x0[6:8] != 0, [x0[i] > 0 or i in held for i in range(8, 13)]])
    if not np.all(positive):
        bad = _NAMES[int(np.argmin(positive))]
        raise ModelError(f"initial: {bad}", "masses, r1, r2, bending and torsion must be > 0 and r3, r4 "
                         "nonzero (a stiffness may be 0 only if held fixed)")
    scale_j = float(np.max(target_j))

    def unpack(z: np.ndarray) -> np.ndarray:
        x = x0.copy()
        x[free] = signs[free] * np.exp(z)
        return x

    def residuals(z: np.ndarray) -> np.ndarray:
        x = unpack(z)
        try:
            model_w = panel_frequencies(x[:4], x[4:8], x[8:12], x[12])
        except (ModelError, SolverError):
            # A trial step far outside any physical range (overflow): reject it.
            return np.full(4 + r, 1e6)
        # A mass gone negligible is condensed away with its mode: count it as lost.
        model_w = np.concatenate([model_w, np.zeros(4 - model_w.size)])[:r]
        res = np.concatenate([[(x[:4].sum() - mass) / mass],
                              (panel_inertia(x[:4], x[4:8]) - target_j) / scale_j,
                              (model_w - omega) / omega])
        return w * res

    z0 = np.log(np.abs(x0[free]))
    try:
        # Trial steps far outside any physical range overflow (exp, the trust
        # region's powers and ratios); residuals() rejects them and the result
        # says whether the fit converged, so the warnings are noise.
        with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
            sol = scipy.optimize.least_squares(residuals, z0, method="trf", x_scale=1.0, xtol=1e-14,
                                               ftol=1e-14, gtol=1e-14, max_nfev=2000)
    except (ValueError, ModelError) as err:
        raise SolverError(f"fit_solar_panel: the optimiser failed: {err}") from err
    x = unpack(sol.x)
    model = panel_frequencies(x[:4], x[4:8], x[8:12], x[12])
    s = np.linalg.svd(sol.jac, compute_uv=False)
    rank = int(np.sum(s > 1e-8 * s[0])) if s.size else 0
    rel = residuals(sol.x)
    ok = bool(sol.status > 0 and np.max(np.abs(rel)) <= tol)
    return PanelFit(
        masses=x[:4], lengths=x[4:8], bending=x[8:12], torsion=float(x[12]), frequencies=model,
        mass_residual=float(x[:4].sum() - mass), inertia_residual=panel_inertia(x[:4], x[4:8]) - target_j,
        frequency_residual=model[:r] - omega, relative_residuals=rel, free=tuple(_NAMES[i] for i in free),
        rank=rank, success=ok, message=str(sol.message),
    )
