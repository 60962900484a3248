"""The [[modal_appendage]] element: FE-style modal tables against the beam element."""

import json

import numpy as np
import pytest
import scipy.linalg

import flexcraft
from flexcraft.errors import ModelError
from flexcraft.paths import resolve
from flexcraft.spacecraft import Spacecraft, load, loads

HUB = {"mass": 40.0, "inertia": [[30.0, 1.0, -2.0], [1.0, 25.0, 0.5], [-2.0, 0.5, 20.0]]}
BEAM = {"length": 2.0, "mass_per_length": 3.0, "bending": 5.0, "bending_2": 9.0, "tip_mass": 0.8, "elements": 6}
# Appendage frame: x along the boom, y its bending normal; rows in the body frame.
C = np.array([[0.0, 0.6, 0.8], [0.0, -0.8, 0.6], [1.0, 0.0, 0.0]])
ATTACH = [0.4, 0.3, -0.2]


def fe_export():
    """What an FE tool reports for the boom in its own frame, root at the origin."""
    sc = Spacecraft.from_dict({"hub": {"mass": 1.0, "inertia": np.eye(3)},
                               "beam": [dict(BEAM, root=[0, 0, 0], axis=[1, 0, 0], normal=[0, 1, 0])]})
    lm = flexcraft.lagrange_model(sc, translation="free")
    m_ee, k_ee, m_re = lm.mass[6:, 6:], lm.stiffness[6:, 6:], lm.mass[:6, 6:]
    lam, phi = scipy.linalg.eigh(k_ee, m_ee)  # mass-normalised
    gamma = np.vstack([m_re[3:6] @ phi, m_re[0:3] @ phi])  # rows Tx..Tz, Rx..Rz
    mu, length, tip = BEAM["mass_per_length"], BEAM["length"], BEAM["tip_mass"]
    mass = mu * length + tip
    x = (mu * length**2 / 2 + tip * length) / mass
    i_cm = mu * length**3 / 12 + mu * length * (length / 2 - x) ** 2 + tip * (length - x) ** 2
    return np.sqrt(lam) / (2 * np.pi), gamma, mass, [x, 0.0, 0.0], np.diag([0.0, i_cm, i_cm])


def reference():
    beam = dict(BEAM, root=ATTACH, axis=C[0].tolist(), normal=C[1].tolist())
    return Spacecraft.from_dict({"hub": HUB, "beam": [beam]})


def write_csv(path, freqs, gamma):
    rows = ["# boom, cantilevered modes about the root, appendage frame", "mode,frequency_hz,Tx,Ty,Tz,Rx,Ry,Rz"]
    rows += [",".join([str(i + 1), repr(float(f)), *(repr(float(g)) for g in gamma[:, i])])
             for i, f in enumerate(freqs)]
    path.write_text("\n".join(rows) + "\n")


def toml(mass, com, inertia, extra):
    return f"""
[hub]
mass = {HUB['mass']}
inertia = {HUB['inertia']}
[[modal_appendage]]
name = "boom"
attach = {ATTACH}
orientation = {C.tolist()}
mass = {mass!r}
center_of_mass = {com}
inertia = {inertia.tolist()}
{extra}
"""


def test_all_modes_from_a_csv_table_reproduce_the_beam(tmp_path):
    freqs, gamma, mass, com, inertia = fe_export()
    write_csv(tmp_path / "boom_modes.csv", freqs, gamma)
    (tmp_path / "craft.toml").write_text(toml(mass, com, inertia, 'modes_file = "boom_modes.csv"'))
    sc = load(tmp_path / "craft.toml")
    assert sc.modal_appendages[0].n_elastic == len(freqs) == 24
    for axis in ("x", "y", "z"):
        a, b = flexcraft.modal_model(reference(), axis=axis), flexcraft.modal_model(sc, axis=axis)
        np.testing.assert_allclose(b.omega, a.omega, rtol=1e-9)
        np.testing.assert_allclose(b.k, a.k, rtol=1e-7, atol=1e-10 * a.k.sum())
        assert b.inertia == pytest.approx(a.inertia, rel=1e-12)
    # The file reference is resolved at load time; the TOML round trip is inline.
    assert loads(sc.to_toml()) == sc


def test_truncated_mode_sets_converge_from_above(tmp_path):
    freqs, gamma, mass, com, inertia = fe_export()
    full = flexcraft.modal_model(reference(), axis="z")
    order = np.argsort(freqs)
    previous = np.inf
    for m in (2, 4, 8, 24):
        keep = order[:m]
        data = {"frequencies_hz": freqs[keep].tolist(), "participation": gamma[:, keep].tolist(),
                "mass": mass, "center_of_mass": com, "inertia": inertia.tolist()}
        (tmp_path / "modes.json").write_text(json.dumps(data))
        d = {"hub": HUB, "modal_appendage": [{"attach": ATTACH, "orientation": C, "modes_file": "modes.json"}]}
        w1 = flexcraft.modal_model(Spacecraft.from_dict(d, directory=tmp_path), axis="z").omega[0]
        # Monotone up to the eigensolvers' accuracy on the lowest mode of a
        # stiff beam (ε·ω²_max/ω²_min ≈ 1e-11 relative).
        assert full.omega[0] <= w1 * (1 + 1e-10) <= previous * (1 + 1e-10)
        previous = w1
    assert previous == pytest.approx(full.omega[0], rel=1e-9)


