"""print(result), IPython's pretty form and Jupyter's HTML table of the result classes.

Each table is read back, from the HTML and from the text, and compared with the
arrays it shows, so a wrong column, a dropped row or a mis-escaped name fails.
"""

from __future__ import annotations

import itertools
import re
from html.parser import HTMLParser

import numpy as np
import pytest

import flexcraft
from flexcraft import Spacecraft, examples


class _Tables(HTMLParser):
    """Rows of cell strings of every <table>, and the text of every <p>."""

    def __init__(self) -> None:
        super().__init__()
        self.tables: list[list[list[str]]] = []
        self.paragraphs: list[str] = []
        self._row: list[str] | None = None
        self._cell: list[str] | None = None
        self._para: list[str] | None = None

    def handle_starttag(self, tag, attrs):
        if tag == "table":
            self.tables.append([])
        elif tag == "tr":
            self._row = []
        elif tag in ("td", "th"):
            self._cell = []
        elif tag == "p":
            self._para = []

    def handle_endtag(self, tag):
        if tag in ("td", "th"):
            self._row.append("".join(self._cell))
            self._cell = None
        elif tag == "tr":
            self.tables[-1].append(self._row)
        elif tag == "p":
            self.paragraphs.append("".join(self._para))
            self._para = None

    def handle_data(self, data):
        for part in (self._cell, self._para):
            if part is not None:
                part.append(data)


def html_tables(obj) -> _Tables:
    parser = _Tables()
    parser.feed(obj._repr_html_())
    return parser


def text_rows(text: str) -> list[list[list[str]]]:
    """Every table of a text report: header and rows (all as wide as the rule under
    the header, the columns being right-justified), cells split at the column gaps."""
    lines = text.splitlines()
    tables = []
    for i, line in enumerate(lines):
        if "-" in line and set(line) <= {"-", " "}:
            body = [lines[i - 1], *itertools.takewhile(lambda r: len(r) == len(line), lines[i + 1:])]
            tables.append([re.split(r"\s{2,}", r.strip()) for r in body])
    return tables


def numbers(rows, column):
    return np.array([float(r[column]) for r in rows[1:]])


@pytest.fixture(scope="module")
def comsat():
    return examples.load("geo_comsat")


def test_a_modal_model_shows_every_mode_in_html_and_text(comsat):
    m = flexcraft.modal_model(comsat, "z")
    (table,) = html_tables(m).tables
    assert table[0] == ["mode", "ω (rad/s)", "f (Hz)", "k", "α_c (rad, f=1)"]
    assert len(table) == m.n_modes + 1
    np.testing.assert_allclose(numbers(table, 1), m.omega, rtol=1e-5)
    np.testing.assert_allclose(numbers(table, 2), m.omega / (2 * np.pi), rtol=1e-5)
    np.testing.assert_allclose(numbers(table, 3), m.k, rtol=1e-5)
    np.testing.assert_allclose(numbers(table, 4), m.alpha_c(), rtol=1e-5)
    (text,) = text_rows(str(m))
    assert text == table
    assert str(m).startswith(f"geo_comsat, axis z: {m.n_modes} flexure modes, J = {m.inertia:.6g} kg·m²")


def test_a_three_axis_model_has_one_k_column_per_axis(comsat):
    m = flexcraft.modal_model(comsat, None)
    (table,) = html_tables(m).tables
    assert table[0][3:] == ["k_x", "k_y", "k_z"]
    for j in range(3):
        np.testing.assert_allclose(numbers(table, 3 + j), m.k[:, j], rtol=1e-5, atol=1e-300)


def test_a_mechanism_is_stated_above_the_table():
    doc = {"spacecraft": {"translation": "locked"}, "hub": {"mass": 100.0, "inertia": np.diag([50.0] * 3).tolist()},
           "hinged_panel": [{"hinge": [1, 0, 0], "hinge_axis": [0, 0, 1], "arm": [1, 0, 0], "mass": 5.0,
                             "inertia": np.zeros((3, 3)).tolist(), "stiffness": 0.0},
                            {"hinge": [-1, 0, 0], "hinge_axis": [0, 0, 1], "arm": [-1, 0, 0], "mass": 5.0,
                             "inertia": np.zeros((3, 3)).tolist(), "stiffness": 40.0}]}
    m = flexcraft.modal_model(Spacecraft.from_dict(doc), "z")
    assert f"1 zero-stiffness mechanism(s), rigid gain g = {m.rigid_gain:.6g}" in str(m)
    assert any("zero-stiffness mechanism" in p for p in html_tables(m).paragraphs)


