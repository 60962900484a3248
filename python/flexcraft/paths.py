"""Parameter paths: naming one number of a spacecraft, or the same number of many elements.

A path reads ``kind[element].field[index]...``:

- ``kind`` is ``hub`` (no brackets) or an element kind (``solar_panel``,
  ``platform``, ``hinged_panel``); ``spacecraft.name`` and
  ``spacecraft.translation`` name the top-level settings.
- ``element`` is an index (``solar_panel[1]``), an element name
  (``solar_panel[wing+y]``, ``hinged_panel[hinged_panel[0]]``; a name with
  unbalanced or nested brackets can only be reached by index),
  or ``*`` for every element of the kind (``solar_panel[*]``).
- ``field`` is a file key (:data:`flexcraft.spacecraft.LAYOUT`), and one index
  per dimension picks a vector component or matrix entry
  (``solar_panel[0].masses[2]``, ``hub.inertia[2][2]``).

:func:`resolve` turns a path into indices of
:attr:`flexcraft.spacecraft.FlatDescription.params`, which is how the dynamic
portrait tells the Rust core what to sweep.

Examples
--------
>>> from flexcraft.spacecraft import loads
>>> sc = loads('''
... [hub]
... mass = 1000.0
... inertia = [[900, 0, 0], [0, 800, 0], [0, 0, 600]]
... ''')
>>> resolve(sc, "hub.inertia[2][2]")
(9,)
>>> resolve(sc, "hub.inertia[0][1]")  # symmetric: [1][0] moves with it
(2, 4)
>>> describe(sc, "hub.mass")
'hub.mass (kg)'
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from flexcraft import _validate as v
from flexcraft.errors import ModelError
from flexcraft._layout import ARRAY_ATTRIBUTES, LAYOUT, Field

if TYPE_CHECKING:
    from flexcraft.spacecraft import Spacecraft

__all__ = ["Target", "assign", "describe", "locate", "resolve"]

_PATH = re.compile(
    # A selector may hold one level of brackets, for default names like "solar_panel[0]".
    r"(?P<kind>[A-Za-z_]\w*)(?:\[(?P<selector>(?:[^\[\]]|\[[^\[\]]*\])*)\])?"
    r"\.(?P<field>[A-Za-z_]\w*)(?P<index>(?:\[[^\]]*\])*)"
)
_EXAMPLES = "e.g. solar_panel[0].masses[2], solar_panel[*].lengths[0] or hub.inertia[2][2]"
_SINGLE = ("spacecraft", "hub")


@dataclass(frozen=True)
class Target:
    """What a path addresses, checked against a spacecraft.

    Attributes
    ----------
    path : str
        The path as written, without surrounding whitespace.
    kind : str
        ``"spacecraft"``, ``"hub"`` or an element kind.
    elements : tuple of int
        Indices of the addressed elements within their kind (``(0,)`` for the
        hub and the spacecraft).
    field : str
        The file key.
    index : tuple of int
        The indices given after the field; ``()`` for a scalar or a whole field.
    shape : tuple of int or None
        The field's shape; ``None`` for a non-numeric field (names, translation).
    symmetric : bool
        The field is a symmetric matrix, so entry [i][j] comes with [j][i].
    unit : str or None
        The field's unit; ``None`` for a non-numeric field.
    """

    path: str
    kind: str
    elements: tuple[int, ...]
    field: str
    index: tuple[int, ...]
    shape: tuple[int, ...] | None
    symmetric: bool
    unit: str | None


def _count(n: int, kind: str) -> str:
    noun = kind.replace("_", " ")
    return f"no {noun}s" if n == 0 else f"{n} {noun}" + ("s" if n != 1 else "")


def _select(sc: Spacecraft, kind: str, selector: str | None, prefix: str) -> tuple[int, ...]:
    """Indices of the elements of ``kind`` that ``selector`` picks."""
    if kind in _SINGLE:
        if selector is not None:
            raise ModelError(prefix, f"there is only one {kind}; write {kind}.<field> without brackets")
        return (0,)
    if kind not in ARRAY_ATTRIBUTES:
        raise ModelError(kind, f"unknown element kind; {v.did_you_mean(kind, (*_SINGLE, *ARRAY_ATTRIBUTES))}")
    items = getattr(sc, ARRAY_ATTRIBUTES[kind])
    if selector is None:
        raise ModelError(kind, f"say which {kind}: {kind}[0], {kind}[<name>] or {kind}[*]")
    selector = selector.strip()
    if not items:
        raise ModelError(prefix, f"the spacecraft has {_count(0, kind)}")
    if selector == "*":
        return tuple(range(len(items)))
    if selector.isdigit():
        if int(selector) >= len(items):
            raise ModelError(prefix, f"the spacecraft has {_count(len(items), kind)}")
        return (int(selector),)
    names = [el.name for el in items]
    if selector not in names:
        raise ModelError(prefix, f"no {kind} is named {selector!r}; {v.did_you_mean(selector, names)}")
    return (names.index(selector),)


def _field(sc: Spacecraft, kind: str, element: int, name: str, prefix: str) -> Field | None:
    """The field ``name`` of one element (``None`` for a non-numeric field)."""
    if kind == "spacecraft":
        layout: tuple[Field, ...] = ()
        textual = ("name", "translation")
    elif kind == "hub":
        layout, textual = LAYOUT["hub"], ()
    else:
        layout, textual = getattr(sc, ARRAY_ATTRIBUTES[kind])[element].layout(), ("name",)
    fields = {f.name: f for f in layout}
    if name in textual:
        return None
    if name not in fields:
        raise ModelError(
            f"{prefix}.{name}", f"unknown field of {kind}; {v.did_you_mean(name, [*textual, *fields])}"
        )
    return fields[name]


def _indices(text: str, field: Field | None, where: str) -> tuple[int, ...]:
    """Parse ``[i][j]...`` after a field and check it against the field's shape."""
    raw = re.findall(r"\[([^\]]*)\]", text)
    if not raw:
        return ()
    if field is None:
        raise ModelError(where + text, "this field is not numeric and takes no index")
    shape = field.shape
    if len(raw) > len(shape):
        what = "a scalar; remove the index" if not shape else f"{_shape(shape)}; give {_n_indices(len(shape))}"
        raise ModelError(where + text, f"{field.name} is {what}")
    out = []
    for item, size in zip(raw, shape):
        where += f"[{item}]"
        item = item.strip()
        if not item.isdigit():
            raise ModelError(where, f"index must be an integer 0..{size - 1}, got {item!r}")
        if int(item) >= size:
            raise ModelError(where, f"index {item} out of range: {field.name} is {_shape(shape)} (0..{size - 1})")
        out.append(int(item))
    return tuple(out)


