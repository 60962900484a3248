"""Every option of every command, one hostile value at a time (the others valid).

Each run must succeed or exit 2 with one line on stderr: never a traceback,
a warning printed before the error, a hang or a machine brought down (a
probe of this kind found ``portrait --workers 10**20`` starting worker
processes until the memory ran out, and ``--plot chart`` without an extension
escaping as matplotlib's ValueError).
"""

from __future__ import annotations

import argparse
import warnings

import pytest

from flexcraft import cli

BASE = {
    "portrait": ["eo_smallsat", "--sweep", "hub.mass=100:200:3"],
    "simulate": ["eo_smallsat", "--axis", "x", "--t-end", "5"],
    "tf": ["eo_smallsat", "--axis", "x"],
    "modes": ["eo_smallsat"],
    "classify": ["eo_smallsat"],
    "reduce": ["eo_smallsat", "--axis", "x"],
}
HOSTILE = ["nan", "1e400", "-1", "0", "", "x", "99999999999999999999"]


def _options():
    parser = cli.build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    for command, base in BASE.items():
        for action in sub.choices[command]._actions:
            if action.option_strings and action.nargs != 0 and action.dest != "help":
                yield command, base, action.option_strings[-1]


@pytest.mark.parametrize(("command", "base", "option"), list(_options()), ids=lambda v: v if isinstance(v, str) else "")
def test_one_hostile_option_value_succeeds_or_is_one_line(command, base, option, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # figures and saved portraits land here
    for value in HOSTILE:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            try:
                rc = cli.main([command, *base, option, value])
            except SystemExit as exit_:  # argparse: a value of the wrong type
                rc = exit_.code
        err = [line for line in capsys.readouterr().err.splitlines() if line.strip()]
        assert rc in (0, 2), f"{option} {value!r}: exit {rc}"
        if rc == 2 and not any(line.startswith("usage:") for line in err):
            assert len(err) == 1, f"{option} {value!r}: {err}"
