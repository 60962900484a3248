"""Spacecraft schema: round trips, defaults, flat layout, validation messages."""

from __future__ import annotations

import dataclasses
import os
import pickle
import tomllib

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from craft import example
from flexcraft.errors import FlexcraftError, ModelError, PlausibilityWarning, SolverError
from flexcraft.spacecraft import (
    LAYOUT,
    HingedPanel,
    Hub,
    Platform,
    SolarPanel,
    Spacecraft,
    load,
    loads,
)

MINIMAL_HUB = {"mass": 10, "inertia": [[3, 0, 0], [0, 4, 0], [0, 0, 5]]}
DELETE = object()


def mutated(keys: tuple, value: object) -> dict:
    """The example dict with the entry at ``keys`` replaced (or deleted)."""
    d = example()
    container = d
    for key in keys[:-1]:
        container = container[key]
    if value is DELETE:
        del container[keys[-1]]
    else:
        container[keys[-1]] = value
    return d


def error_of(d: dict) -> str:
    with pytest.raises(ModelError) as info:
        Spacecraft.from_dict(d)
    return str(info.value)


# -- errors ----------------------------------------------------------------------------


def test_error_hierarchy_and_format():
    err = ModelError("hub.mass", "must be > 0, got -1")
    assert isinstance(err, FlexcraftError) and isinstance(err, ValueError)
    assert (err.path, err.reason, str(err)) == ("hub.mass", "must be > 0, got -1", "hub.mass: must be > 0, got -1")
    assert str(ModelError(None, "nothing")) == "nothing"
    again = pickle.loads(pickle.dumps(err))
    assert (again.path, again.reason, str(again)) == (err.path, err.reason, str(err))
    solver = SolverError("not positive definite")
    assert isinstance(solver, np.linalg.LinAlgError) and isinstance(solver, FlexcraftError)
    assert not isinstance(solver, ModelError)


# -- round trips -----------------------------------------------------------------------


def test_dict_and_toml_round_trips_are_exact():
    sc = Spacecraft.from_dict(example())
    assert Spacecraft.from_dict(sc.to_dict()) == sc
    assert loads(sc.to_toml()) == sc
    assert tomllib.loads(sc.to_toml()) == sc.to_dict()


def test_save_and_load(tmp_path):
    sc = Spacecraft.from_dict(example())
    target = tmp_path / "craft.toml"
    sc.save(target)
    assert load(target) == sc
    assert load(str(target)) == sc
    assert os.listdir(tmp_path) == ["craft.toml"]  # no temporary file left behind


def test_interrupted_save_keeps_the_old_file(tmp_path, monkeypatch):
    target = tmp_path / "craft.toml"
    target.write_text("old contents")

    def fail(fd):
        raise OSError("disk full")

    monkeypatch.setattr(os, "fsync", fail)
    with pytest.raises(OSError, match="disk full"):
        Spacecraft.from_dict(example()).save(target)
    assert target.read_text() == "old contents"
    assert os.listdir(tmp_path) == ["craft.toml"]


def test_values_are_stored_exactly_not_normalised():
    d = mutated(("solar_panel", 0, "axis"), [0, 2.5, 0])
    d["solar_panel"][0]["normal"] = [0.1, 0, 0.3]
    d["hub"]["mass"] = 0.1 + 0.2
    with pytest.warns(PlausibilityWarning, match="hub.inertia"):  # a 0.3 kg hub of 900 kg·m²
        sc = Spacecraft.from_dict(d)
    assert sc.solar_panels[0].axis == (0.0, 2.5, 0.0)
    assert sc.solar_panels[0].normal == (0.1, 0.0, 0.3)
    assert sc.hub.mass == 0.1 + 0.2
    assert all(type(x) is float for x in sc.hub.inertia[0])


