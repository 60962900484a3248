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
from typing import Any

import numpy as np

from flexcraft import _fe_checks
from flexcraft._craig_bampton_model import CraigBampton
from flexcraft._nastran_files import load_extseout, load_nas2cam
from flexcraft.errors import ModelError

__all__ = ["CraigBampton", "read_craig_bampton"]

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
