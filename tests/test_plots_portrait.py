"""Figures of the dynamic portrait, rendered with Agg and checked for content."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest
from craft import hub, solar_panel

from flexcraft import ModelError, Spacecraft, plot, portrait

ANGLE = "solar_panel[0].drive_angle_deg"


def _wing():
    return Spacecraft.from_dict({
        "hub": hub(900.0, ((350.0, 0, 0), (0, 320.0, 0), (0, 0, 350.0))),
        "solar_panel": [solar_panel(root=(0.0, 1.0, 0.0), drive=0.0, masses=[20.0, 18.0, 9.0, 9.0],
                                    lengths=[2.5, 2.4, 1.0, -1.0], bending=[200.0, 180.0, 500.0, 450.0])],
    })


@pytest.fixture(scope="module")
def tracked():
    return portrait(_wing(), {ANGLE: np.linspace(3.0, 173.0, 35)}, axis="z", order="tracked", progress=False)


def _mode_lines(ax):
    return [ln for ln in ax.get_lines() if ln.get_label().startswith("mode ")]


def test_dynamic_portrait_stacks_omega_k_alpha_with_tracked_colours_and_minima(tracked):
    minima = tracked.minima("alpha_c")
    axes = plot.dynamic_portrait(tracked, minima=minima)
    assert len(axes) == 3 and axes[0].figure is axes[2].figure
    omega_ax, k_ax, alpha_ax = axes
    lines = _mode_lines(omega_ax)
    assert len(lines) == tracked.n_modes
    for i, ln in enumerate(lines):
        np.testing.assert_allclose(ln.get_xdata(), tracked.coords[ANGLE])
        np.testing.assert_allclose(ln.get_ydata(), tracked.omega[:, i])
    # The same mode has the same colour in every panel.
    colours = {ln.get_label(): ln.get_color() for ln in lines}
    for ax in (k_ax, alpha_ax):
        for ln in _mode_lines(ax):
            assert ln.get_color() == colours[ln.get_label()]
    assert "(rad/s)" in omega_ax.get_ylabel() and "(rad)" in alpha_ax.get_ylabel()
    assert "(deg)" in alpha_ax.get_xlabel() and alpha_ax.get_yscale() == "log"
    diamonds = [ln for ln in alpha_ax.get_lines() if ln.get_marker() == "D"]
    assert len(diamonds) == len(minima) > 0
    floor = 1e-9 * np.nanmax(tracked.alpha_c)
    for d, m in zip(diamonds, minima):
        assert abs(d.get_xdata()[0] - 90.0) < 1e-5
        # A minimum below the drawn range sits hollow on the floor, not at a made-up value.
        below = not m.value > floor
        assert (d.get_markerfacecolor() == "none") == below
        assert d.get_ydata()[0] == (floor if below else m.value)
    labels = [t.get_text() for t in alpha_ax.get_legend().get_texts()]
    assert set(labels) <= {"minimum", "minimum below the scale", "LFS boundary"} and "minimum" in "".join(labels)
    # The exact LFS crossings, refined, as vertical marks on every panel.
    crossings = tracked.boundary("lfs")
    marks = [ln for ln in alpha_ax.get_lines() if ln.get_linestyle() == "-."]
    assert len(crossings) > 0 and [m.get_xdata()[0] for m in marks] == pytest.approx(list(crossings))
    assert not [ln for ln in k_ax.get_lines() if ln.get_marker() == "D"]


def test_lfs_stretches_are_highlighted(tracked):
    ax = plot.portrait_lines(tracked, "k")
    thick = [ln for ln in ax.get_lines() if ln.get_linewidth() > 4]
    significant = [i for i in range(tracked.n_modes) if tracked.lfs[:, i].any()]
    assert significant, "the soft wing is an LFS about z near γ = 0"
    assert len(thick) == len(significant)
    y = thick[0].get_ydata()
    np.testing.assert_array_equal(np.isfinite(y), tracked.lfs[:, significant[0]])


def test_portrait_map_shows_the_quantity_and_the_lfs_boundary():
    p = portrait(_wing(), {"solar_panel[0].lengths[1]": np.linspace(1.5, 3.5, 9), ANGLE: np.linspace(0, 180, 13)},
                 axis="z", progress=False)
    lfs = p.lfs.any(axis=-1)
    assert lfs.any() and not lfs.all()
    ax = plot.portrait_map(p, "k")
    mesh = ax.collections[0]
    np.testing.assert_allclose(np.asarray(mesh.get_array()).reshape(p.shape), p.k.max(axis=-1))
    assert ax.get_legend().get_texts()[0].get_text() == "LFS boundary"
    # The refined boundary, drawn in two strokes through the located crossings.
    curves = p.boundary("lfs")
    drawn = [ln for ln in ax.get_lines() if len(ln.get_xdata()) and ln.get_linestyle() == "--"]
    assert len(drawn) == len(curves) > 0
    for ln, c in zip(drawn, curves):
        np.testing.assert_allclose(np.column_stack([ln.get_ydata(), ln.get_xdata()]), c)
    assert "(m)" in ax.get_ylabel() and "(deg)" in ax.get_xlabel()
    one = plot.portrait_map(p, "omega", mode=1, lfs_boundary=False)
    np.testing.assert_allclose(np.asarray(one.collections[0].get_array()).reshape(p.shape), p.omega[..., 1])


def test_figures_reject_what_they_cannot_draw(tracked):
    with pytest.raises(ModelError, match="2-D"):
        plot.portrait_map(tracked)
    with pytest.raises(ModelError, match="quantity"):
        plot.portrait_lines(tracked, "mass")
    three = portrait(_wing(), {ANGLE: [0.0, 10.0]}, axis=None, progress=False)
    with pytest.raises(ModelError, match="control_axis"):
        plot.portrait_lines(three, "k")
    assert plot.portrait_lines(three, "k", control_axis="x").get_ylabel().endswith("axis x")
    grid = portrait(_wing(), {"hub.mass": [800.0, 900.0], ANGLE: [0.0, 10.0, 20.0]}, axis="z", progress=False)
    with pytest.raises(ModelError, match="at="):
        plot.portrait_lines(grid)
    ax = plot.portrait_lines(grid, at={"hub.mass": 1})
    np.testing.assert_allclose(_mode_lines(ax)[0].get_ydata(), grid.omega[1, :, 0])


def _legend_texts(ax):
    return [t.get_text() for t in ax.get_legend().get_texts()]


def _outside(ax):
    """The legend's box lies right of the axes' box (it covers no data)."""
    ax.figure.canvas.draw()
    legend = ax.get_legend().get_window_extent()
    return legend.x0 >= ax.get_window_extent().x1


@pytest.fixture(scope="module")
def yaw():
    from flexcraft import examples

    drive = "solar_panel[0].drive_angle_deg|-solar_panel[1].drive_angle_deg"
    return portrait(examples.load("geo_comsat"), {drive: np.linspace(0.0, 180.0, 61)}, axis="z", progress=False)


def test_review_figure_labels_legends_emphasis_and_thresholds(yaw):
    minima = yaw.minima()
    omega_ax, k_ax, alpha_ax = plot.dynamic_portrait(yaw, minima=minima)
    # The x label is the path's last name with its unit, not the raw linked path.
    assert alpha_ax.get_xlabel() == "drive angle (deg)"
    # Only the modes excited about z are drawn, and the legend lists exactly those.
    k = yaw.k
    excited = [i for i in range(yaw.n_modes) if (k[:, i] > 1e-9 * k.max()).any()]
    assert 0 < len(excited) < yaw.n_modes
    mode_entries = [t for t in _legend_texts(omega_ax) if t.startswith("mode ")]
    assert sorted(int(t.split()[1]) - 1 for t in mode_entries) == excited
    assert all(_outside(ax) for ax in (omega_ax, k_ax, alpha_ax))
    # The dominant mode (2 at most angles) is the thickest line, in a strong red, and says so.
    lines = {ln.get_label(): ln for ln in omega_ax.get_lines() if ln.get_label().startswith("mode ")}
    dominant = np.bincount(yaw.dominant).argmax()
    top = lines[f"mode {dominant + 1} (dominant)"]
    assert top.get_color() == "C3" and top.get_linewidth() == max(ln.get_linewidth() for ln in lines.values())
    plain = [ln for label, ln in lines.items() if "(" not in label]
    assert plain and all(ln.get_linewidth() < top.get_linewidth() for ln in plain)
    # k = π²/4 on the k panel; ω = √(2k)/t_ref where k ≥ π²/4 on the ω panel.
    threshold = [ln for ln in k_ax.get_lines() if ln.get_label().startswith("k = π²/4")]
    assert len(threshold) == 1 and threshold[0].get_ydata()[0] == pytest.approx(np.pi**2 / 4)
    assert any(t.startswith("ω = √(2k)/t_ref") for t in _legend_texts(omega_ax))
    dotted = [ln for ln in omega_ax.get_lines() if ln.get_linestyle() == ":" and len(ln.get_xdata())]
    d = int(dominant)
    limit = np.where(k[:, d] >= np.pi**2 / 4, np.sqrt(2 * k[:, d]), np.nan)
    assert any(np.allclose(ln.get_ydata(), limit, equal_nan=True) for ln in dotted)
    # Every minimum carries its mode number.
    assert sorted(t.get_text() for t in alpha_ax.texts) == sorted(str(m.mode + 1) for m in minima)


def test_user_labels_per_sweep(yaw):
    drive = yaw.paths[0]
    ax = plot.portrait_lines(yaw, "alpha_c", label="solar-array drive γ (deg)")
    assert ax.get_xlabel() == "solar-array drive γ (deg)"
    axes = plot.dynamic_portrait(yaw, label={drive: "γ (deg)"})
    assert axes[-1].get_xlabel() == "γ (deg)"
    p = portrait(_wing(), {"solar_panel[0].lengths[1]": [2.0, 3.0], ANGLE: [0.0, 90.0]}, axis="z", progress=False)
    ax = plot.portrait_map(p, label={"solar_panel[0].lengths[1]": "outer length (m)"})
    assert ax.get_ylabel() == "outer length (m)" and ax.get_xlabel() == "drive angle (deg)"
    with pytest.raises(ModelError, match="names no swept path"):
        plot.portrait_map(p, label={"hub.mass": "m"})
    with pytest.raises(ModelError, match="two axes"):
        plot.portrait_map(p, label="one")


def test_classification_chart_rings_the_dominant_mode_and_keeps_its_legend_off_the_data():
    from flexcraft import classify, examples, modal_model

    c = classify(modal_model(examples.load("geo_comsat"), "z"))
    ax = plot.classification_chart(c)
    assert f"dominant: mode {c.dominant + 1}" in _legend_texts(ax) and _outside(ax)
    bold = [t for t in ax.texts if t.get_fontweight() == "bold"]
    assert [t.get_text() for t in bold] == [str(c.dominant + 1)]
