"""The loop over a portrait grid (flexcraft.margin_portrait) against
loop_analysis of the modal model solved at each point; the loop figures and
the ``loop`` command."""

from __future__ import annotations

import json

import matplotlib
import numpy as np
import pytest

import flexcraft
from flexcraft import plot
from flexcraft.cli import main
from flexcraft.control import LinearController
from flexcraft.errors import ModelError
from flexcraft.loop import CLASSES
from flexcraft.spacecraft import Spacecraft

matplotlib.use("Agg")

WINGS = "solar_panel[0].drive_angle_deg|-solar_panel[1].drive_angle_deg"


@pytest.fixture(scope="module")
def craft():
    sc = flexcraft.examples.load("geo_comsat")
    m = flexcraft.modal_model(sc, axis="z")
    return sc, LinearController.from_bandwidth(m.inertia, 0.05, 0.7, rolloff=(2, 0.5))


def at_angle(sc: Spacecraft, angle: float) -> Spacecraft:
    d = sc.to_dict()
    d["solar_panel"][0]["drive_angle_deg"] = angle
    d["solar_panel"][1]["drive_angle_deg"] = -angle
    return Spacecraft.from_dict(d)


def test_every_point_is_the_loop_of_its_own_modal_model(craft):
    sc, c = craft
    angles = np.array([0.0, 30.0, 60.0, 90.0])
    mp = flexcraft.margin_portrait(sc, {WINGS: angles}, c, axis="z", sample_time=0.1, delay=0.02, progress=False)
    assert mp.shape == (4,) and mp.mode_class.shape == (4, mp.n_modes)
    for i, x in enumerate(angles):
        a = flexcraft.loop_analysis(flexcraft.modal_model(at_angle(sc, x), axis="z"), c, sample_time=0.1, delay=0.02)
        assert mp.stable[i] == a.stable
        assert mp.unstable_poles[i] == np.sum(np.abs(a.closed_loop_poles) >= 1)
        for q in ("phase_margin_deg", "gain_margin_db", "delay_margin", "modulus_margin", "disk_margin"):
            assert getattr(mp, q)[i] == pytest.approx(getattr(a, q), rel=1e-8, abs=1e-12), q
        assert [CLASSES[k] for k in mp.mode_class[i]] == list(a.mode_class)
        np.testing.assert_allclose(mp.mode_cl_damping[i], a.mode_cl_damping, rtol=1e-6, atol=1e-12)


def test_a_pd_fine_at_one_drive_angle_loses_a_mode_at_another(craft):
    sc, c = craft
    mp = flexcraft.margin_portrait(sc, {WINGS: np.linspace(0.0, 90.0, 7)}, c, axis="z", progress=False)
    assert mp.stable.any() and not mp.stable.all()
    unstable = mp.mode_class == CLASSES.index("unstable")
    assert unstable.any(axis=1).tolist() == (~mp.stable).tolist()
    worst = mp.worst()
    value, at = worst["phase_margin_deg"]
    assert value == mp.phase_margin_deg[np.argmin(np.abs(mp.phase_margin_deg))]
    assert set(at) == {WINGS}
    assert "stable at" in str(mp) and "<table>" in mp._repr_html_()


def test_a_two_dimensional_grid_and_progress(craft):
    sc, c = craft
    seen = []
    mp = flexcraft.margin_portrait(sc, {WINGS: [0.0, 45.0, 90.0], "hub.mass": [2000.0, 3000.0]}, c, axis="z",
                                   progress=lambda done, total: seen.append((done, total)), chunk=2)
    assert mp.shape == (3, 2) and mp.mode_cl_damping.shape == (3, 2, mp.n_modes)
    assert seen[-1] == (6, 6) and len(seen) == 3


@pytest.mark.parametrize("quantity, level", [("stable", 0.0), ("phase_margin_deg", 30.0)])
def test_boundaries_of_the_loop_are_where_the_loop_of_their_own_model_changes(craft, quantity, level):
    """Each refined crossing is bracketed, tol of the range away on either side,
    by the standalone loop of the modal model solved there: unstable against
    stable, or a phase margin below the level against one above it."""
    sc, c = craft
    angles = np.linspace(0.0, 180.0, 19)
    tol = 1e-6
    mp = flexcraft.margin_portrait(sc, {WINGS: angles}, c, axis="z", sample_time=0.1, progress=False)
    found = mp.boundary(quantity, level=level, tol=tol)
    assert found.size == 2 and np.all(np.diff(found) > 0)

    def side(angle):
        a = flexcraft.loop_analysis(flexcraft.modal_model(at_angle(sc, angle), axis="z"), c, sample_time=0.1)
        return a.stable if quantity == "stable" else a.phase_margin_deg >= level

    for x in found:
        # At most one grid step from a grid point whose verdict differs from the other side's.
        step = 3 * tol * 180.0
        assert side(x - step) != side(x + step), x
    grid_changes = angles[:-1][np.diff(mp.stable.astype(int)) != 0] if quantity == "stable" else None
    if grid_changes is not None:
        assert np.all(np.abs(found - grid_changes - 5.0) <= 5.0)


