"""Craig–Bampton models from Nastran output, rigidized to the attachment point.

A Craig–Bampton (fixed-interface) model of an appendage has boundary DOF b (the
interface grids, each in its own output coordinate system) and modal DOF q (the
mass-normalised modes with the boundary fixed):

    M = [[M_bb, M_bq], [M_qb, I]],   K = [[K_bb, 0], [0, diag(ω_i²)]].

flexcraft attaches an appendage at one point P on a rigid hub, so the boundary
moves rigidly with P: u_b = R u_P, with R (n_b × 6) the geometric rigid-body
modes of the boundary about P in the model's basic axes (pyyeti's
``n2p.rbgeom_uset``, which knows every grid's coordinate system). Then
M_PP = Rᵀ M_bb R is the appendage's rigid mass about P and Γ = Rᵀ M_bq its modal
participation factors: exactly the table of :func:`flexcraft.read_modes`, in
the appendage frame = the model's basic axes (the ``orientation`` of the
``[[modal_appendage]]`` places that frame in the body frame).

The files are read with pyyeti (``pip install 'flexcraft[nastran]'``): an
``nas2cam`` run's ``.op2`` with its ``.op4`` beside it, or an ``EXTSEOUT``
export's ``.asm`` with its ``.pch`` and ``.op4`` (:mod:`flexcraft._nastran_files`).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from flexcraft import _fe_checks, _fe_units
from flexcraft.errors import ModelError

__all__ = ["CraigBampton", "read_craig_bampton"]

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


def read_craig_bampton(path: str | os.PathLike[str], *, reference: Sequence[float] | int,
                       superelement: int | None = None, units: str = "m-kg-s",
                       name: str | None = None) -> dict[str, Any]:
    """Read a Craig–Bampton model from Nastran output as a modal appendage table.

    The boundary grids (any number, each in its own coordinate system) are
    rigidized to the attachment point ``reference``; the table is in SI, about
    that point, in the model's basic axes.

    Parameters
    ----------
    path : str or os.PathLike
        An ``nas2cam`` run's ``.op2`` file, with its ``.op4`` beside it; or an
        ``EXTSEOUT(ASMBULK, MATOP4=...)`` export's ``.asm`` file, with its
        ``.pch`` and ``.op4`` beside it.
    reference : (3,) sequence of float, or int
        The attachment point in the model's basic frame, in the file's length
        unit; or the ID of a grid of the model (of the boundary, for an
        ``EXTSEOUT`` export) at that point.
    superelement : int, optional
        The appendage's superelement ID in an ``nas2cam`` run (required if the
        run holds several; an ``EXTSEOUT`` export holds one).
    units : str
        The file's unit system, e.g. ``"mm-kg-s"``, ``"mm-t-s"``, ``"in-lbf-s"``
        (all in :data:`flexcraft._fe_units.UNIT_SYSTEMS`). Default SI.
    name : str, optional
        Names the appendage in messages.

    Returns
    -------
    dict
        ``mass`` (kg), ``center_of_mass`` (3, m, from P), ``inertia`` (3 × 3,
        kg·m², about the centre of mass), ``frequencies_hz`` (m, the
        fixed-interface modes) and ``participation`` (6 × m, rows Tx, Ty, Tz in
        kg^½, Rx, Ry, Rz in kg^½·m): keyword arguments of
        :class:`flexcraft.spacecraft.ModalAppendage`, as :func:`flexcraft.read_modes` returns.

    Raises
    ------
    ModelError
        If pyyeti is missing, the superelement is absent or ambiguous, the
        units unknown, or the model fails a check: modal mass not the identity,
        K_qq not diagonal and positive, K_bq not zero, a boundary that strains
        under rigid motion (grounded, or wrong coordinate systems), a rigid
        mass matrix that is not a rigid body's.
    FileNotFoundError
        If one of the files is missing.

    Warns
    -----
    ModelWarning
        Near-repeated modes; mass and size that make no physical sense in the
        declared units.

    Examples
    --------
    >>> import os, pytest, warnings
    >>> pyyeti = pytest.importorskip("pyyeti")  # its test data hold a Craig–Bampton model
    >>> run = os.path.join(os.path.dirname(pyyeti.__file__), "tests", "nas2cam_csuper", "nas2cam.op2")
    >>> with warnings.catch_warnings():
    ...     warnings.simplefilter("ignore")  # its modes come in near-repeated pairs
    ...     t = read_craig_bampton(run, superelement=101, reference=[600, 150, 150], units="mm-kg-s")
    >>> round(t["mass"], 4), len(t["frequencies_hz"])
    (1.5345, 22)
    """
    from flexcraft._nastran_files import load_extseout, load_nas2cam

    if os.fspath(path).lower().endswith(".asm"):
        if superelement is not None:
            raise ModelError(f"{os.fspath(path)}: superelement", "an EXTSEOUT export holds one superelement: "
                                                                 "leave superelement out")
        cb = load_extseout(path, reference=reference, name=name)
    else:
        cb = load_nas2cam(path, superelement=superelement, reference=reference, name=name)
    cb.check()
    table = cb.table(units)
    _fe_checks.warn_repeated(np.array(table["frequencies_hz"]), cb.where)
    _fe_checks.warn_implausible(table["mass"], np.array(table["center_of_mass"]), np.array(table["inertia"]),
                                cb.where)
    return table
