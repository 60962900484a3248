"""Figures of the LFS definition and of reduction, rendered with Agg and checked
for what they show: points, boundaries, bars, curves, labels."""

from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest
from matplotlib.collections import PathCollection, PolyCollection
from matplotlib.container import BarContainer
from matplotlib.figure import Figure

import flexcraft
from flexcraft import ModelError, classify, plot, reduce
from flexcraft.lfs import K_THRESHOLD
from test_lfs import model, second_dominant


def labelled(ax, label):
    found = [ln for ln in ax.get_lines() if ln.get_label() == label]
    assert len(found) == 1, [ln.get_label() for ln in ax.get_lines()]
    return found[0]


def test_classification_chart_shows_modes_boundaries_and_region():
    # Modes: 0 significant; 1 k too small; 2 too stiff; 3 not excited (k = 0, hidden).
    c = classify(model([1.0, 0.5, 6.0, 7.0], [3.0, 0.5, 4.0, 0.0]), reference_time=0.5)
    ax = plot.classification_chart(c)
    points = {coll.get_label(): coll for coll in ax.collections if isinstance(coll, PathCollection)}
    np.testing.assert_allclose(points["significant mode"].get_offsets(), [[3.0, 1.0]])
    np.testing.assert_allclose(points["mode"].get_offsets(), [[0.5, 0.25], [4.0, 36.0]])
    # Marker area grows with α_c: mode 1 (α_c = 3) is the dominant one.
    sig_size = points["significant mode"].get_sizes()[0]
    assert sig_size > points["mode"].get_sizes().max()
    assert sorted(t.get_text() for t in ax.texts if t.get_text().isdigit()) == ["1", "2", "3"]
    assert any("1 mode(s) with k" in t.get_text() for t in ax.texts)
    vertical = labelled(ax, "k = π²/4")
    assert vertical.get_xdata()[0] == pytest.approx(K_THRESHOLD)
    slope = labelled(ax, "ω² = 2k/t_ref² (t_ref = 0.5 s)")
    np.testing.assert_allclose(np.asarray(slope.get_ydata()) / np.asarray(slope.get_xdata()), 2 / 0.25)
    region = [coll for coll in ax.collections if isinstance(coll, PolyCollection)]
    assert len(region) == 1 and region[0].get_label() == "LFS region"
    verts = region[0].get_paths()[0].vertices
    assert verts[:, 0].min() == pytest.approx(K_THRESHOLD)  # the region starts at k = π²/4
    assert ax.get_xscale() == "log" and ax.get_yscale() == "log"
    assert ax.get_title().endswith(": LFS")
    assert "k" in ax.get_xlabel() and "rad²/s²" in ax.get_ylabel()


def test_classification_chart_of_a_rigid_like_axis_draws_on_given_axes():
    ax = Figure().add_subplot()
    c = classify(model([20.0, 40.0], [0.1, 0.01]))
    assert plot.classification_chart(c, ax=ax) is ax
    assert ax.get_title().endswith("not LFS")
    assert not any(coll.get_label() == "significant mode" for coll in ax.collections)


def test_mode_ranking_orders_by_alpha_c_and_separates_kept_from_dropped():
    m = model([0.5, 1.0, 2.0, 5.0, 6.0], [0.02, 1.0, 0.3, 2.0, 0.0])
    r = reduce(m)
    # α_c = [0.08, 1, 0.075, 0.08, 0]: ranking modes 2, 1, 4, 3 (stable on the tie); mode 5 hidden.
    ax = plot.mode_ranking(r)
    bars = {b.get_label(): b for b in ax.containers if isinstance(b, BarContainer)}
    assert set(bars) == {"kept", "dropped"}
    kept_heights = [p.get_height() for p in bars["kept"]]
    assert kept_heights == pytest.approx([1.0])
    dropped_heights = [p.get_height() for p in bars["dropped"]]
    assert dropped_heights == pytest.approx([0.08, 0.08, 0.075])
    ticks = [t.get_text().split("\n")[0] for t in ax.get_xticklabels()]
    assert ticks == ["2", "1", "4", "3"]
    assert ax.get_xticklabels()[0].get_text().split("\n")[1] == "1"  # ω of mode 2
    threshold = [ln for ln in ax.get_lines() if ln.get_label().startswith("threshold 0.1")]
    assert threshold[0].get_ydata()[0] == pytest.approx(0.1)
    assert any("1 mode(s) with α̃_c = 0" in t.get_text() for t in ax.texts)
    assert any(t.get_text() == "d" for t in ax.texts)
    assert ax.get_yscale() == "log"


