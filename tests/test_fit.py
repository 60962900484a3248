"""Fitting the lumped solar panel (C1–C3): recovery, mode types, ties, bounds, refusals, TOML."""

import tomllib
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, example, given, settings
from hypothesis import strategies as st

import flexcraft
from flexcraft.errors import ModelError
from flexcraft.fit import SYMMETRIC_TIP, fit_solar_panel
from flexcraft.lumped_panel import panel_inertia, panel_modes
from flexcraft.spacecraft import Hub, SolarPanel, Spacecraft

MASSES, LENGTHS, BENDING, TORSION = [20.0, 18.0, 9.0, 8.0], [2.5, 2.4, 1.0, -0.9], [2000.0, 1800.0, 500.0, 450.0], 300.0
# Lengths, m1, m3 and B3 known: C1-C3 then fix m2, m4, B1, B2, B4, C_γ uniquely.
KNOWN = {"lengths": LENGTHS, "masses[0]": 20.0, "masses[2]": 9.0, "bending[2]": 500.0}
# The trial wing: 45 kg, 9 m x 2.5 m, cantilevered bending 0.45 Hz and torsion 1.1 Hz.
WING = {"mass": 45.0, "frequencies_hz": {"bending": 0.45, "torsion": 1.1}, "span": 9.0, "chord": 2.5}


def targets_of(modes):
    out = {}
    for kind, f in zip(modes.types, modes.frequencies_hz):
        out.setdefault(kind, []).append(float(f))
    return out


@pytest.mark.parametrize("start", [
    {"masses": [20, 12, 9, 12], "bending": [1000, 1000, 500, 1000], "torsion": 100},
    {"masses": [20, 15, 9, 10], "bending": [3000, 1000, 500, 600], "torsion": 500},
])
def test_recovers_the_parameters_that_generated_the_frequencies(start):
    truth = panel_modes(MASSES, LENGTHS, BENDING, TORSION)
    assert truth.types == ("bending", "torsion", "bending", "chordwise")
    fit = fit_solar_panel(sum(MASSES), targets_of(truth), inertia=panel_inertia(MASSES, LENGTHS),
                          initial=start, fixed=KNOWN)
    assert fit.rank == len(fit.free) == 6
    np.testing.assert_allclose(fit.masses, MASSES, rtol=1e-7)
    np.testing.assert_allclose(fit.bending, BENDING, rtol=1e-7)
    assert fit.torsion == pytest.approx(TORSION, rel=1e-7)
    np.testing.assert_allclose(fit.modes.frequencies_hz, truth.frequencies_hz, rtol=1e-9)


def test_the_trial_wing_lands_on_its_targets_with_a_9_m_span():
    fit = fit_solar_panel(**WING, ties=[*SYMMETRIC_TIP, "bending[1] = bending[0]"])
    assert fit.span == pytest.approx(9.0, rel=1e-14)
    assert fit.modes.types[:2] == ("bending", "torsion")
    np.testing.assert_allclose(fit.modes.frequencies_hz[:2], [0.45, 1.1], rtol=1e-6)
    # A uniform plate's moments: m c²/12 about the span, m L²/3 about the chord.
    np.testing.assert_allclose(fit.inertia, [45 * 2.5**2 / 12, 45 * 81 / 3, 45 * 2.5**2 / 12 + 45 * 81 / 3])
    np.testing.assert_allclose(panel_inertia(fit.masses, fit.lengths), fit.inertia, rtol=1e-9)
    # The tip pair carries all of J_a: r3 = sqrt(J_a / (m3 + m4)), beyond the half-chord.
    assert fit.lengths[2] == pytest.approx(np.sqrt(fit.inertia[0] / (fit.masses[2] + fit.masses[3])), rel=1e-9)
    assert fit.lengths[2] > 2.5 / 2
    assert np.all(fit.masses > 0) and np.all(fit.bending > 0) and fit.torsion > 0


def test_ties_hold_exactly():
    ties = ["bending[1] = bending[0]", "lengths[3] = -lengths[2]", "masses[3] = 0.3*masses[2]",
            "bending[3] = 1.7*bending[2]"]
    fit = fit_solar_panel(**WING, ties=ties)
    assert fit.bending[1] == fit.bending[0]
    assert fit.lengths[3] == -fit.lengths[2]
    assert fit.masses[3] == 0.3 * fit.masses[2]
    assert fit.bending[3] == 1.7 * fit.bending[2]
    assert not {"bending[1]", "lengths[3]", "masses[3]", "bending[3]"} & set(fit.free)
    np.testing.assert_allclose(fit.modes.frequencies_hz[fit.target_modes], [0.45, 1.1], rtol=1e-6)


