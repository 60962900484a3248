"""Parameter paths: resolve to flat indices, describe with units, precise errors."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from craft import example
from flexcraft.errors import ModelError
from flexcraft.paths import describe, locate, resolve
from flexcraft.spacecraft import LAYOUT, Spacecraft


def two_wings() -> dict:
    """The example craft with products of inertia on the hub and the antenna, a
    second wing, and the default antenna offset and hinged-panel name."""
    d = example()
    d["hub"]["inertia"] = [[900, 10, 20], [10, 800, 30], [20, 30, 600]]
    wing = d["solar_panel"][0]
    wing["drive_angle_deg"] = 15.0
    d["solar_panel"].append(dict(
        wing, name="wing-y", root=[0, -1.0, 0], axis=[0, -1, 0], drive_angle_deg=-15.0, masses=[30, 31, 12, 13],
        lengths=[3.5, 3.4, 1.2, -1.3], bending=[3000, 3001, 600, 601], torsion=400))
    d["platform"][0]["inertia"] = [[5, 0.5, 0], [0.5, 6, 0], [0, 0, 8]]
    del d["platform"][0]["offset"]
    del d["hinged_panel"][0]["name"]
    return d


@pytest.fixture(scope="module")
def sc() -> Spacecraft:
    return Spacecraft.from_dict(two_wings())


def values(sc, path):
    return sc.flatten().params[list(resolve(sc, path))].tolist()


# Offsets: hub 0, wing+y 10, wing-y 33, antenna 56, hinged_panel[0] 78.
KNOWN = [
    ("hub.mass", (0,), [1000]),
    ("hub.inertia[2][2]", (9,), [600]),
    ("hub.inertia[0][1]", (2, 4), [10, 10]),
    ("hub.inertia[2][0]", (7, 3), [20, 20]),
    ("solar_panel[*].lengths[0]", (24, 47), [2.5, 3.5]),
    ("solar_panel[1].masses[2]", (33 + 12,), [12]),
    ("solar_panel[wing+y].torsion", (32,), [300]),
    ("solar_panel[ wing-y ].root[1]", (34,), [-1]),
    ("solar_panel[*].drive_angle_deg", (19, 42), [15, -15]),
    ("platform[0].mass", (56 + 9,), [50]),
    ("platform[antenna].inertia[1][0]", (56 + 13, 56 + 11), [0.5, 0.5]),
    ("platform[0].offset[2]", (56 + 21,), [0]),
    ("hinged_panel[*].stiffness", (97,), [300]),
    ("hinged_panel[hinged_panel[0]].arm[0]", (84,), [1.5]),  # a default name
    ("  hub.mass  ", (0,), [1000]),
]


@pytest.mark.parametrize("path, indices, expected", KNOWN)
def test_resolve_known_indices(sc, path, indices, expected):
    assert resolve(sc, path) == indices
    assert values(sc, path) == expected
    assert all(type(i) is int for i in resolve(sc, path))


def test_flat_offsets_assumed_above(sc):
    assert sc.flatten().offsets.tolist() == [0, 10, 33, 56, 78, 98]


@given(st.data())
def test_every_scalar_path_reads_its_own_value(data):
    sc = Spacecraft.from_dict(two_wings())
    pairs = sc.elements()
    position = data.draw(st.integers(0, len(pairs) - 1))
    kind, element = pairs[position]
    field = data.draw(st.sampled_from(LAYOUT[kind]))
    index = tuple(data.draw(st.integers(0, n - 1)) for n in field.shape)
    within = sum(1 for k, _ in pairs[:position] if k == kind)
    prefix = "hub" if kind == "hub" else data.draw(st.sampled_from([f"{kind}[{within}]", f"{kind}[{element.name}]"]))
    path = f"{prefix}.{field.name}" + "".join(f"[{i}]" for i in index)
    expected = np.asarray(getattr(element, field.name), dtype=float)[index]
    got = values(sc, path)
    assert got[0] == expected
    assert len(got) == (2 if field.symmetric and index[0] != index[1] else 1)


def test_describe(sc):
    assert describe(sc, "solar_panel[*].lengths[0]") == "solar_panel[*].lengths[0] (m)"
    assert describe(sc, "hub.inertia[2][2]") == "hub.inertia[2][2] (kg·m²)"
    assert describe(sc, "platform[0].mass") == "platform[0].mass (kg)"
    assert describe(sc, "platform[0].torsion") == "platform[0].torsion (N·m²)"
    assert describe(sc, "solar_panel[0].torsion") == "solar_panel[0].torsion (N·m/rad)"
    assert describe(sc, "solar_panel[1].bending[3]") == "solar_panel[1].bending[3] (N·m²)"
    assert describe(sc, "hinged_panel[*].stiffness") == "hinged_panel[*].stiffness (N·m/rad)"
    assert describe(sc, "solar_panel[*].drive_angle_deg") == "solar_panel[*].drive_angle_deg (deg)"
    assert describe(sc, "platform[0].axis[2]") == "platform[0].axis[2] (dimensionless)"
    with pytest.raises(ModelError, match="add 2 indices"):
        describe(sc, "hub.inertia")


ERRORS = [
    ("hub.inertia", "hub.inertia", "addresses a 3x3 matrix, not one number; add 2 indices, e.g. hub.inertia[0][0]"),
    ("hub.inertia[1]", "hub.inertia[1]", "addresses a whole row, not one number; add one index, e.g. hub.inertia[1][0]"),
    ("solar_panel[0].masses", "solar_panel[0].masses", "addresses a 4-vector, not one number; add one index"),
    ("solar_panel[5].masses[0]", "solar_panel[5]", "the spacecraft has 2 solar panels"),
    ("platform[1].mass", "platform[1]", "the spacecraft has 1 platform"),
    ("solar_panell[0].torsion", "solar_panell", "unknown element kind; did you mean 'solar_panel'?"),
    ("solar_panel[0].mases[0]", "solar_panel[0].mases", "unknown field of solar_panel; did you mean 'masses'?"),
    ("hub.inertai[0][0]", "hub.inertai", "did you mean 'inertia'?"),
    ("solar_panel[0].masses[4]", "solar_panel[0].masses[4]", "index 4 out of range: masses is a 4-vector (0..3)"),
    ("hub.inertia[0][3]", "hub.inertia[0][3]", "index 3 out of range: inertia is a 3x3 matrix (0..2)"),
    ("solar_panel[0].masses[-1]", "solar_panel[0].masses[-1]", "index must be an integer 0..3, got '-1'"),
    ("solar_panel[0].masses[*]", "solar_panel[0].masses[*]", "index must be an integer 0..3, got '*'"),
    ("platform[0].mass[0]", "platform[0].mass[0]", "mass is a scalar; remove the index"),
    ("hub.inertia[0][0][0]", "hub.inertia[0][0][0]", "inertia is a 3x3 matrix; give 2 indices"),
    ("solar_panel[wing+].torsion", "solar_panel[wing+]", "no solar_panel is named 'wing+'; did you mean 'wing+y'?"),
    ("solar_panel.torsion", "solar_panel", "say which solar_panel: solar_panel[0], solar_panel[<name>] or solar_panel[*]"),
    ("hub[0].mass", "hub[0]", "there is only one hub"),
    ("solar_panel[0].name", "solar_panel[0].name", "name is not a numeric parameter"),
    ("spacecraft.translation", "spacecraft.translation", "translation is not a numeric parameter"),
    ("solar_panel[0].name[0]", "solar_panel[0].name[0]", "not numeric and takes no index"),
    ("hub", "hub", "not a parameter path"),
    ("hub.mass extra", "hub.mass extra", "not a parameter path"),
    ("solar_panel[a[b[c]]].torsion", "solar_panel[a[b[c]]].torsion", "not a parameter path"),
    ("solar_panel[wing+y.torsion", "solar_panel[wing+y.torsion", "not a parameter path"),
]


@pytest.mark.parametrize("path, where, reason", ERRORS)
def test_resolve_errors(sc, path, where, reason):
    with pytest.raises(ModelError) as info:
        resolve(sc, path)
    assert info.value.path == where
    assert reason in info.value.reason


def test_wildcard_over_an_absent_kind():
    bare = Spacecraft.from_dict({"hub": {"mass": 1, "inertia": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}})
    with pytest.raises(ModelError, match=r"^platform\[\*\]: the spacecraft has no platforms$"):
        resolve(bare, "platform[*].mass")
    with pytest.raises(ModelError, match="a parameter path must be a string"):
        resolve(bare, 3)


def test_locate_accepts_whole_and_textual_fields(sc):
    whole = locate(sc, "solar_panel[*].masses")
    assert (whole.kind, whole.elements, whole.field, whole.index, whole.shape, whole.unit) == (
        "solar_panel", (0, 1), "masses", (), (4,), "kg")
    name = locate(sc, "platform[antenna].name")
    assert (name.elements, name.shape, name.unit) == ((0,), None, None)
    assert locate(sc, "hub.inertia[0][2]").symmetric
    assert not locate(sc, "solar_panel[0].masses[1]").symmetric
