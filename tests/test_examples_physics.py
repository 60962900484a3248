"""Physics of the bundled examples, and the package against the reference model.

The first group needs only the TOML files and tests/reference.py: the examples
must be what their comments claim (an LFS, a rigid-like craft, a large model).
The second group cross-checks flexcraft's Lagrange and modal models against the
independent reference and is skipped until the native core imports.
"""

from __future__ import annotations

import functools
import tomllib
from pathlib import Path

import numpy as np
import pytest

from reference import reference_matrices, reference_modes

EXAMPLES_DIR = Path(__file__).parents[1] / "python" / "flexcraft" / "examples"
NAMES = sorted(p.stem for p in EXAMPLES_DIR.glob("*.toml"))
TRANSLATIONS = ["free", "locked"]
AXES = ["x", "y", "z"]
# The paper's section 6 with t_ref = 1 s: significant when k >= pi^2/4 and
# omega^2 <= 2 k.
K_MIN = np.pi**2 / 4.0


def _doc(name: str) -> dict:
    return tomllib.loads((EXAMPLES_DIR / f"{name}.toml").read_text(encoding="utf-8"))


# Cached: the station's reference model takes about a second to build and
# solve, and many tests read it. Callers must not modify the arrays.
@functools.cache
def _matrices(name: str, translation: str):
    return reference_matrices(_doc(name), translation)


@functools.cache
def _modes(name: str, translation: str, cluster_rtol: float = 1e-6):
    M, K, _ = _matrices(name, translation)
    return reference_modes(M, K, 6 if translation == "free" else 3, cluster_rtol=cluster_rtol)


def _significant(modes, axis: int) -> np.ndarray:
    # Judged per equal-frequency cluster: within a cluster the split of k
    # between modes is the eigensolver's choice, its total is not, and a basis
    # rotation can gather all of it into one mode.
    k = modes.cluster_k(axis)
    omega = modes.cluster_omega()
    return (k >= K_MIN) & (omega**2 <= 2.0 * k)


def test_all_three_examples_are_bundled():
    assert NAMES == ["eo_smallsat", "geo_comsat", "station"]


@pytest.mark.parametrize("translation", TRANSLATIONS)
def test_geo_comsat_is_an_lfs_about_yaw(translation):
    modes = _modes("geo_comsat", translation)
    significant = {a: _significant(modes, i) for i, a in enumerate(AXES)}
    assert significant["z"].any()
    assert not significant["x"].any() and not significant["y"].any()
    # The significant mode is the first coupled wing bending mode, in the
    # 0.05-0.2 Hz band, and carries a clear margin over pi^2/4.
    (first,) = np.flatnonzero(significant["z"])
    f_hz = modes.cluster_omega()[first] / (2 * np.pi)
    assert 0.05 <= f_hz <= 0.2
    assert modes.cluster_k(2)[first] > 1.05 * K_MIN
    # The uncoupled wing mode sits near the hub-fixed wing frequency, lower.
    assert 0.05 <= modes.omega[0] / (2 * np.pi) < f_hz


@pytest.mark.parametrize("translation", TRANSLATIONS)
def test_eo_smallsat_is_not_an_lfs(translation):
    modes = _modes("eo_smallsat", translation)
    for axis in range(3):
        k = modes.cluster_k(axis)
        omega = modes.cluster_omega()
        # Every mode fails both conditions, not just one, by a wide margin.
        assert np.all(k < 0.2 * K_MIN)
        assert np.all(omega**2 > 50.0 * 2.0 * k)


def _condensed_count(doc: dict) -> int:
    # Raw coordinates: 5 per solar panel (one massless combination each),
    # 5 per platform, 1 per hinged panel.
    panels, platforms = len(doc.get("solar_panel", [])), len(doc.get("platform", []))
    return 4 * panels + 5 * platforms + len(doc.get("hinged_panel", []))


