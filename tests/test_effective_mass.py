"""The modal effective mass report, and the checks of hand-written tables."""

import json
import warnings

import numpy as np
import pytest

import flexcraft
from flexcraft.cli import main
from flexcraft.errors import ModelError, ModelWarning

import outboard

# A point mass m on a massless cantilever of length l along x, bending in y:
# one mode, Γ = (0, √m, 0, 0, 0, l√m) about the root; all of Ty in the mode.
M, L = 3.0, 2.0
POINT = {"mass": M, "center_of_mass": [L, 0, 0], "inertia": np.zeros((3, 3)).tolist(),
         "frequencies_hz": [0.8], "participation": [[0], [np.sqrt(M)], [0], [0], [0], [L * np.sqrt(M)]]}


def test_a_point_mass_on_a_cantilever_puts_all_its_mass_in_the_mode():
    em = flexcraft.effective_mass(POINT, name="tip")
    assert em.percent[0].tolist() == pytest.approx([0, 100, 0, 0, 0, 100])
    assert em.effective_mass[0, 5] == pytest.approx(M * L**2)  # kg·m² about the root
    # Alone in space the mass has nothing to vibrate against: no finite free-free mode.
    assert em.free_free_hz.tolist() == [np.inf]


def test_two_equal_masses_on_an_axial_spring_vibrate_free_free_at_root_two_times_fixed():
    """Mass m at the root, m at x = l on an axial spring: fixed, the tip mass carries half
    the Tx mass; free, the two vibrate about their centre at √2 times the fixed frequency."""
    t = {"mass": 2 * M, "center_of_mass": [L / 2, 0, 0], "inertia": np.diag([0, M * L**2 / 2, M * L**2 / 2]).tolist(),
         "frequencies_hz": [0.8], "participation": [[np.sqrt(M)], [0], [0], [0], [0], [0]]}
    em = flexcraft.effective_mass(t)
    assert em.percent[0].tolist() == pytest.approx([50, 0, 0, 0, 0, 0])
    assert em.free_free_hz[0] == pytest.approx(0.8 * np.sqrt(2), rel=1e-12)


def test_rotation_rows_in_the_wrong_unit_are_refused():
    """Rx..Rz in kg^½·mm read as kg^½·m: the modes claim a million times the inertia."""
    t = dict(POINT, mass=M * 1.25, inertia=np.diag([0, 0.1, 0.1]).tolist())
    flexcraft.effective_mass(t)  # the right unit passes
    wrong = dict(t, participation=[[0], [np.sqrt(M)], [0], [0], [0], [1e3 * L * np.sqrt(M)]])
    with pytest.raises(ModelError, match=r"tip.participation: the modes' effective mass exceeds .*mostly along Rz"):
        flexcraft.effective_mass(wrong, name="tip")


def test_a_flipped_sign_of_a_cross_axis_factor_is_refused():
    """Ty and Rz of the mode move together (Ty + l θz): flipping one sign alone claims a
    coupling of the wrong sign that no rigid mass holds."""
    # Rigid mass 1.25 m at 0.8 l: the mode's Ty–Rz coupling m l is the rigid one, the
    # residual diag(m/4, 0.1 kg·m²) on (Ty, Rz).
    t = dict(POINT, mass=M * 1.25, center_of_mass=[L * 0.8, 0, 0],
             inertia=np.diag([0.1, 0.2 * M * L**2, 0.2 * M * L**2 + 0.1]).tolist())
    flexcraft.effective_mass(t)
    flipped = dict(t, participation=[[0], [np.sqrt(M)], [0], [0], [0], [-L * np.sqrt(M)]])
    with pytest.raises(ModelError, match="effective mass exceeds the appendage's rigid mass"):
        flexcraft.effective_mass(flipped)


