"""Craig–Bampton models out of Nastran files, read with pyyeti and rigidized to one point.

Two exports hold the same thing, the a-set matrices over the boundary DOF b
and the fixed-interface modes q, with the boundary grids' coordinates and
frames: an ``nas2cam`` run (``.op2`` with the USET table, ``.op4`` with MAA and
KAA, every superelement of the run) and an ``EXTSEOUT(ASMBULK, MATOP4=...)``
export of one superelement (``.asm`` with the boundary GRID and CORD2* cards
and the SECONCT order, ``.pch`` with the EXTRN DOF list, ``.op4`` with MXX and
KXX). Either becomes a :class:`flexcraft.craig_bampton.CraigBampton`.
"""

from __future__ import annotations

import numbers
import os
from collections.abc import Sequence
from typing import Any

import numpy as np

from flexcraft import _validate as v
from flexcraft._craig_bampton_model import CraigBampton
from flexcraft.errors import ModelError

__all__ = ["load_extseout", "load_nas2cam"]


def _nastran() -> Any:
    try:
        from pyyeti import nastran
        from pyyeti.nastran import op2, op4  # noqa: F401 (loads the submodules)
    except ImportError:
        raise ModelError(None, "reading Nastran output needs pyyeti: pip install 'flexcraft[nastran]'") from None
    return nastran


def _opened(path: str | os.PathLike[str], name: str | None, extensions: tuple[str, ...],
            what: str) -> tuple[Any, str, str]:
    """pyyeti's nastran package, the files' base name and the label for messages,
    once every file of the export is there."""
    nastran = _nastran()
    file = os.fspath(path)
    base = file[: -len(extensions[0])] if file.lower().endswith(extensions[0]) else file
    label = f"{name} ({os.path.basename(file)})" if name else os.path.basename(file)
    for ext in extensions:
        if not os.path.isfile(base + ext):
            raise FileNotFoundError(f"{base + ext}: {what}'s {ext} file is needed")
    return nastran, base, label


def _point(reference: Sequence[float] | int, uset: Any, label: str) -> np.ndarray:
    """P in basic: the coordinates given, or the location of the grid whose ID is given."""
    if isinstance(reference, numbers.Integral) and not isinstance(reference, (bool, np.bool_)):
        if (int(reference), 1) not in uset.index:
            grids = sorted({int(g) for g, dof in uset.index if dof == 1})
            raise ModelError(f"{label}: reference", f"no grid {int(reference)} in the model's USET table "
                                                    f"(grids {grids[:12]}{' ...' if len(grids) > 12 else ''}): "
                                                    "give the point's basic coordinates instead")
        return uset.loc[(int(reference), 1), ["x", "y", "z"]].to_numpy(dtype=float)
    return np.array(v.vector(reference, f"{label}: reference", 3))


def rigidized(uset_b: Any, maa: np.ndarray, kaa: np.ndarray, b: np.ndarray, point: np.ndarray,
              where: str) -> CraigBampton:
    """The a-set model with its boundary DOF ``b`` (mask) moving rigidly with ``point``.

    ``uset_b`` is the boundary's USET table (rows in the a-set order of ``b``);
    every other a-set DOF is a modal coordinate.
    """
    nastran = _nastran()
    q = ~b
    if maa.shape != (b.size, b.size) or kaa.shape != maa.shape:
        raise ModelError(where, f"the mass {maa.shape} and stiffness {kaa.shape} matrices do not match the "
                                f"a-set of {b.size} DOF")
    if not b.any() or not q.any():
        raise ModelError(where, f"{int(b.sum())} boundary and {int(q.sum())} modal DOF: a Craig–Bampton "
                                "model needs both (a b-set and a q-set of SPOINTs)")
    rb = np.asarray(nastran.rbgeom_uset(uset_b, point))
    if np.linalg.matrix_rank(rb) < 6:
        raise ModelError(where, "the boundary cannot carry all six rigid motions (its grids are collinear or "
                                "their DOF too few): it cannot be rigidized to one point")
    t = np.zeros((b.size, 6 + int(q.sum())))
    t[np.ix_(b, range(6))] = rb
    t[q, 6:] = np.eye(int(q.sum()))
    grids = tuple(int(g) for g in uset_b.index.get_level_values(0).unique())
    return CraigBampton(t.T @ maa @ t, t.T @ kaa @ t, point, grids, where)


def load_nas2cam(path: str | os.PathLike[str], *, superelement: int | None = None,
                 reference: Sequence[float] | int, name: str | None = None) -> CraigBampton:
    """The Craig–Bampton model of one superelement of an ``nas2cam`` run, rigidized to ``reference``.

    Parameters
    ----------
    path : str or os.PathLike
        The ``.op2`` file (its ``.op4`` beside it, same base name).
    superelement : int, optional
        The superelement ID; required when the run holds more than one
        besides the residual (0).
    reference : (3,) sequence of float, or int
        P, the attachment point, in the model's basic frame, file length
        unit; or the ID of the grid at P.
    name : str, optional
        Names the appendage in messages.

    Returns
    -------
    CraigBampton
        Not yet checked (see :meth:`CraigBampton.check`).
    """
    nastran, base, label = _opened(path, name, (".op2", ".op4"), "an nas2cam run")
    nas = nastran.op2.rdnas2cam(base)
    found = sorted(int(s) for s in nas["maa"] if int(s) != 0)
    if superelement is None:
        if len(found) != 1:
            raise ModelError(f"{label}: superelement", f"the run holds superelements {found}: name one")
        superelement = found[0]
    if superelement not in found:
        raise ModelError(f"{label}: superelement", f"no superelement {superelement} in this run (it holds {found})")
    where = f"{label[:-1]}, superelement {superelement})" if name else f"{label}, superelement {superelement}"
    uset = nas["uset"][superelement]
    point = _point(reference, uset, label)
    b = np.asarray(nastran.mksetpv(uset, "a", "b"), dtype=bool)
    uset_b = uset.iloc[np.asarray(nastran.mksetpv(uset, "p", "b"), dtype=bool)]
    return rigidized(uset_b, np.asarray(nas["maa"][superelement]), np.asarray(nas["kaa"][superelement]), b,
                     point, where)


def load_extseout(path: str | os.PathLike[str], *, reference: Sequence[float] | int,
                  name: str | None = None) -> CraigBampton:
    """The Craig–Bampton model of an ``EXTSEOUT`` export, rigidized to ``reference``.

    ``path`` is the ``.asm`` file, with the ``.pch`` and the ``.op4`` (MXX,
    KXX) beside it, same base name; ``reference`` (a boundary grid's ID, or
    coordinates) and ``name`` as for :func:`load_nas2cam`, and the result too.
    """
    nastran, base, where = _opened(path, name, (".asm", ".pch", ".op4"), "an EXTSEOUT export")
    uset, _, b = nastran.asm2uset(base + ".asm")
    point = _point(reference, uset, where)
    matrices = nastran.op4.read(base + ".op4")
    missing = [m for m in ("mxx", "kxx") if m not in matrices]
    if missing:
        raise ModelError(where, f"{base}.op4 holds no {' or '.join(m.upper() for m in missing)}: export the "
                                "matrices with EXTSEOUT(..., MATOP4=unit)")
    b = np.asarray(b, dtype=bool)
    return rigidized(uset.iloc[b], np.asarray(matrices["mxx"]), np.asarray(matrices["kxx"]), b, point, where)
