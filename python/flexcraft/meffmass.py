"""Modal tables from a Nastran ``.f06``: real eigenvalues, participation factors, rigid mass.

For appendages whose structures team sends only the printed output of a
fixed-base (cantilevered) SOL 103 run with::

    PARAM,GRDPNT,g               $ rigid mass about the attachment grid g
    MEFFMASS(GRID=g,PARTFAC,SUMMARY) = YES

three tables are read: the real eigenvalues (pyyeti's ``rdeigen``), the grid
point weight generator's 6 × 6 rigid mass about g (pyyeti's ``rdgpwg``; it
prints weight, so it is multiplied by WTMASS) and the modal participation
factors, which no library reads, by the parser here. The participation table
comes as a block of T1, T2, T3 and a block of R1, R2, R3 columns (or one block
of all six), rows ``MODE FREQUENCY values...``, across page breaks.

What this route cannot do:

- Effective masses alone (``MEFFM``, ``FRACSUM``) are squares: they lose the
  signs of the cross-axis coupling (a mode that moves Ty and Rz together),
  which the attitude dynamics need. Without the participation factors the file
  is refused.
- A free-free run's elastic modes are orthogonal to rigid motion: their
  participation is zero and they are not the modes of an appendage fixed to a
  hub. Tables with rigid-body (zero-frequency) modes are refused.
- It cannot check what the Craig–Bampton route checks in the matrices (K_bq,
  grounding): the printed tables do not hold them. The boundary must be a
  single grid, the reference point of both tables.
- Printed values carry seven significant digits: the model agrees with the
  matrices' to about 1e-6.
"""

from __future__ import annotations

import os
import re
from typing import Any

import numpy as np

from flexcraft import _fe_checks, _fe_units
from flexcraft import _validate as v
from flexcraft.errors import ModelError

__all__ = ["read_meffmass"]

# Printed generalized masses (seven digits) off 1 by more than this are not a
# mass normalisation.
PRINTED_RTOL = 1e-5
# A gap of this much in ω² below the lowest modes marks them as rigid-body modes
# (a frequency ratio of 1000): no cantilevered appendage spans that between
# its first two modes, every free-free run does.
RIGID_GAP = 1e-6

_NUMBER = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eEdD][-+]?\d+)?$")
_T, _R = ("T1", "T2", "T3"), ("R1", "R2", "R3")


def participation_factors(lines: list[str], where: str) -> dict[int, np.ndarray]:
    """Mode number -> (frequency, Tx, Ty, Tz, Rx, Ry, Rz) from the f06's participation tables.

    Raises
    ------
    ModelError
        If there is no participation table, a block is missing, or a mode
        appears twice (several subcases or superelements in one file).
    """
    blocks: dict[str, dict[int, list[float]]] = {"T": {}, "R": {}}
    in_table, columns = False, None
    for number, line in enumerate(lines, start=1):
        upper = line.upper()
        if "MODAL" in upper and not any(ch.isdigit() for ch in upper):
            in_table = "PARTICIPATION FACTORS" in upper and "RATIO" not in upper
            columns = None
            continue
        if not in_table:
            continue
        tokens = line.split()
        if set(_T) <= set(tokens):
            columns = ("T", "R") if set(_R) <= set(tokens) else ("T",)
        elif set(_R) <= set(tokens):
            columns = ("R",)
        if columns is None or not tokens or not tokens[0].isdigit() or not all(_NUMBER.match(t) for t in tokens):
            continue
        values = [float(t.replace("D", "E").replace("d", "e")) for t in tokens[1:]]
        if len(values) != 1 + 3 * len(columns):
            raise ModelError(f"{where}: line {number}", f"a participation row needs a frequency and "
                                                        f"{3 * len(columns)} factors, got {len(values) - 1}")
        mode = int(tokens[0])
        for k, block in enumerate(columns):
            if mode in blocks[block]:
                raise ModelError(f"{where}: line {number}", f"mode {mode} appears twice in the participation "
                                                            "factors: give a file with one subcase and superelement")
            blocks[block][mode] = [values[0], *values[1 + 3 * k : 4 + 3 * k]]
    if not blocks["T"] and not blocks["R"]:
        raise ModelError(where, "no MODAL PARTICIPATION FACTORS table: request MEFFMASS(PARTFAC) (effective "
                                "masses alone lose the signs of the cross-axis coupling the dynamics need)")
    if blocks["T"].keys() != blocks["R"].keys():
        missing = sorted(set(blocks["T"]) ^ set(blocks["R"]))
        raise ModelError(where, f"the translational and rotational participation tables list different modes "
                                f"(e.g. mode {missing[0]}): both blocks are needed")
    return {m: np.array(blocks["T"][m] + blocks["R"][m][1:]) for m in sorted(blocks["T"])}


def _eigenvalues(name: str, where: str) -> np.ndarray:
    from pyyeti.nastran import bulk

    tables = bulk.rdeigen(name, use_pandas=False)
    if not tables:
        raise ModelError(where, "no REAL EIGENVALUES table: the file must be the f06 of a SOL 103 run")
    if len(tables) != 1:
        raise ModelError(where, f"eigenvalue tables of superelements {sorted(tables)}: give one superelement's run")
    (table,) = tables.values()
    return np.asarray(table)