def test_mode_types_come_from_eigenvectors_when_torsion_lies_above_the_second_bending():
    fit = fit_solar_panel(45.0, {"bending": [0.45, 1.5], "torsion": 2.5}, span=9.0, chord=2.5, ties=SYMMETRIC_TIP)
    assert fit.modes.types == ("bending", "bending", "torsion", "chordwise")
    assert fit.target_modes.tolist() == [0, 1, 2]
    np.testing.assert_allclose(fit.modes.frequencies_hz[:3], [0.45, 1.5, 2.5], rtol=1e-6)
    # A symmetric tip decouples torsion: m1, m2 still, m3 and m4 opposite, and
    # ω_t² = k_t / J_a with k_t = C_γ in series with 3 b3 + 3 b4 (b_i = B_i / |r_i|).
    shape = fit.modes.shapes[:, 2]
    assert np.abs(shape[:2]).max() < 1e-9 * np.abs(shape).max()
    assert shape[2] == pytest.approx(-shape[3], rel=1e-9)
    tips = 3 * (fit.bending[2] / abs(fit.lengths[2]) + fit.bending[3] / abs(fit.lengths[3]))
    k_t = fit.torsion * tips / (fit.torsion + tips)
    assert np.sqrt(k_t / fit.inertia[0]) / (2 * np.pi) == pytest.approx(2.5, rel=1e-6)


def test_a_bundled_wing_has_its_torsion_above_its_second_bending():
    # geo_comsat's wings: torsion at 0.347 Hz just above the second bending at 0.346 Hz.
    panel = flexcraft.examples.load("geo_comsat").solar_panels[0]
    modes = panel_modes(panel.masses, panel.lengths, panel.bending, panel.torsion)
    assert modes.labels() == ("bending 1", "bending 2", "torsion 1", "chordwise 1")
    assert modes.frequencies_hz[1] < modes.frequencies_hz[2] < 1.01 * modes.frequencies_hz[1]
    np.testing.assert_allclose(modes.energy.sum(axis=1), 1.0, rtol=1e-12)
    assert modes.energy[[0, 1, 2, 3], [0, 0, 1, 2]].min() > 0.99


@pytest.mark.parametrize("panel", [
    (MASSES, LENGTHS, BENDING, TORSION),
    ([30.0, 2.0, 1.0, 4.0], [4.0, 1.0, 2.5, -0.5], [5e4, 1e3, 20.0, 800.0], 5.0),
    ([10.0, 10.0, 3.0, 3.0], [3.0, 3.0, 0.8, 1.6], [900.0, 900.0, 300.0, 300.0], 0.0),
])
def test_the_modes_are_the_cores_condensed_frequencies(panel):
    # Independent route: the core condenses its own massless combination.
    masses, lengths, bending, torsion = panel
    sp = SolarPanel(root=(0, 0, 0), axis=(1, 0, 0), normal=(0, 0, 1), masses=masses, lengths=lengths,
                    bending=bending, torsion=torsion)
    hub = Hub(mass=1.0, inertia=((1, 0, 0), (0, 1, 0), (0, 0, 1)))
    lm = flexcraft.lagrange_model(Spacecraft(hub=hub, solar_panels=(sp,)), translation="locked", condensed=True)
    lam = np.linalg.eigvals(np.linalg.solve(lm.mass[3:, 3:], lm.stiffness[3:, 3:])).real
    modes = panel_modes(masses, lengths, bending, torsion)
    np.testing.assert_allclose(modes.omega, np.sqrt(np.sort(lam)), rtol=1e-9)
    # Mass-normalised displacements of the four masses.
    np.testing.assert_allclose(modes.shapes.T @ np.diag(masses) @ modes.shapes, np.eye(4), atol=1e-12)


def panels():
    """Wing-like panels: spring constants of a kind within a factor 4 of each other
    (the fit is a local search from a few starts; far from that, give ``initial``)."""
    span = st.floats(1.0, 5.0)
    pair = st.tuples(st.floats(100.0, 5000.0), st.floats(0.25, 4.0)).map(lambda b: [b[0], b[0] * b[1]])
    return st.tuples(st.lists(st.floats(1.0, 20.0), min_size=4, max_size=4),
                     st.tuples(span, span, st.floats(0.3, 2.0), st.floats(-2.0, -0.3)),
                     st.tuples(pair, pair).map(lambda p: p[0] + p[1]), st.floats(50.0, 1000.0))