def test_load_errors(tmp_path):
    with pytest.raises(FileNotFoundError):
        load(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[hub]\nmass = = 3\n")
    with pytest.raises(ModelError) as info:
        load(bad)
    assert info.value.path == str(bad)
    assert "invalid TOML" in str(info.value) and "line 2" in str(info.value)
    with pytest.raises(ModelError, match="invalid TOML"):
        loads("[hub")


# -- hypothesis: every valid spacecraft round-trips ------------------------------------

small_int_vectors = st.tuples(*[st.integers(-3, 3)] * 3).filter(any)
scales = st.floats(0.01, 100.0)
coords = st.floats(-50.0, 50.0, allow_nan=False)
positives = st.floats(1e-3, 1e4)
nonnegatives = st.floats(0.0, 1e4)


@st.composite
def inertias(draw, definite: bool):
    """A rotated physical inertia: moments (b + c, a + c, a + b) obey the triangle rule."""
    low = 1e-2 if definite else 0.0
    a, b, c = (draw(st.floats(low, 1e3)) for _ in range(3))
    q = np.array([draw(st.floats(-1, 1)) for _ in range(4)])
    assume(np.linalg.norm(q) > 0.1)
    w, x, y, z = q / np.linalg.norm(q)
    rot = np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])
    return (rot @ np.diag([b + c, a + c, a + b]) @ rot.T).tolist()


def vector_of(ints, scale):
    return [float(i) * scale for i in ints]


@st.composite
def named(draw, kind: str, i: int, table: dict) -> dict:
    if draw(st.booleans()):
        table["name"] = draw(st.text("ab+-_ é.", min_size=0, max_size=4)) + f"{kind}#{i}"
    return table


@st.composite
def solar_panels(draw, i: int):
    axis = np.array(draw(small_int_vectors))
    other = np.array(draw(small_int_vectors))
    normal = np.cross(axis, other)
    assume(normal.any())
    bending = [draw(nonnegatives) for _ in range(4)]
    torsion = draw(nonnegatives)
    assume(torsion > 0 or bending[2] > 0 or bending[3] > 0)
    side = draw(st.sampled_from([1.0, -1.0]))
    table = {
        "root": [draw(coords) for _ in range(3)],
        "axis": vector_of(axis, draw(scales)),
        "normal": vector_of(normal, draw(scales)),
        "masses": [draw(positives) for _ in range(4)],
        "lengths": [draw(positives), draw(positives), side * draw(positives), -side * draw(positives)],
        "bending": bending,
        "torsion": torsion,
    }
    if draw(st.booleans()):
        table["drive_angle_deg"] = draw(st.floats(-720.0, 720.0))
    return draw(named("solar_panel", i, table))


@st.composite
def platforms(draw, i: int):
    table = {
        "attach": [draw(coords) for _ in range(3)],
        "axis": vector_of(draw(small_int_vectors), draw(scales)),
        "length": draw(positives),
        "bending": draw(nonnegatives),
        "torsion": draw(nonnegatives),
        "mass": draw(positives),
        "inertia": draw(inertias(definite=False)),
    }
    if draw(st.booleans()):
        table["offset"] = [draw(coords) for _ in range(3)]
    return draw(named("platform", i, table))


@st.composite
def hinged_panels(draw, i: int):
    hinge_axis = draw(small_int_vectors)
    arm = [draw(coords) for _ in range(3)]
    assume(np.linalg.norm(np.cross(hinge_axis, arm)) > 1e-3 * np.linalg.norm(arm))
    table = {
        "hinge": [draw(coords) for _ in range(3)],
        "hinge_axis": vector_of(hinge_axis, draw(scales)),
        "arm": arm,
        "mass": draw(positives),
        "inertia": draw(inertias(definite=False)),
        "stiffness": draw(nonnegatives),
    }
    return draw(named("hinged_panel", i, table))