def _n_indices(n: int) -> str:
    return "one index" if n == 1 else f"{n} indices"


def _shape(shape: tuple[int, ...]) -> str:
    return f"a {shape[0]}-vector" if len(shape) == 1 else "a " + "x".join(map(str, shape)) + " matrix"


def locate(sc: Spacecraft, path: str) -> Target:
    """Parse ``path`` and check it against ``sc``.

    Unlike :func:`resolve` this accepts paths to whole fields and to
    non-numeric fields (``solar_panel[0].name``), as
    :meth:`Spacecraft.with_values` does.

    Parameters
    ----------
    sc : Spacecraft
    path : str

    Returns
    -------
    Target

    Raises
    ------
    ModelError
        For malformed paths, unknown kinds or fields (with a suggestion),
        element indices or names the spacecraft does not have, and indices out
        of range.
    """
    if not isinstance(path, str):
        raise ModelError(None, f"a parameter path must be a string, got {v.show(path)}")
    match = _PATH.fullmatch(path.strip())
    if match is None:
        raise ModelError(path, f"not a parameter path; write kind[element].field[index], {_EXAMPLES}")
    kind, selector = match["kind"], match["selector"]
    prefix = kind if selector is None else f"{kind}[{selector}]"
    elements = _select(sc, kind, selector, prefix)
    # Every selected element is checked: later kinds may have per-element shapes.
    fields = [_field(sc, kind, i, match["field"], prefix) for i in elements]
    index: tuple[int, ...] = ()
    for field in fields:
        index = _indices(match["index"], field, f"{prefix}.{match['field']}")
    field = fields[0]
    return Target(
        path=path.strip(),
        kind=kind,
        elements=elements,
        field=match["field"],
        index=index,
        shape=None if field is None else field.shape,
        symmetric=field is not None and field.symmetric,
        unit=None if field is None else field.unit,
    )


