"""The [[beam]] element through the Python API: schema, paths, modal model, portrait."""

import dataclasses
import math

import numpy as np
import pytest

import flexcraft
from flexcraft import _core
from flexcraft.errors import ModelError, PlausibilityWarning
from flexcraft.paths import describe, resolve
from flexcraft.spacecraft import LAYOUT, MODES, Beam, Spacecraft, loads

L, MU, EI = 2.0, 3.0, 5.0

TOML = """
[spacecraft]
name = "booms"
translation = "free"
[hub]
mass = 10.0
inertia = [[{j0}, 0, 0], [0, {j0}, 0], [0, 0, {j0}]]
[[beam]]
name = "boom+x"
root = [{r}, 0, 0]
axis = [1, 0, 0]
normal = [0, 1, 0]
length = 2.0
mass_per_length = 3.0
bending = 5.0
elements = 40
[[beam]]
name = "boom-x"
root = [-{r}, 0, 0]
axis = [-1, 0, 0]
normal = [0, -1, 0]
length = 2.0
mass_per_length = 3.0
bending = 5.0
elements = 40
"""


def booms(ratio=2.0, r=0.2):
    """Hub with two opposite booms, J0 = ratio · 2 μL³/3, roots at R = r L."""
    return loads(TOML.format(j0=ratio * 2 * MU * L**3 / 3, r=r * L))


def test_layout_matches_the_dataclass_and_the_rust_core():
    names = [f.name for f in LAYOUT["beam"]]
    assert names == [f.name for f in dataclasses.fields(Beam) if f.name != "name"]
    core = _core.layout()
    assert set(core) == set(LAYOUT)
    for kind, fields in LAYOUT.items():
        # The Rust core marks the per-mode dimension with usize::MAX, Python with MODES.
        rust = [(n, tuple(MODES if d > 2**32 else d for d in s)) for n, s in core[kind]]
        assert rust == [(f.name, f.shape) for f in fields], kind


def test_defaults_round_trip_and_flat_block():
    sc = booms()
    b = sc.beams[0]
    assert (b.bending_2, b.torsion, b.torsion_inertia, b.tip_mass, b.elements) == (0.0, 0.0, 0.0, 0.0, 40)
    assert isinstance(b.elements, int)
    assert loads(sc.to_toml()) == sc
    assert Spacecraft.from_dict(sc.to_dict()) == sc
    assert sc.n_elastic == 2 * 80
    flat = sc.flatten()
    assert flat.kinds == ("hub", "beam", "beam")
    block = flat.block(1)
    assert block.size == 26 and block[9:12].tolist() == [L, MU, EI] and block[25] == 40.0
    both = sc.with_values({"beam[0].bending_2": 7.0, "beam[0].torsion": 2.0, "beam[0].elements": 3})
    assert both.beams[0].n_elastic == 3 * 5


def test_labels_name_the_beam_coordinates():
    sc = booms().with_values({"beam[*].elements": 2})
    labels = flexcraft.lagrange_model(sc).labels
    assert labels[6:10] == ("boom+x.w1", "boom+x.dw1", "boom+x.w2", "boom+x.dw2") or labels[6:10] == (
        "beam[0].w1", "beam[0].dw1", "beam[0].w2", "beam[0].dw2")


@pytest.mark.parametrize(
    ("key", "value", "message"),
    [
        ("length", 0, "beam[0].length: must be > 0, got 0"),
        ("mass_per_length", -1, "beam[0].mass_per_length: must be > 0, got -1"),
        ("bending", 0.0, "beam[0].bending: must be > 0, got 0.0"),
        ("bending_2", -2, "beam[0].bending_2: must be >= 0, got -2"),
        ("tip_mass", -1, "beam[0].tip_mass: must be >= 0, got -1"),
        ("elements", 2.5, "beam[0].elements: must be a whole number from 1 to 2000, got 2.5"),
        ("elements", 0, "beam[0].elements: must be a whole number from 1 to 2000, got 0"),
        ("elements", True, "beam[0].elements: must be a finite real number, got true"),
        ("normal", [1, 0, 0], "beam[0].normal: must be perpendicular to axis"),
        ("tip_inertia", [[1, 0, 0], [0, 1, 0], [0, 0, 3]], "beam[0].tip_inertia: principal moments"),
        ("stiffness", 1, "beam[0].stiffness: unknown key"),
    ],
)
def test_bad_values_name_their_path(key, value, message):
    d = booms().to_dict()
    d["beam"][0][key] = value
    with pytest.raises(ModelError) as err:
        Spacecraft.from_dict(d)
    assert str(err.value).startswith(message)


def test_missing_required_key():
    d = booms().to_dict()
    del d["beam"][1]["bending"]
    with pytest.raises(ModelError, match=r"^beam\[1\]\.bending: required key missing$"):
        Spacecraft.from_dict(d)


