"""Figures of the foundation, rendered with Agg and checked for content."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest

import flexcraft
from flexcraft import plot


def test_step_response_figure_shows_rigid_flexible_and_total():
    m = flexcraft.modal_model(flexcraft.examples.load("geo_comsat"), "z")
    t = np.linspace(0, 60, 400)
    r = m.step_response(t, 1e-3)
    ax = plot.step_response(r)
    lines = ax.get_lines()
    assert [ln.get_label() for ln in lines] == ["rigid ᾱ(t)", "flexible α̃(t)", "total α(t)"]
    np.testing.assert_allclose(lines[0].get_ydata(), r.rigid)
    np.testing.assert_allclose(lines[1].get_ydata(), r.flexible)
    np.testing.assert_allclose(lines[2].get_ydata(), r.total)
    assert "(s)" in ax.get_xlabel() and "(rad)" in ax.get_ylabel()


def test_step_response_figure_draws_on_given_axes_and_rejects_three_axis():
    from matplotlib.figure import Figure

    ax = Figure().add_subplot()
    m = flexcraft.modal_model(flexcraft.examples.load("eo_smallsat"), "x")
    assert plot.step_response(m.step_response(np.linspace(0, 1, 5)), ax=ax) is ax
    m3 = flexcraft.modal_model(flexcraft.examples.load("eo_smallsat"), None)
    with pytest.raises(ValueError, match="single-axis"):
        plot.step_response(m3.step_response(np.linspace(0, 1, 5), torque=[1, 0, 0]))
