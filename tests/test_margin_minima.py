"""Refined minima of a margin portrait's margins (MarginPortrait.minima) against
dense scans of the loop between grid points, periodic sweeps against the same
minimum seen inside another sweep, and the margin map's markers."""

from __future__ import annotations

import matplotlib
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import flexcraft
from craft import geo_yaw_pd
from flexcraft import plot
from flexcraft.errors import ModelError
from flexcraft.margin_portrait import MarginMinimum

matplotlib.use("Agg")

WINGS = "solar_panel[0].drive_angle_deg|-solar_panel[1].drive_angle_deg"
# 36 angles 10° apart that put no grid point on the minima near 90.4° and 270.4°.
ANGLES = np.arange(3.0, 360.0, 10.0)
LOOP = {"axis": "z", "sample_time": 0.1, "progress": False}


@pytest.fixture(scope="module")
def craft():
    return geo_yaw_pd()


@pytest.fixture(scope="module")
def swept(craft):
    sc, c = craft
    return flexcraft.margin_portrait(sc, {WINGS: ANGLES}, c, **LOOP)


def scan(sc, c, lo, hi, n):
    """The margin portrait on n points from lo to hi: an independent dense sweep."""
    x = np.linspace(lo, hi, n)
    return x, flexcraft.margin_portrait(sc, {WINGS: x}, c, **LOOP)


def test_refined_minima_match_a_scan_fifty_times_finer(craft, swept):
    """Every refined minimum is at most its grid value and matches the minimum of a
    scan of its two grid steps at 50× the grid's resolution to that scan's
    resolution: no farther than one scan step from the scan's best point, no
    larger than the scan's minimum, no smaller than it by more than the margin
    changes over one scan step there."""
    sc, c = craft
    found = swept.minima()
    assert {m.quantity for m in found} == {"delay_margin", "modulus_margin"}
    assert len(found) == 4 and all(m.refined and m.stable for m in found)
    for m in found:
        i = m.grid_index[0]
        assert m.grid_value == getattr(swept, m.quantity)[i]
        assert m.value <= m.grid_value
        x, dense = scan(sc, c, ANGLES[i - 1], ANGLES[i + 1], 101)  # a step of 0.2° = 10°/50
        y = getattr(dense, m.quantity)
        j = int(np.argmin(y))
        assert 0 < j < 100, "the scan's minimum is inside the bracket"
        h = x[1] - x[0]
        assert abs(m.coords[WINGS] - x[j]) <= h
        change = max(abs(y[j + 1] - y[j]), abs(y[j - 1] - y[j]))
        assert y[j] - change <= m.value <= y[j] + 1e-12 * y[j]
        assert m.value < m.grid_value - change  # the grid point was off the minimum by more than the scan's step


@settings(max_examples=6, deadline=None)
@given(offset=st.floats(0.0, 1.0), step=st.sampled_from([4.0, 6.5, 10.0]))
def test_the_refined_minimum_does_not_depend_on_the_grid(craft, swept, offset, step):
    """Any grid around the delay margin's minimum near 90.4° refines it to the same
    value and place (to the minimiser's tolerance), however far its grid points are."""
    sc, c = craft
    (ref,) = [m for m in swept.minima("delay_margin") if m.grid_index == (9,)]
    angles = 60.0 + step * (offset + np.arange(int(60.0 / step)))
    (m,) = flexcraft.margin_portrait(sc, {WINGS: angles}, c, **LOOP).minima("delay_margin")
    assert m.value == pytest.approx(ref.value, rel=1e-9) and m.value <= m.grid_value
    assert abs(m.coords[WINGS] - ref.coords[WINGS]) <= 2e-6 * 360.0 + 2e-6 * np.ptp(angles)


def test_a_minimum_across_the_wrap_of_a_full_turn(craft, swept):
    """A sweep from 95° to 445° holds the minimum near 90.4° (≡ 450.4°) across
    its wrap: found from its first grid point, the same value and location
    (mod 180°, the wings' symmetry) as inside the sweep from 3°, and missed
    when the sweep is not periodic."""
    sc, c = craft
    inside = {m.quantity: m for m in swept.minima(["delay_margin", "modulus_margin"]) if m.grid_index == (9,)}
    mp = flexcraft.margin_portrait(sc, {WINGS: np.arange(95.0, 450.0, 10.0)}, c, **LOOP)
    wrapped = [m for m in mp.minima("delay_margin") if m.grid_index == (0,)]
    assert len(wrapped) == 1
    m, ref = wrapped[0], inside["delay_margin"]
    assert 95.0 <= m.coords[WINGS] < 455.0  # wrapped into the sweep's period
    tol = 1e-6 * 360.0
    assert abs((m.coords[WINGS] - ref.coords[WINGS] + 90.0) % 180.0 - 90.0) <= 2 * tol
    assert m.value == pytest.approx(ref.value, rel=1e-9)
    assert all(m.grid_index != (0,) for m in mp.minima("delay_margin", periodic=False))
    # The same turn swept backwards, closed (445° … 85°, the last repeating the
    # first): the grid minimum at 95° is its last distinct point, 85° ≡ 445° its neighbour.
    back = flexcraft.margin_portrait(sc, {WINGS: np.arange(445.0, 84.0, -10.0)}, c, **LOOP)
    (b,) = [m for m in back.minima("delay_margin") if m.grid_index == (35,)]
    assert b.value == pytest.approx(ref.value, rel=1e-9)
    assert abs(b.coords[WINGS] - ref.coords[WINGS]) <= 2 * tol  # 90.4°: within the sweep's 85° … 445°
    with pytest.raises(ModelError, match="periodic"):
        flexcraft.margin_portrait(sc, {WINGS: [0.0, 10.0, 20.0]}, c, **LOOP).minima(periodic=True)