def test_modal_model_matches_the_exact_hub_beam_equation():
    # Rows of the exact table in rust/core/tests/beam.rs: (ratio, r) -> βL, k.
    for (ratio, r), (bl, k) in {(2.0, 0.2): (2.1522659886, 0.7341570770),
                                (0.5, 0.0): (2.4314327684, 1.8201262316)}.items():
        m = flexcraft.modal_model(booms(ratio, r), axis="z")
        rot = m.k > 1e-9
        w = bl**2 * math.sqrt(EI / MU) / L**2
        assert m.omega[rot][0] == pytest.approx(w, rel=1e-5)
        assert m.k[rot][0] == pytest.approx(k, rel=1e-5)


def test_portrait_sweeps_a_beam_length_by_its_path():
    # A very stiff hub leaves the cantilever: ω1 = 1.8751² √(EI/μ) / L². No real
    # hub of 10 kg has that inertia, and the file check says so.
    with pytest.warns(PlausibilityWarning, match="hub.inertia"):
        sc = booms(ratio=1e7, r=0.1).with_values({"beam[*].elements": 20})
    assert resolve(sc, "beam[*].length") == (10 + 9, 10 + 26 + 9)
    assert describe(sc, "beam[0].length") == "beam[0].length (m)"
    lengths = np.array([1.5, 2.0, 3.0])
    p = flexcraft.portrait(sc, {"beam[*].length": lengths}, axis="z", progress=False)
    w1 = p.omega[:, 0]
    expected = 1.875104068**2 * math.sqrt(EI / MU) / lengths**2
    np.testing.assert_allclose(w1, expected, rtol=1e-5)


def test_lfs_classification_accepts_beams():
    m = flexcraft.modal_model(booms(0.5, 0.0), axis="z")
    c = flexcraft.classify(m)
    # The first rotational mode has k = 1.820 < π²/4: not significant.
    first = int(np.flatnonzero(m.k > 1e-9)[0])
    assert c.k[first] == pytest.approx(1.8201262316, rel=1e-5)
    assert not c.k_condition[first] and not c.significant.any()
    assert c.dominant == int(np.argmax(m.alpha_c()))


def _boom(elements):
    """A 10 m boom, bending both ways and twisting, with a tip mass, on a free hub."""
    return Spacecraft.from_dict({
        "hub": {"mass": 500.0, "inertia": [[400.0, 0, 0], [0, 400.0, 0], [0, 0, 300.0]]},
        "beam": [{"root": [0.5, 0, 0], "axis": [1, 0, 0], "normal": [0, 0, 1], "length": 10.0,
                  "mass_per_length": 2.0, "bending": 5e4, "bending_2": 4e4, "torsion": 1e4,
                  "torsion_inertia": 0.01, "tip_mass": 3.0, "elements": elements}],
    })


def test_a_fine_mesh_converges_as_h4_on_both_routes():
    # Hermite elements converge the first mode as h⁴: halving h divides the
    # error by 16. From the assembled stiffness alone the 100-element mesh's
    # rounding (ε·ω²_max, ω² spread 1e10) swamped its 3e-10 discretisation step
    # and the ratio came out −0.09; the soft modes now come from the beam's
    # closed-form flexibility.
    for solver in ("dense", "structured"):
        w = [flexcraft.modal_model(_boom(n), axis=None, solver=solver).omega[0] for n in (25, 50, 100)]
        assert 15.0 < (w[0] - w[1]) / (w[1] - w[2]) < 17.0, (solver, w)
    dense, fast = (flexcraft.modal_model(_boom(100), axis=None, solver=s) for s in ("dense", "structured"))
    np.testing.assert_allclose(fast.omega, dense.omega, rtol=1e-10)
    np.testing.assert_allclose(fast.k, dense.k, rtol=0, atol=1e-10 * dense.k.max())
    assert fast.omega[0] == pytest.approx(dense.omega[0], rel=1e-13)


def test_a_very_fine_mesh_agrees_on_both_routes():
    # 400 elements spread ω² over ~1e13, and so do the soft modes among
    # themselves: one Rayleigh–Ritz pass left the first mode 2.6e-10 off on the
    # dense route; the refinement now repeats on the soft end of the soft span.
    sc = Spacecraft.from_dict({
        "spacecraft": {"translation": "locked"},
        "hub": {"mass": 500.0, "inertia": [[400.0, 0, 0], [0, 400.0, 0], [0, 0, 300.0]]},
        "beam": [{"root": [0.5, 0, 0], "axis": [1, 0, 0], "normal": [0, 0, 1], "length": 10.0,
                  "mass_per_length": 2.0, "bending": 5e4, "elements": 400}],
    })
    dense, fast = (flexcraft.modal_model(sc, axis=None, solver=s) for s in ("dense", "structured"))
    np.testing.assert_allclose(dense.omega, fast.omega, rtol=1e-10)
    assert dense.omega[0] == pytest.approx(fast.omega[0], rel=1e-12)
