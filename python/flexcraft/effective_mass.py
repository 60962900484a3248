"""Modal effective mass of an FE-derived appendage, as pyyeti's ``cbcheck`` prints it.

For mass-normalised cantilevered modes with participation factors Γ (6 × m,
about the attachment point P), mode i's effective mass in direction j is
Γ_ji², and its share of the rigid mass in that direction is 100 Γ_ji² / M_jj
(M the 6 × 6 rigid mass about P). Summed over all the modes of the FE model
each direction reaches 100 %: the total over the modes kept says how much of
the appendage's mass (or inertia) they capture, the rest moves rigidly with the
hub. The free-free frequencies of the appendage alone, a classic cross-check
against the structures team's own free-free run, follow from the same table:
the eigenvalues of diag(ω_i²) against the hub-free mass I − Γᵀ M⁻¹ Γ.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from types import SimpleNamespace
from typing import Any

import numpy as np
import scipy.linalg

from flexcraft import _fe_checks
from flexcraft import _validate as v
from flexcraft._display import Displayed, Report
from flexcraft.errors import ModelError

__all__ = ["EffectiveMass", "effective_mass"]

DIRECTIONS = ("Tx", "Ty", "Tz", "Rx", "Ry", "Rz")
_TABLE_KEYS = ("mass", "center_of_mass", "inertia", "frequencies_hz", "participation")


@dataclass(frozen=True)
class EffectiveMass(Displayed):
    """The modal effective mass table of one appendage.

    Attributes
    ----------
    name : str
    frequencies_hz : (m,) ndarray, Hz
        Cantilevered (fixed-interface) frequencies, in the table's order.
    rigid_mass : (6, 6) ndarray
        About the attachment point, appendage frame, over (Tx, Ty, Tz, Rx, Ry,
        Rz): kg, kg·m, kg·m².
    effective_mass : (m, 6) ndarray
        Γ_ji² per mode and direction: kg (T), kg·m² (R).
    percent : (m, 6) ndarray, %
        ``100 * effective_mass / diag(rigid_mass)``.
    total_percent : (6,) ndarray, % (a fraction of the rigid mass)
        The captured mass per direction, %.
    free_free_hz : (m,) ndarray, Hz
        Elastic frequencies of the appendage alone, free in space (ascending;
        ``inf`` where the modes capture all of a direction's mass).
    near_repeated : tuple of tuple of int
        Groups of modes (1-based) within 0.1 % of each other in frequency.
    density : float or None, kg/m³
        Mass over the cube of the appendage's size (None for a point mass at P),
        the plausibility figure of its units.
    """

    name: str
    frequencies_hz: np.ndarray
    rigid_mass: np.ndarray
    effective_mass: np.ndarray
    percent: np.ndarray
    total_percent: np.ndarray
    free_free_hz: np.ndarray
    near_repeated: tuple[tuple[int, ...], ...]
    density: float | None

    def to_dict(self) -> dict[str, Any]:
        """The table as plain lists, for JSON (directions as keys of ``percent``)."""
        return {
            "name": self.name,
            "frequencies_hz": self.frequencies_hz.tolist(),
            "percent": {d: self.percent[:, j].tolist() for j, d in enumerate(DIRECTIONS)},
            "total_percent": dict(zip(DIRECTIONS, self.total_percent.tolist())),
            "effective_mass": {d: self.effective_mass[:, j].tolist() for j, d in enumerate(DIRECTIONS)},
            "rigid_mass": self.rigid_mass.tolist(),
            "free_free_hz": self.free_free_hz.tolist(),
            "near_repeated": [list(g) for g in self.near_repeated],
            "density": self.density,
        }

    def _report(self) -> Report:
        m = self.rigid_mass
        title = [f"{self.name}: fixed-base modes with percent modal effective mass about the attachment point",
                 f"  rigid mass {m[0, 0]:.6g} kg; inertia about the attachment point "
                 f"{m[3, 3]:.6g}, {m[4, 4]:.6g}, {m[5, 5]:.6g} kg·m²"]
        group = {i: g for g in self.near_repeated for i in g}
        rows = [[i + 1, f"{f:.3f}", *(f"{p:.2f}" for p in pct),
                 "≈ " + "–".join(map(str, group[i + 1])) if i + 1 in group else ""]
                for i, (f, pct) in enumerate(zip(self.frequencies_hz, self.percent))]
        rows.append(["total", "", *(f"{p:.2f}" for p in self.total_percent), ""])
        notes = []
        if self.near_repeated:
            notes.append("≈: near-repeated modes (within 0.1 %): each one's share is not robust, the group's sum is")
        if self.density is not None and not _fe_checks.DENSITY_RANGE[0] <= self.density <= _fe_checks.DENSITY_RANGE[1]:
            notes.append(f"implausible units: mass over size³ is {self.density:.3g} kg/m³")
        free = Report([f"{self.name}: free-free modes of the appendage alone"], ["mode", "f (Hz)"],
                      [[i + 1, f"{f:.6f}"] for i, f in enumerate(self.free_free_hz)])
        return Report(title, ["mode", "f (Hz)", *(f"{d} %" for d in DIRECTIONS), "repeated"], rows, notes, (free,))


def effective_mass(table: Any, *, name: str | None = None) -> EffectiveMass:
    """The percent modal effective mass per mode and direction of a modal appendage.

    Parameters
    ----------
    table : Mapping or ModalAppendage
        What :func:`flexcraft.read_modes` or :func:`flexcraft.read_craig_bampton`
        return (``mass``, ``center_of_mass``, ``inertia``, ``frequencies_hz``,
        ``participation``), or a :class:`flexcraft.spacecraft.ModalAppendage`.
    name : str, optional
        For the report; default the appendage's name, else ``"modal_appendage"``.

    Returns
    -------
    EffectiveMass

    Raises
    ------
    ModelError
        If a key is missing or a value invalid, or if the modes' effective mass
        exceeds the rigid mass (the check every modal appendage passes).

    Examples
    --------
    >>> t = {"mass": 2.0, "center_of_mass": [0.5, 0, 0], "inertia": [[0, 0, 0], [0, 0.1, 0], [0, 0, 0.1]],
    ...      "frequencies_hz": [1.0], "participation": [[0], [1.0], [0], [0], [0], [0.5]]}
    >>> em = effective_mass(t)
    >>> em.percent[0, 1], em.total_percent[1]
    (50.0, 50.0)
    """
    if isinstance(table, Mapping):
        missing = [k for k in _TABLE_KEYS if k not in table]
        if missing:
            raise ModelError(name or "table", f"missing {', '.join(missing)}: a modal appendage table has "
                                              f"{', '.join(_TABLE_KEYS)}")
        name = name or str(table.get("name") or "modal_appendage")
        el = SimpleNamespace(attach=(0.0, 0.0, 0.0), orientation=np.eye(3), **{k: table[k] for k in _TABLE_KEYS})
    else:
        name = name or table.name or "modal_appendage"
        el = table
    fields = v.modal_appendage(el, name)
    mass, com, inertia = fields["mass"], np.array(fields["center_of_mass"]), np.array(fields["inertia"])
    gamma = np.array(fields["participation"])
    freqs = np.array(fields["frequencies_hz"])
    cx = _fe_checks.skew(com)
    rigid = np.block([[mass * np.eye(3), -mass * cx], [mass * cx, inertia - mass * cx @ cx]])
    eff = (gamma**2).T
    diag = np.diag(rigid)
    with np.errstate(divide="ignore", invalid="ignore"):
        percent = np.where(diag > 0, 100 * eff / diag, 0.0)
    hub_free = np.eye(freqs.size) - gamma.T @ np.linalg.pinv(rigid, hermitian=True) @ gamma
    omega = 2 * np.pi * freqs
    mu = scipy.linalg.eigh(0.5 * (hub_free + hub_free.T), np.diag(omega**2), eigvals_only=True)
    # A hub-free mass below 1e-10 of a mode's own is rounding of zero: all of it moves with the modes.
    with np.errstate(divide="ignore"):
        free = np.sort(np.where(mu * omega.max() ** 2 > 1e-10, 1 / np.sqrt(np.abs(mu)) / (2 * np.pi), np.inf))
    groups = tuple(tuple(i + 1 for i in g) for g in _fe_checks.repeated_groups(freqs))
    return EffectiveMass(name, freqs, rigid, eff, percent, percent.sum(axis=0), free, groups,
                         _fe_checks.density(mass, com, inertia))