def test_a_list_of_points_and_a_two_dimensional_grid_refine_as_the_line_does(craft, swept):
    """The same angles as a list of points, or as one line of a 2-D grid, give the
    same minima as the 1-D sweep (every point is solved on its own)."""
    sc, c = craft
    line = swept.minima("modulus_margin", periodic=False)
    near = ANGLES[6:13]  # 63° … 123°, around the minimum near 90.4°
    points = flexcraft.margin_portrait(sc, [{WINGS: float(a)} for a in near], c, **LOOP)
    (p,) = points.minima("modulus_margin")
    assert p.grid_index == (3,) and p.value == pytest.approx(line[0].value, rel=1e-12)
    assert p.coords[WINGS] == pytest.approx(line[0].coords[WINGS], abs=2e-6 * 60.0)
    hub = flexcraft.margin_portrait(sc, {"hub.mass": [2500.0, float(sc.hub.mass)], WINGS: near}, c, **LOOP)
    by_row = {m.grid_index[0]: m for m in hub.minima("modulus_margin", along=WINGS)}
    assert by_row[1].grid_index == (1, 3) and by_row[1].coords["hub.mass"] == float(sc.hub.mass)
    assert by_row[1].value == pytest.approx(line[0].value, rel=1e-12)
    assert hub.minima(along="hub.mass") == []  # two masses: no interior point, no minimum
    first = flexcraft.margin_portrait(sc, {WINGS: near, "hub.mass": [2500.0, float(sc.hub.mass)]}, c, **LOOP)
    by_column = {m.grid_index[1]: m for m in first.minima("modulus_margin", along=WINGS)}
    assert by_column[1].grid_index == (3, 1) and by_column[1].value == pytest.approx(line[0].value, rel=1e-12)
    assert by_column[0].coords == {**hub.minima("modulus_margin")[0].coords}


def test_no_minimum_beside_an_unstable_point_and_unrefined_minima(craft, swept):
    """The gain margin's smallest magnitudes are beside unstable grid points (it
    falls to 0 dB at the stability boundary): not minima between grid points."""
    low = int(np.argmin(np.where(swept.stable, np.abs(swept.gain_margin_db), np.inf)))
    assert not (swept.stable[low - 1] and swept.stable[low + 1])
    assert all(m.grid_index != (low,) for m in swept.minima("gain_margin_db"))
    raw = swept.minima(refine=False)
    assert [m.grid_index for m in raw] == [m.grid_index for m in swept.minima()]
    assert all(not m.refined and m.value == m.grid_value and m.coords == swept.point(m.grid_index) for m in raw)


def test_minima_arguments(swept):
    for bad, match in (({"quantity": "mode_cl_damping"}, "quantity"), ({"along": "hub.mass"}, "along"),
                       ({"tol": 0.0}, "tol")):
        with pytest.raises(ModelError, match=match):
            swept.minima(**bad)


def test_the_margin_map_marks_the_refined_minima(craft, swept):
    found = swept.minima()
    ax = plot.margin_map(swept, "modulus_margin", minima=found)
    assert "refined minimum" in [t.get_text() for t in ax.get_legend().get_texts()]
    (marks,) = [ln for ln in ax.get_lines() if ln.get_label() == "refined minimum"]
    mine = [m for m in found if m.quantity == "modulus_margin"]
    np.testing.assert_array_equal(marks.get_xdata(), [m.coords[WINGS] for m in mine])
    np.testing.assert_array_equal(marks.get_ydata(), [m.value for m in mine])
    assert not any(ln.get_label() == "refined minimum" for ln in plot.margin_map(swept, "phase_margin_deg",
                                                                                  minima=found).get_lines())
    sc, c = craft
    grid = flexcraft.margin_portrait(sc, {"hub.mass": [2500.0, 3000.0], WINGS: ANGLES[6:13]}, c, **LOOP)
    two = grid.minima("modulus_margin")
    ax = plot.margin_map(grid, "modulus_margin", minima=two)
    (marks,) = [ln for ln in ax.get_lines() if ln.get_label() == "refined minimum"]
    np.testing.assert_array_equal(marks.get_xdata(), [m.coords[WINGS] for m in two])
    np.testing.assert_array_equal(marks.get_ydata(), [m.coords["hub.mass"] for m in two])
    with pytest.raises(ModelError, match="MarginMinimum"):
        plot.margin_map(swept, minima=[object()])
    assert isinstance(found[0], MarginMinimum)
