"""The ``flexcraft`` command line.

Each subcommand lives in its own module under ``flexcraft._cli`` with two
functions, ``add_parser(subparsers)`` and ``run(args) -> int``. Every subcommand
takes ``--json`` and then prints exactly one JSON object on stdout. Bad input
exits with status 2 and one line on stderr naming the field, never a traceback;
a :class:`~flexcraft.errors.FlexcraftWarning` is one line on stderr too.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
import warnings
from collections.abc import Sequence
from typing import Any

from .errors import FlexcraftError, FlexcraftWarning

# Subcommand modules, in the order `flexcraft --help` lists them.
COMMANDS = ("demo", "examples", "modes", "effective_mass", "classify", "reduce", "portrait", "tf", "simulate", "loop",
            "fit", "slew")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every subcommand registered."""
    parser = argparse.ArgumentParser(
        prog="flexcraft",
        description="Modal physical model, LFS definition and dynamic portrait of flexible spacecraft.",
    )
    parser.add_argument("--version", action="version", version=f"flexcraft {_version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name in COMMANDS:
        importlib.import_module(f"flexcraft._cli.{name}").add_parser(sub)
    return parser


def _version() -> str:
    from . import __version__

    return __version__


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        with warnings.catch_warnings():
            warnings.showwarning = _one_line_warning(args.command, warnings.showwarning)
            return int(args.run(args) or 0)
    except (FlexcraftError, FileNotFoundError, IsADirectoryError, PermissionError) as exc:
        print(f"flexcraft {args.command}: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        # The reader (e.g. `| head`) went away: stop quietly, like other Unix tools.
        sys.stdout = open(os.devnull, "w")
        return 0
    except KeyboardInterrupt:
        print(f"flexcraft {args.command}: interrupted", file=sys.stderr)
        return 130


def _one_line_warning(command: str, show: Any) -> Any:
    """``showwarning`` printing flexcraft's own warnings as one line on stderr, like
    its errors (a model's doubts are the user's, not a traceback's)."""

    def shown(message: Any, category: type, filename: str, lineno: int, file: Any = None, line: Any = None) -> None:
        if issubclass(category, FlexcraftWarning):
            print(f"flexcraft {command}: warning: {' '.join(str(message).split())}", file=sys.stderr)
        else:
            show(message, category, filename, lineno, file, line)

    return shown


def _one_line(exc: BaseException) -> str:
    if isinstance(exc, OSError) and exc.filename is not None:
        return f"{exc.filename}: {exc.strerror}"
    return " ".join(str(exc).split())


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
