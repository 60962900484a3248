"""The LFS definition (paper section 6): boundaries, reference-time scaling, the
physical meaning of both conditions checked on the step response, and the
spacecraft-level report."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import flexcraft
from flexcraft import ModelError, Spacecraft, classify, classify_spacecraft
from flexcraft.lfs import K_THRESHOLD
from flexcraft.modal import ModalModel


def model(omega, k, *, axis="z", mechanism_k=()):
    omega = np.asarray(omega, dtype=float)
    k = np.asarray(k, dtype=float)
    return ModalModel(
        axis=axis, omega=omega, k=k, inertia=100.0, participation=np.sqrt(k / 100.0),
        mechanism_k=np.asarray(mechanism_k, dtype=float),
        mechanism_participation=np.sqrt(np.asarray(mechanism_k, dtype=float) / 100.0),
        clusters=(), translation="free", name="test",
    )


def hinged(name, hinge_x, arm_x, mass, izz, stiffness):
    return {"name": name, "hinge": [hinge_x, 0.0, 0.0], "hinge_axis": [0.0, 0.0, 1.0], "arm": [arm_x, 0.0, 0.0],
            "mass": mass, "inertia": [[izz / 2, 0, 0], [0, izz, 0], [0, 0, izz]], "stiffness": stiffness}


def second_dominant(light_stiffness=0.3):
    """A hub with a light soft panel (mode 1, barely excited) and a heavy stiffer one (mode 2, dominant)."""
    return Spacecraft.from_dict({
        "spacecraft": {"name": "second_dominant", "translation": "locked"},
        "hub": {"mass": 500.0, "inertia": [[400, 0, 0], [0, 400, 0], [0, 0, 300]]},
        "hinged_panel": [hinged("light", 1.0, 1.0, 2.0, 0.2, light_stiffness),
                         hinged("heavy", -1.0, -2.0, 100.0, 35.0, 400.0)],
    })


def test_k_condition_boundary_is_inclusive():
    below = np.nextafter(K_THRESHOLD, 0.0)
    c = classify(model([0.1, 0.1], [K_THRESHOLD, below]))
    assert c.k_condition.tolist() == [True, False]
    assert c.k_margin[0] == 0.0 and c.k_margin[1] < 0
    assert c.significant.tolist() == [True, False]
    assert K_THRESHOLD == pytest.approx(2.4674011, abs=1e-7)


def test_frequency_condition_boundary_is_inclusive():
    # ω² = 16 = 2k exactly at t_ref = 1 s, then k one ulp smaller.
    c = classify(model([4.0, 4.0], [8.0, np.nextafter(8.0, 0.0)]))
    assert c.frequency_condition.tolist() == [True, False]
    assert c.frequency_margin[0] == 0.0 and c.frequency_margin[1] < 0
    assert c.is_lfs and c.significant_modes.tolist() == [0]


def test_reference_time_scales_the_frequency_boundary():
    m = model([4.0], [8.0])  # on the boundary at t_ref = 1 s
    assert classify(m, reference_time=1.0).significant[0]
    assert not classify(m, reference_time=np.nextafter(1.0, 2.0)).significant[0]
    # ω² t² = 2k at (ω, t) = (2, 2) as well: the boundary is ω = √(2k)/t_ref.
    assert classify(model([2.0], [8.0]), reference_time=2.0).frequency_margin[0] == 0.0
    assert classify(m, reference_time=0.5).frequency_limit[0] == pytest.approx(8.0)
    # The k condition does not involve any time.
    assert classify(m, reference_time=100.0).k_condition[0]


@settings(max_examples=40, deadline=None)
@given(
    omega=st.lists(st.floats(0.01, 50.0), min_size=1, max_size=6),
    k=st.floats(0.0, 10.0),
    t_ref=st.floats(0.05, 20.0),
    e=st.integers(-4, 4),
)
def test_classification_depends_only_on_omega_times_reference_time(omega, k, t_ref, e):
    # (ω, t_ref) → (2^e ω, 2^-e t_ref) changes nothing (powers of two are exact).
    a = classify(model(omega, [k] * len(omega)), reference_time=t_ref)
    b = classify(model(np.array(omega) * 2.0**e, [k] * len(omega)), reference_time=t_ref * 2.0**-e)
    np.testing.assert_array_equal(a.significant, b.significant)
    np.testing.assert_array_equal(a.frequency_margin, b.frequency_margin)


@settings(max_examples=40, deadline=None)
@given(
    omega=st.floats(0.05, 20.0),
    k=st.floats(1e-3, 10.0),
    t_ref=st.floats(0.1, 10.0),
    f=st.floats(1e-4, 10.0),
)
def test_conditions_are_the_papers_step_response_comparisons(omega, k, t_ref, f):
    """Eq. 24: α̃(τ) ≥ ᾱ(τ) at τ = π/ω; eq. 29 generalised: α̃_c ≥ ᾱ(t_ref)."""
    m = model([omega], [k])
    c = classify(m, reference_time=t_ref)
    tau = math.pi / omega
    at_tau = m.step_response(np.array([tau]), f)
    flex, rigid = at_tau.modal[0, 0], at_tau.rigid[0]
    if abs(flex - rigid) > 1e-9 * rigid:
        assert c.k_condition[0] == (flex >= rigid)
    rigid_ref = m.step_response(np.array([t_ref]), f).rigid[0]
    alpha_c = m.alpha_c(f)[0]
    if abs(alpha_c - rigid_ref) > 1e-9 * rigid_ref:
        assert c.frequency_condition[0] == (alpha_c >= rigid_ref)
    # τ is the first maximum of α̃(t): α̃(τ) = 2 α̃_c.
    assert flex == pytest.approx(2 * alpha_c, rel=1e-12)


def test_dominant_is_the_largest_alpha_c_not_the_lowest_mode():
    c = classify(model([0.5, 2.0, 3.0], [0.01, 3.0, 0.5]))
    np.testing.assert_allclose(c.alpha_c, [0.04, 0.75, 0.5 / 9])
    assert c.dominant == 1
    assert c.significant.tolist() == [False, True, False]
    # Ties go to the lower frequency.
    assert classify(model([1.0, 2.0], [1.0, 4.0])).dominant == 0


def test_no_excited_mode_and_no_modes():
    c = classify(model([1.0, 2.0], [0.0, 0.0]))
    assert c.dominant is None and not c.is_lfs
    empty = classify(model([], []))
    assert empty.n_modes == 0 and empty.dominant is None and not empty.is_lfs


def test_constructed_spacecraft_second_mode_dominates_and_is_significant():
    m = flexcraft.modal_model(second_dominant(), "z")
    c = classify(m)
    assert c.alpha_c[1] > 10 * c.alpha_c[0]
    assert c.dominant == 1
    assert c.significant.tolist() == [False, True] and c.is_lfs
    np.testing.assert_allclose(c.k_margin, m.k - np.pi**2 / 4)
    np.testing.assert_allclose(c.frequency_margin, 2 * m.k - m.omega**2)


def test_spacecraft_report_is_the_three_single_axis_reports(tmp_path):
    sc = second_dominant()
    path = tmp_path / "craft.toml"
    sc.save(path)
    report = classify_spacecraft(path, reference_time=0.5)
    assert [c.axis for c in report] == ["x", "y", "z"]
    for c in report.axes:
        own = classify(flexcraft.modal_model(sc, c.axis), reference_time=0.5)
        np.testing.assert_array_equal(c.significant, own.significant)
        np.testing.assert_array_equal(c.k, own.k)
        assert c.dominant == own.dominant and c.reference_time == 0.5
    # The panels swing about z only.
    assert report.lfs_axes == ("z",) and report.is_lfs
    assert report.x.dominant is None
    assert report.translation == "locked"
    assert classify_spacecraft(sc, translation="free").translation == "free"


def test_mechanisms_are_reported_not_classified():
    sc = Spacecraft.from_dict({
        "spacecraft": {"name": "mech", "translation": "locked"},
        "hub": {"mass": 500.0, "inertia": [[400, 0, 0], [0, 400, 0], [0, 0, 300]]},
        "hinged_panel": [hinged("free", 1.0, 1.0, 20.0, 2.0, 0.0), hinged("heavy", -1.0, -2.0, 100.0, 35.0, 400.0)],
    })
    m = flexcraft.modal_model(sc, "z")
    c = classify(m)
    assert c.n_modes == m.n_modes == 1
    assert c.mechanism_k.shape == (1,) and c.mechanism_k[0] > 0
    assert c.rigid_gain == pytest.approx(1 + c.mechanism_k[0])


def test_bundled_examples_verdicts_match_their_descriptions():
    assert classify_spacecraft(flexcraft.examples.load("geo_comsat")).lfs_axes == ("z",)
    assert not classify_spacecraft(flexcraft.examples.load("eo_smallsat")).is_lfs


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan"), float("inf"), "1", True, None])
def test_bad_reference_time(bad):
    with pytest.raises(ModelError) as err:
        classify(model([1.0], [1.0]), reference_time=bad)
    assert err.value.path == "reference_time"


def test_three_axis_model_and_wrong_types_are_refused():
    with pytest.raises(ModelError, match="classify_spacecraft") as err:
        classify(flexcraft.modal_model(second_dominant(), axis=None))
    assert err.value.path == "model.axis"
    with pytest.raises(ModelError, match="classify_spacecraft"):
        classify(second_dominant())