@settings(max_examples=10, derandomize=True, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(panels())
# Found by hypothesis: a chordwise mode below the second bending one, and
# bending and torsion close and coupled (85 % / 15 %); the first start stalls.
@example(([16.92641068052221, 11.808242593393802, 1.5, 1.5228901609070276],
          (1.5260886643893292, 4.89173495151283, 1.851749293430035, -1.8369318563745736),
          [4049.0, 660.0, 100.0, 100.0], 50.0))
@example(([1.5, 1.5228901609070276, 11.808242593393802, 16.92641068052221],
          (1.5260886643893292, 4.89173495151283, 1.851749293430035, -1.8369318563745736),
          [4369.456273936329, 778.3854770144371, 100.0, 4057.31472615633], 50.0))
def test_any_panel_is_refitted_from_its_typed_frequencies(panel):
    # Property: the fit finds a panel with the same mass, moments and typed
    # frequencies as one that has them (lengths known), and the kinetic energy
    # shares of every mode sum to 1. A mode's type is a target only where it is
    # clear: a mode half bending, half torsion (a very lopsided tip) names none.
    masses, lengths, bending, torsion = panel
    truth = panel_modes(masses, lengths, bending, torsion)
    np.testing.assert_allclose(truth.energy.sum(axis=1), 1.0, rtol=1e-12)
    assume(truth.energy.max(axis=1).min() > 0.8)
    fit = fit_solar_panel(sum(masses), targets_of(truth), inertia=panel_inertia(masses, lengths)[:2],
                          fixed={"lengths": list(lengths)})
    assert fit.modes.types == truth.types
    np.testing.assert_allclose(fit.modes.frequencies_hz, truth.frequencies_hz, rtol=1e-6)
    np.testing.assert_allclose(panel_inertia(fit.masses, fit.lengths), panel_inertia(masses, lengths), rtol=1e-6)


def test_c2_moments_are_the_cores_rigid_inertia_about_the_root():
    # Panel at the origin along x with normal z: a = x, w = a x n = -y, n = z.
    panel = SolarPanel(root=(0, 0, 0), axis=(1, 0, 0), normal=(0, 0, 1), masses=MASSES, lengths=LENGTHS,
                       bending=BENDING, torsion=TORSION)
    hub = Hub(mass=1.0, inertia=((1, 0, 0), (0, 1, 0), (0, 0, 1)))
    lm = flexcraft.lagrange_model(Spacecraft(hub=hub, solar_panels=(panel,)), translation="locked")
    j = np.diag(lm.mass[:3, :3]) - 1.0
    np.testing.assert_allclose(panel_inertia(MASSES, LENGTHS), j, rtol=1e-12)


def test_the_span_stays_within_its_tolerance():
    # m2 + m3 + m4 = 15 kg at the tip give 15·9² = 1215 kg·m² = J_w already: a 9 m
    # span leaves nothing for m1 r1², so the span must shrink.
    held = {"masses": [30.0, 5.0, 5.0, 5.0]}
    with pytest.raises(ModelError, match=r"^inertia \(J_w\): not met"):
        fit_solar_panel(**WING, fixed=held)
    fit = fit_solar_panel(**WING, fixed=held, span_tolerance=0.05)
    assert 9.0 * 0.95 <= fit.span < 9.0
    np.testing.assert_allclose(fit.masses, held["masses"])
    np.testing.assert_allclose(panel_inertia(fit.masses, fit.lengths), fit.inertia, rtol=1e-9)


@pytest.mark.parametrize(("kwargs", "message"), [
    # Springs all held: the bending target is out of reach.
    ({"fixed": {"bending": [100.0, 100.0, 500.0, 500.0], "torsion": 1000.0}},
     r"^frequencies_hz\.bending\[0\]: 0\.45 Hz not met: the best fit reaches"),
    # A chordwise mode below the first bending, with a light symmetric tip.
    ({"frequencies_hz": {"bending": 0.45, "torsion": 1.1, "chordwise": 0.2}, "ties": SYMMETRIC_TIP}, r"not met"),
    ({"frequencies_hz": {"bending": 0.45, "in-plane": 0.9}},
     r"^frequencies_hz\.in-plane: the lumped panel deflects only along its normal"),
    ({"inertia": [23.0, 4000.0], "chord": None}, r"^inertia: J_w = 4000 kg·m² needs a span beyond 9 m"),
])
def test_a_target_the_panel_cannot_reach_is_refused(kwargs, message):
    with pytest.raises(ModelError, match=message):
        fit_solar_panel(**(WING | kwargs))


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"mass": -1.0}, r"^mass: must be > 0"),
    ({"frequencies_hz": [0.45, 1.1]}, r"^frequencies_hz: must map mode types"),
    ({"frequencies_hz": {"bend": 0.45}}, r"^frequencies_hz\.bend: unknown mode type"),
    ({"frequencies_hz": {"bending": [1.0, 0.5]}}, r"^frequencies_hz\.bending: must be frequencies > 0"),
    ({"frequencies_hz": {"bending": [1, 2], "torsion": [3, 4], "chordwise": 5}}, r"has four modes; got 5"),
    ({"frequencies_hz": {"bending": 0.45, "torsion": 1e5}}, r"^frequencies_hz: spread over more than four decades"),
    ({"chord": None}, r"^inertia: give the moments"),
    ({"inertia": [20.0, 400.0]}, r"^chord: only sets the moments"),
    ({"chord": None, "inertia": [20.0, 400.0, 500.0]}, r"^inertia: J_n = 500 must be J_a \+ J_w"),
    ({"span_tolerance": 0.9}, r"^span_tolerance: must be in \[0, 0.5\]"),
    ({"fixed": ["span"]}, r"^fixed: span: unknown parameter"),
    ({"fixed": ["masses"]}, r"^fixed: masses\[0\]: has no value to hold"),
    ({"fixed": {"masses": [1, 2]}}, r"^fixed\.masses: must be 4 finite number"),
    ({"fixed": {"masses[0]": 50.0}}, r"^fixed\.masses\[0\]: 50\.0 is outside the panel's range"),
    ({"fixed": {"bending": [1e300] * 4}}, r"^fixed\.bending\[0\]: 1e\+300 is outside the panel's range"),
    ({"initial": {"mass": 1}}, r"^initial: mass: unknown parameter"),
    ({"ties": ["bending[1] == bending[0]"]}, r"^ties: 'bending\[1\] == bending\[0\]' is not"),
    ({"ties": ["torsion = bending[0]"]}, r"^ties: torsion = bending\[0\]: ties a parameter to another of the same"),
    ({"ties": ["masses[1] = -masses[0]"]}, r"the factor must be finite and > 0"),
    ({"ties": ["masses[1] = masses[0]", "masses[0] = masses[1]"]}, r"^ties: form a cycle"),
    ({"ties": ["lengths[0] = lengths[2]"]}, r"^ties: lengths\[0\]: with a span given, r1 and r2 may be tied only"),
    ({"ties": ["torsion = torsion"]}, r"ties a parameter to another"),
    ({"fixed": {"masses[3]": 2.0}, "ties": ["masses[3] = masses[2]"]}, r"^ties: masses\[3\]: is held by fixed"),
    ({"fixed": {"lengths": [3.0, 6.5, 2.0, -2.0]}}, r"^span: the held lengths\[0\] \+ lengths\[1\] lie outside"),
])
def test_bad_input_names_the_argument(kwargs, message):
    with pytest.raises(ModelError, match=message):
        fit_solar_panel(**(WING | kwargs))


