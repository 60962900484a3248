"""The Craig–Bampton model of one appendage rigidized to its attachment
point: its matrices, the checks a fixed-interface reduction must pass, and the
table of :func:`flexcraft.read_modes` it becomes (:mod:`flexcraft.craig_bampton`
documents the method)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from flexcraft import _fe_checks, _fe_units
from flexcraft.errors import ModelError

# |M_qq − I| above this is not a mass normalisation (op2 files hold doubles).
MODAL_MASS_TOL = 1e-6
# K_qq off its diagonal, relative to √(k_ii k_jj), and the mass-scaled
# stiffness coupling of the rigid motion to mode j, relative to ω_j²: a
# Craig–Bampton reduction makes both zero to rounding.
STIFFNESS_RTOL = 1e-6
# Rigid motion of the boundary that strains the model, as the squared frequency
# of the rigid modes over ω_1² (the outboard model: 1e-10): above this the
# boundary is grounded or its geometry is not the one the matrices were made with.
GROUND_RTOL = 1e-6

_DOF = ("Tx", "Ty", "Tz", "Rx", "Ry", "Rz")


@dataclass(frozen=True)
class CraigBampton:
    """A Craig–Bampton model rigidized to one point, in the file's units.

    Attributes
    ----------
    mass_matrix : (6 + m, 6 + m) ndarray
        Over (Tx, Ty, Tz, Rx, Ry, Rz of P, basic axes; q_1..q_m).
    stiffness_matrix : (6 + m, 6 + m) ndarray
        Same order; its 6 × 6 block is the strain of rigid boundary motion.
    reference : (3,) ndarray
        P in the basic frame, file length unit.
    boundary_grids : tuple of int
        The b-set grid IDs.
    where : str
        The source, for messages.
    """

    mass_matrix: np.ndarray
    stiffness_matrix: np.ndarray
    reference: np.ndarray
    boundary_grids: tuple[int, ...]
    where: str

    @property
    def n_modes(self) -> int:
        """m, the number of fixed-interface modes."""
        return self.mass_matrix.shape[0] - 6

    def check(self) -> None:
        """Raise :class:`~flexcraft.errors.ModelError` unless this is a sound Craig–Bampton model.

        Modal mass identity, K_qq diagonal and positive, no stiffness coupling
        of the rigid boundary motion to the modes, and no strain under rigid
        boundary motion (a grounded boundary, or wrong coordinate systems).
        """
        m, k, where = self.mass_matrix, self.stiffness_matrix, self.where
        m_qq, k_qq = m[6:, 6:], k[6:, 6:]
        err = float(np.max(np.abs(m_qq - np.eye(self.n_modes))))
        if err > MODAL_MASS_TOL:
            raise ModelError(where, f"the modal mass M_qq is not the identity (off by {err:.3g}): the modes "
                                    "must be mass-normalised (EIGRL/EIGR with NORM=MASS, the default)")
        lam = np.diag(k_qq).copy()
        if np.any(lam <= 0):
            i = int(np.argmin(lam))
            raise ModelError(where, f"modal stiffness K_qq[{i}, {i}] = {lam[i]:.6g} is not > 0: a fixed-interface "
                                    "mode has no rigid motion (is the boundary set complete?)")
        scale = np.sqrt(np.outer(lam, lam))
        off = np.abs(k_qq - np.diag(lam)) / scale
        if off.max() > STIFFNESS_RTOL:
            raise ModelError(where, f"the modal stiffness K_qq is not diagonal (off by {off.max():.3g} of it): "
                                    "the q-set must hold the fixed-interface modes")
        d = np.diag(m)[:6]
        d = np.maximum(d, 1e-12 * d.max())  # a point mass at P has no rotary inertia
        coupling = np.abs(k[:6, 6:]) / np.sqrt(d)[:, None] / lam[None, :]
        if coupling.max() > STIFFNESS_RTOL:
            i, j = np.unravel_index(int(np.argmax(coupling)), coupling.shape)
            raise ModelError(where, f"K_bq is not zero: rigid motion {_DOF[i]} of the boundary loads mode {j + 1} "
                                    f"({coupling[i, j]:.3g} of its stiffness); a grounded or badly reduced model")
        scaled = k[:6, :6] / np.sqrt(np.outer(d, d))
        rigid = float(np.max(np.abs(np.linalg.eigvalsh(0.5 * (scaled + scaled.T)))))
        if rigid > GROUND_RTOL * lam.min():
            raise ModelError(where, f"rigid motion of the boundary strains the model (rigid modes at "
                                    f"{np.sqrt(rigid) / (2 * np.pi):.3g} Hz, the first fixed-interface mode at "
                                    f"{np.sqrt(lam.min()) / (2 * np.pi):.3g} Hz): the boundary is grounded "
                                    "(an SPC or a spring to ground) or its grids' coordinate systems are not "
                                    "those the matrices were made with")

    def table(self, units: str = "m-kg-s") -> dict[str, Any]:
        """The table :func:`flexcraft.read_modes` returns, SI, about P in the basic axes.

        ``units`` is the file's unit system (:data:`flexcraft._fe_units.UNIT_SYSTEMS`).
        """
        length, mass = _fe_units.unit_system(units, f"{self.where}: units")
        m_pp = _fe_units.rigid_mass_to_si(self.mass_matrix[:6, :6], length, mass)
        total, com, inertia = _fe_checks.mass_properties(m_pp, self.where)
        gamma = _fe_units.participation_to_si(self.mass_matrix[:6, 6:], length, mass)
        return {
            "mass": total,
            "center_of_mass": com.tolist(),
            "inertia": inertia.tolist(),
            "frequencies_hz": (np.sqrt(np.diag(self.stiffness_matrix)[6:]) / (2 * np.pi)).tolist(),
            "participation": gamma.tolist(),
        }