@st.composite
def spacecraft_dicts(draw):
    d: dict = {"hub": {"mass": draw(positives), "inertia": draw(inertias(definite=True))}}
    if draw(st.booleans()):
        d["spacecraft"] = {"name": draw(st.text(min_size=1)).strip() or "x",
                           "translation": draw(st.sampled_from(["free", "locked"]))}
    for kind, strategy in (("solar_panel", solar_panels), ("platform", platforms),
                           ("hinged_panel", hinged_panels)):
        n = draw(st.integers(0, 3))
        if n or draw(st.booleans()):
            d[kind] = [draw(strategy(i)) for i in range(n)]
    return d


# Generated craft span any size and mass: their plausibility warnings are true and beside the point.
@pytest.mark.filterwarnings("ignore::flexcraft.PlausibilityWarning")
@settings(max_examples=150, deadline=None)
@given(spacecraft_dicts())
def test_generated_spacecraft_round_trip(d):
    sc = Spacecraft.from_dict(d)
    assert Spacecraft.from_dict(sc.to_dict()) == sc
    assert loads(sc.to_toml()) == sc
    out = sc.to_dict()
    assert out["hub"]["mass"] == d["hub"]["mass"]
    assert out["hub"]["inertia"] == d["hub"]["inertia"]
    for kind in ("solar_panel", "platform", "hinged_panel"):
        for given_table, written in zip(d.get(kind, []), out.get(kind, [])):
            assert {k: written[k] for k in given_table} == given_table
    flat = sc.flatten()
    sizes = [sum(f.size for f in LAYOUT[kind]) for kind in flat.kinds]
    assert np.diff(flat.offsets).tolist() == sizes
    assert flat.params.shape == (sum(sizes),)


# -- defaults --------------------------------------------------------------------------


def test_defaults_are_filled_and_written():
    d = example()
    del d["spacecraft"]
    for kind in ("solar_panel", "platform", "hinged_panel"):
        del d[kind][0]["name"]
    del d["solar_panel"][0]["drive_angle_deg"]
    del d["platform"][0]["offset"]
    sc = Spacecraft.from_dict(d)
    assert (sc.name, sc.translation) == ("spacecraft", "free")
    assert [el.name for _, el in sc.elements()] == ["hub", "solar_panel[0]", "platform[0]", "hinged_panel[0]"]
    assert sc.solar_panels[0].drive_angle_deg == 0.0
    assert sc.platforms[0].offset == (0.0, 0.0, 0.0)
    out = sc.to_dict()
    assert out["spacecraft"] == {"name": "spacecraft", "translation": "free"}
    assert out["solar_panel"][0]["name"] == "solar_panel[0]"
    assert out["solar_panel"][0]["drive_angle_deg"] == 0.0
    assert out["platform"][0]["offset"] == [0.0, 0.0, 0.0]


def test_empty_element_kinds_are_omitted():
    sc = Spacecraft.from_dict({"hub": MINIMAL_HUB, "platform": []})
    assert set(sc.to_dict()) == {"spacecraft", "hub"}
    assert "[[platform]]" not in sc.to_toml()
    assert sc.elements() == [("hub", sc.hub)]
    assert sc.n_elastic == 0


def test_direct_construction_is_validated_and_normalised():
    hub = Hub(mass=10, inertia=np.diag([3, 4, 5]))
    sc = Spacecraft(hub=hub, translation="locked", hinged_panels=[
        HingedPanel(hinge=[1, 0, 0], hinge_axis=[0, 0, 1], arm=np.array([1, 0, 0]), mass=2,
                    inertia=np.zeros((3, 3)), stiffness=5)])
    assert sc.hub.inertia == ((3.0, 0.0, 0.0), (0.0, 4.0, 0.0), (0.0, 0.0, 5.0))
    assert isinstance(sc.hinged_panels, tuple) and sc.hinged_panels[0].name == "hinged_panel[0]"
    assert sc.hinged_panels[0].arm == (1.0, 0.0, 0.0)
    with pytest.raises(ModelError, match=r"^hub\.mass: must be > 0, got -1$"):
        Spacecraft(hub=Hub(mass=-1, inertia=np.eye(3)))
    with pytest.raises(ModelError, match=r"solar_panel\[0\]: must be a SolarPanel"):
        Spacecraft(hub=hub, solar_panels=[hub])