@pytest.mark.parametrize(("kwargs", "argument"), [
    ({"mass": 1e300}, "mass"), ({"mass": 1e-300}, "mass"), ({"span": 1e300}, "span"),
    ({"frequencies_hz": {"bending": 1e300}}, "frequencies_hz"), ({"chord": 1e300}, "chord"), ({"chord": 1e-200}, "chord"),
])
def test_values_beyond_the_float_range_are_refused_without_relying_on_warnings(kwargs, argument):
    # Overflow is found from the inputs' logarithms, so a ModelError comes on any
    # CPU, whether or not a floating-point warning would have fired.
    with warnings.catch_warnings(), np.errstate(all="raise"):
        warnings.simplefilter("error")
        with pytest.raises(ModelError, match=rf"^{argument}: "):
            fit_solar_panel(**(WING | kwargs))


@pytest.mark.filterwarnings("ignore::flexcraft.PlausibilityWarning")  # a hub too heavy to move, on purpose
def test_the_toml_table_loads_back_with_the_fitted_frequencies():
    fit = fit_solar_panel(**WING, ties=SYMMETRIC_TIP)
    table = fit.to_toml(root=(0.0, 1.2, 0.0), axis=(0.0, 1.0, 0.0), normal=(1.0, 0.0, 0.0), name="wing+y")
    text = "[hub]\nmass = 1e12\ninertia = [[1e12, 0, 0], [0, 1e12, 0], [0, 0, 1e12]]\n\n" + table
    for sc in (flexcraft.loads(text), Spacecraft.from_dict(tomllib.loads(text))):
        (panel,) = sc.solar_panels
        assert panel.name == "wing+y" and panel.root == (0.0, 1.2, 0.0)
        assert panel.lengths == tuple(fit.lengths) and panel.torsion == fit.torsion
        modes = panel_modes(panel.masses, panel.lengths, panel.bending, panel.torsion)
        np.testing.assert_allclose(modes.frequencies_hz, fit.modes.frequencies_hz, rtol=1e-12)
        # The modal pipeline on a hub too heavy to move: the same four frequencies.
        omega = flexcraft.modal_model(sc, axis=None, translation="locked").omega
        np.testing.assert_allclose(omega, fit.modes.omega, rtol=1e-8)
