"""The transfer-function route (eq. 8–12): hand-made transfer functions, round
trips on the bundled examples, agreement with the eigen route, scipy and
python-control inputs, and the errors."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import signal

import flexcraft as fc
from flexcraft.errors import ConditioningError, ModelError


def w_of(omega, k, g=1.0):
    """num, den of g/s² + Σ k/(s² + ω²) by numpy polynomial products (independent of the core)."""
    den_c = np.poly(-np.asarray(omega, float) ** 2) if len(omega) else np.ones(1)
    num_c = g * den_c
    for i, ki in enumerate(k):
        others = np.delete(np.asarray(omega, float) ** 2, i)
        num_c = np.polyadd(num_c, ki * np.r_[np.poly(-others) if others.size else np.ones(1), 0.0])
    to_s = lambda p, extra: np.r_[np.ravel(np.column_stack([p, np.zeros_like(p)]))[:-1], np.zeros(extra)]
    return to_s(num_c, 0), to_s(den_c, 2)


def test_one_mode_by_hand():
    # W = 1/s² + 0.5/(s² + 4) = (1.5 s² + 4)/(s⁴ + 4 s²).
    m = fc.modal_from_transfer_function([1.5, 0, 4], [1, 0, 4, 0, 0])
    assert m.method == "partial_fraction" and m.n_modes == 1
    assert m.omega[0] == pytest.approx(2.0, rel=1e-15)
    assert m.k[0] == pytest.approx(0.5, rel=1e-15)
    assert m.rigid_gain == 1.0 and m.merged == ()
    # Any common scale of num and den is the same transfer function.
    m2 = fc.modal_from_transfer_function([3.0, 0, 8], [2, 0, 8, 0, 0])
    assert m2.k[0] == pytest.approx(0.5, rel=1e-15)


def test_two_modes_by_hand():
    num, den = w_of([1.0, 3.0], [0.3, 0.1])
    np.testing.assert_allclose(den, [1, 0, 10, 0, 9, 0, 0])
    np.testing.assert_allclose(num, [1.4, 0, 12.8, 0, 9])
    m = fc.modal_from_transfer_function(num, den)
    np.testing.assert_allclose(m.omega, [1.0, 3.0], rtol=1e-15)
    np.testing.assert_allclose(m.k, [0.3, 0.1], rtol=1e-14)


def test_repeated_pair_is_merged_and_reported():
    # Modes at ω = 1 (k 0.2 and 0.3) and ω = 2: one pole pair at ω = 1 with k = 0.5.
    num, den = w_of([1.0, 1.0, 2.0], [0.2, 0.3, 0.1])
    m = fc.modal_from_transfer_function(num, den)
    assert m.merged[0][:2] == (0, 2)
    assert m.clusters == ((0, 2),)
    np.testing.assert_allclose(m.omega, [1.0, 1.0, 2.0], rtol=1e-12)
    np.testing.assert_allclose(m.k, [0.5, 0.0, 0.1], rtol=1e-12, atol=0)


def test_near_repeated_pair_resolved_or_merged_by_the_precision():
    omega = [1.0, np.sqrt(1 + 1e-4)]
    num, den = w_of(omega, [0.2, 0.3])
    m = fc.modal_from_transfer_function(num, den, rtol=1e-4)
    np.testing.assert_allclose(m.k, [0.2, 0.3], rtol=1e-7)
    assert np.all(np.abs(m.k - [0.2, 0.3]) <= m.k_error)
    coarse = fc.modal_from_transfer_function(num, den, precision=1e-8, rtol=1e-2)
    assert coarse.merged and coarse.k[0] == pytest.approx(0.5, rel=1e-6)


def test_missing_double_integrator_is_an_error_naming_the_coefficient():
    with pytest.raises(ModelError, match=r"den\[4\].*double integrator"):
        fc.modal_from_transfer_function([1, 0, 4], [1, 0, 5, 0, 4])  # no 1/s²
    with pytest.raises(ModelError, match=r"den\[2\]"):
        fc.modal_from_transfer_function([1, 0, 4], [1, 0, 4, 0])  # a single integrator... odd degree


def test_odd_powers_are_an_error_naming_the_coefficient():
    with pytest.raises(ModelError, match=r"den\[1\].*odd power s\^3"):
        fc.modal_from_transfer_function([1.5, 0, 4], [1, 0.02, 4, 0, 0])
    with pytest.raises(ModelError, match=r"num\[1\].*odd power s\^1"):
        fc.modal_from_transfer_function([1.5, 0.1, 4], [1, 0, 4, 0, 0])
    # Rounding noise below odd_tol is accepted.
    m = fc.modal_from_transfer_function([1.5, 1e-14, 4], [1, 1e-15, 4, 0, 0])
    assert m.k[0] == pytest.approx(0.5, rel=1e-12)


def test_repeated_pole_and_unstable_roots_are_rejected():
    # 1/s² + 1/(s² + 1)²: a double pole in s².
    num = np.polyadd(np.polymul([1, 0, 1], [1, 0, 1]), [1, 0, 0])
    den = np.r_[np.polymul([1, 0, 1], [1, 0, 1]), 0, 0]
    with pytest.raises(ModelError, match="repeated pole"):
        fc.modal_from_transfer_function(num, den)
    with pytest.raises(ModelError, match=">= 0"):
        fc.modal_from_transfer_function([1, 0, -1], [1, 0, -1, 0, 0])


def test_imprecise_close_modes_raise_conditioning_error():
    omega = 1 + 0.01 * np.arange(12)
    num, den = w_of(omega, np.full(12, 0.05))
    with pytest.raises(ConditioningError, match="mode"):
        fc.modal_from_transfer_function(num, den, precision=1e-10)


@pytest.mark.parametrize("name", fc.examples.names())
@pytest.mark.parametrize("axis", "xyz")
def test_round_trip_on_bundled_examples(name, axis):
    """All modes where the polynomials determine them, else the significant ones."""
    m = fc.modal_model(fc.examples.load(name), axis)
    for k_min in (None, 1e-4, 1e-3):
        tf = fc.transfer_function(m, k_min=k_min)
        try:
            r = fc.modal_from_transfer_function(tf)
        except ConditioningError:
            continue  # honestly refused: try fewer modes
        break
    else:
        pytest.fail("no mode set could be resolved")
    significant = (m.k >= 1e-3).sum()
    assert tf.omega.size >= min(8, significant)
    k_scale = m.rigid_gain + tf.k.sum()
    if significant <= 8:
        # The claim: 1e-10 wherever the polynomials determine the mode, which
        # includes every significant one; a near pair of negligible k (geo_comsat's
        # 24.6 rad/s modes, 4e-6 apart) is as good as its stated bound (below).
        well = r.omega_error <= 1e-8
        assert np.all(well[tf.k >= 1e-3])
        np.testing.assert_allclose(r.omega[well], tf.omega[well], rtol=1e-10)
        big = tf.k >= 1e-2 * k_scale
        np.testing.assert_allclose(r.k[big], tf.k[big], rtol=1e-9)
    np.testing.assert_allclose(r.k, tf.k, rtol=0, atol=1e-8 * k_scale)
    # The stated bounds hold.
    assert np.all(np.abs(r.omega / tf.omega - 1) <= r.omega_error + 1e-15)
    assert np.all(np.abs(r.k - tf.k) <= r.k_error + 1e-15)
    assert r.rigid_gain == pytest.approx(m.rigid_gain, rel=1e-12)


@pytest.mark.parametrize("name", ["eo_smallsat", "geo_comsat"])
@pytest.mark.parametrize("axis", "xyz")
def test_partial_fraction_route_agrees_with_the_eigen_route(name, axis):
    sc = fc.examples.load(name)
    eig = fc.modal_model(sc, axis)
    pf = fc.modal_model(sc, axis, method="partial_fraction")
    assert isinstance(pf, fc.PartialFractionModel) and pf.method == "partial_fraction"
    assert pf.n_modes == eig.n_modes and pf.inertia == pytest.approx(eig.inertia, rel=1e-12)
    np.testing.assert_allclose(pf.omega, eig.omega, rtol=1e-9)
    k_scale = eig.rigid_gain + eig.k.sum()
    np.testing.assert_allclose(pf.k, eig.k, rtol=1e-7, atol=1e-8 * k_scale)


def test_partial_fraction_route_refuses_the_station_honestly():
    # 104 modes with 12-fold equal-frequency families: C(s) cannot carry them.
    with pytest.raises(ConditioningError, match="cannot be told apart"):
        fc.modal_model(fc.examples.load("station"), "x", method="partial_fraction")


def test_partial_fraction_route_is_single_axis():
    with pytest.raises(ModelError, match="per axis"):
        fc.modal_model(fc.examples.load("eo_smallsat"), None, method="partial_fraction")
    with pytest.raises(ModelError, match="method"):
        fc.modal_model(fc.examples.load("eo_smallsat"), "x", method="lanczos")


def test_polynomials_follow_the_paper_and_relations_12_hold():
    m = fc.modal_model(fc.examples.load("eo_smallsat"), "y")
    tf = fc.transfer_function(m)
    w2 = m.omega**2
    assert tf.c[0] == 1.0 and tf.c[-1] == pytest.approx(np.prod(w2), rel=1e-14)
    assert tf.d[-1] == pytest.approx(tf.c[-1] * m.rigid_gain, rel=1e-14)  # c_0 = d_0
    assert tf.d[0] == pytest.approx(m.rigid_gain + m.k.sum(), rel=1e-14)  # 12a, first row
    # 12b by explicit sums over subsets (itertools), independent of both the core and numpy.
    n = w2.size
    esym = [sum(np.prod(c) for c in itertools.combinations(w2, r)) for r in range(1, n + 1)]
    np.testing.assert_allclose(tf.c[1:], esym, rtol=1e-13)
    lhs, rhs = tf.relations()["12b"]
    np.testing.assert_allclose(lhs, rhs, rtol=1e-13)
    lhs, rhs = tf.relations()["12a"]  # d − g c cancels: absolute to the size of d
    np.testing.assert_allclose(lhs, rhs, rtol=0, atol=1e-14 * np.abs(tf.d).max())
    # num and den in s agree with an independent product and with W evaluated directly.
    num, den = w_of(m.omega, m.k, m.rigid_gain)
    np.testing.assert_allclose(tf.num, num, rtol=1e-13)
    np.testing.assert_allclose(tf.den, den, rtol=1e-13)
    s = 0.37j
    direct = m.rigid_gain / s**2 + np.sum(m.k / (s**2 + w2))
    assert np.polyval(tf.num, s) / np.polyval(tf.den, s) == pytest.approx(direct, rel=1e-12)


def test_torque_input_and_python_control_state_space():
    control = pytest.importorskip("control")
    m = fc.modal_model(fc.examples.load("eo_smallsat"), "x")
    tf = fc.transfer_function(m, input="torque")
    np.testing.assert_allclose(tf.num, fc.transfer_function(m).num / m.inertia, rtol=1e-15)
    r = fc.modal_from_transfer_function(tf.num, tf.den, input="torque")
    assert r.inertia == pytest.approx(m.inertia, rel=1e-12)
    np.testing.assert_allclose(r.k, m.k, rtol=1e-9, atol=1e-12)
    r3 = fc.modal_from_transfer_function(tf.to_control(), input="torque")
    np.testing.assert_allclose(r3.k, m.k, rtol=1e-9, atol=1e-12)
    with pytest.raises(ModelError, match="discrete"):
        fc.modal_from_transfer_function(control.tf([1], [1, 0, 0], 0.1))


def test_scipy_inputs_and_agreement_with_scipy_residue_where_scipy_is_right():
    omega, k = np.array([0.5, 2.0]), np.array([0.4, 0.1])
    num, den = w_of(omega, k)
    for sys in (signal.lti(num, den), signal.TransferFunction(num, den)):
        m = fc.modal_from_transfer_function(sys)
        np.testing.assert_allclose(m.k, k, rtol=1e-13)
    r, p, _ = signal.residue(num, den)
    # k/(s² + ω²) has residue k/(2iω) at s = iω.
    for w, ki in zip(omega, k):
        at = np.argmin(np.abs(p - 1j * w))
        assert (2j * w * r[at]).real == pytest.approx(ki, rel=1e-8)


def test_scipy_residue_is_wrong_on_a_near_pair_and_flexcraft_is_not():
    omega, k = np.array([1.0, 1.0002]), np.array([0.2, 0.3])
    num, den = w_of(omega, k)
    r, p, _ = signal.residue(num, den)  # tol=1e-3 lumps the pair into a double pole
    near = np.abs(p - 1j) < 1e-2
    assert near.sum() == 2 and np.allclose(p[near], p[near][0])  # one repeated pole, not two
    m = fc.modal_from_transfer_function(num, den, rtol=1e-4)
    np.testing.assert_allclose(m.omega, omega, rtol=1e-12)
    np.testing.assert_allclose(m.k, k, rtol=1e-6)


def test_scipy_residue_is_wrong_on_a_wide_spectrum_and_flexcraft_is_not():
    # residue's absolute tol=1e-3 lumps the ω = 1e-3 pole pair with the double pole at 0.
    omega = np.array([1e-3, 0.05, 1.0, 30.0, 1e3])
    k = np.array([0.5, 0.1, 0.2, 0.05, 0.3])
    num, den = w_of(omega, k)
    r, p, _ = signal.residue(num, den)
    at = np.argmin(np.abs(p - 1e-3j))
    assert abs((2j * 1e-3 * r[at]).real / 0.5 - 1) > 0.1
    m = fc.modal_from_transfer_function(num, den)
    np.testing.assert_allclose(m.omega, omega, rtol=1e-14)
    np.testing.assert_allclose(m.k, k, rtol=1e-12)


def test_bad_arguments_are_model_errors():
    with pytest.raises(ModelError, match="single-axis"):
        fc.transfer_function(fc.modal_model(fc.examples.load("eo_smallsat"), None))
    with pytest.raises(ModelError, match="input"):
        fc.modal_from_transfer_function([1], [1, 0, 0], input="force")
    with pytest.raises(ModelError, match="num"):
        fc.modal_from_transfer_function([np.nan], [1, 0, 0])
    with pytest.raises(ModelError, match="num"):
        fc.modal_from_transfer_function(object())
    with pytest.raises(ModelError, match="degree"):
        fc.modal_from_transfer_function([1, 0, 0, 0, 1], [1, 0, 1, 0, 0])


@settings(max_examples=25, deadline=None)
@given(
    st.lists(st.floats(-3.0, 3.0), min_size=1, max_size=6, unique=True),
    st.lists(st.floats(0.01, 1.0), min_size=6, max_size=6),
)
def test_round_trip_property(log_omega, k):
    omega = np.sort(10.0 ** np.asarray(log_omega))
    if np.any(np.diff(np.log(omega)) < 0.05):
        return  # keep the modes at least 5 % apart
    k = np.asarray(k[: omega.size])
    num, den = w_of(omega, k)
    m = fc.modal_from_transfer_function(num, den)
    assert np.all(np.abs(m.omega / omega - 1) <= m.omega_error + 1e-15)
    assert np.all(np.abs(m.k - k) <= m.k_error + 1e-15)
    np.testing.assert_allclose(m.k, k, rtol=1e-8)