# -- structure and flat layout ---------------------------------------------------------


def test_layout_matches_the_dataclasses():
    for kind, cls in (("hub", Hub), ("solar_panel", SolarPanel), ("platform", Platform),
                      ("hinged_panel", HingedPanel)):
        names = [f.name for f in dataclasses.fields(cls) if f.name != "name"]
        assert [f.name for f in LAYOUT[kind]] == names
    sizes = {kind: sum(f.size for f in fields) for kind, fields in LAYOUT.items()}
    assert sizes == {"hub": 10, "solar_panel": 23, "platform": 22, "hinged_panel": 20, "beam": 26,
                     "modal_appendage": 25}  # modal_appendage: 25 + 7 per mode


def test_elements_order_and_elastic_count():
    d = example()
    d["solar_panel"].append(dict(d["solar_panel"][0], name="wing-y"))
    sc = Spacecraft.from_dict(d)
    assert [(kind, el.name) for kind, el in sc.elements()] == [
        ("hub", "hub"), ("solar_panel", "wing+y"), ("solar_panel", "wing-y"),
        ("platform", "antenna"), ("hinged_panel", "radiator")]
    assert sc.n_elastic == 5 + 5 + 5 + 1


def test_flatten_offsets_and_values():
    flat = Spacecraft.from_dict(example()).flatten()
    assert flat.translation == "free"
    assert flat.kinds == ("hub", "solar_panel", "platform", "hinged_panel")
    assert flat.names == ("hub", "wing+y", "antenna", "radiator")
    assert flat.offsets.dtype == np.int64 and flat.params.dtype == np.float64
    assert flat.offsets.tolist() == [0, 10, 33, 55, 75]
    p = flat.params
    assert not p.flags.writeable and not flat.offsets.flags.writeable
    assert p[0] == 1000.0 and p[1:10].tolist() == [900, 0, 0, 0, 800, 0, 0, 0, 600]
    sp = flat.block(1)
    assert sp[0:3].tolist() == [0, 1, 0] and sp[3:6].tolist() == [0, 1, 0] and sp[6:9].tolist() == [1, 0, 0]
    assert sp[9] == 30.0
    assert sp[10:14].tolist() == [20, 21, 10, 11]
    assert sp[14:18].tolist() == [2.5, 2.4, 1.0, -1.1]
    assert sp[18:22].tolist() == [2000, 2001, 500, 501] and sp[22] == 300
    pl = flat.block(2)
    assert pl[0:3].tolist() == [0, 0, 1] and pl[3:6].tolist() == [0, 0, 1]
    assert pl[6:10].tolist() == [1.5, 5000, 3000, 50]
    assert pl[10:19].tolist() == [5, 0, 0, 0, 6, 0, 0, 0, 8] and pl[19:22].tolist() == [0.1, 0.2, 0.3]
    hp = flat.block(3)
    assert hp[0:9].tolist() == [1, 0, 0, 0, 1, 0, 1.5, 0, 0] and hp[9] == 100
    assert hp[10:19].tolist() == [33.3, 0, 0, 0, 75, 0, 0, 0, 108.3] and hp[19] == 300


def test_flatten_row_major_inertia():
    d = {"hub": {"mass": 1, "inertia": [[10, 1, 2], [1, 11, 3], [2, 3, 12]]}}
    assert Spacecraft.from_dict(d).flatten().params[1:].tolist() == [10, 1, 2, 1, 11, 3, 2, 3, 12]


# -- validation ------------------------------------------------------------------------

