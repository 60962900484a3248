"""Plausibility warnings: legal values far from any spacecraft name the likely unit slip."""

from __future__ import annotations

import tomllib
import warnings

import numpy as np
import pytest

import flexcraft
from flexcraft import PlausibilityWarning
from flexcraft.cli import main


def _scaled(d: dict, *, length: float = 1.0, inertia: float = 1.0) -> dict:
    """geo_comsat's file with every length times ``length`` and every inertia times ``inertia``."""
    lengths = {"root", "lengths", "attach", "length", "offset", "hinge", "arm"}

    def walk(table: dict) -> dict:
        out = {}
        for key, value in table.items():
            if key in lengths:
                value = (np.asarray(value, dtype=float) * length).tolist()
            elif key == "inertia":
                value = (np.asarray(value, dtype=float) * inertia).tolist()
            out[key] = value
        return out

    return {k: [walk(t) for t in v] if isinstance(v, list) else walk(v) for k, v in d.items()}


@pytest.fixture(scope="module")
def comsat():
    return tomllib.loads(flexcraft.examples.load("geo_comsat").to_toml())


def _messages(record) -> list[str]:
    return [str(w.message) for w in record if issubclass(w.category, PlausibilityWarning)]


def test_a_file_in_millimetres_warns_and_names_mm(comsat, tmp_path):
    path = tmp_path / "mm.toml"
    mm = flexcraft.Spacecraft.from_dict(comsat).to_dict()
    with pytest.warns(PlausibilityWarning, match=r"lengths in mm instead of m"):
        sc = flexcraft.Spacecraft.from_dict(_scaled(mm, length=1000.0, inertia=1e6))
    sc.save(path)
    with pytest.warns(PlausibilityWarning) as record:
        sc = flexcraft.load(path)
    assert any("spans 1.86e+04 m" in m for m in _messages(record))
    # Accepted all the same: the model is computed, and its first mode warns too.
    with pytest.warns(PlausibilityWarning, match=r"first flexure mode is .* Hz, far below .* mm instead of m") as rec:
        m = flexcraft.modal_model(sc, "z")
    assert m.omega[0] / (2 * np.pi) < 1e-3
    assert len(_messages(rec)) == 1
    with warnings.catch_warnings():
        warnings.simplefilter("error", PlausibilityWarning)
        flexcraft.modal_model(sc, "x")  # once per craft, not per model


def test_inertia_in_kg_mm2_warns_and_names_it(comsat):
    d = flexcraft.Spacecraft.from_dict(comsat).to_dict()
    d["hub"]["inertia"] = (np.asarray(d["hub"]["inertia"]) * 1e6).tolist()
    with pytest.warns(PlausibilityWarning, match=r"hub.inertia: .* kg·mm² instead of kg·m²") as record:
        flexcraft.Spacecraft.from_dict(d)
    assert len(_messages(record)) == 1  # only the hub: the lengths are right


def test_lengths_in_mm_with_inertia_in_kg_m2_name_mm_twice(comsat):
    d = flexcraft.Spacecraft.from_dict(comsat).to_dict()
    with pytest.warns(PlausibilityWarning) as record:
        flexcraft.Spacecraft.from_dict(_scaled(d, length=1000.0))
    found = _messages(record)
    assert any("lengths in mm instead of m" in m for m in found)
    assert any("hub.inertia is only" in m and "lengths in mm" in m for m in found)


def test_masses_in_grams_warn():
    with pytest.warns(PlausibilityWarning, match=r"masses in g instead of kg"):
        flexcraft.loads("[hub]\nmass = 2.5e6\ninertia = [[3.2e6, 0, 0], [0, 2.8e6, 0], [0, 0, 3.6e6]]")


def test_the_bundled_examples_and_their_sweeps_do_not_warn():
    with warnings.catch_warnings():
        warnings.simplefilter("error", PlausibilityWarning)
        for name in flexcraft.examples.names():
            sc = flexcraft.examples.load(name)
            for axis in ("x", "y", "z", None):
                flexcraft.modal_model(sc, axis)


def test_copies_made_for_a_sweep_do_not_repeat_the_warning(comsat):
    d = flexcraft.Spacecraft.from_dict(comsat).to_dict()
    with pytest.warns(PlausibilityWarning):
        sc = flexcraft.Spacecraft.from_dict(_scaled(d, length=1000.0, inertia=1e6))
    with warnings.catch_warnings():
        warnings.simplefilter("error", PlausibilityWarning)
        sc.with_values({"hub.mass": 2600.0})


def test_the_cli_prints_each_warning_as_one_line_and_still_answers(comsat, tmp_path, capsys):
    path = tmp_path / "mm.toml"
    d = flexcraft.Spacecraft.from_dict(comsat).to_dict()
    with pytest.warns(PlausibilityWarning):
        flexcraft.Spacecraft.from_dict(_scaled(d, length=1000.0, inertia=1e6)).save(path)
    assert main(["modes", str(path), "--axis", "z", "--json"]) == 0
    out, err = capsys.readouterr()
    assert out.startswith("{")
    warned = err.splitlines()
    assert warned and all(line.startswith("flexcraft modes: warning: geo_comsat: ") for line in warned)
    assert any("lengths in mm instead of m" in line for line in warned)
