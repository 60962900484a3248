"""One numbering for people: mode numbers from 1 in text, JSON fields named for
people and figures; arrays and ``*_index`` fields from 0."""

from __future__ import annotations

import json
import re

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest

import flexcraft
from flexcraft import plot
from flexcraft._cli.demo import modal_section
from flexcraft.cli import main

ANGLE = "solar_panel[0].drive_angle_deg|-solar_panel[1].drive_angle_deg"
SWEEP = f"{ANGLE}=0:180:37"


def run_cli(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    assert code == 0, err
    return out


@pytest.fixture(scope="module")
def yaw():
    sc = flexcraft.examples.load("geo_comsat")
    return flexcraft.portrait(sc, {ANGLE: np.linspace(0.0, 180.0, 37)}, axis="z", progress=False)


def _table_rows(text: str, header: str) -> list[list[str]]:
    """The rows under the table whose header line starts with ``header``."""
    lines = text.splitlines()
    start = next(i for i, line in enumerate(lines) if line.split()[:len(header.split())] == header.split())
    rows = []
    for line in lines[start + 2:]:
        if not line.strip() or not (line[0].isspace() or line[0].isdigit()):  # rows are right-aligned
            break
        rows.append(line.split())
    return rows


def test_portrait_minima_count_from_one_in_text_and_json_and_index_the_arrays_from_zero(capsys, yaw):
    doc = json.loads(run_cli(capsys, "portrait", "geo_comsat", "--sweep", SWEEP, "--axis", "z", "--json"))
    minima = doc["minima"]
    assert minima and all(m["mode_number"] == m["mode_index"] + 1 for m in minima)
    alpha = np.asarray(doc["alpha_c"])
    for m in minima:
        # mode_index addresses the arrays: the grid point of the minimum is a local
        # minimum of that column (and of no column if the numbering were shifted).
        column = alpha[:, m["mode_index"]]
        at = int(np.argmin(np.abs(np.asarray(doc["coords"][ANGLE]) - m["coords"][ANGLE])))
        near = column[max(at - 1, 0):at + 2]
        assert column[at] <= near.max() and m["value"] <= near.min() * (1 + 1e-9)
    text = run_cli(capsys, "portrait", "geo_comsat", "--sweep", SWEEP, "--axis", "z")
    rows = _table_rows(text, "axis mode")
    assert [int(r[1]) for r in rows] == [m["mode_number"] for m in minima]
    assert [float(r[2]) for r in rows] == pytest.approx([m["coords"][ANGLE] for m in minima], rel=1e-5)
    # The mode the paper calls uncontrollable at 90°: the dominant bending mode, number 2.
    assert any(int(r[1]) == 2 and abs(float(r[2]) - 90.4) < 0.1 for r in rows)
    assert yaw.minima()[0].mode + 1 == minima[0]["mode_number"]


def test_demo_portrait_table_counts_from_one_and_lists_every_minimum_it_announces(tmp_path):
    lines: list[str] = []
    from flexcraft._cli.portrait import portrait_section

    report = portrait_section(flexcraft.examples.load("geo_comsat"), str(tmp_path), lines.append)
    text = "\n".join(lines)
    announced = int(re.search(r"(\d+) uncontrollable minima", text).group(1))
    rows = _table_rows(text, "mode drive angle")
    assert len(rows) == announced == len(report["uncontrollable"])
    assert [int(r[0]) for r in rows] == [u["mode_number"] for u in report["uncontrollable"]]
    assert all(u["mode_number"] == u["mode_index"] + 1 for u in report["uncontrollable"])
    assert any(int(r[0]) == 2 and abs(float(r[1]) - 90.37) < 0.05 for r in rows)


def test_demo_modal_table_shows_the_modes_it_announces(tmp_path):
    lines: list[str] = []
    modal_section(flexcraft.examples.load("geo_comsat"), str(tmp_path), lines.append)
    text = "\n".join(lines)
    for axis in "xyz":
        block = text.split(f"axis {axis}: ", 1)[1]
        n = int(re.match(r"J = \S+ kg·m², (\d+) modes", block).group(1))
        rows = _table_rows(block, "mode ω (rad/s)")[:n + 1]
        numbers = [int(r[0]) for r in rows if r[0].isdigit()]
        assert numbers[:n] == list(range(1, n + 1))


def test_demo_modal_table_of_a_large_craft_says_which_modes_it_shows(tmp_path):
    lines: list[str] = []
    sc = flexcraft.examples.load("station")
    modal_section(sc, str(tmp_path), lines.append)
    text = "\n".join(lines)
    block = text.split("axis z: ", 1)[1].split("\naxis", 1)[0]
    assert "the 10 with the largest α_c" in block
    numbers = [int(r[0]) for r in _table_rows(block, "mode ω (rad/s)") if r[0].isdigit()]
    m = flexcraft.modal_model(sc, "z")
    assert numbers == sorted(int(i) + 1 for i in np.argsort(-m.alpha_c(), kind="stable")[:10])


def test_classify_and_reduce_json_name_the_dominant_mode_by_number(capsys):
    c = json.loads(run_cli(capsys, "classify", "geo_comsat", "--axis", "z", "--json"))
    assert c["dominant_mode_number"] == c["dominant"] + 1 == 2
    text = run_cli(capsys, "classify", "geo_comsat", "--axis", "z")
    assert f"dominant mode {c['dominant_mode_number']}" in text
    r = json.loads(run_cli(capsys, "reduce", "geo_comsat", "--axis", "z", "--json"))
    assert r["dominant_mode_number"] == r["dominant"] + 1
    assert r["kept_mode_numbers"] == [i + 1 for i in r["kept"]]
    text = run_cli(capsys, "reduce", "geo_comsat", "--axis", "z")
    assert f"dominant: mode {r['dominant_mode_number']}" in text


def test_figures_number_modes_from_one(yaw):
    minima = yaw.minima()
    omega_ax, _, alpha_ax = plot.dynamic_portrait(yaw, minima=minima)
    for line in omega_ax.get_lines():
        found = re.match(r"mode (\d+)", line.get_label())
        if found:  # the legend's "mode N" is the array column N - 1
            np.testing.assert_array_equal(line.get_ydata(), yaw.omega[:, int(found.group(1)) - 1])
    labels = sorted((t.xy[0], t.get_text()) for t in alpha_ax.texts)
    assert labels == sorted((m.coords[ANGLE], str(m.mode + 1)) for m in minima)
    c = flexcraft.classify(flexcraft.modal_model(flexcraft.examples.load("geo_comsat"), "z"))
    chart = plot.classification_chart(c)
    legend = [t.get_text() for t in chart.get_legend().get_texts()]
    assert f"dominant: mode {c.dominant + 1}" in legend
    sc = flexcraft.examples.load("geo_comsat")
    grid = flexcraft.portrait(sc, {"hub.mass": [2000.0, 2600.0], ANGLE: [0.0, 90.0]}, axis="z", progress=False)
    ax = plot.portrait_map(grid, "k", mode=1)
    colorbar = [a for a in ax.figure.axes if a is not ax][0]
    assert colorbar.get_ylabel() == "k_i, mode 2"
