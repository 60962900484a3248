"""Craig–Bampton models from Nastran output: pyyeti's outboard model (superelement 101).

The reference numbers are pyyeti's own: ``cbcheck`` listings of the model with
its boundary rigidized to the centre of the four boundary grids, and NX
Nastran's f06 of the run that made it.
"""

import os
import re
import warnings

import numpy as np
import pytest

import flexcraft
from flexcraft.errors import ModelError, ModelWarning

pyyeti = pytest.importorskip("pyyeti")
from pyyeti.nastran import bulk, op2  # noqa: E402

from flexcraft._nastran_files import load_nas2cam  # noqa: E402
from outboard import CENTER, CRAFT, DATA, RUN  # noqa: E402


def read(**kw):
    options = {"superelement": 101, "reference": CENTER, "units": "mm-kg-s", **kw}
    with pytest.warns(ModelWarning, match="near-repeated modes"):
        return flexcraft.read_craig_bampton(RUN, **options)


@pytest.fixture(scope="module")
def outboard():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ModelWarning)
        return flexcraft.read_craig_bampton(RUN, superelement=101, reference=CENTER, units="mm-kg-s")


def listing():
    with open(os.path.join(DATA, "yeti_outputs", "cbcheck_yeti_101_single.out")) as f:
        return f.read()


def test_the_cbcheck_listing_is_reproduced_to_its_printed_digits(outboard):
    text = listing()
    em = flexcraft.effective_mass(outboard, name="outboard")
    fixed = re.findall(r"^ +(\d+) +(\d+\.\d{3})((?: +\d+\.\d{2}){6})$", text, re.M)
    assert len(fixed) == 22
    for i, (mode, freq, pct) in enumerate(fixed):
        assert int(mode) == i + 1
        assert f"{em.frequencies_hz[i]:.3f}" == freq
        assert [f"{p:.2f}" for p in em.percent[i]] == pct.split()
    total = re.search(r"Total Effective Mass:((?: +\d+\.\d{2}){6})", text).group(1).split()
    assert [f"{p:.2f}" for p in em.total_percent] == total
    free = re.search(r"FREE-FREE MODES:.*?-+\n(.*?)\n\n", text, re.S).group(1).split("\n")
    listed = [line.split()[1] for line in free][6:]  # the first six are the rigid-body modes
    assert [f"{f:.6f}" for f in em.free_free_hz] == listed
    # Mass, centre of mass and inertia about it, in mm and kg as printed.
    assert f"{outboard['mass']:.4f}" == "1.5345"
    assert f"{outboard['center_of_mass'][0] * 1e3:.6f}" == "-430.498389"
    assert [f"{outboard['inertia'][i][i] * 1e6:.4f}" for i in range(3)] == ["355474.1081", "34429.6388", "365598.8195"]


def test_the_frequencies_are_nastrans_own(outboard):
    """NX Nastran's f06 of the outboard run prints the same 22 cantilevered modes."""
    nx = bulk.rdeigen(os.path.join(DATA, "outboard.out"), use_pandas=False)[101]
    np.testing.assert_allclose(outboard["frequencies_hz"], nx[:, 4], rtol=1e-6)


def test_the_table_is_what_read_modes_returns_and_the_file_keys_read_it(outboard, tmp_path):
    assert sorted(outboard) == sorted(["mass", "center_of_mass", "inertia", "frequencies_hz", "participation"])
    (tmp_path / "craft.toml").write_text(CRAFT)
    with pytest.warns(ModelWarning, match=r"outboard \(nas2cam.op2, superelement 101\): near-repeated"):
        sc = flexcraft.load(tmp_path / "craft.toml")
    (app,) = sc.modal_appendages
    np.testing.assert_array_equal(app.participation, outboard["participation"])
    assert app.mass == outboard["mass"]


def test_units_convert_rotation_rows_by_the_length_unit(outboard):
    """mm → m: translation rows unchanged (kg^½), rotation rows × 1e-3 (kg^½·mm → kg^½·m)."""
    cb = load_nas2cam(RUN, superelement=101, reference=CENTER)
    gamma = cb.mass_matrix[:6, 6:]
    np.testing.assert_array_equal(np.array(outboard["participation"])[:3], gamma[:3])
    np.testing.assert_allclose(np.array(outboard["participation"])[3:], gamma[3:] * 1e-3, rtol=1e-15)
    tonne = read(units="mm-t-s")
    assert tonne["mass"] == pytest.approx(1e3 * outboard["mass"], rel=1e-14)


def test_a_grid_id_names_the_reference_point():
    by_grid, by_point = read(reference=3), read(reference=[600.0, 0.0, 300.0])  # grid 3's basic location
    assert by_grid == by_point
    assert read(reference=45) == read(reference=[150.0, -930.0, 150.0])  # an interior grid
    with pytest.raises(ModelError, match=r"reference: no grid 4 in the model's USET table \(grids \[1, 2, 3"):
        flexcraft.read_craig_bampton(RUN, superelement=101, reference=4)


def test_the_reference_point_moves_the_centre_of_mass_not_the_modes(outboard):
    moved = read(reference=[600.0, 0.0, 0.0])
    np.testing.assert_allclose(np.array(moved["center_of_mass"]) - outboard["center_of_mass"], [0, 0.15, 0.15],
                               atol=1e-12)
    np.testing.assert_allclose(moved["inertia"], outboard["inertia"], rtol=1e-9, atol=1e-10)  # of 0.37 kg·m²
    np.testing.assert_array_equal(moved["frequencies_hz"], outboard["frequencies_hz"])
    # Translational participation does not depend on the point, rotational does.
    np.testing.assert_allclose(np.array(moved["participation"])[:3], np.array(outboard["participation"])[:3],
                               rtol=1e-12, atol=1e-15)


