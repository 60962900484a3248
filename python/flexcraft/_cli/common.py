"""Helpers shared by the subcommands: common options, JSON output, tables."""

from __future__ import annotations

import argparse
import sys
from typing import Any

import numpy as np
import orjson

from ..errors import ModelError


def add_file(parser: argparse.ArgumentParser) -> None:
    """The spacecraft FILE argument: a TOML path or a bundled example's name."""
    parser.add_argument("file", metavar="FILE", help="spacecraft TOML file, or the name of a bundled example")


# One rule for --axis in every command: those that report the craft (modes,
# classify, portrait) default to all three axes; those that work on one axis's
# model (reduce, tf, simulate, slew) need it named, so no axis is picked silently.


def add_axes(parser: argparse.ArgumentParser) -> None:
    """``--axis x|y|z|all``, default all three."""
    parser.add_argument("--axis", choices=("x", "y", "z", "all"), default="all",
                        help="control axis (default: all three)")


def add_single_axis(parser: argparse.ArgumentParser, what: str = "control axis") -> None:
    """``--axis x|y|z``, required."""
    parser.add_argument("--axis", choices=("x", "y", "z"), required=True, help=f"{what} (required)")


def add_json(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", action="store_true", help="print one JSON object on stdout")


def add_translation(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--translation",
        choices=("free", "locked"),
        default=None,
        help="override the file's setting: free-floating hub or hub pinned at its CoM",
    )


def load_spacecraft(name: str) -> Any:
    """Load FILE: a path if it exists or ends in .toml, else a bundled example."""
    import os

    from .. import examples
    from ..spacecraft import load

    if os.path.exists(name) or name.endswith(".toml"):
        return load(name)
    return examples.load(name)


def _json_default(value: Any) -> Any:
    """What orjson does not take as it is: array views and subclasses (memory maps)
    as contiguous arrays, numpy strings and other arrays as lists."""
    if isinstance(value, np.ndarray):
        if value.dtype.kind in "fiub":
            return np.ascontiguousarray(value).view(np.ndarray)
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"cannot write {type(value).__name__} as JSON")


def print_json(obj: dict[str, Any]) -> None:
    """Exactly one JSON object on stdout: numpy arrays serialised whole (orjson),
    non-finite floats as null."""
    text = orjson.dumps(obj, default=_json_default, option=orjson.OPT_SERIALIZE_NUMPY | orjson.OPT_NON_STR_KEYS)
    sys.stdout.write(text.decode() + "\n")


def save_figure(fig: Any, path: Any, *, dpi: int = 130) -> None:
    """Write ``fig`` to ``path`` atomically: into a temporary file in the same
    directory, renamed at the end, so an interrupted run leaves no half-written
    figure (the format follows the extension, which must be one matplotlib
    writes)."""
    import os

    from .._atomic import atomic_path

    path = os.fspath(path)
    ext = os.path.splitext(path)[1]
    formats = fig.canvas.get_supported_filetypes()
    if ext.lstrip(".").lower() not in formats:
        what = f"unsupported figure format {ext!r}" if ext else "no file extension to name the figure format"
        raise ModelError(path, f"{what}; end the name in one of " + ", ".join(f".{f}" for f in sorted(formats)))
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=dpi, format=ext.lstrip(".").lower())
