"""``[[modal_appendage]]`` tables whose modes come from Nastran output.

``craig_bampton = { file = "nas2cam.op2", superelement = 101, reference = [600,
150, 150], units = "mm-kg-s" }`` reads a Craig–Bampton model (an ``nas2cam``
``.op2`` or an ``EXTSEOUT`` ``.asm``; :func:`flexcraft.read_craig_bampton`); ``meffmass = { file = "modes.f06",
grid = 27, units = "mm-kg-s", wtmass = 1.0 }`` the printed tables of a fixed-base run
(:func:`flexcraft.read_meffmass`). Either supplies ``mass``,
``center_of_mass``, ``inertia``, ``frequencies_hz`` and ``participation``,
which the table may then not give itself.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import Any

from flexcraft import _validate as v
from flexcraft.errors import ModelError

_SOURCES = {
    "craig_bampton": (("file", "reference", "superelement", "units"), ("file", "reference")),
    "meffmass": (("file", "units", "wtmass", "grid"), ("file",)),
}
_SUPPLIED = ("mass", "center_of_mass", "inertia", "frequencies_hz", "participation", "modes_file")


def _read(kind: str, spec: Mapping[str, Any], file: str, name: str) -> dict[str, Any]:
    from flexcraft.craig_bampton import read_craig_bampton
    from flexcraft.meffmass import read_meffmass

    options = {k: val for k, val in spec.items() if k != "file"}
    if kind == "craig_bampton":
        return read_craig_bampton(file, name=name, **options)
    return read_meffmass(file, name=name, **options)


def with_fe_source(table: Any, path: str, directory: str | os.PathLike[str] | None) -> Any:
    """A ``[[modal_appendage]]`` table with its ``craig_bampton`` or ``meffmass`` read in.

    A relative ``file`` is taken from ``directory`` (the spacecraft file's).
    Tables without either key are returned unchanged.
    """
    if not isinstance(table, Mapping):
        return table
    given = [k for k in _SOURCES if k in table]
    if not given:
        return table
    if len(given) > 1:
        raise ModelError(f"{path}.{given[1]}", f"given with {given[0]}: keep one source of modes")
    kind = given[0]
    for key in _SUPPLIED:
        if key in table:
            raise ModelError(f"{path}.{key}", f"given both inline and by {kind}; keep one")
    where = f"{path}.{kind}"
    spec = v.table(table[kind], where, "an inline table, e.g. { file = ..., units = ... }")
    allowed, required = _SOURCES[kind]
    v.check_keys(spec, where, allowed, required)
    ref = spec["file"]
    if not isinstance(ref, str) or not ref.strip():
        raise ModelError(f"{where}.file", f"must be a file name, got {v.show(ref)}")
    file = ref if os.path.isabs(ref) or directory is None else os.path.join(directory, ref)
    name = table.get("name") if isinstance(table.get("name"), str) else path
    try:
        modes = _read(kind, spec, file, name)
    except FileNotFoundError as err:
        raise ModelError(f"{where}.file", str(err)) from None
    return {**modes, **{k: val for k, val in table.items() if k != kind}}