RULES = [
    (("hub", "mass"), -5, "hub.mass: must be > 0, got -5"),
    (("hub", "mass"), 0, "hub.mass: must be > 0, got 0"),
    (("hub", "mass"), True, "hub.mass: must be a finite real number, got true"),
    (("hub", "mass"), "1000", "hub.mass: must be a finite real number, got '1000'"),
    (("hub", "mass"), float("inf"), "hub.mass: must be finite, got inf"),
    (("hub", "mass"), 10**400, "hub.mass: must be finite, got an integer of 401 digits"),
    (("hub", "mass"), DELETE, "hub.mass: required key missing"),
    (("hub", "inertia"), [[1, 0, 0], [0, 1, 0]], "hub.inertia: must be a 3x3 matrix"),
    (("hub", "inertia"), [[1, 0, 0], [0, 1, 0], [0, 0]], "hub.inertia[2]: must be a list of 3 numbers, got [0, 0]"),
    (("hub", "inertia"), [[900, 1.0, 0], [2.0, 800, 0], [0, 0, 600]],
     "hub.inertia: not symmetric: [0][1] = 1.0 but [1][0] = 2.0"),
    (("hub", "inertia"), [[1, 0, 0], [0, 1, 0], [0, 0, 0]], "hub.inertia: must be positive definite"),
    (("hub", "inertia"), [[1, 0, 0], [0, 1, 0], [0, 0, 2.1]],
     "hub.inertia: principal moments [1, 1, 2.1] violate the triangle inequality I1 + I2 >= I3"),
    (("hub", "inertia"), [[1, 0, 0], [0, "a", 0], [0, 0, 1]], "hub.inertia[1][1]: must be a finite real number, got 'a'"),
    (("spacecraft", "translation"), "fixed", "spacecraft.translation: must be 'free' or 'locked', got 'fixed'"),
    (("spacecraft", "name"), "", "spacecraft.name: must be a non-empty string, got ''"),
    (("spacecraft", "nmae"), "x", "spacecraft.nmae: unknown key; did you mean 'name'?"),
    (("solar_panel", 0, "masses", 2), -3, "solar_panel[0].masses[2]: must be > 0, got -3"),
    (("solar_panel", 0, "masses"), [1, 2, 3], "solar_panel[0].masses: must be a list of 4 numbers, got [1, 2, 3]"),
    (("solar_panel", 0, "root"), "origin", "solar_panel[0].root: must be a list of 3 numbers, got 'origin'"),
    (("solar_panel", 0, "axis"), [0, 0, 0], "solar_panel[0].axis: must be a nonzero vector, got [0, 0, 0]"),
    (("solar_panel", 0, "normal"), [0.0, 0.0, 0.0], "solar_panel[0].normal: must be a nonzero vector, got [0.0, 0.0, 0.0]"),
    (("solar_panel", 0, "normal"), [1, 1e-5, 0], "solar_panel[0].normal: must be perpendicular to axis"),
    (("solar_panel", 0, "drive_angle_deg"), float("nan"), "solar_panel[0].drive_angle_deg: must be finite, got nan"),
    (("solar_panel", 0, "lengths", 0), 0, "solar_panel[0].lengths[0]: must be > 0, got 0"),
    (("solar_panel", 0, "lengths", 1), -2.4, "solar_panel[0].lengths[1]: must be > 0, got -2.4"),
    (("solar_panel", 0, "lengths", 2), 0, "solar_panel[0].lengths[2]: must be nonzero, got 0"),
    (("solar_panel", 0, "lengths", 3), 0.0, "solar_panel[0].lengths[3]: must be nonzero, got 0.0"),
    (("solar_panel", 0, "bending", 1), -1, "solar_panel[0].bending[1]: must be >= 0, got -1"),
    (("solar_panel", 0, "torsion"), -1, "solar_panel[0].torsion: must be >= 0, got -1"),
    (("solar_panel", 0, "mases"), [1, 1, 1, 1], "solar_panel[0].mases: unknown key; did you mean 'masses'?"),
    (("solar_panel", 0, "torsion"), DELETE, "solar_panel[0].torsion: required key missing"),
    (("solar_panel", 0, "name"), "7", "solar_panel[0].name: '7' reads as an index"),
    (("solar_panel", 0, "name"), "*", "solar_panel[0].name: '*' reads as an index"),
    (("solar_panel", 0, "name"), 3, "solar_panel[0].name: must be a non-empty string, got 3"),
    (("platform", 0, "axis"), [0, 0, 0], "platform[0].axis: must be a nonzero vector, got [0, 0, 0]"),
    (("platform", 0, "length"), 0, "platform[0].length: must be > 0, got 0"),
    (("platform", 0, "bending"), -1, "platform[0].bending: must be >= 0, got -1"),
    (("platform", 0, "torsion"), -1, "platform[0].torsion: must be >= 0, got -1"),
    (("platform", 0, "mass"), 0, "platform[0].mass: must be > 0, got 0"),
    (("platform", 0, "inertia"), [[1, 0, 0], [0, 1, 0], [0, 0, -0.5]], "platform[0].inertia: must be positive semi-definite"),
    (("platform", 0, "inertia"), [[1, 0, 0], [0, 1, 0], [0, 0, 3]], "platform[0].inertia: principal moments"),
    (("platform", 0, "inertia"), [[1, 0.5, 0], [0, 1, 0], [0, 0, 1]], "platform[0].inertia: not symmetric"),
    (("platform", 0, "offset"), [0, 0], "platform[0].offset: must be a list of 3 numbers"),
    (("hinged_panel", 0, "hinge_axis"), [0, 0, 0], "hinged_panel[0].hinge_axis: must be a nonzero vector"),
    (("hinged_panel", 0, "mass"), -100, "hinged_panel[0].mass: must be > 0, got -100"),
    (("hinged_panel", 0, "stiffness"), -300, "hinged_panel[0].stiffness: must be >= 0, got -300"),
    (("hinged_panel", 0, "inertia"), [[1, 0, 0], [0, -1, 0], [0, 0, 1]], "hinged_panel[0].inertia: must be positive semi-definite"),
    (("hinged_panel", 0, "arm"), [0, "x", 0], "hinged_panel[0].arm[1]: must be a finite real number, got 'x'"),
    (("solar_panels",), [], "solar_panels: unknown key; did you mean 'solar_panel'?"),
    (("hub",), DELETE, "hub: required table missing"),
    (("hub",), [MINIMAL_HUB], "hub: must be a table ([hub])"),
    (("platform",), {"mass": 1}, "platform: must be an array of tables ([[platform]]), got a table"),
    (("hinged_panel", 0), 5, "hinged_panel[0]: must be a table ([[hinged_panel]]), got 5"),
]