@pytest.mark.parametrize("translation", TRANSLATIONS)
def test_station_has_at_least_100_elastic_coordinates(translation):
    modes = _modes("station", translation)
    assert len(modes.omega) >= 100
    assert len(modes.omega) == _condensed_count(_doc("station"))
    assert np.all(modes.omega > 0.0)


@pytest.mark.parametrize("name", NAMES)
def test_examples_count_one_massless_combination_per_solar_panel(name):
    doc = _doc(name)
    _, _, labels = _matrices(name, "free")
    assert len(labels) - 6 - len(doc.get("solar_panel", [])) == _condensed_count(doc)
    assert len(_modes(name, "free").omega) == _condensed_count(doc)


@pytest.mark.parametrize("name", NAMES)
def test_examples_are_plausible(name):
    # Positive, realistic scales: a craft's inertia is larger than its hub's,
    # and its flexible share never reaches absurd values.
    for translation in TRANSLATIONS:
        modes = _modes(name, translation)
        J0 = np.diag(np.asarray(_doc(name)["hub"]["inertia"], float))
        assert np.all(modes.inertia > J0)
        assert np.all(modes.k >= 0.0)
        assert np.all(modes.k.sum(axis=0) < 20.0)
        assert 0.01 < modes.omega[0] / (2 * np.pi) < 10.0


# ---------------------------------------------------------------------------
# The package against the reference (skipped until flexcraft._core imports)
# ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def flexcraft():
    pytest.importorskip("flexcraft._core")
    import flexcraft

    return flexcraft


@pytest.mark.parametrize("translation", TRANSLATIONS)
@pytest.mark.parametrize("name", NAMES)
def test_lagrange_model_matches_reference(flexcraft, name, translation):
    sc = flexcraft.load(EXAMPLES_DIR / f"{name}.toml")
    model = flexcraft.lagrange_model(sc, translation=translation)
    M, K, labels = _matrices(name, translation)
    assert list(model.labels) == labels
    # Relative to the largest entry: the matrices mix kg, kg m and kg m^2.
    np.testing.assert_allclose(model.mass, M, rtol=0, atol=1e-12 * np.abs(M).max())
    np.testing.assert_allclose(model.stiffness, K, rtol=0, atol=1e-12 * np.abs(K).max())


@pytest.mark.parametrize("axis", AXES)
@pytest.mark.parametrize("translation", TRANSLATIONS)
@pytest.mark.parametrize("name", NAMES)
def test_modal_model_matches_reference(flexcraft, name, translation, axis):
    sc = flexcraft.load(EXAMPLES_DIR / f"{name}.toml")
    model = flexcraft.modal_model(sc, axis=axis, translation=translation)
    # Coarse clusters (1e-4 relative) so that near-equal frequencies, whose
    # split of k is ill-conditioned, are compared by their basis-free total.
    ref = _modes(name, translation, cluster_rtol=1e-4)
    i = AXES.index(axis)
    np.testing.assert_allclose(model.omega, ref.omega, rtol=1e-9)
    assert model.inertia == pytest.approx(ref.inertia[i], rel=1e-12)
    totals = np.array([model.k[c].sum() for c in ref.clusters])
    np.testing.assert_allclose(totals, ref.cluster_k(i), rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("name", NAMES)
def test_examples_module(flexcraft, name):
    from flexcraft import examples

    assert examples.names() == NAMES
    # The installed copy (wherever the package lives) is the file in the tree.
    assert examples.path(name).read_bytes() == (EXAMPLES_DIR / f"{name}.toml").read_bytes()
    assert examples.load(name).to_dict() == flexcraft.load(EXAMPLES_DIR / f"{name}.toml").to_dict()
    summary = examples.describe(name)
    assert summary and "\n" not in summary and "#" not in summary
    with pytest.raises(flexcraft.ModelError, match=f"did you mean '{name}'"):
        examples.path(name[:-1] + "q")