def test_mode_ranking_marks_values_below_the_axis():
    r = reduce(model([1.0, 2.0, 3.0], [1.0, 1e-14, 0.5]))
    ax = plot.mode_ranking(r)
    below = [ln for ln in ax.get_lines() if ln.get_label().startswith("below")]
    assert len(below) == 1 and list(below[0].get_xdata()) == [2]  # third in the ranking
    assert ax.get_ylim()[0] == pytest.approx(1e-9)


def test_rigid_vs_flexible_is_the_papers_fig_8():
    c = classify(flexcraft.modal_model(second_dominant(), "z"))
    f = 0.5
    ax = plot.rigid_vs_flexible(c, f=f)
    w, k = c.omega[1], c.k[1]
    tau = math.pi / w
    rigid = labelled(ax, "rigid ᾱ(t) = f t²/2")
    flex = labelled(ax, "flexible α̃(t), mode 2")
    t = np.asarray(rigid.get_xdata())
    np.testing.assert_allclose(rigid.get_ydata(), f * t**2 / 2)
    np.testing.assert_allclose(flex.get_ydata(), f * k / w**2 * (1 - np.cos(w * t)), atol=1e-15)
    assert t[-1] == pytest.approx(2.5 * tau)
    assert labelled(ax, f"τ = π/ω = {tau:.3g} s").get_xdata()[0] == pytest.approx(tau)
    marks = labelled(ax, "ᾱ(τ), α̃(τ)")
    np.testing.assert_allclose(marks.get_ydata(), [f * tau**2 / 2, 2 * f * k / w**2])
    # k > π²/4 here, so the flexure maximum exceeds the rigid displacement.
    assert marks.get_ydata()[1] > marks.get_ydata()[0]
    assert "≥ π²/4" in ax.get_title()
    other = plot.rigid_vs_flexible(c, mode=0)
    assert "< π²/4" in other.get_title()


def test_rigid_vs_flexible_refuses_an_axis_without_excited_modes():
    c = classify(model([1.0], [0.0]))
    with pytest.raises(ModelError, match="no mode is excited"):
        plot.rigid_vs_flexible(c)
    with pytest.raises(ModelError, match="mode"):
        plot.rigid_vs_flexible(c, mode=3)


@pytest.mark.parametrize("part", ["flexible", "total"])
def test_reduction_response_shows_full_reduced_and_their_difference(part):
    m = flexcraft.modal_model(second_dominant(), "z")
    r = reduce(m, method="frequency", f=0.1)
    t = np.linspace(0, 30, 300)
    ax = plot.reduction_response(r, t=t, part=part)
    full = labelled(ax, "full (2 modes)")
    red = labelled(ax, "reduced (1 modes)")
    diff = labelled(ax, "difference e(t)")
    sf, sr = m.step_response(t, 0.1), r.model.step_response(t, 0.1)
    want_full, want_red = (sf.flexible, sr.flexible) if part == "flexible" else (sf.total, sr.total)
    np.testing.assert_allclose(full.get_ydata(), want_full)
    np.testing.assert_allclose(red.get_ydata(), want_red)
    np.testing.assert_allclose(diff.get_ydata(), r.error(t), atol=1e-14)
    worst = [ln for ln in ax.get_lines() if ln.get_label().startswith("worst e")][0]
    assert worst.get_xdata()[0] == r.worst_time and worst.get_ydata()[0] == r.worst_error
    assert labelled(ax, "bound 2 Σ_dropped α̃_c").get_ydata()[0] == pytest.approx(r.error_bound)


def test_reduction_response_default_times_span_the_horizon():
    r = reduce(flexcraft.modal_model(second_dominant(), "z"))
    ax = plot.reduction_response(r)
    x = np.asarray(labelled(ax, "difference e(t)").get_xdata())
    assert x[0] == 0.0 and x[-1] == pytest.approx(r.horizon) and 1000 <= x.size <= 20000
    with pytest.raises(ModelError, match="part"):
        plot.reduction_response(r, part="rigid")
