"""Bundled example spacecraft.

Each example is a TOML spacecraft file (docs/guide/spacecraft.rst) shipped with the
package, its numbers documented in its own comments:

- ``eo_smallsat``: a 160 kg Earth-observation satellite with latched deployable
  panels; rigid-like, not a Large Flexible Spacecraft on any axis.
- ``geo_comsat``: a 3 t geostationary communications satellite with two 16 m
  solar wings and a reflector; an LFS about yaw.
- ``station``: a 135 t station with twelve array blankets, eight docked or
  berthed bodies and sixteen radiators; 104 elastic coordinates.

Examples
--------
>>> from flexcraft import examples
>>> examples.names()
['eo_smallsat', 'geo_comsat', 'station']
>>> examples.path("geo_comsat").name
'geo_comsat.toml'
"""

from __future__ import annotations

import difflib
import pathlib
from importlib import resources
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from flexcraft.spacecraft import Spacecraft

__all__ = ["describe", "load", "names", "path"]

_SUFFIX = ".toml"


def _files() -> dict[str, pathlib.Path]:
    root = resources.files(__name__)
    found = {}
    for entry in root.iterdir():
        if entry.name.endswith(_SUFFIX) and entry.is_file():
            # A package installed from a wheel or a source tree is a plain
            # directory, so the traversable is a real file path.
            found[entry.name[: -len(_SUFFIX)]] = pathlib.Path(str(entry))
    return found


def names() -> list[str]:
    """Names of the bundled examples.

    Returns
    -------
    list of str
        File stems, sorted.
    """
    return sorted(_files())


def path(name: str) -> pathlib.Path:
    """Path of a bundled example's TOML file.

    Parameters
    ----------
    name : str
        One of :func:`names`.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    flexcraft.errors.ModelError
        If there is no example of that name; the message lists the closest
        names.
    """
    files = _files()
    try:
        return files[name]
    except KeyError:
        # Imported here: examples must stay importable on their own.
        from flexcraft.errors import ModelError

        close = difflib.get_close_matches(name, files, n=3)
        hint = f"did you mean {' or '.join(repr(c) for c in close)}? " if close else ""
        available = ", ".join(sorted(files))
        reason = f"no bundled example of that name; {hint}available: {available}"
        raise ModelError(f"examples.{name}", reason) from None


def load(name: str) -> Spacecraft:
    """Load a bundled example as a validated spacecraft.

    Parameters
    ----------
    name : str
        One of :func:`names`.

    Returns
    -------
    flexcraft.spacecraft.Spacecraft

    Raises
    ------
    flexcraft.errors.ModelError
        If there is no example of that name.
    """
    from flexcraft import spacecraft

    return spacecraft.load(path(name))


def describe(name: str) -> str:
    """One-paragraph description of a bundled example.

    Parameters
    ----------
    name : str
        One of :func:`names`.

    Returns
    -------
    str
        The first paragraph of the file's leading comment block, joined into
        one line.

    Raises
    ------
    flexcraft.errors.ModelError
        If there is no example of that name.

    Examples
    --------
    >>> from flexcraft import examples
    >>> examples.describe("geo_comsat").startswith("Geostationary")
    True
    """
    paragraph: list[str] = []
    for line in path(name).read_text(encoding="utf-8").splitlines():
        if not line.startswith("#"):
            break
        text = line.lstrip("#").strip()
        if not text:
            if paragraph:
                break
            continue
        paragraph.append(text)
    return " ".join(paragraph)
