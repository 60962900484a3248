"""``flexcraft portrait``: JSON against the Python API, files, one-line errors, the demo section."""

from __future__ import annotations

import json

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest

import flexcraft
from flexcraft._cli.portrait import parse_sweep, portrait_section
from flexcraft.cli import main

ANGLE = "solar_panel[0].drive_angle_deg|-solar_panel[1].drive_angle_deg"


def run_cli(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_json_matches_the_python_api(capsys):
    code, out, err = run_cli(capsys, "portrait", "geo_comsat", "--sweep", f"{ANGLE}=0:90:7",
                             "--sweep", "solar_panel[*].lengths[1]=8,10", "--axis", "z", "--order", "frequency",
                             "--json")
    assert code == 0 and err == ""
    doc = json.loads(out)
    assert doc["dims"] == [ANGLE, "solar_panel[*].lengths[1]"] and doc["shape"] == [7, 2]
    p = flexcraft.portrait(flexcraft.examples.load("geo_comsat"),
                           {ANGLE: np.linspace(0, 90, 7), "solar_panel[*].lengths[1]": [8.0, 10.0]},
                           axis="z", order="frequency", progress=False)
    np.testing.assert_allclose(doc["omega"], p.omega, rtol=1e-15)
    np.testing.assert_allclose(doc["alpha_c"], p.alpha_c, rtol=1e-15)
    np.testing.assert_array_equal(doc["lfs"], p.lfs)
    np.testing.assert_array_equal(doc["dominant"], p.dominant)
    assert doc["coords"]["solar_panel[*].lengths[1]"] == [8.0, 10.0] and doc["minima"] == []


def test_tracked_sweep_reports_minima_and_writes_files(capsys, tmp_path):
    fig, npz, csv = tmp_path / "p.png", tmp_path / "p.npz", tmp_path / "p.csv"
    code, out, err = run_cli(capsys, "portrait", "geo_comsat", "--sweep", f"{ANGLE}=0:180:37", "--axis", "z",
                             "--out", str(fig), "--save", str(npz), "--csv", str(csv))
    assert code == 0, err
    assert "minima of α_c" in out and "uncontrollable" in out and f"wrote figure {fig}" in out
    assert fig.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    p = flexcraft.load_portrait(npz)
    assert p.shape == (37,) and p.order == "tracked"
    assert np.loadtxt(csv, delimiter=",", skiprows=1).shape[0] == 37
    code, out, _ = run_cli(capsys, "portrait", "geo_comsat", "--sweep", f"{ANGLE}=0:180:37", "--axis", "z", "--json")
    doc = json.loads(out)
    zero = [m for m in doc["minima"] if m["uncontrollable"]]
    assert zero and all(m["value"] < 1e-12 for m in zero)


@pytest.mark.parametrize("sweep, message", [
    ("solar_panel[*].drive_angel_deg=0:1:2", "did you mean 'drive_angle_deg'"),
    ("solar_panel[*].masses[0]=-1:1:2", "at grid point 0"),
    ("hub.mass=1:2", "START:STOP:COUNT"),
    ("hub.mass", "PATH=START:STOP:COUNT"),
])
def test_bad_sweeps_exit_2_with_one_line(capsys, sweep, message):
    code, out, err = run_cli(capsys, "portrait", "geo_comsat", "--sweep", sweep)
    assert code == 2 and out == ""
    assert message in err and err.count("\n") == 1


def test_parse_sweep_forms():
    path, values = parse_sweep(" hub.mass = 1:3:5 ")
    assert path == "hub.mass"
    np.testing.assert_array_equal(values, [1.0, 1.5, 2.0, 2.5, 3.0])
    np.testing.assert_array_equal(parse_sweep("hub.mass=4,2")[1], [4.0, 2.0])


def test_three_d_figure_is_refused(capsys, tmp_path):
    code, _, err = run_cli(capsys, "portrait", "geo_comsat", "--sweep", "hub.mass=2000,2600",
                           "--sweep", "platform[0].length=1,2", "--sweep", "platform[0].mass=30,40",
                           "--out", str(tmp_path / "x.png"))
    assert code == 2 and "1-D or 2-D" in err


def test_demo_section_portrays_the_lfs_example(tmp_path):
    lines = []
    report = portrait_section(flexcraft.examples.load("geo_comsat"), str(tmp_path), lines.append)
    assert report["paths"][0] == ANGLE
    assert report["uncontrollable"] and 0 < report["lfs_fraction_2d"] < 1
    for f in report["figures"]:
        assert open(f, "rb").read(4) == b"\x89PNG"
    assert any("uncontrollable minima" in s for s in lines)


def test_labels_name_the_swept_paths_and_all_axes_draw_one_column_each(capsys, tmp_path):
    fig = tmp_path / "p.png"
    code, out, err = run_cli(capsys, "portrait", "geo_comsat", "--sweep", f"{ANGLE}=0:180:13",
                             "--label", f"{ANGLE}=drive angle (deg)", "--out", str(fig))
    assert code == 0, err
    assert "axis x, y, z" in out and fig.read_bytes()[:4] == b"\x89PNG"
    assert {row.split()[0] for row in out.split("uncontrollable\n", 1)[1].splitlines()[1:]
            if row[:1].isspace()} <= {"x", "y", "z"}
    code, _, err = run_cli(capsys, "portrait", "geo_comsat", "--sweep", f"{ANGLE}=0:180:3", "--label", "hub.mass=m")
    assert code == 2 and "--label: names no swept path: hub.mass" in err and err.count("\n") == 1
