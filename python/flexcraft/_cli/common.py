"""Helpers shared by the subcommands: common options, JSON output, tables."""

from __future__ import annotations

import argparse
import json
import math
import sys
from typing import Any

import numpy as np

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


def jsonable(value: Any) -> Any:
    """Numpy arrays and scalars to lists and floats; non-finite floats to None."""
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
    if isinstance(value, (np.floating, float)):
        v = float(value)
        return v if math.isfinite(v) else None
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    return value


def print_json(obj: dict[str, Any]) -> None:
    """Exactly one JSON object on stdout."""
    json.dump(jsonable(obj), sys.stdout)
    sys.stdout.write("\n")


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
