"""The f06 route: modal tables from a fixed-base run's printed MEFFMASS output.

The f06 files are written (``nastran_f06.py``) from the outboard model's own
matrices, in Nastran's layouts, to seven printed digits.
"""

import warnings

import numpy as np
import pytest
import scipy.linalg

import flexcraft
from flexcraft.errors import ModelError, ModelWarning

pyyeti = pytest.importorskip("pyyeti")

from flexcraft._nastran_files import load_nas2cam  # noqa: E402
from nastran_f06 import write_f06  # noqa: E402
from outboard import CENTER, RUN  # noqa: E402


@pytest.fixture(scope="module")
def cb():
    return load_nas2cam(RUN, superelement=101, reference=CENTER)


def fixed_base(cb):
    freqs = np.sqrt(np.diag(cb.stiffness_matrix)[6:]) / (2 * np.pi)
    return freqs, cb.mass_matrix[:6, 6:], cb.mass_matrix[:6, :6]


def quiet(fn, *args, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ModelWarning)
        return fn(*args, **kw)


def test_the_f06_tables_give_the_matrices_table_to_printed_precision(cb, tmp_path):
    write_f06(tmp_path / "outboard.f06", *fixed_base(cb))
    with pytest.warns(ModelWarning, match="near-repeated modes .* 1–2, 3–4"):
        f06 = flexcraft.read_meffmass(tmp_path / "outboard.f06", units="mm-kg-s")
    ref = cb.table("mm-kg-s")
    np.testing.assert_allclose(f06["frequencies_hz"], ref["frequencies_hz"], rtol=1e-6)
    gamma, gamma_ref = np.array(f06["participation"]), np.array(ref["participation"])
    # Seven digits of each factor: 5e-7 of the row's largest.
    assert np.all(np.abs(gamma - gamma_ref) <= 6e-7 * np.abs(gamma_ref).max(axis=1, keepdims=True))
    assert f06["mass"] == pytest.approx(ref["mass"], rel=1e-6)
    np.testing.assert_allclose(f06["center_of_mass"], ref["center_of_mass"], atol=1e-6 * 0.43)
    np.testing.assert_allclose(f06["inertia"], ref["inertia"], atol=1e-6 * 0.37)


def test_the_reference_point_is_checked_when_stated(cb, tmp_path):
    write_f06(tmp_path / "o.f06", *fixed_base(cb))  # the weight generator about point 0
    assert quiet(flexcraft.read_meffmass, tmp_path / "o.f06", units="mm-kg-s", grid=0)["mass"] > 1.5
    with pytest.raises(ModelError, match=r"grid: the weight generator's reference point is 0, not 27.*GRDPNT,27"):
        quiet(flexcraft.read_meffmass, tmp_path / "o.f06", units="mm-kg-s", grid=27)


def test_one_block_of_six_columns_reads_as_two_blocks(cb, tmp_path):
    write_f06(tmp_path / "blocks.f06", *fixed_base(cb))
    write_f06(tmp_path / "one.f06", *fixed_base(cb), partfac="one")
    blocks = quiet(flexcraft.read_meffmass, tmp_path / "blocks.f06", units="mm-kg-s")
    one = quiet(flexcraft.read_meffmass, tmp_path / "one.f06", units="mm-kg-s")
    assert one == blocks


def test_wtmass_scales_the_weight_generator_not_the_modes(cb, tmp_path):
    freqs, gamma, rigid = fixed_base(cb)
    write_f06(tmp_path / "weight.f06", freqs, gamma, rigid / 0.00259)
    t = quiet(flexcraft.read_meffmass, tmp_path / "weight.f06", units="mm-kg-s", wtmass=0.00259)
    assert t["mass"] == pytest.approx(cb.table("mm-kg-s")["mass"], rel=1e-6)
    # WTMASS applied twice leaves the rigid mass 386 times too small: the modes
    # then claim more mass than the appendage has.
    t = quiet(flexcraft.read_meffmass, tmp_path / "weight.f06", units="mm-kg-s", wtmass=0.00259**2)
    with pytest.raises(ModelError, match="effective mass exceeds the appendage's rigid mass"):
        flexcraft.effective_mass(t)


def test_a_free_free_table_is_refused(cb, tmp_path):
    """The appendage's free-free modes: six rigid-body modes, elastic ones without participation."""
    m, k = cb.mass_matrix, cb.stiffness_matrix.copy()
    k[:6, :6] = 0.0
    lam, phi = scipy.linalg.eigh(k, m)
    gamma = (phi.T @ m[:, :6]).T  # Φᵀ M D about the reference point
    lam[:6] = [-2.1e-9, 3.0e-10, 1.2e-8, 4.4e-9, -7.0e-10, 2.5e-9]  # as printed by a free-free run
    write_f06(tmp_path / "free.f06", np.sqrt(np.abs(lam)) / (2 * np.pi), gamma, m[:6, :6], eigenvalues=lam)
    with pytest.raises(ModelError, match="rigid-body mode.*free-free table.*fixed-base"):
        flexcraft.read_meffmass(tmp_path / "free.f06", units="mm-kg-s")


def test_effective_masses_without_participation_factors_are_refused(cb, tmp_path):
    write_f06(tmp_path / "meff.f06", *fixed_base(cb), partfac=None)
    with pytest.raises(ModelError, match=r"no MODAL PARTICIPATION FACTORS table: request MEFFMASS\(PARTFAC\).*signs"):
        flexcraft.read_meffmass(tmp_path / "meff.f06", units="mm-kg-s")


def test_tables_of_two_runs_are_told_apart(cb, tmp_path):
    write_f06(tmp_path / "a.f06", *fixed_base(cb))
    text = (tmp_path / "a.f06").read_text()
    shifted = text.replace("1.650001E+00        1.000000E+00", "1.660001E+00        1.000000E+00", 1)
    (tmp_path / "b.f06").write_text(shifted)
    with pytest.raises(ModelError, match="mode 1 is at 1.65 Hz in the participation factors but 1.66 Hz"):
        flexcraft.read_meffmass(tmp_path / "b.f06", units="mm-kg-s")
    renorm = text.replace("1.650001E+00        1.000000E+00", "1.650001E+00        2.000000E+00", 1)
    (tmp_path / "c.f06").write_text(renorm)
    with pytest.raises(ModelError, match="generalized mass is 2, not 1"):
        flexcraft.read_meffmass(tmp_path / "c.f06", units="mm-kg-s")
    (tmp_path / "d.f06").write_text(text + text)
    with pytest.raises(ModelError, match="appears twice"):
        flexcraft.read_meffmass(tmp_path / "d.f06", units="mm-kg-s")