def test_a_classification_marks_exactly_the_significant_modes(comsat):
    report = flexcraft.classify_spacecraft(comsat)
    parsed = html_tables(report)
    assert len(parsed.tables) == 3
    assert parsed.paragraphs[0] == "geo_comsat: a Large Flexible Spacecraft (t_ref = 1 s)"
    for c, table in zip(report.axes, parsed.tables):
        assert [r[-1] for r in table[1:]] == ["yes" if s else "no" for s in c.significant]
        np.testing.assert_allclose(numbers(table, 4), c.k_margin, rtol=1e-5, atol=1e-5)
        (text,) = text_rows(str(c))
        assert text == table
    assert len(text_rows(str(report))) == 3


def test_a_reduction_marks_the_kept_modes(comsat):
    r = flexcraft.reduce(flexcraft.modal_model(comsat, "z"))
    (table,) = html_tables(r).tables
    kept = [i for i, row in enumerate(table[1:]) if row[-1] == "kept"]
    assert kept == sorted(r.kept.tolist())
    assert f"worst step-response error over [0, {r.horizon:.6g} s] = {r.worst_error:.6g} rad" in str(r)


def test_a_spacecraft_lists_its_elements_with_mass_and_coordinates(comsat):
    (table,) = html_tables(comsat).tables
    assert [row[0] for row in table[1:]] == ["hub", "wing+y", "wing-y", "reflector"]
    assert numbers(table, 3).sum() == comsat.n_elastic
    total = comsat.hub.mass + sum(sum(p.masses) for p in comsat.solar_panels) + comsat.platforms[0].mass
    assert numbers(table, 2).sum() == pytest.approx(total)
    assert f"{total:.6g} kg" in str(comsat)


def test_a_beam_counts_its_distributed_and_tip_mass():
    sc = flexcraft.load("docs/examples/boom_sat.toml")
    (table,) = html_tables(sc).tables
    beam = sc.beams[0]
    assert float(table[2][2]) == pytest.approx(beam.mass_per_length * beam.length + beam.tip_mass)


def test_a_portrait_shows_the_range_of_each_mode(comsat):
    angles = np.linspace(0.0, 180.0, 9)
    p = flexcraft.portrait(comsat, {"solar_panel[0].drive_angle_deg": angles}, axis="z", progress=False)
    (table,) = html_tables(p).tables
    np.testing.assert_allclose(numbers(table, 1), p.omega.min(axis=0), rtol=1e-5)
    np.testing.assert_allclose(numbers(table, 2), p.omega.max(axis=0), rtol=1e-5)
    np.testing.assert_allclose(numbers(table, 3), p.alpha_c.max(axis=0), rtol=1e-5)
    shares = [float(row[4].rstrip(" %")) for row in table[1:]]
    np.testing.assert_allclose(shares, 100 * p.lfs.mean(axis=0), rtol=1e-2)
    assert "solar_panel[0].drive_angle_deg: 0 … 180 (9 values)" in str(p)


def test_names_are_escaped_in_html():
    doc = examples.load("eo_smallsat").to_dict()
    doc["spacecraft"]["name"] = "<b>probe & co</b>"
    page = Spacecraft.from_dict(doc)._repr_html_()
    assert "&lt;b&gt;probe &amp; co&lt;/b&gt;" in page and "<b>probe" not in page


def test_ipython_pretty_prints_the_text_report(comsat):
    class Printer:
        def __init__(self):
            self.out = []

        def text(self, s):
            self.out.append(s)

    m = flexcraft.modal_model(comsat, "x")
    printer = Printer()
    m._repr_pretty_(printer, False)
    assert printer.out == [str(m)]
    printer = Printer()
    m._repr_pretty_(printer, True)
    assert printer.out == [repr(m)]
