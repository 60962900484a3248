"""Writes the tables of a Nastran SOL 103 ``.f06`` (test data for flexcraft.meffmass).

The layouts are those of MSC/NX Nastran: the real eigenvalue table as NX prints
it (pyyeti's ``rdeigen`` reads it), the grid point weight generator's as in
pyyeti's own test output (its ``rdgpwg`` reads it) and the MEFFMASS tables with
the column ends of MSC Nastran's (mode 4, frequency 20, then 18 per value),
with a page break inside the participation factors.
"""

from __future__ import annotations

import numpy as np

_PAGE = "1    OUTBOARD" + " " * 62 + "DECEMBER 22, 2026  NX NASTRAN  5/ 1/14   PAGE {:5d}"
_EIGEN_HEAD = [
    " " * 46 + "R E A L   E I G E N V A L U E S",
    "   MODE    EXTRACTION      EIGENVALUE            RADIANS             CYCLES            GENERALIZED"
    "         GENERALIZED",
    "    NO.       ORDER                                                                       MASS"
    "              STIFFNESS",
]


def _matrix_rows(rows: np.ndarray, indent: int) -> list[str]:
    return [" " * indent + "*" + "".join(f"{x:14.6E}" for x in r) + " *" for r in rows]


def _gpwg(rigid: np.ndarray) -> list[str]:
    mass = rigid[0, 0]
    cx = rigid[3:, :3] / mass
    cg = np.array([cx[2, 1], cx[0, 2], cx[1, 0]])
    skew = rigid[3:, :3] / mass
    i_cg = rigid[3:, 3:] + mass * skew @ skew
    lines = [" " * 27 + "O U T P U T   F R O M   G R I D   P O I N T   W E I G H T   G E N E R A T O R",
             "0" + " " * 53 + "REFERENCE POINT =        0", " " * 64 + "M O"]
    lines += _matrix_rows(rigid, 22)
    lines += [" " * 65 + "S", *_matrix_rows(np.eye(3), 43), " " * 31 + "DIRECTION",
              " " * 26 + "MASS AXIS SYSTEM (S)     MASS              X-C.G.        Y-C.G.        Z-C.G."]
    for axis in "XYZ":
        lines.append(" " * 34 + f"{axis}{mass:23.6E}{cg[0]:18.6E}{cg[1]:14.6E}{cg[2]:14.6E}")
    lines += [" " * 64 + "I(S)", *_matrix_rows(i_cg, 43)]
    return lines


def _modal_table(title: str, subtitle: str, labels: tuple[str, ...], freqs: np.ndarray,
                 values: np.ndarray, page: list[int], break_after: int | None) -> list[str]:
    head = [" " * 43 + title, " " * 37 + subtitle,
            "  MODE       FREQUENCY" + "".join(f"{lab:>18}" for lab in labels), "   NO."]
    lines = list(head)
    for i, (f, row) in enumerate(zip(freqs, values)):
        if break_after is not None and i == break_after:
            page[0] += 1
            lines += [_PAGE.format(page[0]), " ", *head]
        lines.append(f"{i + 1:4d}{f:16.6E}" + "".join(f"{x:18.6E}" for x in row))
    return lines


def write_f06(path, frequencies_hz, participation, rigid_mass, *, eigenvalues=None, partfac="blocks"):
    """Write an f06 holding a SOL 103 run's eigenvalues, GPWG and MEFFMASS tables.

    ``participation`` is 6 × m (rows T1..R3), ``rigid_mass`` 6 × 6, both in the
    run's units; ``eigenvalues`` (default (2πf)²) may hold rigid-body modes;
    ``partfac`` prints the participation factors in a translational and a
    rotational block (``"blocks"``), in one block of six columns (``"one"``) or
    not at all (None: effective masses only).
    """
    freqs = np.asarray(frequencies_hz, dtype=float)
    gamma = np.asarray(participation, dtype=float)
    lam = (2 * np.pi * freqs) ** 2 if eigenvalues is None else np.asarray(eigenvalues, dtype=float)
    page = [1]
    lines = [_PAGE.format(page[0]), " ", *_gpwg(np.asarray(rigid_mass, dtype=float))]
    page[0] += 1
    lines += [_PAGE.format(page[0]), " ", *_EIGEN_HEAD]
    for i, x in enumerate(lam):
        omega = np.sqrt(abs(x))
        lines.append(f"{i + 1:9d}{i + 1:10d}{x:20.6E}{omega:20.6E}{omega / (2 * np.pi):20.6E}{1.0:20.6E}{x:20.6E}")
    half = len(freqs) // 2
    blocks = {"blocks": (("(FOR TRANSLATIONAL DEGREES OF FREEDOM)", ("T1", "T2", "T3"), gamma[:3]),
                         ("(FOR ROTATIONAL DEGREES OF FREEDOM)", ("R1", "R2", "R3"), gamma[3:])),
              "one": (("", ("T1", "T2", "T3", "R1", "R2", "R3"), gamma),), None: ()}
    for subtitle, labels, rows in blocks[partfac]:
        page[0] += 1
        lines += [_PAGE.format(page[0]), " "]
        lines += _modal_table("MODAL PARTICIPATION FACTORS", subtitle, labels, freqs, rows.T, page, half)
    page[0] += 1
    lines += [_PAGE.format(page[0]), " "]
    lines += _modal_table("MODAL EFFECTIVE MASS", "(FOR TRANSLATIONAL DEGREES OF FREEDOM)", ("T1", "T2", "T3"),
                          freqs, (gamma[:3] ** 2).T, page, None)
    with open(path, "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")
