"""Offline intersphinx inventories for the outside names the docs link to.

The build machines reach package registries only, not the projects' sites, so
intersphinx cannot download numpy's, scipy's, matplotlib's, python-control's
and Python's ``objects.inv``. This module writes small inventories in the same
format (version 2) with the names these pages and the docstrings use, pointing
at the projects' stable documentation. Add a name here when a page links a
new one.
"""

from __future__ import annotations

import pathlib
import zlib

#: project -> (base URL, [(name, domain:role, relative URI)]).
INVENTORIES: dict[str, tuple[str, list[tuple[str, str, str]]]] = {
    "python": ("https://docs.python.org/3/", [
        ("float", "py:class", "library/functions.html#float"),
        ("int", "py:class", "library/functions.html#int"),
        ("str", "py:class", "library/stdtypes.html#str"),
        ("bool", "py:class", "library/functions.html#bool"),
        ("dict", "py:class", "library/stdtypes.html#dict"),
        ("tuple", "py:class", "library/stdtypes.html#tuple"),
        ("list", "py:class", "library/stdtypes.html#list"),
        ("callable", "py:function", "library/functions.html#callable"),
        ("ValueError", "py:exception", "library/exceptions.html#ValueError"),
        ("FileNotFoundError", "py:exception", "library/exceptions.html#FileNotFoundError"),
        ("os.PathLike", "py:class", "library/os.html#os.PathLike"),
        ("tomllib", "py:module", "library/tomllib.html#module-tomllib"),
        # numpydoc's default aliases of bool, sequence, iterable, mapping, dict-like.
        ("bltin-boolean-values", "std:label", "library/stdtypes.html#boolean-type-bool"),
        ("sequence", "std:term", "glossary.html#term-sequence"),
        ("iterable", "std:term", "glossary.html#term-iterable"),
        ("mapping", "std:term", "glossary.html#term-mapping"),
    ]),
    "numpy": ("https://numpy.org/doc/stable/", [
        ("numpy.ndarray", "py:class", "reference/generated/numpy.ndarray.html"),
        ("numpy.linalg.LinAlgError", "py:exception", "reference/generated/numpy.linalg.LinAlgError.html"),
        ("numpy.roots", "py:function", "reference/generated/numpy.roots.html"),
        ("numpy.linspace", "py:function", "reference/generated/numpy.linspace.html"),
        ("array_like", "std:term", "glossary.html#term-array_like"),
    ]),
    "scipy": ("https://docs.scipy.org/doc/scipy/", [
        ("scipy.linalg.eigh", "py:function", "reference/generated/scipy.linalg.eigh.html"),
        ("scipy.signal.residue", "py:function", "reference/generated/scipy.signal.residue.html"),
        ("scipy.signal.TransferFunction", "py:class", "reference/generated/scipy.signal.TransferFunction.html"),
        ("scipy.integrate.solve_ivp", "py:function", "reference/generated/scipy.integrate.solve_ivp.html"),
    ]),
    "matplotlib": ("https://matplotlib.org/stable/", [
        ("matplotlib.axes.Axes", "py:class", "api/_as_gen/matplotlib.axes.Axes.html"),
        ("matplotlib.figure.Figure", "py:class", "api/_as_gen/matplotlib.figure.Figure.html"),
        ("matplotlib.pyplot.subplots", "py:function", "api/_as_gen/matplotlib.pyplot.subplots.html"),
    ]),
    "control": ("https://python-control.readthedocs.io/en/latest/", [
        ("control.StateSpace", "py:class", "generated/control.StateSpace.html"),
        ("control.ss", "py:function", "generated/control.ss.html"),
        ("control.TransferFunction", "py:class", "generated/control.TransferFunction.html"),
    ]),
}


# Display titles of labels (a label's link text comes from the inventory).
_TITLES = {"bltin-boolean-values": "Boolean Values"}


def write(directory: pathlib.Path) -> dict[str, tuple[str, str]]:
    """Write ``<project>.inv`` files into ``directory``.

    Parameters
    ----------
    directory : pathlib.Path
        Created if needed.

    Returns
    -------
    dict
        The ``intersphinx_mapping`` of conf.py: project -> (base URL, inventory path).
    """
    directory.mkdir(parents=True, exist_ok=True)
    mapping = {}
    for project, (base, entries) in INVENTORIES.items():
        header = (
            "# Sphinx inventory version 2\n"
            f"# Project: {project}\n# Version: stable\n"
            "# The remainder of this file is compressed using zlib.\n"
        )
        body = "".join(f"{name} {role} {-1 if role == 'std:label' else 1} {uri} {_TITLES.get(name, '-')}\n"
                       for name, role, uri in entries)
        path = directory / f"{project}.inv"
        path.write_bytes(header.encode() + zlib.compress(body.encode()))
        mapping[project] = (base, str(path))
    return mapping
