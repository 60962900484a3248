"""Small spacecraft built in code for tests: dict builders, a rigid rotation, and the
loop tests' craft with its controller."""

from __future__ import annotations

import copy

import numpy as np
from hypothesis import strategies as st

import flexcraft
from flexcraft.control import LinearController


def example() -> dict:
    """One named element of each panel kind on a diagonal hub, every optional field
    set: the craft of the schema and parameter-path tests."""
    return {
        "spacecraft": {"name": "example", "translation": "free"},
        "hub": {"mass": 1000.0, "inertia": [[900, 0, 0], [0, 800, 0], [0, 0, 600]]},
        "solar_panel": [{
            "name": "wing+y", "root": [0, 1.0, 0], "axis": [0, 1, 0], "normal": [1, 0, 0], "drive_angle_deg": 30.0,
            "masses": [20, 21, 10, 11], "lengths": [2.5, 2.4, 1.0, -1.1], "bending": [2000, 2001, 500, 501],
            "torsion": 300,
        }],
        "platform": [{
            "name": "antenna", "attach": [0, 0, 1.0], "axis": [0, 0, 1], "length": 1.5, "bending": 5000,
            "torsion": 3000, "mass": 50, "inertia": [[5, 0, 0], [0, 6, 0], [0, 0, 8]], "offset": [0.1, 0.2, 0.3],
        }],
        "hinged_panel": [{
            "name": "radiator", "hinge": [1.0, 0, 0], "hinge_axis": [0, 1, 0], "arm": [1.5, 0, 0], "mass": 100,
            "inertia": [[33.3, 0, 0], [0, 75, 0], [0, 0, 108.3]], "stiffness": 300,
        }],
    }


def hub(mass=800.0, inertia=((600.0, 12.0, -5.0), (12.0, 500.0, 8.0), (-5.0, 8.0, 450.0))):
    return {"mass": mass, "inertia": [list(r) for r in inertia]}


def solar_panel(root=(0.1, 1.0, 0.0), axis=(0.0, 1.0, 0.0), normal=(1.0, 0.0, 0.0), drive=30.0, **kw):
    d = {
        "root": list(root), "axis": list(axis), "normal": list(normal), "drive_angle_deg": drive,
        "masses": [20.0, 18.0, 9.0, 8.0], "lengths": [2.5, 2.4, 1.0, -0.9],
        "bending": [2000.0, 1800.0, 500.0, 450.0], "torsion": 300.0,
    }
    d.update(kw)
    return d


def platform(**kw):
    d = {
        "attach": [0.2, 0.1, 1.0], "axis": [0.0, 0.2, 1.0], "length": 1.5, "bending": 5000.0,
        "torsion": 3000.0, "mass": 50.0, "inertia": [[5.0, 0, 0], [0, 6.0, 0], [0, 0, 8.0]],
        "offset": [0.1, 0.0, 0.3],
    }
    d.update(kw)
    return d


def hinged_panel(**kw):
    d = {
        "hinge": [1.0, 0.0, -0.3], "hinge_axis": [0.0, 1.0, 0.0], "arm": [1.5, 0.0, 0.1],
        "mass": 30.0, "inertia": [[3.0, 0, 0], [0, 7.0, 0], [0, 0, 9.0]], "stiffness": 300.0,
    }
    d.update(kw)
    return d


def mixed(translation="free"):
    """A lopsided craft with every element kind and products of inertia."""
    return {
        "spacecraft": {"name": "mixed", "translation": translation},
        "hub": hub(),
        "solar_panel": [
            solar_panel(),
            solar_panel(root=(0.0, -1.1, 0.2), axis=(0.0, -1.0, 0.1), drive=-15.0,
                        masses=[21.0, 17.0, 10.0, 9.0], lengths=[2.6, 2.3, 0.9, -1.0]),
        ],
        "platform": [platform()],
        "hinged_panel": [hinged_panel()],
    }


_VECTORS = {
    "solar_panel": ("root", "axis", "normal"),
    "platform": ("attach", "axis", "offset"),
    "hinged_panel": ("hinge", "hinge_axis", "arm"),
}


def rotated(doc: dict, r: np.ndarray) -> dict:
    """The same craft turned rigidly by rotation matrix ``r`` (vectors r·v, tensors r I rᵀ)."""
    out = copy.deepcopy(doc)
    out["hub"]["inertia"] = (r @ np.array(doc["hub"]["inertia"]) @ r.T).tolist()
    for kind, keys in _VECTORS.items():
        for el in out.get(kind, []):
            for key in keys:
                if key in el:
                    el[key] = (r @ np.array(el[key], dtype=float)).tolist()
            if "inertia" in el:
                el["inertia"] = (r @ np.array(el["inertia"]) @ r.T).tolist()
    return out


def rotation(axis, angle) -> np.ndarray:
    """Rotation matrix about ``axis`` by ``angle`` (rad), Rodrigues' formula."""
    a = np.asarray(axis, dtype=float)
    a = a / np.linalg.norm(a)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


vec = st.lists(st.floats(-2, 2, allow_nan=False), min_size=3, max_size=3)
nonzero = vec.filter(lambda v: np.linalg.norm(v) > 0.3)


@st.composite
def random_craft(draw):
    """Random valid spacecraft documents: hinged panels, platforms, maybe a solar panel."""
    doc = {"spacecraft": {"translation": draw(st.sampled_from(["free", "locked"]))},
           "hub": hub(mass=draw(st.floats(50, 5000)),
                      inertia=np.diag(draw(st.lists(st.floats(50, 100), min_size=3, max_size=3))).tolist())}
    doc["hinged_panel"] = [
        hinged_panel(hinge=draw(vec), hinge_axis=draw(nonzero), arm=draw(nonzero), mass=draw(st.floats(0.5, 100)),
                     stiffness=draw(st.floats(1, 1e4)))
        for _ in range(draw(st.integers(0, 3)))
    ]
    doc["platform"] = [platform(attach=draw(vec), axis=draw(nonzero), mass=draw(st.floats(1, 200)),
                                bending=draw(st.floats(10, 1e5)), offset=draw(vec))
                       for _ in range(draw(st.integers(0, 2)))]
    if draw(st.booleans()):
        doc["solar_panel"] = [solar_panel(drive=draw(st.floats(-180, 180)))]
    return doc


def geo_yaw_pd():
    """geo_comsat and the PD with a second-order roll-off its loop tests close about
    yaw: a 0.05 rad/s bandwidth, damping 0.7 on the rigid inertia."""
    sc = flexcraft.examples.load("geo_comsat")
    j = flexcraft.modal_model(sc, axis="z").inertia
    return sc, LinearController.from_bandwidth(j, 0.05, 0.7, rolloff=(2, 0.5))
