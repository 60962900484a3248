"""Double phase plane figures and time histories, rendered with Agg and checked for content."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest

from flexcraft import plot
from flexcraft.control import OpenLoop, Relay
from flexcraft.errors import ClosedLoopWarning, ModelError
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


def _relay_run(t_end=300.0, **kw):
    return simulate(M, Relay(0.5, 2e-3, hysteresis=5e-4, lead=2.0), t_end=t_end, x0=(0.02, 0.0), **kw)


def test_closed_loop_history_has_three_panels_with_the_dead_band_capture_and_exact_torque():
    sim = _relay_run()
    att, rate, torque = plot.closed_loop_history(sim)
    assert len(att.figure.axes) == 3
    assert att.get_ylabel() == "attitude α (rad)" and rate.get_ylabel() == "rate α̇ (rad/s)"
    assert torque.get_ylabel() == "torque Γ (N·m)" and torque.get_xlabel() == "time t (s)"
    bands = sorted(line.get_ydata()[0] for line in att.lines if line.get_linestyle() == "--")
    assert bands == [-2e-3, 2e-3]
    (cap,) = [line for line in att.lines if line.get_label().startswith("captured at")]
    assert cap.get_xdata()[0] == sim.capture_time
    assert att.get_title().startswith("t: captured in ±0.002 rad at t = ")
    np.testing.assert_array_equal(rate.lines[0].get_ydata(), sim.rate)
    # The torque panel draws the exact segments (every pulse), not the samples.
    (steps,) = torque.patches
    np.testing.assert_array_equal(steps.get_data().edges, sim.bounds)
    assert f"{sim.firings} firings" in [t.get_text() for t in torque.get_legend().get_texts()][-1]
    att.figure.canvas.draw()
    with pytest.raises(ModelError, match="^ax: must be three Axes"):
        plot.closed_loop_history(sim, ax=[att])


def test_double_phase_plane_draws_the_relay_switching_lines():
    sim = _relay_run()
    dpp = double_phase_plane(sim, M)
    ax = plot.double_phase_plane(dpp)
    fire = [line for line in ax.lines if line.get_label().startswith("fire")]
    stop = [line for line in ax.lines if line.get_label().startswith("stop")]
    assert len(fire) == len(stop) == 1 and len([ln for ln in ax.lines if ln.get_color() == "C2"]) == 4
    # σ = α + τ ω_d β = δ: the line through (δ, 0) with slope −1/(τ ω_d).
    assert fire[0]._xy1 == (2e-3, 0.0) and fire[0]._slope == pytest.approx(-1 / (2.0 * dpp.omega_d))
    with pytest.warns(ClosedLoopWarning, match="limit-cycles"):
        no_lead = double_phase_plane(simulate(M, Relay(0.5, 2e-3), t_end=20.0, x0=(0.02, 0.0)), M)
    vertical = [ln for ln in plot.double_phase_plane(no_lead).lines if ln.get_color() == "C2"]
    assert sorted(ln.get_xdata()[0] for ln in vertical) == [-2e-3, 2e-3]


def test_a_coarse_run_is_resampled_exactly_for_the_fastest_drawn_mode():
    # 2001 samples over 600 s (0.3 s) of a drawn 2 rad/s mode (3.1 s, α̃_c 6 % of
    # the dominant one): polygons; the plane re-evaluates the exact history at
    # 40 samples per period instead, and agrees with a finely sampled run of the
    # same law at the same times.
    m = ModalModel(**{**M.__dict__, "k": np.array([3.0, 3.0]), "participation": np.sqrt(np.array([3.0, 3.0]) / 100)})
    law = Relay(0.5, 2e-3, hysteresis=5e-4, lead=2.0)
    dpp = double_phase_plane(simulate(m, law, t_end=600.0, x0=(0.02, 0.0)), m)
    step = 2 * np.pi / 2.0 / 40
    assert np.max(np.diff(dpp.t)) <= step * (1 + 1e-12) and dpp.t[-1] == 600.0
    ref = double_phase_plane(simulate(m, law, t_end=600.0, x0=(0.02, 0.0), t_eval=dpp.t), m)
    np.testing.assert_array_equal(ref.t, dpp.t)
    # The core's run and the re-evaluation round differently (3e-13 rad measured
    # over 600 s): 1e-10 of the initial error.
    np.testing.assert_allclose(dpp.composite, ref.composite, rtol=0, atol=2e-12)
    np.testing.assert_allclose(dpp.rigid, ref.rigid, rtol=0, atol=2e-12)
    np.testing.assert_array_equal(dpp.centre, ref.centre)


@pytest.mark.parametrize("size", [(7.0, 4.2), (3.0, 3.0), (2.5, 2.5)])
def test_washout_plane_tick_labels_do_not_overlap(size):
    # The ring's radii are small (1e-5 to 1e-2 rad) and its scales equal: with the
    # data limits widened after the ticks were chosen, 2.5-inch planes ran their
    # x labels together.
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    for torque in (1.0, 1e-3):
        fig = Figure(figsize=size, layout="constrained")
        ax = plot.washout_plane(double_phase_plane(simulate(M, OpenLoop(torque), t_end=60.0), M), ax=fig.add_subplot())
        canvas = FigureCanvasAgg(fig)
        canvas.draw()
        renderer = canvas.get_renderer()
        for axis, ticks in ((ax.xaxis, ax.get_xticklabels()), (ax.yaxis, ax.get_yticklabels())):
            lo, hi = sorted(axis.get_view_interval())
            boxes = [t.get_window_extent(renderer) for t, at in zip(ticks, axis.get_ticklocs())
                     if t.get_text() and lo <= at <= hi]
            assert len(boxes) >= 3
            assert not any(a.overlaps(b) for i, a in enumerate(boxes) for b in boxes[i + 1:])