def test_margin_portrait_errors(craft):
    sc, c = craft
    with pytest.raises(ModelError, match="single-axis"):
        flexcraft.margin_portrait(sc, {WINGS: [0.0]}, c, axis=None, progress=False)
    with pytest.raises(ModelError) as err:
        flexcraft.margin_portrait(sc, {WINGS: [0.0]}, c, axis="z", damping=[0.01, 0.02], progress=False)
    assert err.value.path == "damping"
    with pytest.raises(ModelError, match="did you mean|unknown|no "):
        flexcraft.margin_portrait(sc, {"solar_panel[0].drive_angle": [0.0]}, c, axis="z", progress=False)
    mp = flexcraft.margin_portrait(sc, {WINGS: [0.0, 90.0]}, c, axis="z", progress=False)
    with pytest.raises(ModelError, match="quantity"):
        mp.boundary("mode_cl_damping")
    with pytest.raises(ModelError, match="product grid"):
        flexcraft.margin_portrait(sc, [{WINGS: 0.0}, {WINGS: 90.0}], c, axis="z", progress=False).boundary()


# -- figures -----------------------------------------------------------------------


def legend(ax) -> list[str]:
    return [t.get_text() for t in ax.get_legend().get_texts()]


def test_bode_nichols_nyquist_mark_the_modes_by_class(craft):
    sc, c = craft
    a = flexcraft.loop_analysis(flexcraft.modal_model(sc, axis="z"), c, sample_time=0.1)
    ax = plot.loop_bode(a)
    assert ax.get_ylabel() == "|L| (dB)" and "π/T" in legend(ax) and "gain-stabilised" in legend(ax)
    assert plot.loop_bode(a, quantity="phase").get_ylabel() == "arg L (deg)"
    ax = plot.nichols(a)
    assert ax.get_xlabel() == "arg L (deg)" and any("dB" in t for t in legend(ax)) and len(ax.patches) >= 1
    ax = plot.nyquist(a)
    assert any(t.startswith("modulus margin") for t in legend(ax))
    # The main curve is the loop itself.
    w = np.array([0.05, 0.2])
    line = ax.get_lines()[0]
    assert np.min(np.abs(line.get_xdata() - a.frequency_response(w)[0].real)) < 0.05
    with pytest.raises(ModelError):
        plot.loop_bode(a, quantity="magnitude")


def test_margin_maps_and_mode_damping(craft):
    sc, c = craft
    mp = flexcraft.margin_portrait(sc, {WINGS: np.linspace(0.0, 90.0, 7)}, c, axis="z", progress=False)
    ax = plot.margin_map(mp, "phase_margin_deg")
    assert ax.get_ylabel() == "phase margin (deg)" and "unstable" in legend(ax)
    np.testing.assert_allclose(ax.get_lines()[0].get_ydata(), mp.phase_margin_deg)
    ax = plot.mode_damping(mp)
    assert "unstable" in legend(ax) and ax.get_ylabel() == "closed-loop damping ζ"
    mp2 = flexcraft.margin_portrait(sc, {WINGS: [0.0, 45.0, 90.0], "hub.mass": [2000.0, 3000.0]}, c, axis="z",
                                    progress=False)
    ax = plot.margin_map(mp2, "delay_margin")
    assert len(ax.collections) >= 1 and ax.get_title().endswith("delay margin (s)")


# -- command line ------------------------------------------------------------------


def test_loop_command_json_matches_the_api(capsys):
    assert main(["loop", "geo_comsat", "--axis", "z", "--bandwidth", "0.02", "--rolloff", "2:0.2",
                 "--notch", "1.12:0.05:0.5", "--sample-time", "0.1", "--delay", "0.02", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    m = flexcraft.modal_model(flexcraft.examples.load("geo_comsat"), axis="z")
    c = LinearController.from_bandwidth(m.inertia, 0.02, rolloff=(2, 0.2), notches=[(1.12, 0.05, 0.5)])
    a = flexcraft.loop_analysis(m, c, sample_time=0.1, delay=0.02)
    assert out["stable"] == a.stable and out["phase_margin_deg"] == pytest.approx(a.phase_margin_deg)
    assert out["mode_class"] == list(a.mode_class)


def test_loop_command_reads_a_controller_file(tmp_path, capsys):
    f = tmp_path / "ctl.toml"
    f.write_text("[controller]\nkp = 10.0\nkd = 3000.0\nrolloff = [2, 0.3]\nsample_time = 0.1\n")
    assert main(["loop", "geo_comsat", "--controller", str(f), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["sample_time"] == 0.1
    assert main(["loop", "geo_comsat", "--controller", str(f)]) == 0
    assert "attitude loop about z" in capsys.readouterr().out
    f.write_text("[controller]\nkp = 10.0\ngain = 3\n")
    assert main(["loop", "geo_comsat", "--controller", str(f)]) == 2
    assert "controller.gain" in capsys.readouterr().err


@pytest.mark.parametrize("argv", [["--rolloff", "2"], ["--bandwidth", "0.1", "--kp", "3"], [], ["--damping", "0"]])
def test_loop_command_bad_options_exit_2(argv, capsys):
    base = [] if "--bandwidth" in argv or "--kp" in argv or not argv else ["--kp", "1", "--kd", "10"]
    assert main(["loop", "geo_comsat", *base, *argv]) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