def _entries(target: Target) -> list[tuple[int, ...]]:
    """The matrix entries a complete index moves: itself, and its mirror if symmetric."""
    entries = [target.index]
    if target.symmetric and target.index[0] != target.index[1]:
        entries.append(target.index[::-1])
    return entries


def assign(d: dict[str, Any], target: Target, value: Any) -> None:
    """Set what ``target`` addresses to ``value`` in ``d``, a :meth:`Spacecraft.to_dict`.

    An off-diagonal entry of a symmetric matrix sets its mirror too. Nothing is
    validated here: build the spacecraft from ``d`` afterwards.

    Raises
    ------
    ModelError
        For a partial index (a matrix row), or an entry of a field that an
        earlier assignment replaced with something of the wrong shape.
    """
    if 0 < len(target.index) < len(target.shape or ()):
        raise ModelError(target.path, "give every index of the entry, or none to set the whole field")
    for i in target.elements:
        table = d[target.kind] if target.kind in _SINGLE else d[target.kind][i]
        if not target.index:
            table[target.field] = value
            continue
        for entry in _entries(target):
            try:
                row = table[target.field]
                for k in entry[:-1]:
                    row = row[k]
                row[entry[-1]] = value
            except (TypeError, IndexError, KeyError) as err:
                raise ModelError(target.path, f"cannot set an entry of {v.show(table[target.field])}") from err


def _row_major(index: tuple[int, ...], shape: tuple[int, ...]) -> int:
    flat = 0
    for i, size in zip(index, shape):
        flat = flat * size + i
    return flat


def resolve(sc: Spacecraft, path: str) -> tuple[int, ...]:
    """Indices into ``sc.flatten().params`` of the number(s) a path addresses.

    Parameters
    ----------
    sc : Spacecraft
    path : str
        E.g. ``"solar_panel[*].lengths[0]"`` (one index per solar panel),
        ``"hub.inertia[0][1]"`` (two indices: [0][1] and [1][0] move together),
        ``"solar_panel[wing+y].torsion"``.

    Returns
    -------
    tuple of int
        In canonical element order; every index is distinct.

    Raises
    ------
    ModelError
        As :func:`locate`, and for a path to a whole vector or matrix (add the
        index) or to a non-numeric field.
    """
    return _resolve(sc, path)[1]


def _resolve(sc: Spacecraft, path: str) -> tuple[Target, tuple[int, ...]]:
    target = locate(sc, path)
    if target.shape is None:
        raise ModelError(path, f"{target.field} is not a numeric parameter")
    missing = len(target.shape) - len(target.index)
    if missing:
        whole = "a whole row" if target.index else _shape(target.shape)
        example = path.strip() + "[0]" * missing
        raise ModelError(
            path, f"addresses {whole}, not one number; add {_n_indices(missing)}, e.g. {example}"
        )
    offsets = sc.flatten().offsets
    first = [kind for kind, _ in sc.elements()].index(target.kind)
    out = []
    for i in target.elements:
        element = sc.hub if target.kind == "hub" else getattr(sc, ARRAY_ATTRIBUTES[target.kind])[i]
        base = int(offsets[first + i]) + element.field_offsets()[target.field]
        out.extend(base + _row_major(entry, target.shape) for entry in _entries(target))
    return target, tuple(out)


def describe(sc: Spacecraft, path: str) -> str:
    """A human label with units, e.g. ``"solar_panel[*].lengths[0] (m)"``.

    Parameters
    ----------
    sc : Spacecraft
    path : str
        A path :func:`resolve` accepts.

    Returns
    -------
    str

    Raises
    ------
    ModelError
        As :func:`resolve`.
    """
    target, _ = _resolve(sc, path)
    return f"{path.strip()} ({target.unit})"