def test_paths_and_portrait_reach_the_modal_table():
    freqs, gamma, mass, com, inertia = fe_export()
    keep = np.argsort(freqs)[:3]
    sc = Spacecraft.from_dict({"hub": HUB, "modal_appendage": [{
        "attach": ATTACH, "orientation": C, "mass": mass, "center_of_mass": com, "inertia": inertia,
        "frequencies_hz": freqs[keep], "participation": gamma[:, keep]}]})
    assert resolve(sc, "modal_appendage[0].frequencies_hz[2]") == (10 + 25 + 2,)
    assert resolve(sc, "modal_appendage[0].participation[5][1]") == (10 + 25 + 3 + 5 * 3 + 1,)
    with pytest.raises(ModelError, match=r"index 3 out of range"):
        resolve(sc, "modal_appendage[0].frequencies_hz[3]")
    f0 = freqs[keep][0]
    p = flexcraft.portrait(sc, {"modal_appendage[0].frequencies_hz[0]": [f0, 2 * f0]}, axis="z", progress=False)
    assert p.omega[1, 0] > p.omega[0, 0]


BASE = {"attach": [0, 0, 0], "mass": 2.0, "center_of_mass": [0, 0, 0],
        "inertia": [[0.1, 0, 0], [0, 0.2, 0], [0, 0, 0.2]], "frequencies_hz": [0.5],
        "participation": [[0], [1.4], [0], [0], [0], [0]]}


@pytest.mark.parametrize(
    ("key", "value", "message"),
    [
        ("orientation", [[2, 0, 0], [0, 1, 0], [0, 0, 1]], "modal_appendage[0].orientation: must be a rotation matrix"),
        ("orientation", [[1, 0, 0], [0, 1, 0], [0, 0, -1]], "modal_appendage[0].orientation: must be a rotation matrix"),
        ("frequencies_hz", [0.0], "modal_appendage[0].frequencies_hz[0]: must be > 0, got 0.0"),
        ("frequencies_hz", [], "modal_appendage[0].frequencies_hz: must be a non-empty list"),
        ("participation", [[0], [1.4], [0]], "modal_appendage[0].participation: must be 6 rows"),
        ("participation", [[0], [1.4, 0], [0], [0], [0], [0]],
         "modal_appendage[0].participation[1]: must be a list of 1 numbers"),
        ("participation", [[0], [1.5], [0], [0], [0], [0]],
         "modal_appendage[0].participation: the modes' effective mass exceeds the appendage's rigid mass "
         "(mostly along Ty"),
        ("mass", 0, "modal_appendage[0].mass: must be > 0, got 0"),
        ("modes_file", "nowhere.csv", "modal_appendage[0].modes_file: no such file"),
    ],
)
def test_bad_values_name_their_path(key, value, message):
    d = {"hub": HUB, "modal_appendage": [dict(BASE, **{key: value})]}
    if key == "modes_file":
        del d["modal_appendage"][0]["frequencies_hz"], d["modal_appendage"][0]["participation"]
    with pytest.raises(ModelError) as err:
        Spacecraft.from_dict(d)
    assert str(err.value).startswith(message), str(err.value)


def test_bad_tables_name_file_row_and_column(tmp_path):
    f = tmp_path / "m.csv"
    f.write_text("frequency_hz,Tx,Ty,Tz,Rx,Ry\n0.5,0,0,0,0,0\n")
    with pytest.raises(ModelError, match=r"missing column 'Rz'"):
        flexcraft.read_modes(f)
    f.write_text("frequency_hz,Tx,Ty,Tz,Rx,Ry,Rz\n# a comment\n0.5,0,x,0,0,0,0\n")
    with pytest.raises(ModelError, match=r"line 3, Ty: must be a number, got 'x'"):
        flexcraft.read_modes(f)
    g = tmp_path / "m.json"
    g.write_text(json.dumps({"frequencies_hz": [1.0], "participation": [[0]] * 6, "damping": 0.01}))
    with pytest.raises(ModelError, match=r"m\.json\.damping: unknown key"):
        flexcraft.read_modes(g)
    with pytest.raises(ModelError, match=r"must end in \.csv or \.json"):
        flexcraft.read_modes(tmp_path / "m.txt")
    d = {"hub": HUB, "modal_appendage": [dict(BASE, modes_file=str(g))]}
    with pytest.raises(ModelError, match=r"frequencies_hz: given both inline and in modes_file"):
        Spacecraft.from_dict(d)


def test_the_core_checks_what_a_sweep_can_break():
    # Python validated the file; a sweep can still push the factors past the mass.
    sc = Spacecraft.from_dict({"hub": HUB, "modal_appendage": [BASE]})
    with pytest.raises(ModelError, match=r"participation: the modes' effective mass exceeds"):
        flexcraft.portrait(sc, {"modal_appendage[0].participation[1][0]": [1.0, 1.6]}, axis="z", progress=False)