@pytest.mark.parametrize("keys, value, message", RULES, ids=[m.split(":")[0] + ":" + m.split(":")[1][:24] for *_, m in RULES])
def test_validation_message(keys, value, message):
    assert message in error_of(mutated(keys, value))


def test_error_paths_point_at_the_right_element():
    d = example()
    d["solar_panel"].append(dict(d["solar_panel"][0], name="wing-y", masses=[20, 20, -3, 10]))
    with pytest.raises(ModelError) as info:
        Spacecraft.from_dict(d)
    assert info.value.path == "solar_panel[1].masses[2]"
    assert str(info.value) == "solar_panel[1].masses[2]: must be > 0, got -3"


def test_massless_twist_rejected_and_allowed_with_any_twist_stiffness():
    d = mutated(("solar_panel", 0, "torsion"), 0)
    d["solar_panel"][0]["bending"] = [2000, 2000, 0, 0]
    message = error_of(d)
    assert message.startswith("solar_panel[0].torsion: ")
    assert "neither" not in message and "give torsion > 0 or bending[2] or bending[3] > 0" in message
    for bending in ([2000, 2000, 1, 0], [2000, 2000, 0, 1]):
        d["solar_panel"][0]["bending"] = bending
        Spacecraft.from_dict(d)
    d["solar_panel"][0]["bending"] = [2000, 2000, 0, 0]
    d["solar_panel"][0]["torsion"] = 1e-3
    Spacecraft.from_dict(d)


