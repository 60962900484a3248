"""Model-order reduction (eq. 15): selection, the record of what was dropped, and
the error measures against closed forms and the full model's step response."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import flexcraft
from flexcraft import ModelError, reduce
from flexcraft.modal import ModalModel
from flexcraft.reduction import _worst_step_error, worst_step_error
from test_lfs import model, second_dominant


def dropped_motion(m, dropped, t, f):
    """Σ_dropped α̃_ci (1 − cos ω_i t), written from eq. 23."""
    a = f * m.k[dropped] / m.omega[dropped] ** 2
    return np.array([np.sum(a * (1 - np.cos(m.omega[dropped] * s))) for s in t])


def test_excitability_keeps_the_dominant_second_mode_frequency_truncation_loses_it():
    m = flexcraft.modal_model(second_dominant(), "z")
    by_alpha = reduce(m)
    by_freq = reduce(m, method="frequency")
    assert by_alpha.dominant == by_freq.dominant == 1
    assert by_alpha.kept.tolist() == [1] and by_alpha.dropped.tolist() == [0]
    assert by_freq.kept.tolist() == [0] and by_freq.dropped.tolist() == [1]  # same order, 1 mode
    a = m.alpha_c()
    assert by_alpha.static_error == pytest.approx(a[0], rel=1e-14)
    assert by_freq.static_error == pytest.approx(a[1], rel=1e-14)
    # The default horizon (ten periods of mode 1) holds peaks of either dropped mode.
    assert by_alpha.worst_error == pytest.approx(2 * a[0], rel=1e-12)
    assert by_freq.worst_error == pytest.approx(2 * a[1], rel=1e-12)
    assert by_freq.worst_error > 20 * by_alpha.worst_error
    # The earliest peak of a single dropped mode: t = π/ω.
    assert by_freq.worst_time == pytest.approx(math.pi / m.omega[1], rel=1e-7)


@pytest.mark.parametrize("method", ["excitability", "frequency"])
def test_step_response_error_is_the_dropped_modes_contribution(method):
    sc = flexcraft.examples.load("geo_comsat")
    m = flexcraft.modal_model(sc, "z")
    f = 0.02
    r = reduce(m, method=method, f=f, threshold=0.05)
    t = np.linspace(0.0, 60.0, 701)
    diff = m.step_response(t, f).total - r.model.step_response(t, f).total
    expected = dropped_motion(m, r.dropped, t, f)
    scale = np.abs(m.step_response(t, f).total).max()
    np.testing.assert_allclose(diff, expected, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(r.error(t), expected, rtol=1e-12, atol=1e-18)
    # The measures are the dropped modes' too.
    a = m.alpha_c(f)[r.dropped]
    assert r.static_error == pytest.approx(a.sum(), rel=1e-13)
    assert r.error_bound == pytest.approx(2 * a.sum(), rel=1e-13)
    assert r.horizon >= t[-1]  # so the worst error covers every sample above
    assert expected.max() <= r.worst_error * (1 + 1e-12) + 1e-18
    assert r.worst_error <= r.error_bound * (1 + 1e-12)
    assert r.error(np.array([r.worst_time]))[0] == pytest.approx(r.worst_error, rel=1e-12)


def test_reduced_model_is_the_kept_modes_of_the_full_one():
    m = flexcraft.modal_model(flexcraft.examples.load("geo_comsat"), "z")
    r = reduce(m)
    red = r.model
    assert isinstance(red, ModalModel)
    np.testing.assert_array_equal(red.omega, m.omega[r.kept])
    np.testing.assert_array_equal(red.k, m.k[r.kept])
    np.testing.assert_array_equal(red.participation, m.participation[r.kept])
    assert red.inertia == m.inertia and red.rigid_gain == m.rigid_gain and red.axis == "z"
    assert sorted(r.kept.tolist() + r.dropped.tolist()) == list(range(m.n_modes))
    a, b, c, d = red.to_state_space()
    assert a.shape == (2 + 2 * r.kept.size,) * 2
    # The full model is untouched.
    assert m.n_modes == r.full.n_modes and r.full is m


def test_threshold_is_strict_as_eq_15():
    # α_c = k/ω² with ω = 1: the second mode sits exactly on 0.1·α_cd, and is dropped.
    m = model([1.0, 1.5, 2.0], [1.0, 0.1 * 1.5**2, np.nextafter(0.1, 1.0) * 4.0])
    r = reduce(m)
    assert r.alpha_c[1] == 0.1 and r.threshold_value == 0.1
    assert r.kept.tolist() == [0, 2]
    assert reduce(m, threshold=0.0).kept.tolist() == [0, 1, 2]
    # A threshold above 1 still keeps the dominant mode.
    assert reduce(m, threshold=5.0).kept.tolist() == [0]


def test_selection_does_not_depend_on_f_and_errors_scale_with_it():
    m = model([0.5, 1.0, 2.0, 5.0], [0.02, 1.0, 0.3, 2.0])
    r1, r2 = reduce(m, f=1.0), reduce(m, f=3.0)
    np.testing.assert_array_equal(r1.kept, r2.kept)
    for name in ("static_error", "worst_error", "error_bound", "threshold_value"):
        assert getattr(r2, name) == pytest.approx(3 * getattr(r1, name), rel=1e-10)
    assert r2.chi == pytest.approx(r1.chi, rel=1e-14)


def test_wash_out_ratio_closed_form():
    # α_c = [1, 0.5, 0.25, 0.05]: χ = 0.8 (eq. 20); threshold 0.3 keeps modes 0, 1.
    m = model([1.0, 1.0, 2.0, 2.0], [1.0, 0.5, 1.0, 0.2])
    r = reduce(m, threshold=0.3)
    assert r.kept.tolist() == [0, 1]
    assert r.chi == pytest.approx(0.8)
    assert r.chi_reduced == pytest.approx(0.5)
    assert r.ring_width == pytest.approx(0.8)


def test_keep_forces_modes_and_is_recorded():
    m = model([0.5, 1.0, 2.0, 5.0], [0.02, 1.0, 0.3, 2.0])
    r = reduce(m, keep=[3, 0, 3])
    assert r.forced.tolist() == [0, 3]
    assert set(r.kept.tolist()) >= {0, 1, 3}
    rf = reduce(m, method="frequency", n_modes=1, keep=[np.int64(2)])
    assert rf.kept.tolist() == [0, 2]


def test_frequency_method_counts_only_excited_modes_and_defaults_to_equal_order():
    # Mode 1 has k = 0 (a cluster partner): frequency truncation skips it.
    m = model([0.5, 0.5, 1.0, 2.0, 5.0], [0.2, 0.0, 0.01, 3.0, 0.01])
    by_alpha = reduce(m)
    assert by_alpha.kept.tolist() == [0, 3]
    by_freq = reduce(m, method="frequency")
    assert by_freq.kept.tolist() == [0, 2]
    assert reduce(m, method="frequency", n_modes=3).kept.tolist() == [0, 2, 3]
    assert reduce(m, method="frequency", n_modes=99).kept.tolist() == [0, 2, 3, 4]


def test_clusters_are_renumbered_in_the_reduced_model():
    base = model([0.5, 1.0, 1.0, 1.0, 3.0], [0.01, 2.0, 0.0, 0.0, 3.0])
    m = ModalModel(**{**base.__dict__, "clusters": ((1, 4),)})
    assert reduce(m).model.clusters == ()  # one cluster member kept: no cluster left
    r = reduce(m, keep=[2, 3])
    assert r.kept.tolist() == [1, 2, 3, 4]
    assert r.model.clusters == ((0, 3),)


def test_worst_error_closed_forms():
    # One mode: 2a at t = π/ω once the horizon reaches it, a (1 − cos ωT) at T before.
    # (The time of a flat maximum is fixed only to about √ε.)
    assert worst_step_error([0.3], [2.0], 10.0) == pytest.approx((0.6, math.pi / 2), rel=1e-7)
    value, when = worst_step_error([0.3], [2.0], 1.0)
    assert when == 1.0 and value == pytest.approx(0.3 * (1 - math.cos(2.0)), rel=1e-14)
    # Commensurate odd frequencies all peak at t = π: the bound 2 Σ a is reached.
    value, when = worst_step_error([1.0, 0.5, 0.25], [1.0, 3.0, 5.0], 10.0)
    assert value == pytest.approx(3.5, rel=1e-13) and when == pytest.approx(math.pi, rel=1e-7)
    # ω = 1, 2 with equal a: max of 2 − cos t − cos 2t is 25/8 at cos t = −1/4, below the bound 4.
    value, when = worst_step_error([1.0, 1.0], [1.0, 2.0], 6.0)
    assert value == pytest.approx(25 / 8, rel=1e-13)
    assert when == pytest.approx(math.acos(-0.25), rel=1e-7)
    assert worst_step_error([], [], 5.0) == (0.0, 0.0)


@settings(max_examples=25, deadline=None)
@given(
    a=st.lists(st.floats(1e-4, 1.0), min_size=1, max_size=5),
    w=st.lists(st.floats(0.1, 8.0), min_size=5, max_size=5),
    horizon=st.floats(0.5, 40.0),
)
def test_worst_error_against_brute_force(a, w, horizon):
    a = np.array(a)
    w = np.array(w[: a.size])
    value, when = worst_step_error(a, w, horizon)
    t = np.linspace(0.0, horizon, 200_001)
    brute = ((1 - np.cos(np.outer(t, w))) @ a).max()
    assert 0.0 <= when <= horizon
    assert value == pytest.approx(float((a * (1 - np.cos(w * when))).sum()), rel=1e-12)
    assert value <= 2 * a.sum() * (1 + 1e-12)
    # Never below a sample (dense brute force) by more than its own guarantee, and in practice exact.
    assert value >= brute - 1e-4 * a.sum()
    assert value >= brute * (1 - 1e-9)


def test_a_1e6_frequency_spread_costs_no_more_than_a_narrow_one():
    # ω = 1 and 1e6 rad/s (a 1e12 stiffness ratio), ten slow periods: sampling the
    # fast mode would take ~1e9 evaluations. The slow mode peaks at π, the fast one
    # is brought to its own peak within π/1e6 of it: e reaches 2 Σ a to (π·1e-6)²/2.
    m = model([1.0, 1e6], [0.02, 0.01 * 1e12])
    r = reduce(m, threshold=10.0, f=1.0)  # keeps the dominant slow mode, drops the fast one
    assert r.dropped.tolist() == [1]
    a = m.alpha_c(1.0)
    value, when, margin = _worst_step_error(a, m.omega, 20 * math.pi)
    assert value == pytest.approx(2 * a.sum(), rel=1e-11)
    assert when == pytest.approx(math.pi, abs=math.pi * 1e-6)
    assert value == pytest.approx(float((a * (1 - np.cos(m.omega * when))).sum()), rel=1e-12)
    assert 0.0 <= margin <= 1e-4 * a.sum() + 1e-11 * a.sum()
    assert r.worst_error == pytest.approx(2 * a[1], rel=1e-11) and r.worst_error_margin >= 0.0


@pytest.mark.parametrize(
    "a, w, horizon",
    [
        ([1.0, 0.5, 0.3], [1.0, 40.0, 97.0], 20.0),      # fast modes well apart: phasing is near exact
        ([0.2, 1.0, 0.7], [0.3, 55.0, 55.0 * 2**0.5], 30.0),  # close incommensurate fast modes
        ([1.0, 1.0], [1.0, 2.0], 6.0),                    # below the budget's reach: sampled as before
    ],
)
def test_phased_fast_modes_bracket_the_true_maximum(a, w, horizon):
    # A tiny budget forces the fast modes out of the sampled search; the sampled search
    # of them all (unlimited budget) is the reference: max e ∈ [value, value + margin].
    a, w = np.array(a), np.array(w)
    value, when, margin = _worst_step_error(a, w, horizon, budget=200.0)
    ref, _, ref_margin = _worst_step_error(a, w, horizon, budget=np.inf)
    assert ref_margin <= 1e-4 * a.sum() + 1e-12
    assert value == pytest.approx(float((a * (1 - np.cos(w * when))).sum()), rel=1e-12)
    assert ref <= value + margin + 1e-12   # ref is attained, so ≤ the true max ≤ value + margin
    assert value <= ref + 1e-4 * a.sum()   # value is attained, so ≤ the true max ≤ ref + 1e-4 Σa
    assert value + margin <= 2 * a.sum() * (1 + 1e-12) + 1e-4 * a.sum()


def test_no_excited_mode_keeps_only_forced_modes():
    m = model([1.0, 2.0], [0.0, 0.0])
    r = reduce(m)
    assert r.dominant is None and r.kept.size == 0 and r.chi == 0.0 and r.static_error == 0.0
    assert reduce(m, keep=[1]).kept.tolist() == [1]


@pytest.mark.parametrize(
    "kwargs, path",
    [
        ({"threshold": -0.1}, "threshold"),
        ({"threshold": float("nan")}, "threshold"),
        ({"threshold": "0.1"}, "threshold"),
        ({"method": "balanced"}, "method"),
        ({"n_modes": 2}, "n_modes"),
        ({"method": "frequency", "n_modes": -1}, "n_modes"),
        ({"method": "frequency", "n_modes": 1.5}, "n_modes"),
        ({"keep": [7]}, "keep[0]"),
        ({"keep": [0, -1]}, "keep[1]"),
        ({"keep": [1.0]}, "keep[0]"),
        ({"keep": "01"}, "keep"),
        ({"f": 0.0}, "f"),
        ({"f": float("inf")}, "f"),
        ({"horizon": 0.0}, "horizon"),
        ({"horizon": -5.0}, "horizon"),
    ],
)
def test_bad_arguments_name_the_field(kwargs, path):
    with pytest.raises(ModelError) as err:
        reduce(model([1.0, 2.0], [1.0, 0.5]), **kwargs)
    assert err.value.path == path


def test_bad_models():
    with pytest.raises(ModelError, match="single-axis"):
        reduce(flexcraft.modal_model(second_dominant(), axis=None))
    with pytest.raises(ModelError, match="no flexure modes"):
        reduce(model([], []))
    with pytest.raises(ModelError, match="ModalModel"):
        reduce(second_dominant())
