"""``flexcraft classify`` and ``flexcraft reduce``: JSON against the Python API,
tables, figures, one-line errors; the demo's LFS section."""

from __future__ import annotations

import json

import numpy as np
import pytest

import flexcraft
from cli_run import one_line_error, run_cli
from flexcraft import classify, classify_spacecraft, reduce
from flexcraft._cli.classify import lfs_section
from flexcraft.cli import main
from test_lfs import second_dominant

PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture
def craft(tmp_path):
    path = tmp_path / "second_dominant.toml"
    second_dominant().save(path)
    return str(path)


def test_classify_json_of_one_axis_matches_the_api(capsys, craft):
    code, out, err = run_cli(capsys, "classify", craft, "--axis", "z", "--reference-time", "0.5", "--json")
    assert code == 0 and err == ""
    doc = json.loads(out)
    c = classify(flexcraft.modal_model(second_dominant(), "z"), reference_time=0.5)
    assert doc["is_lfs"] is True and doc["dominant"] == 1 and doc["axis"] == "z"
    assert doc["reference_time"] == 0.5 and doc["name"] == "second_dominant"
    for key in ("omega", "k", "alpha_c", "k_margin", "frequency_margin"):
        np.testing.assert_allclose(doc[key], getattr(c, key), rtol=1e-15)
    for key in ("significant", "k_condition", "frequency_condition"):
        assert doc[key] == getattr(c, key).tolist()


def test_classify_json_of_all_axes(capsys, craft):
    code, out, _ = run_cli(capsys, "classify", craft, "--json")
    doc = json.loads(out)
    assert code == 0 and doc["is_lfs"] is True and doc["lfs_axes"] == ["z"]
    assert [a["axis"] for a in doc["axes"]] == ["x", "y", "z"]
    assert doc["axes"][0]["dominant"] is None  # nothing swings about x


def test_classify_table_and_chart(capsys, craft, tmp_path):
    chart = tmp_path / "chart.png"
    code, out, _ = run_cli(capsys, "classify", craft, "--plot", str(chart))
    assert code == 0
    assert out.startswith("second_dominant: a Large Flexible Spacecraft")
    assert "axis z: LFS, 2 modes, dominant mode 2" in out and "axis x: not LFS" in out
    assert chart.read_bytes()[:8] == PNG


def test_classify_bundled_example_by_name(capsys):
    code, out, _ = run_cli(capsys, "classify", "eo_smallsat", "--json")
    assert code == 0 and json.loads(out)["is_lfs"] is False
    assert classify_spacecraft(flexcraft.examples.load("eo_smallsat")).is_lfs is False


def test_reduce_json_matches_the_api(capsys, craft):
    code, out, err = run_cli(capsys, "reduce", craft, "--axis", "z", "--json", "--force", "0.2")
    assert code == 0 and err == ""
    doc = json.loads(out)
    r = reduce(flexcraft.modal_model(second_dominant(), "z"), f=0.2)
    assert doc["kept"] == [1] and doc["dropped"] == [0] and doc["dominant"] == 1
    assert doc["method"] == "excitability" and doc["f"] == 0.2
    for key in ("static_error", "worst_error", "worst_time", "error_bound", "chi", "chi_reduced", "horizon"):
        assert doc[key] == pytest.approx(getattr(r, key), rel=1e-15), key


def test_reduce_frequency_keep_and_figure(capsys, craft, tmp_path):
    code, out, _ = run_cli(capsys, "reduce", craft, "--axis", "z", "--method", "frequency", "--json")
    assert code == 0 and json.loads(out)["kept"] == [0]
    code, out, _ = run_cli(capsys, "reduce", craft, "--axis", "z", "--keep", "1", "--horizon", "5", "--json")
    doc = json.loads(out)
    assert doc["kept"] == [0, 1] and doc["forced"] == [0] and doc["dropped"] == [] and doc["worst_error"] == 0.0
    figure = tmp_path / "reduce.png"
    code, out, _ = run_cli(capsys, "reduce", craft, "--axis", "z", "--plot", str(figure))
    assert code == 0 and "keeps 1 of 2 modes (dominant: mode 2)" in out and "worst step-response error" in out
    assert figure.read_bytes()[:8] == PNG


@pytest.mark.parametrize(
    "argv, fragment",
    [
        (["reduce", "{craft}", "--axis", "z", "--keep", "3"], "--keep[0]: must be a mode number in 1..2"),
        (["reduce", "{craft}", "--axis", "z", "--threshold", "-1"], "threshold: must be >= 0"),
        (["reduce", "{craft}", "--axis", "z", "--modes", "1"], "n_modes: applies to method='frequency'"),
        (["reduce", "{craft}", "--axis", "z", "--horizon", "0"], "horizon: must be a finite time > 0"),
        (["classify", "{craft}", "--reference-time", "-2"], "reference_time: must be a finite time > 0"),
        (["reduce", "{craft}", "--axis", "x"], "model: has no flexure modes"),
    ],
)
def test_bad_input_exits_2_with_one_line(capsys, craft, argv, fragment):
    if argv[-1] == "x":
        # An axis about which nothing is excited still has modes; a hub alone has none.
        hub_only = craft.replace("second_dominant.toml", "hub.toml")
        flexcraft.loads("[hub]\nmass = 10.0\ninertia = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n").save(hub_only)
        argv = [a.replace("{craft}", hub_only) for a in argv]
    assert fragment in one_line_error(capsys, *[a.replace("{craft}", craft) for a in argv])


def test_reduce_requires_an_axis(capsys, craft):
    with pytest.raises(SystemExit) as exc:
        main(["reduce", craft])
    assert exc.value.code == 2
    assert "--axis" in capsys.readouterr().err


def test_demo_section_classifies_reduces_and_writes_figures(tmp_path):
    said = []
    report = lfs_section(second_dominant(), str(tmp_path), said.append)
    assert report["is_lfs"] is True and report["lfs_axes"] == ["z"]
    red = report["reduction"]
    assert red["axis"] == "z"
    assert red["excitability"]["kept"].tolist() == [1] and red["frequency"]["kept"].tolist() == [0]
    assert red["frequency"]["worst_error"] > 20 * red["excitability"]["worst_error"]
    names = sorted(p.split("/")[-1] for p in report["figures"])
    assert names == sorted([
        "classification_x.png", "classification_y.png", "classification_z.png", "rigid_vs_flexible_z.png",
        "mode_ranking_z_excitability.png", "reduction_z_excitability.png",
        "mode_ranking_z_frequency.png", "reduction_z_frequency.png",
    ])
    assert all((tmp_path / n).read_bytes()[:8] == PNG for n in names)
    assert any("frequency reduction: keeps modes [1]" in s for s in said)


def test_demo_includes_the_lfs_section(capsys, tmp_path):
    code, out, _ = run_cli(capsys, "demo", "--out-dir", str(tmp_path), "--json")
    assert code == 0
    section = json.loads(out)["LFS definition and model reduction"]
    assert section["lfs_axes"] == ["z"]  # geo_comsat: an LFS about yaw
    assert section["reduction"]["axis"] == "z"
