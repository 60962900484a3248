"""Double phase plane figures and time histories, rendered with Agg and checked for content."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest

from flexcraft import plot
from flexcraft.control import OpenLoop, Relay
from flexcraft.errors import ModelError
from flexcraft.modal import ModalModel
from flexcraft.phase import alpha_star, double_phase_plane
from flexcraft.simulate import simulate

M = ModalModel(axis="x", omega=np.array([0.5, 2.0]), k=np.array([3.0, 0.3]), inertia=100.0,
               participation=np.sqrt(np.array([3.0, 0.3]) / 100), mechanism_k=np.zeros(0),
               mechanism_participation=np.zeros(0), clusters=(), translation="free", name="t")


def test_fig6_double_phase_plane_draws_the_rigid_and_true_trajectories():
    sim = simulate(M, OpenLoop(1.0), t_end=20.0, t_eval=np.linspace(0, 20, 401))
    dpp = double_phase_plane(sim, M)
    ax = plot.double_phase_plane(dpp)
    rigid, true = ax.lines[0], ax.lines[1]
    np.testing.assert_allclose(rigid.get_xdata(), dpp.rigid)
    np.testing.assert_allclose(true.get_ydata(), dpp.rigid_beta + dpp.flex_beta)
    assert "β" in ax.get_ylabel()
    ax.figure.canvas.draw()


def test_fig7_washout_ring_has_mean_radius_and_width():
    sim = simulate(M, OpenLoop(1.0), t_end=60.0)
    dpp = double_phase_plane(sim, M)
    ax = plot.washout_plane(dpp)
    mean = ax.lines[1]
    assert np.hypot(mean.get_xdata(), mean.get_ydata()) == pytest.approx(dpp.mean_radius)
    inner, outer = ax.lines[2], ax.lines[3]
    r_in = np.hypot(inner.get_xdata(), inner.get_ydata())[0]
    r_out = np.hypot(outer.get_xdata(), outer.get_ydata())[0]
    assert r_out - r_in == pytest.approx(dpp.width)
    assert "χ" in ax.get_title()


def test_fig9_marks_alpha_star():
    ax = plot.lfs_phase(M, 0.01)
    star = [ln for ln in ax.lines if ln.get_label().startswith("α*")][0]
    np.testing.assert_allclose(star.get_xdata(), alpha_star(M, 0.01))
    # The crossing lies on the parabola α̇²/ω² = 2fα/ω².
    np.testing.assert_allclose(star.get_ydata()[0] ** 2, 2 * 0.01 * alpha_star(M, 0.01) / 0.25)


def test_time_histories():
    sim = simulate(M, Relay(0.5, 0.002, hysteresis=5e-4, lead=2.0), t_end=100.0, x0=(0.02, 0.0))
    for q, n in (("alpha", 1), ("rate", 1), ("torque", 1), ("modal", 2)):
        ax = plot.time_history(sim, quantity=q)
        assert len(ax.lines) == n
        assert ax.get_xlabel() == "time t (s)"
    np.testing.assert_allclose(plot.time_history(sim, quantity="torque").lines[0].get_ydata(), sim.torque)
    with pytest.raises(ModelError, match="quantity"):
        plot.time_history(sim, quantity="nope")


def test_fig7_with_the_equivalent_process_ring():
    from flexcraft.phase import equivalent_process

    k = np.array([3.0, 0.2, 0.25, 0.3])
    m = ModalModel(axis="x", omega=np.array([0.5, 2.0, 2.3, 2.9]), k=k, inertia=100.0,
                   participation=np.sqrt(k / 100), mechanism_k=np.zeros(0), mechanism_participation=np.zeros(0),
                   clusters=(), translation="free", name="t4")
    sim = simulate(m, OpenLoop(1.0), t_end=60.0, t_eval=np.linspace(0, 60, 1201))
    dpp = double_phase_plane(sim, m)
    eq = equivalent_process(m, 1.0 / m.inertia, seed=0)
    ax = plot.washout_plane(dpp, equivalent=eq)
    ring = ax.lines[-1]
    assert "eq. 21" in ring.get_label()
    a_r, b_r = eq.at(dpp.t)
    np.testing.assert_allclose(ring.get_xdata(), dpp.flex - dpp.centre + a_r)
    np.testing.assert_allclose(ring.get_ydata(), dpp.flex_beta + b_r)
    # The dominant circle has radius α̃_cd; the process moves the points off it by
    # at most its envelope, in α, and by its rate over ω_d, in β.
    r = np.hypot(ring.get_xdata(), ring.get_ydata())
    acd = 3.0 / 100 / 0.25
    bound = np.max(np.hypot(a_r, b_r))
    assert np.all(np.abs(r - acd) <= bound * (1 + 1e-9))
    assert np.max(np.abs(r - acd)) > 0.5 * bound
    assert len(plot.washout_plane(dpp).lines) == len(ax.lines) - 1
    ax.figure.canvas.draw()
    other = equivalent_process(ModalModel(**{**m.__dict__, "omega": m.omega * 1.5}), 0.01, seed=0)
    with pytest.raises(ModelError, match="equivalent"):
        plot.washout_plane(dpp, equivalent=other)
