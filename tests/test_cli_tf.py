"""``flexcraft tf`` and ``flexcraft modes --from-tf``."""

from __future__ import annotations

import json

import numpy as np
import pytest

import flexcraft as fc
from cli_run import one_line_error
from flexcraft.cli import main


def run_json(capsys, argv):
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


def test_tf_json_matches_the_api_and_round_trips_through_modes(capsys, tmp_path):
    out = run_json(capsys, ["tf", "eo_smallsat", "--axis", "y", "--json"])
    m = fc.modal_model(fc.examples.load("eo_smallsat"), "y")
    tf = fc.transfer_function(m)
    np.testing.assert_allclose(out["num"], tf.num, rtol=1e-15)
    np.testing.assert_allclose(out["den"], tf.den, rtol=1e-15)
    assert out["axis"] == "y" and out["input"] == "acceleration" and out["c"][0] == 1.0
    path = tmp_path / "w.json"
    path.write_text(json.dumps(out))
    modes = run_json(capsys, ["modes", "--from-tf", str(path), "--json"])
    np.testing.assert_allclose(modes["omega"], m.omega, rtol=1e-10)
    np.testing.assert_allclose(modes["k"], m.k, rtol=1e-9, atol=1e-12)
    assert modes["method"] == "partial_fraction" and len(modes["k_error"]) == m.n_modes
    assert modes["inertia"] == pytest.approx(m.inertia)


def test_tf_text_shows_the_polynomials(capsys):
    assert main(["tf", "eo_smallsat", "--axis", "x", "--input", "torque"]) == 0
    text = capsys.readouterr().out
    assert "C(s) = 1 s²^3" in text and "D(s) =" in text and "α/Γ" in text


def test_modes_from_tf_text_reports_merged_roots(capsys, tmp_path):
    # Two modes at ω = 1 (k 0.2 + 0.3) and one at ω = 2 (k 0.1), built by hand.
    c = np.polymul(np.polymul([1, 1], [1, 1]), [1, 4])  # in s²
    d = c + np.r_[0.2 * np.polymul([1, 1], [1, 4]) + 0.3 * np.polymul([1, 1], [1, 4]) + 0.1 * np.polymul([1, 1], [1, 1]), 0]
    even = lambda p: np.ravel(np.column_stack([p, np.zeros_like(p)]))[:-1]
    path = tmp_path / "w.json"
    path.write_text(json.dumps({"num": even(d).tolist(), "den": np.r_[even(c), 0, 0].tolist()}))
    assert main(["modes", "--from-tf", str(path)]) == 0
    text = capsys.readouterr().out
    assert "merged: modes 1..2" in text and "0.5" in text


@pytest.mark.parametrize(
    ("content", "needle"),
    [
        ("not json", "not valid JSON"),
        ('{"num": [1]}', "den"),
        ('{"num": [1, 0, 4], "den": [1, 0, 5, 0, 4]}', "double integrator"),
        ('{"num": [1, 0, 4], "den": [1, 0.3, 4, 0, 0]}', "odd power"),
        ('{"num": [1], "den": [1, 0, 0], "bogus": 1}', "unknown key"),
    ],
)
def test_bad_tf_files_exit_2_with_one_line(capsys, tmp_path, content, needle):
    path = tmp_path / "w.json"
    path.write_text(content)
    assert needle in one_line_error(capsys, "modes", "--from-tf", str(path))


def test_modes_without_file_or_from_tf_is_an_error(capsys):
    assert main(["modes"]) == 2
    assert "--from-tf" in capsys.readouterr().err
