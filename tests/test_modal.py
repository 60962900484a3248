"""The modal physical model through the Python API, checked against
independent routes: direct integration of the Lagrange equations, the
three-axis model, the state-space and python-control forms, and invariants."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp
from scipy.linalg import expm

import flexcraft
from craft import hinged_panel, hub, mixed, nonzero, platform, random_craft, rotated, rotation
from flexcraft import ModelError, Spacecraft


def sc_of(doc):
    return Spacecraft.from_dict(doc)


def attitude_compliance(m, s2):
    """Single-axis α/Γ at s² = s2 from ω, k, J."""
    return (m.rigid_gain / s2 + np.sum(m.k / (s2 + m.omega**2))) / m.inertia


@pytest.mark.parametrize("translation", ["free", "locked"])
def test_step_response_matches_direct_integration_of_the_lagrange_equations(translation):
    sc = sc_of(mixed(translation))
    lag = flexcraft.lagrange_model(sc, condensed=True)
    torque = np.array([0.3, -0.2, 1.0])
    m3 = flexcraft.modal_model(sc, axis=None)
    t_end = 3 * 2 * np.pi / m3.omega[0]
    t = np.linspace(0, t_end, 400)

    n = lag.mass.shape[0]
    minv = np.linalg.inv(lag.mass)
    force = lag.input @ torque

    def rhs(_, y):
        q, v = y[:n], y[n:]
        return np.concatenate([v, minv @ (force - lag.stiffness @ q)])

    sol = solve_ivp(rhs, (0, t_end), np.zeros(2 * n), t_eval=t, method="DOP853", rtol=1e-12, atol=1e-14)
    theta_ode = sol.y[:3].T
    theta_modal = m3.step_response(t, torque=torque).total
    scale = np.abs(theta_ode).max()
    np.testing.assert_allclose(theta_modal, theta_ode, atol=1e-8 * scale)
    # Per axis, the about-axis torque alone gives the diagonal response.
    for i, axis in enumerate("xyz"):
        m = flexcraft.modal_model(sc, axis)
        tq = np.zeros(3)
        tq[i] = 1.0
        own = m3.step_response(t, torque=tq).total[:, i]
        np.testing.assert_allclose(m.step_response(t, torque=1.0).total, own, rtol=1e-9, atol=1e-15)


def test_single_axis_models_are_the_diagonal_of_the_three_axis_model():
    sc = sc_of(mixed())
    m3 = flexcraft.modal_model(sc, axis=None)
    jinv = np.linalg.inv(m3.inertia)
    for i, axis in enumerate("xyz"):
        m = flexcraft.modal_model(sc, axis)
        np.testing.assert_allclose(m.omega, m3.omega, rtol=1e-14)
        np.testing.assert_allclose(m.k, m3.k[:, i], rtol=1e-9, atol=1e-14)
        assert m.inertia == pytest.approx(1 / jinv[i, i], rel=1e-13)
        for s2 in (0.03, 1.0, 25.0):
            three = jinv[i, i] / s2 + np.sum(m3.participation[:, i] ** 2 / (s2 + m3.omega**2))
            assert attitude_compliance(m, s2) == pytest.approx(three, rel=1e-12)


def test_state_space_and_python_control_reproduce_the_transfer_function():
    m = flexcraft.modal_model(sc_of(mixed()), "y")
    a, b, c, d = m.to_state_space()
    for w in (0.05, 0.7, 3.0, 30.0):
        s = 1j * w
        g = (c @ np.linalg.solve(s * np.eye(a.shape[0]) - a, b) + d)[0, 0]
        assert g.real == pytest.approx(attitude_compliance(m, s * s).real, rel=1e-9)
    sys = m.to_control()
    resp = sys(0.7j)
    assert complex(np.squeeze(resp)).real == pytest.approx(attitude_compliance(m, -0.49).real, rel=1e-9)
    # The state-space step response (matrix exponential) is the closed form.
    t = 2.0
    n = a.shape[0]
    big = expm(np.block([[a, b], [np.zeros((1, n + 1))]]) * t)
    x = big[:n, n:]
    assert (c @ x)[0, 0] == pytest.approx(m.step_response(np.array([t]), torque=1.0).total[0], rel=1e-9)


def test_three_axis_state_space_matches_step_response():
    m3 = flexcraft.modal_model(sc_of(mixed()), None)
    a, b, c, _ = m3.to_state_space()
    torque = np.array([0.1, 0.4, -0.2])
    n = a.shape[0]
    t = 1.7
    big = expm(np.block([[a, b @ torque[:, None]], [np.zeros((1, n + 1))]]) * t)
    np.testing.assert_allclose(c @ big[:n, n], m3.step_response(np.array([t]), torque=torque).total[0], rtol=1e-9)


def test_papers_single_mode_formulas_22_23():
    doc = {"spacecraft": {"translation": "locked"}, "hub": hub(inertia=((50, 0, 0), (0, 45, 0), (0, 0, 40))),
           "hinged_panel": [hinged_panel(hinge=[1.2, 0, 0], hinge_axis=[0, 0, 1], arm=[0.8, 0, 0], mass=3.0,
                                         inertia=[[0, 0, 0], [0, 0, 0], [0, 0, 0]], stiffness=70.0)]}
    m = flexcraft.modal_model(sc_of(doc), "z")
    f = 0.02
    t = np.linspace(0, 10, 50)
    r = m.step_response(t, f)
    (w,), (k,) = m.omega, m.k
    np.testing.assert_allclose(r.rigid, f * t**2 / 2, rtol=1e-15)
    np.testing.assert_allclose(r.flexible, f * k / w**2 * (1 - np.cos(w * t)), rtol=1e-12, atol=1e-18)
    assert m.alpha_c(f)[0] == pytest.approx(f * k / w**2)


def test_identical_appendages_leave_uncontrollable_modes():
    panels = [hinged_panel(hinge=[np.cos(a), np.sin(a), 0.0], hinge_axis=[0, 0, 1],
                           arm=[1.5 * np.cos(a), 1.5 * np.sin(a), 0.0], inertia=[[3, 0, 0], [0, 3, 0], [0, 0, 5]])
              for a in 2 * np.pi * np.arange(4) / 4]
    doc = {"spacecraft": {"translation": "free"}, "hub": hub(inertia=((350, 0, 0), (0, 350, 0), (0, 0, 300))),
           "hinged_panel": panels}
    m = flexcraft.modal_model(sc_of(doc), "z")
    assert m.n_modes == 4
    assert np.sum(m.k > 1e-9) == 1  # only the symmetric swing turns the hub about z
    assert np.all(np.abs(m.k[m.k <= 1e-9]) < 1e-12)


def test_mechanism_is_reported_and_enters_the_rigid_gain():
    doc = {"spacecraft": {"translation": "locked"}, "hub": hub(),
           "hinged_panel": [hinged_panel(stiffness=0.0), hinged_panel(hinge=[0, 1, 0], hinge_axis=[1, 0, 0], arm=[0, 1, 0])]}
    m = flexcraft.modal_model(sc_of(doc), "y")
    assert m.mechanism_k.shape == (1,)
    assert m.rigid_gain == pytest.approx(1 + m.mechanism_k[0])
    assert m.mechanism_k[0] > 0.05


def excitability_identity(sc):
    """1 + Σk + Σk_mech = J_α [M_c⁻¹]_αα for every axis (docs/theory.rst section 5)."""
    mc = flexcraft.lagrange_model(sc, condensed=True).mass
    mc_inv = np.linalg.inv(mc)
    for i, axis in enumerate("xyz"):
        m = flexcraft.modal_model(sc, axis)
        lhs = 1 + m.k.sum() + m.mechanism_k.sum()
        assert lhs == pytest.approx(m.inertia * mc_inv[i, i], rel=1e-9)


@pytest.mark.filterwarnings("ignore::flexcraft.errors.PlausibilityWarning")  # random craft need not be plausible
@settings(max_examples=40, deadline=None)
@given(random_craft())
def test_excitability_identity_on_random_spacecraft(doc):
    excitability_identity(sc_of(doc))


@settings(max_examples=25, deadline=None)
@given(random_craft(), nonzero, st.floats(0, 2 * np.pi))
def test_rotating_the_spacecraft_rotates_the_model(doc, axis, angle):
    r = rotation(axis, angle)
    a = flexcraft.modal_model(sc_of(doc), None)
    b = flexcraft.modal_model(sc_of(rotated(doc, r)), None)
    np.testing.assert_allclose(b.omega, a.omega, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(b.inertia, r @ a.inertia @ r.T, rtol=1e-10, atol=1e-9 * np.abs(a.inertia).max())
    # The flexible compliance Σ L Lᵀ/ω² is a tensor: it turns with the craft.
    ca = (a.participation.T / a.omega**2) @ a.participation
    cb = (b.participation.T / b.omega**2) @ b.participation
    np.testing.assert_allclose(cb, r @ ca @ r.T, atol=1e-9 * max(np.abs(ca).max(), 1e-12))


@settings(max_examples=25, deadline=None)
@given(random_craft(), st.randoms(use_true_random=False))
def test_listing_order_does_not_change_the_model(doc, rnd):
    shuffled = {**doc}
    for kind in ("hinged_panel", "platform"):
        items = list(doc.get(kind, []))
        rnd.shuffle(items)
        shuffled[kind] = items
    for axis in "xyz":
        a = flexcraft.modal_model(sc_of(doc), axis)
        b = flexcraft.modal_model(sc_of(shuffled), axis)
        np.testing.assert_allclose(b.omega, a.omega, rtol=1e-10)
        for s2 in (0.1, 10.0):
            assert attitude_compliance(b, s2) == pytest.approx(attitude_compliance(a, s2), rel=1e-10)


def test_free_and_locked_translation():
    one_sided = {"spacecraft": {}, "hub": hub(), "hinged_panel": [hinged_panel()]}
    f = flexcraft.modal_model(sc_of(one_sided), "y", translation="free")
    lk = flexcraft.modal_model(sc_of(one_sided), "y", translation="locked")
    assert abs(f.omega[0] / lk.omega[0] - 1) > 1e-3
    # Turned 180° about y: the pair keeps the system CoM at the hub centre.
    mirrored = hinged_panel(hinge=[-1.0, 0.0, -0.3], arm=[-1.5, 0.0, -0.1])
    sym = {"spacecraft": {}, "hub": hub(inertia=((600, 0, 0), (0, 500, 0), (0, 0, 450))),
           "hinged_panel": [hinged_panel(hinge=[1.0, 0, 0.3]), mirrored]}
    f = flexcraft.modal_model(sc_of(sym), "y", translation="free")
    lk = flexcraft.modal_model(sc_of(sym), "y", translation="locked")
    for s2 in (0.1, 4.0, 100.0):
        assert attitude_compliance(f, s2) == pytest.approx(attitude_compliance(lk, s2), rel=1e-11)


def test_lagrange_model_shapes_and_massless_panel_combination():
    sc = sc_of(mixed())
    raw = flexcraft.lagrange_model(sc)
    assert raw.mass.shape == (6 + 5 + 5 + 5 + 1,) * 2
    assert raw.labels[:6] == ("theta_x", "theta_y", "theta_z", "x", "y", "z")
    assert raw.labels[6] == "solar_panel[0].q1"
    eig = np.linalg.eigvalsh(raw.mass)
    assert np.sum(eig < 1e-9 * eig.max()) == 2  # one massless combination per solar panel
    massless = np.zeros(raw.mass.shape[0])
    massless[6:11] = [0, 0, -1, -1, 1]
    np.testing.assert_allclose(raw.mass @ massless, 0, atol=1e-12)
    cond = flexcraft.lagrange_model(sc, condensed=True)
    assert cond.mass.shape[0] == raw.mass.shape[0] - 2
    assert np.linalg.eigvalsh(cond.mass).min() > 0
    locked = flexcraft.lagrange_model(sc, translation="locked")
    assert locked.n_rigid == 3 and locked.mass.shape[0] == raw.mass.shape[0] - 3


def test_bad_arguments_name_the_field():
    sc = sc_of(mixed())
    with pytest.raises(ModelError, match="axis"):
        flexcraft.modal_model(sc, "w")
    with pytest.raises(ModelError, match="translation"):
        flexcraft.modal_model(sc, "x", translation="pinned")
    with pytest.raises(ModelError, match="cluster_tol"):
        flexcraft.modal_model(sc, "x", cluster_tol=-1)
    with pytest.raises(ModelError, match="torque"):
        flexcraft.modal_model(sc, None).step_response([0.0, 1.0])
    with pytest.raises(ModelError, match="t: must be finite"):
        flexcraft.modal_model(sc, "x").step_response([0.0, np.nan])


def test_massless_mechanism_is_a_model_error_naming_the_element():
    doc = {"spacecraft": {}, "hub": hub(),
           "platform": [platform(torsion=0.0, inertia=[[0, 0, 0], [0, 0, 0], [0, 0, 0]], offset=[0, 0, 0])]}
    with pytest.raises(ModelError, match=r"^platform\[0\]: .*neither mass nor stiffness"):
        flexcraft.modal_model(sc_of(doc), "x")


def test_to_control_without_python_control_says_how_to_install(monkeypatch):
    import builtins

    real = builtins.__import__

    def fake(name, *args, **kw):
        if name == "control":
            raise ImportError("no control")
        return real(name, *args, **kw)

    monkeypatch.setattr(builtins, "__import__", fake)
    with pytest.raises(ImportError, match="pip install control"):
        flexcraft.modal_model(sc_of(mixed()), "x").to_control()
