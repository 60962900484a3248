"""Fitting the lumped solar panel (C1–C3): recovery, independent routes, CLI."""

import json
import subprocess
import sys

import numpy as np
import pytest

import flexcraft
from flexcraft.errors import ModelError
from flexcraft.fit import fit_solar_panel, panel_frequencies, panel_inertia
from flexcraft.spacecraft import Hub, SolarPanel, Spacecraft

MASSES, LENGTHS, BENDING, TORSION = [20.0, 18.0, 9.0, 8.0], [2.5, 2.4, 1.0, -0.9], [2000.0, 1800.0, 500.0, 450.0], 300.0
# Lengths, m1, m3 and B3 known: C1-C3 then fix m2, m4, B1, B2, B4, C_γ uniquely.
FIXED = ["lengths", "masses[0]", "masses[2]", "bending[2]"]


def truth():
    return panel_inertia(MASSES, LENGTHS), panel_frequencies(MASSES, LENGTHS, BENDING, TORSION)


@pytest.mark.parametrize("start", [
    {"masses": [20, 12, 9, 12], "bending": [1000, 1000, 500, 1000], "torsion": 100},
    {"masses": [20, 15, 9, 10], "bending": [3000, 1000, 500, 600], "torsion": 500},
])
def test_recovers_the_parameters_that_generated_the_frequencies(start):
    inertia, omega = truth()
    fit = fit_solar_panel(sum(MASSES), inertia, omega, initial=dict(start, lengths=LENGTHS), fixed=FIXED)
    assert fit.success and fit.rank == len(fit.free) == 6
    np.testing.assert_allclose(fit.masses, MASSES, rtol=1e-8)
    np.testing.assert_allclose(fit.bending, BENDING, rtol=1e-8)
    assert fit.torsion == pytest.approx(TORSION, rel=1e-8)
    assert abs(fit.mass_residual) < 1e-9 and np.abs(fit.frequency_residual).max() < 1e-9


def test_fewer_frequencies_and_free_lengths_leave_a_family_the_rank_counts():
    inertia, omega = truth()
    fit = fit_solar_panel(sum(MASSES), inertia, omega[:2])
    # C1, C2 (two independent moments) and two frequencies: five conditions.
    assert fit.success and len(fit.free) == 13 and fit.rank == 5
    np.testing.assert_allclose(fit.frequencies[:2], omega[:2], rtol=1e-8)
    np.testing.assert_allclose(panel_inertia(fit.masses, fit.lengths), inertia, rtol=1e-8)


def test_the_fitted_panel_has_those_frequencies_on_a_held_hub():
    # Independent route: the modal pipeline, a hub so heavy that it stays put.
    fit = fit_solar_panel(60.0, [20.0, 400.0, 420.0], [1.0, 4.0, 7.0, 12.0])
    assert fit.success
    big = 1e12
    hub = Hub(mass=big, inertia=((big, 0, 0), (0, big, 0), (0, 0, big)))
    panel = fit.solar_panel(root=(0, 1, 0), axis=(0, 1, 0), normal=(1, 0, 0))
    m = flexcraft.modal_model(Spacecraft(hub=hub, solar_panels=(panel,)), axis="x")
    np.testing.assert_allclose(m.omega, [1.0, 4.0, 7.0, 12.0], rtol=1e-8)


def test_c2_moments_are_the_cores_rigid_inertia_about_the_root():
    # Panel at the origin along x with normal z: a = x, w = a x n = -y, n = z.
    panel = SolarPanel(root=(0, 0, 0), axis=(1, 0, 0), normal=(0, 0, 1), masses=MASSES, lengths=LENGTHS,
                       bending=BENDING, torsion=TORSION)
    hub = Hub(mass=1.0, inertia=((1, 0, 0), (0, 1, 0), (0, 0, 1)))
    lm = flexcraft.lagrange_model(Spacecraft(hub=hub, solar_panels=(panel,)), translation="locked")
    j = np.diag(lm.mass[:3, :3]) - 1.0
    np.testing.assert_allclose(panel_inertia(MASSES, LENGTHS), j, rtol=1e-12)


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"mass": -1.0}, r"^mass: must be > 0"),
    ({"inertia": [1.0, 2.0]}, r"^inertia: must be 3 moments"),
    ({"frequencies": [2.0, 1.0]}, r"^frequencies: must be strictly ascending"),
    ({"frequencies": [1.0] * 5}, r"^frequencies: must be 1 to 4"),
    ({"fixed": ["span"]}, r"^fixed: span: unknown parameter"),
    ({"initial": {"masses": [1, 2]}}, r"^initial\.masses: must be 4 finite numbers"),
    ({"initial": {"mass": 1}}, r"^initial\.mass: unknown key"),
    ({"weights": [1.0]}, r"^weights: must be 8 non-negative numbers"),
])
def test_bad_input_names_the_argument(kwargs, message):
    args = {"mass": 60.0, "inertia": [20.0, 400.0, 420.0], "frequencies": [1.0, 4.0, 7.0, 12.0], **kwargs}
    with pytest.raises(ModelError, match=message):
        fit_solar_panel(args.pop("mass"), args.pop("inertia"), args.pop("frequencies"), **args)


def cli(*args):
    return subprocess.run([sys.executable, "-m", "flexcraft.cli", *args], capture_output=True, text=True, timeout=120)


def test_cli_prints_the_panel_and_the_residuals():
    inertia, omega = truth()
    common = ["fit-panel", "--mass", str(sum(MASSES)), "--inertia", ",".join(map(repr, inertia.tolist())),
              "--frequencies", ",".join(map(repr, omega.tolist()))]
    out = cli(*common, "--json")
    assert out.returncode == 0, out.stderr
    rec = json.loads(out.stdout)
    assert rec["success"] and rec["rank"] == 7 and len(rec["free"]) == 13
    assert abs(sum(rec["masses"]) - sum(MASSES)) < 1e-8
    text = cli(*common)
    assert text.returncode == 0 and "C3 ω4 (rad/s)" in text.stdout and "converged" in text.stdout
    bad = cli("fit-panel", "--mass", "1", "--inertia", "1,x,3", "--frequencies", "1")
    assert bad.returncode == 2 and "--inertia: must be comma-separated numbers" in bad.stderr
