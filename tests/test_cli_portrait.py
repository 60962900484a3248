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


def test_refine_prints_and_writes_the_refined_boundaries(capsys, tmp_path):
    csv_path = tmp_path / "b.csv"
    args = ["portrait", "geo_comsat", "--sweep", "solar_panel[*].lengths[1]=6:9:4", "--sweep", f"{ANGLE}=20:50:4",
            "--axis", "z", "--refine", "lfs", "--tol", "1e-10"]
    code, out, err = run_cli(capsys, *args, "--boundary-csv", str(csv_path))
    assert code == 0, err
    assert "lfs boundary (axis z, tol 1e-10 of each range): 1 curve(s)" in out and f"wrote boundaries {csv_path}" in out
    p = flexcraft.portrait(flexcraft.examples.load("geo_comsat"),
                           {"solar_panel[*].lengths[1]": np.linspace(6, 9, 4), ANGLE: np.linspace(20, 50, 4)},
                           axis="z", progress=False)
    (curve,) = p.boundary("lfs", tol=1e-10)
    rows = np.genfromtxt(csv_path, delimiter=",", skip_header=1, dtype=None, encoding=None)
    # The CLI's portrait is tracked, the Python one in frequency order: the same crossings to the tolerance.
    np.testing.assert_allclose([[r[4], r[5]] for r in rows], curve, rtol=0, atol=1e-10 * 30)
    assert {(r[0], r[2], r[3]) for r in rows} == {("lfs", "z", 0)}
    code, out, _ = run_cli(capsys, *args, "--json")
    doc = json.loads(out)
    (record,) = doc["boundaries"]
    assert record["quantity"] == "lfs" and record["mode_number"] is None and record["tol"] == 1e-10
    np.testing.assert_allclose(record["curves"][0], [[r[4], r[5]] for r in rows], rtol=1e-15)
    np.testing.assert_allclose(doc["lfs_margin"], p.lfs_margin, rtol=1e-12, atol=1e-13)
    code, out, _ = run_cli(capsys, "portrait", "geo_comsat", "--sweep", f"{ANGLE}=0:180:19", "--axis", "z",
                           "--refine", "lfs", "--json")
    (record,) = json.loads(out)["boundaries"]
    assert np.asarray(record["points"]).shape == (2, 1)


def test_refine_modes_lists_crossings_and_veerings(capsys):
    args = ["portrait", "geo_comsat", "--sweep", f"{ANGLE}=0:180:19", "--axis", "z", "--refine", "modes"]
    code, out, err = run_cli(capsys, *args)
    assert code == 0, err
    assert "closest approaches of neighbouring frequency branches" in out
    code, out, _ = run_cli(capsys, *args, "--json")
    doc = json.loads(out)
    p = flexcraft.portrait(flexcraft.examples.load("geo_comsat"), {ANGLE: np.linspace(0, 180, 19)}, axis="z",
                           order="tracked", progress=False)
    expect = p.approaches()
    assert [a["mode_indices"] for a in doc["approaches"]] == [list(a.modes) for a in expect] != []
    np.testing.assert_allclose([a["gap"] for a in doc["approaches"]], [a.gap for a in expect], rtol=1e-9)


def test_boundary_csv_needs_refine(capsys, tmp_path):
    code, _, err = run_cli(capsys, "portrait", "geo_comsat", "--sweep", f"{ANGLE}=0:180:5",
                           "--boundary-csv", str(tmp_path / "b.csv"))
    assert code == 2 and "--refine lfs" in err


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