# Each check fails on a deliberately broken input.

def patched(monkeypatch, edit):
    """rdnas2cam returning the outboard run edited by ``edit(nas)``."""
    original = op2.rdnas2cam

    def rd(*args, **kw):
        nas = original(*args, **kw)
        edit(nas)
        return nas

    monkeypatch.setattr(op2, "rdnas2cam", rd)


def edit_matrix(key, change):
    """An edit of the run: ``change`` applied to a copy of superelement 101's ``key`` matrix."""
    def edit(nas):
        a = nas[key][101].copy()
        change(a)
        nas[key][101] = a
    return edit


def grid_11_in_basic(nas):
    """Grid 11 read as if its output frame (CID 10) were basic."""
    uset = nas["uset"][101].copy()
    rows = uset.index.get_level_values(0) == 11
    block = uset.loc[rows, ["x", "y", "z"]].to_numpy().copy()
    block[1:] = [[0, 1, 0], [0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]
    uset.loc[rows, ["x", "y", "z"]] = block
    nas["uset"][101] = uset


def ground(k):
    k[1, 1] += 10.0  # a 10 N/mm spring from grid 3 (y) to ground


def unnormalise(m):
    m[24:, 24:] *= 1.01


def couple(k):
    k[2, 30] = k[30, 2] = 5.0  # grid 3 (z) to mode 7


def lump(m):
    m[0, 0] += 0.01  # 10 g on grid 3, x only


@pytest.mark.parametrize("edit, message", [
    (edit_matrix("kaa", ground), "rigid motion of the boundary strains the model.*grounded"),
    (grid_11_in_basic, "rigid motion of the boundary strains the model.*coordinate systems"),
    (edit_matrix("maa", unnormalise), "M_qq is not the identity"),
    (edit_matrix("kaa", couple), "K_bq is not zero: rigid motion Tz of the boundary loads mode 7"),
    (edit_matrix("maa", lump), "not a rigid body's: its translational masses"),
], ids=["grounded", "coordinate system ignored", "not mass-normalised", "K_bq", "no rigid body"])
def test_each_check_fails_on_a_broken_model(monkeypatch, edit, message):
    patched(monkeypatch, edit)
    with pytest.raises(ModelError, match=message):
        flexcraft.read_craig_bampton(RUN, superelement=101, reference=CENTER, units="mm-kg-s")


def test_a_wrong_unit_system_gets_a_plausibility_warning():
    with warnings.catch_warnings(record=True) as right:
        warnings.simplefilter("always")
        flexcraft.read_craig_bampton(RUN, superelement=101, reference=CENTER, units="mm-kg-s")
    assert not [w for w in right if "implausible" in str(w.message)]
    with pytest.warns(ModelWarning) as wrong:
        flexcraft.read_craig_bampton(RUN, superelement=101, reference=CENTER)  # mm read as m
    pattern = r"a 1.534 kg appendage 488.1 m in size .* implausible density 1.3\d*e-08 kg/m³"
    assert [w for w in wrong if re.search(pattern, str(w.message))]
    with pytest.raises(ModelError, match="unknown unit system 'mm-kg'"):
        flexcraft.read_craig_bampton(RUN, superelement=101, reference=CENTER, units="mm-kg")


def test_bad_arguments_name_what_to_fix(tmp_path):
    with pytest.raises(ModelError, match=r"superelement: no superelement 7 in this run \(it holds \[101, 102\]\)"):
        flexcraft.read_craig_bampton(RUN, superelement=7, reference=CENTER)
    with pytest.raises(ModelError, match="holds superelements \\[101, 102\\]: name one"):
        flexcraft.read_craig_bampton(RUN, reference=CENTER)
    with pytest.raises(FileNotFoundError, match="op4"):
        (tmp_path / "x.op2").write_bytes(b"")
        flexcraft.read_craig_bampton(tmp_path / "x.op2", reference=CENTER)


def test_the_extseout_export_of_the_same_model_has_the_same_modes(outboard):
    """pyyeti's EXTSEOUT run of the outboard (.asm, .pch, .op4) against its nas2cam run.

    The modes are the same; the rigid mass is larger by what the nas2cam run's
    partition gave the residual (the elements joining only boundary grids).
    """
    asm = os.path.join(DATA, os.pardir, "nas2cam_extseout", "outboard.asm")
    with pytest.warns(ModelWarning, match=r"outboard.asm: near-repeated"):
        ext = flexcraft.read_craig_bampton(asm, reference=CENTER, units="mm-kg-s")
    np.testing.assert_allclose(ext["frequencies_hz"], outboard["frequencies_hz"], rtol=1e-12)
    np.testing.assert_allclose(np.abs(ext["participation"]), np.abs(outboard["participation"]), rtol=1e-9,
                               atol=1e-12 * np.abs(outboard["participation"]).max())
    assert ext["mass"] == pytest.approx(1.5904, abs=1e-4) and outboard["mass"] == pytest.approx(1.5345, abs=1e-4)
    with pytest.raises(ModelError, match="an EXTSEOUT export holds one superelement"):
        flexcraft.read_craig_bampton(asm, reference=CENTER, superelement=101)