def test_implausible_units_are_reported_and_missing_keys_named():
    em = flexcraft.effective_mass(dict(POINT, center_of_mass=[2000.0, 0, 0],
                                       participation=[[0], [np.sqrt(M)], [0], [0], [0], [2000 * np.sqrt(M)]]))
    assert em.density == pytest.approx(M / 2000.0**3)
    assert "implausible units" in str(em)
    with pytest.raises(ModelError, match="missing participation"):
        flexcraft.effective_mass({k: v for k, v in POINT.items() if k != "participation"})


def test_near_repeated_modes_are_flagged_in_the_report():
    t = dict(POINT, mass=2 * M, center_of_mass=[0, 0, 0], frequencies_hz=[0.8, 0.8004, 3.0],
             participation=[[0, 0, 0], [1.0, 0.5, 0.2], [0, 0, 0], [0, 0, 0], [0, 0, 0], [0.0, 0.0, 0.0]])
    em = flexcraft.effective_mass(t)
    assert em.near_repeated == ((1, 2),)
    assert "≈ 1–2" in str(em)


needs_pyyeti = pytest.mark.skipif(outboard.pyyeti is None, reason="reading Nastran output needs pyyeti")


@needs_pyyeti
def test_the_cli_prints_the_table_as_text_html_and_json(tmp_path, capsys):
    (tmp_path / "craft.toml").write_text(outboard.CRAFT)
    assert main(["effective-mass", str(tmp_path / "craft.toml"), "--html", str(tmp_path / "t.html")]) == 0
    out, err = capsys.readouterr()
    assert "effective-mass: warning: outboard (nas2cam.op2, superelement 101): near-repeated modes" in err
    assert "   19  110.852   0.00  84.32   0.45   0.00   0.32  45.85" in out
    assert "total           22.32  90.76  90.60  96.20  96.20  97.96" in out
    page = (tmp_path / "t.html").read_text()
    assert "<td style=\"text-align:left\">84.32</td>" in page and page.count("<table>") == 2
    assert main(["effective-mass", str(tmp_path / "craft.toml"), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    (app,) = data["appendages"]
    assert round(app["total_percent"]["Rz"], 2) == 97.96
    assert app["near_repeated"][0] == [1, 2]
    assert len(app["free_free_hz"]) == 22 and round(app["free_free_hz"][0], 6) == 1.761982


@needs_pyyeti
def test_flexcraft_modes_of_a_craft_built_from_nastran_output(tmp_path, capsys):
    (tmp_path / "craft.toml").write_text(outboard.CRAFT)
    assert main(["modes", str(tmp_path / "craft.toml"), "--axis", "z", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ModelWarning)
        model = flexcraft.modal_model(flexcraft.load(tmp_path / "craft.toml"), axis="z")
    assert len(data["omega"]) == 22
    np.testing.assert_allclose(data["omega"], model.omega, rtol=1e-15)
    np.testing.assert_allclose(data["k"], model.k, rtol=1e-15)
    assert max(data["k"]) > 0.05  # the outboard's yaw modes matter to a 1.2 kg·m² hub
    (tmp_path / "plain.toml").write_text("[hub]\nmass = 1.0\ninertia = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n")
    assert main(["effective-mass", str(tmp_path / "plain.toml")]) == 2
    assert "has no [[modal_appendage]]" in capsys.readouterr().err


def test_without_pyyeti_the_readers_say_how_to_get_it(monkeypatch, tmp_path):
    import sys

    monkeypatch.setitem(sys.modules, "pyyeti.nastran", None)  # import fails as if not installed
    (tmp_path / "x.op2").write_bytes(b"")
    (tmp_path / "x.op4").write_bytes(b"")
    (tmp_path / "x.f06").write_text("")
    with pytest.raises(ModelError, match=r"needs pyyeti: pip install 'flexcraft\[nastran\]'"):
        flexcraft.read_craig_bampton(tmp_path / "x.op2", reference=[0, 0, 0])
    with pytest.raises(ModelError, match=r"needs pyyeti: pip install 'flexcraft\[nastran\]'"):
        flexcraft.read_meffmass(tmp_path / "x.f06")