def test_normal_perpendicularity_tolerance():
    # |a.n| <= 1e-6 |a||n| passes, just above fails.
    Spacecraft.from_dict(mutated(("solar_panel", 0, "normal"), [1, 0.9e-6, 0]))
    with pytest.raises(ModelError, match="perpendicular"):
        Spacecraft.from_dict(mutated(("solar_panel", 0, "normal"), [1, 1.1e-6, 0]))


def test_hinged_panel_needs_a_mass_moment_about_its_hinge():
    d = mutated(("hinged_panel", 0, "arm"), [0, 2.0, 0])  # parallel to the hinge axis
    d["hinged_panel"][0]["inertia"] = [[4, 0, 0], [0, 0, 0], [0, 0, 4]]  # h^T I h = 0
    message = error_of(d)
    assert message.startswith("hinged_panel[0].arm: the panel has no mass moment about its hinge")
    assert "move the centre of mass off the hinge line" in message
    d["hinged_panel"][0]["inertia"] = [[4, 0, 0], [0, 1e-3, 0], [0, 0, 4]]  # a thin panel on its axis
    Spacecraft.from_dict(d)
    d["hinged_panel"][0]["inertia"] = [[0, 0, 0], [0, 0, 0], [0, 0, 0]]
    d["hinged_panel"][0]["arm"] = [1e-3, 2.0, 0]  # a point mass just off the hinge line
    Spacecraft.from_dict(d)
    d["hinged_panel"][0]["arm"] = [0, 0, 0]
    assert "no mass moment" in error_of(d)


def test_inertia_tolerances():
    hub = {"mass": 1, "inertia": [[1, 0, 0], [0, 1, 0], [0, 0, 2 * (1 + 0.5e-9)]]}
    Spacecraft.from_dict({"hub": hub})  # triangle equality within 1e-9 (a flat plate)
    hub["inertia"][2][2] = 2 * (1 + 2e-9)
    with pytest.raises(ModelError, match="triangle"):
        Spacecraft.from_dict({"hub": hub})
    hub["inertia"] = [[4, 1, 0], [1 + 1e-9, 4, 0], [0, 0, 4]]  # asymmetry 2.5e-10 of the largest entry
    Spacecraft.from_dict({"hub": hub})
    hub["inertia"][1][0] = 1 + 1e-8
    with pytest.raises(ModelError, match="not symmetric"):
        Spacecraft.from_dict({"hub": hub})
    point_mass = mutated(("platform", 0, "inertia"), [[0, 0, 0], [0, 0, 0], [0, 0, 0]])
    assert Spacecraft.from_dict(point_mass).platforms[0].inertia == ((0.0,) * 3,) * 3


def test_numbers_accepted():
    d = mutated(("hub", "mass"), np.float32(2.5))
    d["hub"]["inertia"] = np.diag([3, 4, 5]).astype(np.int64)
    sc = Spacecraft.from_dict(d)
    assert sc.hub.mass == 2.5 and type(sc.hub.mass) is float
    assert sc.hub.inertia[2] == (0.0, 0.0, 5.0)


def test_unknown_keys_without_a_close_match_list_the_valid_ones():
    message = error_of(mutated(("platform", 0, "zzz"), 1))
    assert message.startswith("platform[0].zzz: unknown key; expected one of: ")
    assert "'attach'" in message and "'offset'" in message


def test_duplicate_names():
    d = example()
    d["platform"][0]["name"] = "wing+y"
    assert error_of(d) == "platform[0].name: duplicate name 'wing+y' (also solar_panel[0])"
    d = example()
    d["hinged_panel"][0]["name"] = "hub"
    assert error_of(d) == "hinged_panel[0].name: duplicate name 'hub' (also the hub)"
    d = example()
    del d["solar_panel"][0]["name"]
    d["platform"][0]["name"] = "solar_panel[0]"  # collides with a default name
    assert "duplicate name 'solar_panel[0]'" in error_of(d)