def _check_cantilevered(lam: np.ndarray, where: str) -> None:
    """Refuse rigid-body modes: a free-free run (or an incompletely fixed base)."""
    order = np.sort(lam)
    k = min(6, order.size - 1)
    gaps = order[:k] < RIGID_GAP * order[1 : k + 1]
    if order[0] <= 0 or gaps.any():
        n = int(np.nonzero(gaps)[0].max()) + 1 if gaps.any() else int(np.sum(order <= 0))
        raise ModelError(where, f"{n} rigid-body mode(s) (eigenvalue {order[0]:.3g}): this is a free-free table, "
                                "whose elastic modes do not participate in rigid motion; run the fixed-base modes "
                                "(the attachment grid constrained in all six DOF)")


def read_meffmass(path: str | os.PathLike[str], *, units: str = "m-kg-s", wtmass: float = 1.0,
                  grid: int | None = None, name: str | None = None) -> dict[str, Any]:
    """Read a cantilevered appendage's modal table from a Nastran ``.f06``.

    Parameters
    ----------
    path : str or os.PathLike
        The ``.f06`` of a fixed-base SOL 103 run with ``PARAM,GRDPNT,g`` and
        ``MEFFMASS(GRID=g,PARTFAC,SUMMARY)``, g the attachment grid (see
        :mod:`flexcraft.meffmass` for what this route cannot do).
    units : str
        The run's unit system, e.g. ``"mm-kg-s"`` (see
        :data:`flexcraft._fe_units.UNIT_SYSTEMS`). Default SI.
    wtmass : float
        The run's ``PARAM,WTMASS`` (the weight generator prints mass / WTMASS).
    grid : int, optional
        The attachment grid g: the weight generator's reference point must be
        it (0 is the basic origin). Default: whatever it is.
    name : str, optional
        Names the appendage in messages.

    Returns
    -------
    dict
        ``mass``, ``center_of_mass``, ``inertia``, ``frequencies_hz`` and
        ``participation``, SI, about g in the basic axes: as
        :func:`flexcraft.read_craig_bampton` returns.

    Raises
    ------
    ModelError
        If pyyeti is missing; a table is missing (participation factors, the
        weight generator, eigenvalues) or repeated; the modes have rigid-body
        (zero) frequencies (a free-free table); generalized masses are not 1;
        the two tables' frequencies disagree; the weight generator's reference
        point is not ``grid``; the rigid mass is not a rigid body's.
    FileNotFoundError
        If the file is missing.

    Warns
    -----
    ModelWarning
        Near-repeated modes; mass and size that make no physical sense in the
        declared units.
    """
    file = os.fspath(path)
    where = f"{name} ({os.path.basename(file)})" if name else os.path.basename(file)
    if not os.path.isfile(file):
        raise FileNotFoundError(f"{file}: no such f06 file")
    length, mass_unit = _fe_units.unit_system(units, f"{where}: units")
    wtmass = v.number(wtmass, f"{where}: wtmass", "> 0")
    try:
        from pyyeti.nastran import bulk
    except ImportError:
        raise ModelError(None, "reading Nastran output needs pyyeti: pip install 'flexcraft[nastran]'") from None
    with open(file, encoding="utf-8", errors="replace") as f:
        lines = f.read().splitlines()
    factors = participation_factors(lines, where)
    eig = _eigenvalues(file, where)
    _check_cantilevered(eig[:, 2], where)
    by_mode = {int(r[0]): r for r in eig}
    for mode, row in factors.items():
        if mode not in by_mode:
            raise ModelError(where, f"mode {mode} has participation factors but no eigenvalue")
        cycles, genmass = by_mode[mode][4], by_mode[mode][5]
        if abs(genmass - 1) > PRINTED_RTOL:
            raise ModelError(where, f"mode {mode}'s generalized mass is {genmass:g}, not 1: the modes must be "
                                    "mass-normalised (EIGRL NORM=MASS, the default)")
        if abs(row[0] - cycles) > PRINTED_RTOL * cycles:
            raise ModelError(where, f"mode {mode} is at {row[0]:g} Hz in the participation factors but "
                                    f"{cycles:g} Hz among the eigenvalues: the tables are of different runs")
    m0, _, refpt, _ = bulk.rdgpwg(file)
    if m0 is None:
        raise ModelError(where, "no grid point weight generator table: add PARAM,GRDPNT,g (g the attachment grid)")
    if grid is not None and refpt != grid:
        raise ModelError(f"{where}: grid", f"the weight generator's reference point is {refpt}, not {grid}: the "
                                           f"rigid mass is about another point (set PARAM,GRDPNT,{grid})")
    rigid = _fe_units.rigid_mass_to_si(np.asarray(m0) * wtmass, length, mass_unit)
    mass, com, inertia = _fe_checks.mass_properties(rigid, where)
    data = np.array(list(factors.values()))
    gamma = _fe_units.participation_to_si(data[:, 1:].T, length, mass_unit)
    freqs = np.array([by_mode[m][4] for m in factors])
    _fe_checks.warn_repeated(freqs, where)
    _fe_checks.warn_implausible(mass, com, inertia, where)
    return {
        "mass": mass,
        "center_of_mass": com.tolist(),
        "inertia": inertia.tolist(),
        "frequencies_hz": freqs.tolist(),
        "participation": gamma.tolist(),
    }
