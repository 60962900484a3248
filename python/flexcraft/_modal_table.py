"""Modal tables of FE-derived appendages: CSV or JSON files of cantilevered modes.

A ``[[modal_appendage]]`` table may name a ``modes_file`` instead of giving
``frequencies_hz`` and ``participation`` inline; :func:`read_modes` reads it.

CSV: a header row ``frequency_hz, Tx, Ty, Tz, Rx, Ry, Rz`` (any order, an
optional ``mode`` column is ignored), one row per mode; lines starting with
``#`` are comments. The participation factors are those of the mass-normalised
cantilevered modes about the attachment point, in the appendage frame (kg^½
for Tx..Tz, kg^½·m for Rx..Rz), as NASTRAN's modal participation factors.

JSON: an object with ``frequencies_hz`` (m,) and ``participation`` (6 rows of
m), and optionally the rigid mass properties ``mass``, ``center_of_mass`` and
``inertia`` (about the centre of mass, appendage frame).
"""

from __future__ import annotations

import csv
import json
import os
from collections.abc import Mapping
from typing import Any

from flexcraft import _validate as v
from flexcraft.errors import ModelError

__all__ = ["read_modes"]

_COLUMNS = ("frequency_hz", "Tx", "Ty", "Tz", "Rx", "Ry", "Rz")
_JSON_KEYS = ("frequencies_hz", "participation", "mass", "center_of_mass", "inertia")


def _csv(text: str, name: str) -> dict[str, Any]:
    kept = [(n, line) for n, line in enumerate(text.splitlines(), start=1)
            if line.strip() and not line.lstrip().startswith("#")]
    numbers = [n for n, _ in kept]
    rows = list(csv.reader(line for _, line in kept))
    if not rows:
        raise ModelError(name, f"no header row: expected the columns {', '.join(_COLUMNS)}")
    header = [h.strip() for h in rows[0]]
    by_lower = {h.lower(): i for i, h in enumerate(header)}
    index = {}
    for col in _COLUMNS:
        if col.lower() not in by_lower:
            raise ModelError(name, f"missing column {col!r}: expected the columns {', '.join(_COLUMNS)}")
        index[col] = by_lower[col.lower()]
    for h in header:
        if h.lower() not in {c.lower() for c in (*_COLUMNS, "mode")}:
            raise ModelError(name, f"unknown column {h!r}; {v.did_you_mean(h, (*_COLUMNS, 'mode'))}")
    if len(rows) == 1:
        raise ModelError(name, "no modes: add one row per mode under the header")
    values: dict[str, list[float]] = {c: [] for c in _COLUMNS}
    for r, row in zip(numbers[1:], rows[1:]):
        if len(row) != len(header):
            raise ModelError(f"{name}: line {r}", f"has {len(row)} values, the header {len(header)}")
        for col in _COLUMNS:
            cell = row[index[col]].strip()
            try:
                values[col].append(float(cell))
            except ValueError:
                raise ModelError(f"{name}: line {r}, {col}", f"must be a number, got {cell!r}") from None
    return {
        "frequencies_hz": values["frequency_hz"],
        "participation": [values[c] for c in _COLUMNS[1:]],
    }


def _json(text: str, name: str) -> dict[str, Any]:
    try:
        data = json.loads(text)
    except json.JSONDecodeError as err:
        raise ModelError(name, f"invalid JSON: {err}") from err
    table = v.table(data, name, "a JSON object")
    v.check_keys(table, name, _JSON_KEYS, ("frequencies_hz", "participation"))
    return dict(table)


def read_modes(path: str | os.PathLike[str]) -> dict[str, Any]:
    """Read the cantilevered modes of an FE-derived appendage from a CSV or JSON file.

    Parameters
    ----------
    path : str or os.PathLike
        A ``.csv`` or ``.json`` file (format in :mod:`flexcraft._modal_table`).

    Returns
    -------
    dict
        ``frequencies_hz`` (list of m floats, Hz) and ``participation`` (6 lists
        of m floats, rows Tx, Ty, Tz, Rx, Ry, Rz), plus whichever of ``mass``,
        ``center_of_mass`` and ``inertia`` a JSON file gives: keyword arguments
        of :class:`flexcraft.ModalAppendage`. Values are validated when the
        appendage becomes part of a spacecraft.

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    ModelError
        For another extension, a missing or unknown column or key, or a cell
        that is not a number (the message names the file, line and column).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> f = pathlib.Path(tempfile.mkdtemp()) / "modes.csv"
    >>> _ = f.write_text("frequency_hz,Tx,Ty,Tz,Rx,Ry,Rz\\n0.5,0,1.2,0,0,0,3.1\\n")
    >>> read_modes(f)["participation"][1]
    [1.2]
    """
    name = os.fspath(path)
    ext = os.path.splitext(name)[1].lower()
    if ext not in (".csv", ".json"):
        raise ModelError(name, f"a modes file must end in .csv or .json, got {ext or 'no extension'!r}")
    with open(name, encoding="utf-8") as f:
        text = f.read()
    return _csv(text, name) if ext == ".csv" else _json(text, name)


def with_modes_file(table: Any, path: str, directory: str | os.PathLike[str] | None) -> Any:
    """A ``[[modal_appendage]]`` table with its ``modes_file`` read in (others unchanged).

    A relative ``modes_file`` is taken from ``directory`` (the spacecraft
    file's). Keys the table gives itself win over a JSON file's mass
    properties; giving ``frequencies_hz`` or ``participation`` both inline and
    in the file is an error.
    """
    if not isinstance(table, Mapping) or "modes_file" not in table:
        return table
    ref = table["modes_file"]
    where = f"{path}.modes_file"
    if not isinstance(ref, str) or not ref.strip():
        raise ModelError(where, f"must be the name of a .csv or .json file, got {v.show(ref)}")
    for key in ("frequencies_hz", "participation"):
        if key in table:
            raise ModelError(f"{path}.{key}", "given both inline and in modes_file; keep one")
    file = ref if os.path.isabs(ref) or directory is None else os.path.join(directory, ref)
    try:
        modes = read_modes(file)
    except FileNotFoundError:
        raise ModelError(where, f"no such file: {file}") from None
    return {**modes, **{k: val for k, val in table.items() if k != "modes_file"}}
