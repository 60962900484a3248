"""Export for control design: structural damping and rounding-noise modes in
``ModalModel.to_state_space`` and ``to_control``."""

from __future__ import annotations

import numpy as np
import pytest

import flexcraft
from flexcraft.errors import ModelError
from flexcraft.modal import K_NOISE, ModalModel

OMEGA = np.array([0.7, 2.0, 5.5, 13.0])
K = np.array([1.3, 1e-26, 0.04, 1e-6])


def axis_model(omega=OMEGA, k=K, inertia=250.0):
    return ModalModel(axis="z", omega=omega, k=k, inertia=inertia, participation=np.sqrt(k / inertia),
                      mechanism_k=np.zeros(0), mechanism_participation=np.zeros(0), clusters=(),
                      translation="free", name="test")


def _sorted(poles):
    return np.array(sorted(poles, key=lambda p: (round(p.imag, 9), p.real)))


def test_damped_poles_are_minus_zeta_omega_plus_minus_j_omega_root_one_minus_zeta_squared():
    zeta = np.array([0.002, 0.01, 0.05, 0.3])
    a, b, c, d = axis_model().to_state_space(damping=zeta)
    kept = np.array([0, 2, 3])  # mode 2's k = 1e-26 is rounding noise
    w, z = OMEGA[kept], zeta[kept]
    expected = np.concatenate([[0.0, 0.0], -z * w + 1j * w * np.sqrt(1 - z**2), -z * w - 1j * w * np.sqrt(1 - z**2)])
    np.testing.assert_allclose(_sorted(np.linalg.eigvals(a)), _sorted(expected), atol=1e-12)
    # The transfer function is g/(J s²) + Σ k_i / (J (s² + 2ζ_i ω_i s + ω_i²)), evaluated independently.
    for s in (0.3j, 1.1j, 7.0j):
        g = (c @ np.linalg.solve(s * np.eye(a.shape[0]) - a, b) + d)[0, 0]
        closed = (1 / s**2 + np.sum(K[kept] / (s**2 + 2 * z * w * s + w**2))) / 250.0
        assert g == pytest.approx(closed, rel=1e-12)


def test_one_damping_ratio_for_every_mode_and_python_control_agrees():
    m = axis_model()
    sys = m.to_control(damping=0.01)
    poles = _sorted(sys.poles())
    a, _, _, _ = m.to_state_space(damping=[0.01] * 4)
    np.testing.assert_allclose(poles, _sorted(np.linalg.eigvals(a)), atol=1e-12)
    assert sys.state_labels == ["rigid", "rigid_rate", "mode1", "mode1_rate", "mode3", "mode3_rate",
                                "mode4", "mode4_rate"]
    # An undamped export keeps its poles on the imaginary axis.
    assert np.max(np.abs(m.to_control().poles().real)) == 0.0


def test_rounding_noise_modes_are_dropped_by_default_and_k_min_chooses():
    m = axis_model()
    assert m.control_modes().tolist() == [0, 2, 3]
    assert K_NOISE * K.max() > 1e-26  # the default level sits above the noise mode
    assert m.to_state_space()[0].shape == (8, 8)
    assert m.control_modes(k_min=0.0).tolist() == [0, 1, 2, 3]
    assert m.to_state_space(k_min=0.0)[0].shape == (10, 10)
    assert m.control_modes(k_min=1e-3).tolist() == [0, 2]
    a, b, c, _ = m.to_state_space(k_min=1e-3)
    assert a.shape == (6, 6) and b[3::2, 0].tolist() == pytest.approx((K[[0, 2]] / 250.0).tolist())
    with pytest.raises(ModelError, match="k_min"):
        m.to_state_space(k_min=np.nan)


def test_three_axis_model_keeps_a_mode_excited_about_any_axis():
    sc = flexcraft.examples.load("geo_comsat")
    m3 = flexcraft.modal_model(sc, None)
    kept = m3.control_modes()
    largest = m3.k.max(axis=1)
    np.testing.assert_array_equal(kept, np.flatnonzero(largest >= K_NOISE * largest.max()))
    assert 0 < kept.size < m3.n_modes  # geo_comsat has modes of rounding-noise k on every axis
    a, b, c, _ = m3.to_state_space(damping=0.005)
    assert a.shape == (6 + 2 * kept.size,) * 2
    np.testing.assert_array_equal(b[7::2], m3.participation[kept])
    assert np.all(np.linalg.eigvals(a).real <= 0)


@pytest.mark.parametrize("damping, message", [
    (1.0, r"\[0, 1\)"), (-0.01, r"\[0, 1\)"), ([0.01, 0.02], "one per mode"), (np.nan, "finite"),
])
def test_bad_damping_is_a_model_error(damping, message):
    with pytest.raises(ModelError, match=message):
        axis_model().to_state_space(damping=damping)
