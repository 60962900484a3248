"""The command line: tables, JSON, the demo, and one-line errors with status 2."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

import flexcraft
from cli_run import one_line_error, run_cli
from flexcraft.cli import main


def test_modes_json_matches_the_python_api(capsys):
    code, out, err = run_cli(capsys, "modes", "geo_comsat", "--axis", "z", "--json")
    assert code == 0 and err == ""
    doc = json.loads(out)
    assert set(doc) >= {"axis", "inertia", "omega", "k", "alpha_c"}
    m = flexcraft.modal_model(flexcraft.examples.load("geo_comsat"), "z")
    assert doc["axis"] == "z"
    np.testing.assert_allclose(doc["omega"], m.omega, rtol=1e-15)
    np.testing.assert_allclose(doc["k"], m.k, rtol=1e-15)
    np.testing.assert_allclose(doc["alpha_c"], m.alpha_c(), rtol=1e-15)
    assert doc["omega"] == sorted(doc["omega"])


def test_modes_all_axes_and_locked_translation(capsys, tmp_path):
    path = tmp_path / "sc.toml"
    path.write_text(flexcraft.examples.load("eo_smallsat").to_toml())
    code, out, _ = run_cli(capsys, "modes", str(path), "--translation", "locked", "--json")
    assert code == 0
    doc = json.loads(out)
    assert [a["axis"] for a in doc["axes"]] == ["x", "y", "z"]
    assert all(a["translation"] == "locked" for a in doc["axes"])
    m = flexcraft.modal_model(flexcraft.load(path), "y", translation="locked")
    np.testing.assert_allclose(doc["axes"][1]["k"], m.k)


def test_modes_table_lists_every_mode(capsys):
    code, out, _ = run_cli(capsys, "modes", "geo_comsat", "--axis", "x")
    assert code == 0
    m = flexcraft.modal_model(flexcraft.examples.load("geo_comsat"), "x")
    assert "axis x" in out and "ω (rad/s)" in out
    assert f"{m.omega[0]:.6g}" in out and f"{m.omega[-1]:.6g}" in out


def test_examples_lists_the_bundled_files(capsys):
    code, out, _ = run_cli(capsys, "examples", "--json")
    assert code == 0
    names = [e["name"] for e in json.loads(out)["examples"]]
    assert names == flexcraft.examples.names()
    assert {"geo_comsat", "eo_smallsat"} <= set(names)


@pytest.mark.parametrize(
    "text, fragment",
    [
        ("[hub]\nmass = -1.0\ninertia = [[1,0,0],[0,1,0],[0,0,1]]\n", "hub.mass: must be > 0"),
        ("[hub]\nmas = 1.0\n", "did you mean 'mass'"),
        ("[hub\n", "invalid TOML"),
    ],
)
def test_bad_files_exit_2_with_one_line(capsys, tmp_path, text, fragment):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    assert fragment in one_line_error(capsys, "modes", str(path))


def test_missing_file_and_unknown_example(capsys):
    code, _, err = run_cli(capsys, "modes", "no/such/file.toml")
    assert code == 2 and "No such file" in err
    code, _, err = run_cli(capsys, "modes", "geo_comsatt")
    assert code == 2 and "did you mean 'geo_comsat'" in err


def test_usage_errors_exit_2():
    proc = subprocess.run([sys.executable, "-m", "flexcraft.cli", "modes", "geo_comsat", "--axis", "w"],
                          capture_output=True, text=True)
    assert proc.returncode == 2 and "invalid choice" in proc.stderr


def test_demo_writes_the_step_response_figure(capsys, tmp_path):
    code, out, _ = run_cli(capsys, "demo", "--out-dir", str(tmp_path), "--json")
    assert code == 0
    report = json.loads(out)
    figures = report["modal physical model"]["figures"]
    assert figures and all((tmp_path / p.split("/")[-1]).stat().st_size > 10_000 for p in figures)
    assert report["name"] == "geo_comsat"


def test_figures_are_written_atomically(tmp_path):
    from matplotlib.figure import Figure

    from flexcraft._cli.common import save_figure

    fig = Figure()
    fig.add_subplot().plot([0, 1], [0, 1])
    target = tmp_path / "out.png"
    save_figure(fig, target)
    assert target.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"

    class Interrupted(Figure):
        def savefig(self, fname, **kw):
            with open(fname, "wb") as fh:
                fh.write(b"partial")
            raise KeyboardInterrupt

    before = target.read_bytes()
    with pytest.raises(KeyboardInterrupt):
        save_figure(Interrupted(), target)
    assert target.read_bytes() == before  # the old figure survives
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.png"]  # no temporary left


@pytest.mark.parametrize("argv", [
    ["reduce", "geo_comsat"],
    ["tf", "geo_comsat"],
    ["simulate", "geo_comsat", "--t-end", "1"],
    ["slew", "geo_comsat", "--angle-deg", "1", "--torque", "1"],
])
def test_commands_on_one_axis_need_it_named(capsys, argv):
    with pytest.raises(SystemExit) as exit_:
        main(argv)
    assert exit_.value.code == 2
    assert "the following arguments are required: --axis" in capsys.readouterr().err


def test_commands_that_report_the_craft_default_to_all_three_axes(capsys):
    sweep = "solar_panel[0].drive_angle_deg|-solar_panel[1].drive_angle_deg=0:90:4"
    modes = json.loads(run_cli(capsys, "modes", "geo_comsat", "--json")[1])
    assert [a["axis"] for a in modes["axes"]] == ["x", "y", "z"]
    lfs = json.loads(run_cli(capsys, "classify", "geo_comsat", "--json")[1])
    assert [a["axis"] for a in lfs["axes"]] == ["x", "y", "z"]
    p = json.loads(run_cli(capsys, "portrait", "geo_comsat", "--sweep", sweep, "--json")[1])
    assert p["axis"] is None and np.shape(p["k"]) == (4, 13, 3)
    assert {m["axis"] for m in p["minima"]} <= {"x", "y", "z"}
    z = json.loads(run_cli(capsys, "portrait", "geo_comsat", "--sweep", sweep, "--axis", "z", "--json")[1])
    np.testing.assert_allclose(np.asarray(p["k"])[..., 2], z["k"], rtol=1e-12, atol=1e-20)
