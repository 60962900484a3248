"""Every relay example of the README, the docs and the demo captures, and says so.

The examples are found in the files, not listed here, so a new one is covered:
``flexcraft simulate ... --law relay`` commands (continuation lines joined;
``FILE`` is the guide's stand-in for a spacecraft, run as ``geo_comsat``),
Python code blocks and gallery scripts that build a ``Relay(`` (run with
``flexcraft.simulate`` recording every relay run), and inline ``simulate(m,
Relay(...))`` literals (with ``m`` the yaw model of ``geo_comsat``, the guide's
example craft).
"""

from __future__ import annotations

import json
import pathlib
import re
import shlex

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest

import flexcraft
from flexcraft.cli import main
from flexcraft.control import Relay

ROOT = pathlib.Path(__file__).resolve().parents[1]
FILES = sorted([ROOT / "README.md", *(ROOT / "docs").rglob("*.rst"), *(ROOT / "docs").rglob("*.md"),
                *(ROOT / "docs" / "gallery").glob("*.py")])
#: Lines after an example within which its text must say that it captures.
SAYS = 12


def _rel(path):
    return str(path.relative_to(ROOT))


def _commands():
    """(file, line, command) of every relay ``flexcraft simulate`` command."""
    found = []
    for path in FILES:
        text = path.read_text()
        for m in re.finditer(r"flexcraft simulate (?:\\\n|[^`\n#\\])*", text):
            cmd = m.group(0).replace("\\\n", " ")
            if "--law relay" in cmd:
                found.append((path, text.count("\n", 0, m.start()) + 1, cmd))
    return found


def _python_blocks():
    """(file, line, code) of every Python block, gallery script or inline literal building a Relay."""
    found = []
    for path in FILES:
        text = path.read_text()
        if path.suffix == ".py":
            blocks = [(1, text)]
        elif path.suffix == ".md":
            blocks = [(text.count("\n", 0, m.start()) + 2, m.group(1))
                      for m in re.finditer(r"```python\n(.*?)```", text, re.S)]
        else:
            blocks = []
            for m in re.finditer(r"\.\. code-block:: python\n\n((?:(?:[ ]{3}.*)?\n)+)", text):
                code = "\n".join(line[3:] for line in m.group(1).splitlines())
                blocks.append((text.count("\n", 0, m.start()) + 3, code))
            blocks += [(text.count("\n", 0, m.start()) + 1, "sim = " + m.group(1))
                       for m in re.finditer(r"``(simulate\([^`]*Relay\([^`]*\))``", text)]
        found += [(path, line, code) for line, code in blocks if "Relay(" in code]
    return found


def _says_capture(path, line, code):
    lines = path.read_text().splitlines()
    return "captur" in code or any("captur" in s for s in lines[line - 1 : line - 1 + SAYS])


def test_the_examples_are_found():
    # The README's command and Python block, the guide's, the CLI table's row.
    files = {_rel(p) for p, _, _ in _commands()} | {_rel(p) for p, _, _ in _python_blocks()}
    assert {"README.md", "docs/guide/simulation.rst", "docs/guide/cli.rst"} <= files
    assert len(_commands()) >= 2 and len(_python_blocks()) >= 3


@pytest.mark.parametrize(("path", "line", "cmd"), _commands(),
                         ids=lambda v: _rel(v) if isinstance(v, pathlib.Path) else str(v))
def test_every_relay_command_captures_and_says_so(path, line, cmd, capsys):
    args = [a.replace("FILE", "geo_comsat") for a in shlex.split(cmd)[1:]]
    if "--out" in args:  # the figure is tested elsewhere
        i = args.index("--out")
        del args[i : i + 2]
    assert main([*args, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["outcome"] == "captured", f"{_rel(path)}:{line}: {cmd}"
    assert _says_capture(path, line, cmd), f"{_rel(path)}:{line} does not say that it captures"


@pytest.mark.parametrize(("path", "line", "code"), _python_blocks(),
                         ids=lambda v: _rel(v) if isinstance(v, pathlib.Path) else str(v) if isinstance(v, int) else "")
def test_every_relay_python_example_captures_and_says_so(path, line, code, monkeypatch):
    runs = []
    real = flexcraft.simulate

    def recording(model, law, **kw):
        sim = real(model, law, **kw)
        if isinstance(law, Relay):
            runs.append(sim)
        return sim

    monkeypatch.setattr(flexcraft, "simulate", recording)
    m = flexcraft.modal_model(flexcraft.examples.load("geo_comsat"), axis="z")
    scope = {"np": np, "flexcraft": flexcraft, "simulate": recording, "Relay": Relay, "m": m}
    exec(compile(code, f"{_rel(path)}:{line}", "exec"), scope)
    assert runs, f"{_rel(path)}:{line} builds a Relay but flies none"
    assert all(sim.outcome == "captured" for sim in runs), f"{_rel(path)}:{line}: {[s.outcome for s in runs]}"
    assert _says_capture(path, line, code), f"{_rel(path)}:{line} does not say that it captures"


def test_the_demo_relay_captures_and_says_so(tmp_path):
    from flexcraft._cli.simulate import demo_section

    said = []
    report = demo_section(flexcraft.examples.load("geo_comsat"), str(tmp_path), said.append)
    assert report["outcome"] == "captured" and report["capture_time"] < 112.0
    assert any(s.startswith("relay capture about z: captured in ±0.002 rad at t = ") for s in said)
