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

import os
from collections.abc import Sequence
from typing import Any

import numpy as np

from flexcraft import _validate as v
from flexcraft.craig_bampton import CraigBampton
from flexcraft.errors import ModelError

__all__ = ["load_extseout", "load_nas2cam"]


def _nastran() -> Any:
    try:
        from pyyeti import nastran
        from pyyeti.nastran import op2, op4  # noqa: F401 (loads the submodules)
    except ImportError:
        raise ModelError(None, "reading Nastran output needs pyyeti: pip install 'flexcraft[nastran]'") from None
    return nastran


def _opened(path: str | os.PathLike[str], name: str | None, reference: Sequence[float],
            extensions: tuple[str, ...], what: str) -> tuple[Any, str, str, np.ndarray]:
    """pyyeti's nastran package, the files' base name, the label for messages and
    the reference point, once every file of the export is there."""
    nastran = _nastran()
    file = os.fspath(path)
    base = file[: -len(extensions[0])] if file.lower().endswith(extensions[0]) else file
    label = f"{name} ({os.path.basename(file)})" if name else os.path.basename(file)
    for ext in extensions:
        if not os.path.isfile(base + ext):
            raise FileNotFoundError(f"{base + ext}: {what}'s {ext} file is needed")
    return nastran, base, label, np.array(v.vector(reference, f"{label}: reference", 3))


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
                 reference: Sequence[float], name: str | None = None) -> CraigBampton:
    """The Craig–Bampton model of one superelement of an ``nas2cam`` run, rigidized to ``reference``.

    Parameters
    ----------
    path : str or os.PathLike
        The ``.op2`` file (its ``.op4`` beside it, same base name).
    superelement : int, optional
        The superelement ID; required when the run holds more than one
        besides the residual (0).
    reference : (3,) sequence of float
        P, the attachment point, in the model's basic frame, file length unit.
    name : str, optional
        Names the appendage in messages.

    Returns
    -------
    CraigBampton
        Not yet checked (see :meth:`CraigBampton.check`).
    """
    nastran, base, label, point = _opened(path, name, reference, (".op2", ".op4"), "an nas2cam run")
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
    b = np.asarray(nastran.mksetpv(uset, "a", "b"), dtype=bool)
    uset_b = uset.iloc[np.asarray(nastran.mksetpv(uset, "p", "b"), dtype=bool)]
    return rigidized(uset_b, np.asarray(nas["maa"][superelement]), np.asarray(nas["kaa"][superelement]), b,
                     point, where)


def load_extseout(path: str | os.PathLike[str], *, reference: Sequence[float],
                  name: str | None = None) -> CraigBampton:
    """The Craig–Bampton model of an ``EXTSEOUT`` export, rigidized to ``reference``.

    Parameters
    ----------
    path : str or os.PathLike
        The ``.asm`` file, with the ``.pch`` and the ``.op4`` (MXX, KXX) beside
        it, same base name.
    reference : (3,) sequence of float
        P, the attachment point, in the model's basic frame, file length unit.
    name : str, optional
        Names the appendage in messages.

    Returns
    -------
    CraigBampton
        Not yet checked (see :meth:`CraigBampton.check`).
    """
    nastran, base, where, point = _opened(path, name, reference, (".asm", ".pch", ".op4"), "an EXTSEOUT export")
    uset, _, b = nastran.asm2uset(base + ".asm")
    matrices = nastran.op4.read(base + ".op4")
    missing = [m for m in ("mxx", "kxx") if m not in matrices]
    if missing:
        raise ModelError(where, f"{base}.op4 holds no {' or '.join(m.upper() for m in missing)}: export the "
                                "matrices with EXTSEOUT(..., MATOP4=unit)")
    b = np.asarray(b, dtype=bool)
    return rigidized(uset.iloc[b], np.asarray(matrices["mxx"]), np.asarray(matrices["kxx"]), b, point, where)
