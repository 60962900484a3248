"""``flexcraft fit-panel`` and the guide's worked example: the trial platform
rebuilt from its specification by ``fit-panel`` alone."""

import json
import pathlib
import re
import shlex
import subprocess
import warnings
import sys

import numpy as np
import pytest

import flexcraft
from flexcraft.lumped_panel import panel_modes

GUIDE = pathlib.Path(__file__).resolve().parents[1] / "docs" / "guide" / "panel_fit.rst"


def cli(*args):
    return subprocess.run([sys.executable, "-m", "flexcraft.cli", *args], capture_output=True, text=True, timeout=300)


def guide_commands():
    """The ``$ flexcraft fit-panel ...`` commands of the guide (continuations joined)
    that print a table to paste."""
    text = re.sub(r"\\\n\s*", "", GUIDE.read_text())
    return [shlex.split(line.split("$ flexcraft ", 1)[1]) for line in text.splitlines()
            if "$ flexcraft fit-panel" in line and "--toml" in line]


def guide_toml():
    """The guide's ``code-block:: toml``: the craft without its wings."""
    block = GUIDE.read_text().split(".. code-block:: toml\n", 1)[1]
    lines = []
    for line in block.splitlines()[1:]:
        if line and not line.startswith("   "):
            break
        lines.append(line[3:])
    return "\n".join(lines) + "\n"


@pytest.fixture(scope="module")
def platform():
    records = []
    for args in guide_commands():
        out = cli(*args, "--json")
        assert out.returncode == 0, out.stderr
        records.append(json.loads(out.stdout))
    return records, flexcraft.loads(guide_toml() + "\n" + "\n".join(r["toml"] for r in records))


def test_the_guides_platform_lands_on_its_targets_with_a_9_m_span(platform):
    records, sc = platform
    assert [p.name for p in sc.solar_panels] == ["wing+y", "wing-y"]
    assert sc.hub.mass == 2500.0 and sc.platforms[0].mass == 40.0
    for panel, rec in zip(sc.solar_panels, records):
        assert panel.lengths[0] + panel.lengths[1] == pytest.approx(9.0, rel=1e-14)
        assert sum(panel.masses) == pytest.approx(45.0, rel=1e-12)
        assert np.linalg.norm(panel.root) == pytest.approx(1.2)
        # The pasted table's own panel, recomputed: 0.45 Hz bending, 1.10 Hz torsion.
        modes = panel_modes(panel.masses, panel.lengths, panel.bending, panel.torsion)
        assert modes.types[:2] == ("bending", "torsion")
        np.testing.assert_allclose(modes.frequencies_hz[:2], [0.45, 1.10], rtol=1e-6)
        assert rec["mode_types"] == list(modes.types)
        assert [(t["type"], t["mode"]) for t in rec["targets"]] == [("bending", 1), ("torsion", 2)]


@pytest.mark.filterwarnings("ignore::flexcraft.PlausibilityWarning")  # a hub too heavy to move, on purpose
def test_the_guides_platform_on_a_held_hub_has_each_wing_at_its_data_sheet_frequencies(platform):
    # Independent route: the whole craft's modal model, its hub made immovable.
    _, sc = platform
    doc = sc.to_dict()
    big = 1e12
    doc["hub"] = {"mass": big, "inertia": [[big, 0, 0], [0, big, 0], [0, 0, big]]}
    omega = flexcraft.modal_model(flexcraft.Spacecraft.from_dict(doc), axis=None, translation="locked").omega
    hz = omega / (2 * np.pi)
    for target in (0.45, 1.10):
        assert np.sum(np.isclose(hz, target, rtol=1e-8)) == 2  # one per wing


def test_the_guides_printed_table_is_what_the_command_prints():
    args = guide_commands()[0]
    out = cli(*args)
    assert out.returncode == 0, out.stderr
    shown = GUIDE.read_text()
    lines = out.stdout.splitlines()
    # The summary and the mode table (the masses' 7th digit may follow the CPU's rounding).
    for row in [lines[0], *lines[5:11]]:
        assert row in shown, f"the guide does not show {row!r}"
    assert "[[solar_panel]]" in out.stdout and 'name = "wing+y"' in out.stdout


def test_the_free_craft_has_the_coupled_bending_pair_the_guide_describes(platform):
    _, sc = platform
    m = flexcraft.modal_model(sc, axis="z")
    hz = m.omega / (2 * np.pi)
    dominant = int(np.argmax(m.alpha_c()))
    assert hz[dominant] == pytest.approx(0.59, abs=0.005) and m.k[dominant] == pytest.approx(0.72, abs=0.005)
    uncoupled = int(np.argmin(np.abs(hz - 0.455)))
    assert abs(hz[uncoupled] - 0.455) < 0.001 and m.k[uncoupled] < 1e-12


def test_cli_held_masses_ties_and_refusals():
    base = ["fit-panel", "--mass", "45", "--span", "9", "--chord", "2.5", "--bending-hz", "0.45"]
    out = cli(*base, "--torsion-hz", "1.1", "--masses", "36,4.5,2.25,2.25", "--tie", "lengths[3]=-lengths[2]",
              "--fix", "bending[3]=3000", "--json")
    assert out.returncode == 0, out.stderr
    rec = json.loads(out.stdout)
    assert rec["masses"] == [36.0, 4.5, 2.25, 2.25] and rec["bending"][3] == 3000.0
    assert rec["lengths"][3] == -rec["lengths"][2]
    assert "masses[0]" not in rec["free"] and "lengths[3]" not in rec["free"]
    assert sorted(rec["mode_labels"]) == ["bending 1", "bending 2", "chordwise 1", "torsion 1"]
    for extra, message in [
        (["--torsion-hz", "1.1", "--masses", "10,20,7.5,7.5"], "inertia (J_w): not met"),
        (["--in-plane-hz", "0.9"], "frequencies_hz.in-plane: the lumped panel deflects only along its normal"),
        (["--fix", "bending[3]"], "--fix: must be NAME=VALUE"),
        (["--masses", "1,x,3,4"], "--masses: must be comma-separated numbers"),
    ]:
        bad = cli(*base, *extra)
        assert bad.returncode == 2 and message in bad.stderr, bad.stderr
    none = cli("fit-panel", "--mass", "45", "--span", "9", "--chord", "2.5")
    assert none.returncode == 2 and "give at least one target" in none.stderr


HOSTILE = ["nan", "1e400", "-1", "0", "", "x", "99999999999999999999"]
BASE = ["fit-panel", "--mass", "45", "--span", "9", "--chord", "2.5", "--bending-hz", "0.45", "--torsion-hz", "1.1"]


def fit_panel_options():
    import argparse

    from flexcraft import cli as flexcraft_cli

    sub = next(a for a in flexcraft_cli.build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    return [a.option_strings[-1] for a in sub.choices["fit-panel"]._actions
            if a.option_strings and a.nargs != 0 and a.dest != "help"]


@pytest.mark.parametrize("option", fit_panel_options())
def test_one_hostile_option_value_succeeds_or_is_one_line(option, capsys):
    from flexcraft import cli as flexcraft_cli

    for value in HOSTILE:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            try:
                rc = flexcraft_cli.main([*BASE, "--toml", option, value])
            except SystemExit as exit_:  # argparse: a value of the wrong type
                rc = exit_.code
        err = [line for line in capsys.readouterr().err.splitlines() if line.strip()]
        assert rc in (0, 2), f"{option} {value!r}: exit {rc}"
        assert rc == 0 or len(err) == 1 or err[0].startswith("usage:"), f"{option} {value!r}: {err}"