def test_top_level_must_be_a_table():
    with pytest.raises(ModelError, match="must be a table"):
        Spacecraft.from_dict([1, 2])


# -- with_values -----------------------------------------------------------------------


def test_with_values():
    d = example()
    d["solar_panel"].append(dict(d["solar_panel"][0], name="wing-y"))
    sc = Spacecraft.from_dict(d)
    new = sc.with_values({
        "solar_panel[*].lengths[0]": 3,
        "solar_panel[wing-y].torsion": 10.0,
        "hub.inertia[0][1]": 1.5,
        "platform[0].offset": (1, 2, 3),
        "spacecraft.translation": "locked",
        "hinged_panel[radiator].name": "rad",
    })
    assert [p.lengths[0] for p in new.solar_panels] == [3.0, 3.0]
    assert [p.torsion for p in new.solar_panels] == [300.0, 10.0]
    assert new.hub.inertia[0][1] == new.hub.inertia[1][0] == 1.5
    assert new.platforms[0].offset == (1.0, 2.0, 3.0)
    assert new.translation == "locked" and new.hinged_panels[0].name == "rad"
    assert sc.solar_panels[0].lengths[0] == 2.5  # the original is untouched
    assert new.with_values({}) == new


def test_with_values_revalidates_and_checks_paths():
    sc = Spacecraft.from_dict(example())
    with pytest.raises(ModelError, match=r"^solar_panel\[0\]\.masses\[1\]: must be > 0, got -1$"):
        sc.with_values({"solar_panel[0].masses[1]": -1})
    with pytest.raises(ModelError, match="did you mean 'masses'"):
        sc.with_values({"solar_panel[0].mass[1]": 1})
    with pytest.raises(ModelError, match="give every index"):
        sc.with_values({"hub.inertia[0]": [1, 2, 3]})
    with pytest.raises(ModelError, match=r"^hub\.inertia\[0\]\[0\]: cannot set an entry of 'big'$"):
        sc.with_values({"hub.inertia": "big", "hub.inertia[0][0]": 1})
    with pytest.raises(ModelError, match="perpendicular"):
        sc.with_values({"solar_panel[0].axis": [1, 0, 0]})
    turned = sc.with_values({"solar_panel[0].axis": [0, 0, 1], "solar_panel[0].normal": [1, 0, 0]})
    assert turned.solar_panels[0].axis == (0.0, 0.0, 1.0)


@pytest.mark.parametrize("factor, accepted", [(0.5, True), (2.0, False)])
def test_python_validation_and_the_core_share_the_perpendicularity_tolerance(factor, accepted):
    """A panel normal ``factor`` × PERPENDICULAR_RTOL off perpendicular (in
    cos(angle)): Python's validation (from_dict) and the core's own check (a
    sweep writes the value past the validation) give the same verdict."""
    import flexcraft
    from flexcraft import _core

    sc = flexcraft.examples.load("geo_comsat")
    doc = sc.to_dict()
    assert doc["solar_panel"][0]["axis"] == [0.0, 1.0, 0.0] and doc["solar_panel"][0]["normal"] == [1.0, 0.0, 0.0]
    tilt = factor * _core.PERPENDICULAR_RTOL
    doc["solar_panel"][0]["normal"] = [1.0, tilt, 0.0]
    sweep = {"solar_panel[0].normal[1]": [tilt]}
    if accepted:
        Spacecraft.from_dict(doc)
        flexcraft.portrait(sc, sweep, axis="z", progress=False)
    else:
        with pytest.raises(ModelError, match=r"solar_panel\[0\].normal: must be perpendicular"):
            Spacecraft.from_dict(doc)
        with pytest.raises(ModelError, match=r"solar_panel\[0\].normal: must be perpendicular"):
            flexcraft.portrait(sc, sweep, axis="z", progress=False)
