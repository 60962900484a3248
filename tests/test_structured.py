"""The structured eigen-solver (hybrid coordinates, secular equation) against
the dense route: same ω, k, participation, clusters, on every example, on
random spacecraft and on rings of identical appendages."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

import flexcraft
from craft import hinged_panel, hub, mixed, random_craft, solar_panel
from flexcraft import ModelError, Spacecraft, _core


def _raw(sc, solver, shapes=False):
    return _core.structured_modal(sc.native(), 1e-9, solver, shapes)


def assert_same(sc):
    """ω to 1e-10 relative, k per axis to 1e-9 (absolute near zero), same clusters."""
    a = flexcraft.modal_model(sc, None, solver="structured")
    b = flexcraft.modal_model(sc, None, solver="dense")
    np.testing.assert_allclose(a.omega, b.omega, rtol=1e-10, atol=0)
    np.testing.assert_allclose(a.inertia, b.inertia, rtol=1e-12)
    assert a.clusters == b.clusters
    # Outside clusters each mode's three-axis k; inside, the basis-free Σ L Lᵀ
    # (with equal singular values the canonical basis itself is not unique).
    single = np.ones(a.n_modes, dtype=bool)
    for lo, hi in a.clusters:
        single[lo:hi] = False
        pa, pb = a.participation[lo:hi], b.participation[lo:hi]
        np.testing.assert_allclose(pa.T @ pa, pb.T @ pb, rtol=1e-9, atol=1e-9 * np.abs(b.participation).max() ** 2)
    np.testing.assert_allclose(a.k[single], b.k[single], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(a.mechanism_k, b.mechanism_k, rtol=1e-9, atol=1e-9)
    for axis in "xyz":
        sa, sb = flexcraft.modal_model(sc, axis, solver="structured"), flexcraft.modal_model(sc, axis, solver="dense")
        np.testing.assert_allclose(sa.k, sb.k, rtol=1e-9, atol=1e-9)
        # 1 + Σk = J_α/J_hf,α holds for the structured route on its own.
        assert 1 + sa.k.sum() + sa.mechanism_k.sum() == pytest.approx(1 + sb.k.sum() + sb.mechanism_k.sum(), rel=1e-10)


@pytest.mark.parametrize("name", flexcraft.examples.names())
def test_bundled_examples_agree_with_the_dense_route(name):
    assert_same(flexcraft.examples.load(name))


@pytest.mark.parametrize("translation", ["free", "locked"])
def test_every_element_kind_agrees(translation):
    assert_same(Spacecraft.from_dict(mixed(translation)))


def ring(n, translation="free"):
    panels = []
    for i in range(n):
        a = 2 * np.pi * i / n
        c, s = np.cos(a), np.sin(a)
        panels.append(hinged_panel(hinge=[c, s, 0.0], hinge_axis=[-s, c, 0.0], arm=[1.5 * c, 1.5 * s, 0.0],
                                   inertia=[[5.0, 0, 0], [0, 5.0, 0], [0, 0, 5.0]]))
    return Spacecraft.from_dict({"spacecraft": {"translation": translation},
                                 "hub": hub(inertia=((600.0, 0, 0), (0, 600.0, 0), (0, 0, 800.0))),
                                 "hinged_panel": panels})


@pytest.mark.parametrize("translation", ["free", "locked"])
def test_identical_appendages_give_a_zero_k_family(translation):
    # N identical hinged panels: one constrained frequency of multiplicity N,
    # at most d of its combinations couple to the hub, the rest have k = 0.
    n = 10
    sc = ring(n, translation)
    assert_same(sc)
    m = flexcraft.modal_model(sc, None, solver="structured")
    decoupled = np.sum(np.abs(m.participation).max(axis=1) < 1e-12)
    assert decoupled >= n - (6 if translation == "free" else 3)
    # They sit exactly at the hub-fixed frequency ω_c² = c/(m |h × d|² + hᵀIh).
    p = hinged_panel()
    omega_c2 = p["stiffness"] / (p["mass"] * 1.5**2 + 5.0)
    assert np.any(np.isclose(m.omega**2, omega_c2, rtol=1e-12))


@pytest.mark.parametrize("split", [1e-6, 1e-4, 1e-2])
def test_nearly_identical_appendages_agree_with_the_dense_route(split):
    # Stiffnesses a relative `split` apart: distinct rank-one poles (not merged,
    # not deflated) with their roots packed between them, where the branch counts
    # and the inverse-iteration eigenpairs of T are hardest to tell apart. (Below
    # ~1e-7 the modes themselves are ill-determined in any solver: a split of 1e-9
    # gives a pair 1.4e-9 apart whose individual k differ by 1e-7 between routes.)
    sc = ring(8)
    doc = sc.to_dict()
    for i, panel in enumerate(doc["hinged_panel"]):
        panel["stiffness"] = panel["stiffness"] * (1.0 + split * i)
    assert_same(Spacecraft.from_dict(doc))


def bench_craft(n_panels=24, translation="free"):
    """The benchmark's craft (benches/bench_structured.py): different solar panels around a hub."""
    panels = []
    for i in range(n_panels):
        a = 2 * np.pi * (i + 0.37 * (i % 3)) / n_panels
        c, s, f = float(np.cos(a)), float(np.sin(a)), 1.0 + 0.3 * ((i * 7919) % 101) / 101
        panels.append(solar_panel(root=(c, s, 0.1 * (i % 5)), axis=(c, s, 0.0), normal=(0.0, 0.0, 1.0),
                                  drive=10.0 * (i % 7), masses=[20 * f, 18.0, 9 / f, 8.0],
                                  lengths=[2.5 * f, 2.4, 1.0, -0.9 * f], bending=[2000.0, 1800 * f, 500.0, 450.0],
                                  torsion=300 / f))
    return Spacecraft.from_dict({"spacecraft": {"translation": translation}, "hub": hub(), "solar_panel": panels})


def test_many_distinct_panels_agree_with_the_dense_route():
    # 96 roots started from one-pole models.
    assert_same(bench_craft())


CAPPED_RUN = """
import sys, numpy as np, flexcraft
from flexcraft import _core
sys.path.insert(0, sys.argv[2])
from test_structured import kernel_results
np.savez(sys.argv[1], kernels=_core.STRUCTURED_KERNELS, **kernel_results())
"""


def kernel_results():
    """ω and k of the bench craft (free hub: d = 6; locked: d = 3), one cold solution and a continued line."""
    out = {}
    for translation in ("free", "locked"):
        sc = bench_craft(20, translation)
        m = flexcraft.modal_model(sc, None, solver="structured")
        out[f"{translation}_omega"], out[f"{translation}_k"] = m.omega, m.k
        p = flexcraft.portrait(sc, {"hub.inertia[2][2]": np.linspace(430.0, 470.0, 40)}, axis=None, progress=False,
                               solver="structured", threads=1)
        out[f"{translation}_line_omega"], out[f"{translation}_line_k"] = p.omega, p.k
    return out


@pytest.mark.parametrize("cap", ["avx2", "portable"])
def test_every_kernel_route_gives_the_same_roots(tmp_path, cap):
    # The same solutions in a process whose kernels FLEXCRAFT_KERNELS caps (AVX2,
    # or the portable matrix products) as here (the best this CPU has): all
    # evaluate T to its rounding, so their roots agree to it.
    import os
    import pathlib
    import subprocess
    import sys

    out = tmp_path / "capped.npz"
    env = dict(os.environ, FLEXCRAFT_KERNELS=cap)
    here = str(pathlib.Path(__file__).parent)
    subprocess.run([sys.executable, "-c", CAPPED_RUN, str(out), here], env=env, check=True, timeout=300)
    capped, native = np.load(out), kernel_results()
    # Capped at most to the cap (a CPU without AVX2 runs the portable route).
    assert str(capped["kernels"]) in ({cap, "portable"} if cap == "avx2" else {"portable"})
    for name, value in native.items():
        if name.endswith("omega"):
            np.testing.assert_allclose(value, capped[name], rtol=1e-13, atol=0, err_msg=name)
        else:
            np.testing.assert_allclose(value, capped[name], rtol=1e-11, atol=1e-13, err_msg=name)


def test_shapes_match_the_dense_route_for_separated_modes():
    sc = flexcraft.examples.load("geo_comsat")
    a, b = _raw(sc, "structured", shapes=True), _raw(sc, "dense", shapes=True)
    assert a["solver"] == "structured" and b["solver"] == "dense"
    assert a["shapes"].shape == b["shapes"].shape
    w2 = b["omega"] ** 2
    gaps = np.diff(w2) / w2[1:]
    for i in range(len(w2)):
        if (i == 0 or gaps[i - 1] > 1e-6) and (i == len(w2) - 1 or gaps[i] > 1e-6):
            np.testing.assert_allclose(a["shapes"][:, i], b["shapes"][:, i], atol=1e-8 * np.abs(b["shapes"][:, i]).max())
    assert _raw(sc, "structured")["shapes"].shape == (0, len(w2))


def test_auto_chooses_by_size():
    assert _raw(flexcraft.examples.load("eo_smallsat"), "auto")["solver"] == "dense"
    big = Spacecraft.from_dict({"hub": hub(), "solar_panel": [
        solar_panel(root=(np.cos(a), np.sin(a), 0.0), axis=(np.cos(a), np.sin(a), 0.0), normal=(0.0, 0.0, 1.0),
                    lengths=[2.5 + 0.01 * i, 2.4, 1.0, -0.9])
        for i, a in enumerate(np.linspace(0, 2 * np.pi, 48, endpoint=False))]})
    assert _raw(big, "auto")["solver"] == "structured"


def test_unknown_solver_is_a_model_error_naming_the_option():
    with pytest.raises(ModelError, match="solver"):
        flexcraft.modal_model(flexcraft.examples.load("eo_smallsat"), "x", solver="fast")


#: Found by a long run: its second mode (ω² 1.2e-6 of the largest) sat just
#: above the dense route's refined range and kept 1.2e-10 in ω there.
JUST_ABOVE_REFINED = {
    "spacecraft": {"translation": "free"},
    "hub": {"mass": 50.0, "inertia": [[50.0, 0.0, 0.0], [0.0, 50.0, 0.0], [0.0, 0.0, 50.0]]},
    "hinged_panel": [
        {"hinge": [0.0, 0.0, 0.0], "hinge_axis": axis, "arm": [0.0, 0.0, 1.0], "mass": 1.0,
         "inertia": [[3.0, 0, 0], [0, 7.0, 0], [0, 0, 9.0]], "stiffness": 1.0}
        for axis in ([0.0, 0.0, 1.0], [0.0, 1.0, 0.0])
    ],
    "platform": [{"attach": [0.0, 0.0, 0.0], "axis": [0.0, 0.0, 1.0], "length": 1.5, "bending": 20154.0,
                  "torsion": 3000.0, "mass": 1.0, "inertia": [[5.0, 0, 0], [0, 6.0, 0], [0, 0, 8.0]],
                  "offset": [0.0, 1.0, 1.0]}],
}


@pytest.mark.filterwarnings("ignore::flexcraft.errors.PlausibilityWarning")  # random craft need not be plausible
@settings(max_examples=30, deadline=None)
@given(random_craft())
@example(JUST_ABOVE_REFINED)
def test_random_spacecraft_agree_with_the_dense_route(doc):
    assert_same(Spacecraft.from_dict(doc))


def _swept(doc):
    """A portrait line through `doc` that moves its poles when it can: a
    platform's bending over a decade, else the hub's (isotropic) inertia."""
    if doc["platform"]:
        b = doc["platform"][0]["bending"]
        return "platform[0].bending", b * np.logspace(-0.5, 0.5, 21)
    return "hub.inertia[0][0]|hub.inertia[1][1]|hub.inertia[2][2]", np.linspace(55.0, 95.0, 21)


#: Found by the continued-portrait test (its two routes disagreed by 1.3e-12 in
#: ω): at platform[0].bending = 115 · 10^0.35 a root sits 3.6e-7 λ below a pole
#: of ‖c‖² ≈ 0.36 (the hinged panel of 402 N·m/rad); its null vector, from T,
#: was off by ~5e-9 along c, and ω by 2.5e-12.
BESIDE_POLE = {'spacecraft': {'translation': 'free'},
 'hub': {'mass': 1104.0, 'inertia': [[50.0, 0.0, 0.0], [0.0, 50.0, 0.0], [0.0, 0.0, 50.0]]},
 'hinged_panel': [{'hinge': [0.0, 0.0, 0.0], 'hinge_axis': [0.0, 0.0, 1.0], 'arm': [0.0, 0.0, 1.0], 'mass': 1.0,
                   'inertia': [[3.0, 0, 0], [0, 7.0, 0], [0, 0, 9.0]], 'stiffness': 1.0},
                  {'hinge': [0.0, 1.0, -1.0], 'hinge_axis': [0.0, 1.0, 0.0], 'arm': [1.125, 0.0, 0.0], 'mass': 17.0,
                   'inertia': [[3.0, 0, 0], [0, 7.0, 0], [0, 0, 9.0]], 'stiffness': 1.0},
                  {'hinge': [-0.828125, -1.140625, 0.125], 'hinge_axis': [0.0, 1.25, 1.0],
                   'arm': [0.0, 0.75, -0.8125], 'mass': 70.0,
                   'inertia': [[3.0, 0, 0], [0, 7.0, 0], [0, 0, 9.0]], 'stiffness': 402.0}],
 'platform': [{'attach': [-1.0, -1.46875, 0.0], 'axis': [0.0, -1.0, 0.0], 'length': 1.5,
               'bending': 115.0, 'torsion': 3000.0, 'mass': 193.0,
               'inertia': [[5.0, 0, 0], [0, 6.0, 0], [0, 0, 8.0]], 'offset': [0.0, 1.0, 0.265625]},
              {'attach': [0.0, 0.9375, 0.0], 'axis': [1.0, 1.875, 0.375], 'length': 1.5, 'bending': 82071.0,
               'torsion': 3000.0, 'mass': 65.0, 'inertia': [[5.0, 0, 0], [0, 6.0, 0], [0, 0, 8.0]],
               'offset': [1.0, -0.125, 0.0]}]}


#: A platform on a light hub: two roots of one interval between poles, 2.7 %
#: apart; a refinement beside the lower pole that stepped beyond T's rounding
#: landed on the other one.
TWO_IN_ONE_INTERVAL = {
    "spacecraft": {"translation": "free"},
    "hub": {"mass": 50.0, "inertia": [[50.0, 0.0, 0.0], [0.0, 50.0, 0.0], [0.0, 0.0, 50.0]]},
    "hinged_panel": [],
    "platform": [{"attach": [0.0, 0.0, 0.0], "axis": [0.0, 1.0, 0.0], "length": 1.5, "bending": 10.0,
                  "torsion": 3000.0, "mass": 1.0, "inertia": [[5.0, 0, 0], [0, 6.0, 0], [0, 0, 8.0]],
                  "offset": [0.0, 0.0, 1.0]}],
}


def _with_bending(doc, bending):
    platforms = [{**doc["platform"][0], "bending": bending}, *doc["platform"][1:]]
    return {**doc, "platform": platforms}


# A mode whose k_y (1.3e-4) is 1e-5 of its k_z (14.7), 5e-4 in ω from its
# neighbour (found by a 100× run): its small component carries k_z's rounding.
SMALL_COMPONENT = {
    "spacecraft": {"translation": "locked"},
    "hub": {"mass": 50.0, "inertia": [[50.0, 0.0, 0.0], [0.0, 50.0, 0.0], [0.0, 0.0, 50.0]]},
    "hinged_panel": [],
    "platform": [
        {"attach": [0.0, 0.0, 0.0], "axis": [1.0, 0.0, 0.0], "length": 1.5, "bending": 91.0, "torsion": 3000.0,
         "mass": 33.0, "inertia": [[5.0, 0, 0], [0, 6.0, 0], [0, 0, 8.0]], "offset": [0.0, 0.0, 2.0]},
        {"attach": [0.0, 0.0, 0.0], "axis": [0.0, 0.0, 1.0], "length": 1.5, "bending": 10.0, "torsion": 3000.0,
         "mass": 1.0, "inertia": [[5.0, 0, 0], [0, 6.0, 0], [0, 0, 8.0]], "offset": [0.0, 0.0, 1.0]},
    ],
    "solar_panel": [
        {"root": [0.1, 1.0, 0.0], "axis": [0.0, 1.0, 0.0], "normal": [1.0, 0.0, 0.0], "drive_angle_deg": 0.0,
         "masses": [20.0, 18.0, 9.0, 8.0], "lengths": [2.5, 2.4, 1.0, -0.9],
         "bending": [2000.0, 1800.0, 500.0, 450.0], "torsion": 300.0},
    ],
}


# Roots 5 and 6 (ω² 419.5 and 428.8) in one interval between poles 400 and 763:
# rational steps on root 6's branch bounced across both from 15.5 to 68.0 above
# the pole and back, the bracket never halving, for 200 iterations (found by CI).
BOUNCING = {
    "spacecraft": {"translation": "free"},
    "hub": {"mass": 3822.0, "inertia": [[50.0, 0.0, 0.0], [0.0, 57.0, 0.0], [0.0, 0.0, 58.0]]},
    "hinged_panel": [
        {"hinge": [1.4375, 0.0, 0.0], "hinge_axis": [1.0, 0.0, 0.0], "arm": [-0.75, 0.0, 0.0], "mass": 69.0,
         "inertia": [[3.0, 0, 0], [0, 7.0, 0], [0, 0, 9.0]], "stiffness": 2289.0},
        {"hinge": [-1.1875, -2.0, 1.125], "hinge_axis": [1.0, -1.0, -1.0], "arm": [-0.53515625, 1.625, 0.0],
         "mass": 15.75, "inertia": [[3.0, 0, 0], [0, 7.0, 0], [0, 0, 9.0]], "stiffness": 701.77451327982},
    ],
    "platform": [
        {"attach": [0.0, 0.5, 0.0], "axis": [-1.0, 0.0, 0.0], "length": 1.5, "bending": 269.0, "torsion": 3000.0,
         "mass": 53.0, "inertia": [[5.0, 0, 0], [0, 6.0, 0], [0, 0, 8.0]], "offset": [1.0, 0.0, 1.0]},
        {"attach": [0.0, -0.03125, 0.21875], "axis": [-1.0, 0.0, 0.0], "length": 1.5, "bending": 35140.0,
         "torsion": 3000.0, "mass": 190.0, "inertia": [[5.0, 0, 0], [0, 6.0, 0], [0, 0, 8.0]],
         "offset": [-0.375, 0.0, 0.0]},
    ],
}


def test_two_roots_of_one_interval_converge_where_rational_steps_bounce():
    doc = {**BOUNCING, "platform": [{**BOUNCING["platform"][0], "bending": 850.6526905852941},
                                    BOUNCING["platform"][1]]}
    assert_same(Spacecraft.from_dict(doc))


@settings(max_examples=25, deadline=None)
@given(random_craft(), st.booleans(), st.sampled_from([(None, None), (1, 5), (2, 7)]))
@example(BESIDE_POLE, False, (None, None))
@example(TWO_IN_ONE_INTERVAL, False, (None, None))
@example(SMALL_COMPONENT, False, (None, None))
@example(BOUNCING, False, (None, None))
def test_portrait_roots_continued_along_grid_lines_are_each_points_own(doc, grid, threads_chunk):
    """The structured portrait starts each point's roots from the previous
    points of its grid line (each worker visits a contiguous segment, and
    carries its roots into the next chunk); every point must still be the
    solution of its own spacecraft (cold start), on a line and on a 2-D grid
    whose lines restart, in chunks that cut lines anywhere."""
    sc = Spacecraft.from_dict(doc)
    key, values = _swept(doc)
    sweeps = {"hub.mass": [0.7 * doc["hub"]["mass"], doc["hub"]["mass"]], key: values} if grid else {key: values}
    threads, chunk = threads_chunk
    p = flexcraft.portrait(sc, sweeps, axis=None, order="frequency", solver="structured", progress=False,
                           threads=threads, chunk=chunk)
    points = [dict(zip(sweeps, v)) for v in itertools.product(*sweeps.values())]
    omega, k = p.omega.reshape(len(points), p.n_modes), p.k.reshape(len(points), p.n_modes, 3)
    for g, point in enumerate(points):
        values = {path: v for key, v in point.items() for path in key.split("|")}
        alone = flexcraft.modal_model(sc.with_values(values), None, solver="structured")
        # Two iterations to the same root agree to its conditioning in the
        # secular equation (measured ≤ 2e-13 in ω; k, whose own accuracy
        # against the dense route is ~1e-10 on soft craft, within 3e-10).
        np.testing.assert_allclose(omega[g], alone.omega, rtol=1e-12, atol=0)
        # Per mode where it is well separated; inside near-equal pairs only
        # the basis-free sum is determined.
        gaps = np.diff(alone.omega) > 1e-6 * alone.omega[1:]
        lone = np.ones(p.n_modes, dtype=bool)
        lone[1:] &= gaps
        lone[:-1] &= gaps
        # A mode's null vector, like any eigenvector, is accurate relative to
        # its norm: a component 1e-5 of the mode's largest k carries that
        # largest k's rounding (SMALL_COMPONENT: k_y = 1.3e-4 beside k_z = 14.7
        # was off by 1.8e-12 between the two iterations, and L_y by 3e-9 of
        # itself against 40 digits on both).
        largest = np.maximum(alone.k.max(axis=1, keepdims=True), 1.0)
        err = np.abs(k[g] - alone.k)
        assert np.all(err[lone] <= 1e-9 * np.abs(alone.k[lone]) + 1e-12 * largest[lone]), (g, err[lone].max())
        np.testing.assert_allclose(k[g].sum(axis=0), alone.k.sum(axis=0), rtol=1e-9, atol=1e-12 * largest.max(initial=1.0))


# A root 2.4e-5 λ above a pole whose coupling (‖c‖² ≈ 0.7) is nearly orthogonal
# to the root's null vector: T's entries carry the rounding of that pole's large
# term, which cancels in the root's own uᵀTu and uᵀT'u.
CANCELLING = {'spacecraft': {'translation': 'free'},
 'hub': {'mass': 330.4, 'inertia': [[71.0, 0.0, 0.0], [0.0, 77.9765625, 0.0], [0.0, 0.0, 50.0]]},
 'hinged_panel': [{'hinge': [-1.03125, 0.5078125, 0.3125],
                   'hinge_axis': [0.0, 2.0, -1.0],
                   'arm': [1.48828125, 0.001953125, 0.78125],
                   'mass': 67.90625,
                   'inertia': [[3.0, 0, 0], [0, 7.0, 0], [0, 0, 9.0]],
                   'stiffness': 4348.0},
                  {'hinge': [-1.9765625, 0.84375, 0.685546875],
                   'hinge_axis': [-0.75, -1.5, 1.0],
                   'arm': [0.875, -0.90625, 0.0],
                   'mass': 85.5,
                   'inertia': [[3.0, 0, 0], [0, 7.0, 0], [0, 0, 9.0]],
                   'stiffness': 2.0}],
 'platform': [{'attach': [1.0106713328765533, 0.0, 0.25],
               'axis': [0.875, -0.875, 0.10546875],
               'length': 1.5,
               'bending': 272.60162910331155,
               'torsion': 3000.0,
               'mass': 64.25,
               'inertia': [[5.0, 0, 0], [0, 6.0, 0], [0, 0, 8.0]],
               'offset': [1.609375, 1.25, 0.0]},
              {'attach': [0.0, 0.0, 1.3125],
               'axis': [-1.0, 0.0, 0.0],
               'length': 1.5,
               'bending': 480.0,
               'torsion': 3000.0,
               'mass': 16.0,
               'inertia': [[5.0, 0, 0], [0, 6.0, 0], [0, 0, 8.0]],
               'offset': [0.0, -2.0, 0.875]}]}


@pytest.mark.parametrize("doc", [CANCELLING, _with_bending(BESIDE_POLE, 115.0 * 10**0.35)],
                         ids=["k-cancelling", "omega-beside-pole"])
def test_roots_beside_a_strongly_coupled_pole_match_40_digit_arithmetic(doc):
    """T's entries carry the rounding of the pole's large term; the roots, and
    their participations, are taken from the complement of that term."""
    import mpmath

    sc = Spacecraft.from_dict(doc)
    lag = flexcraft.lagrange_model(sc, condensed=True)
    nr = lag.n_rigid
    mpmath.mp.dps = 40
    m, kk = mpmath.matrix(lag.mass.tolist()), mpmath.matrix(lag.stiffness.tolist())
    n = lag.mass.shape[0]
    mrr, mre = m[0:nr, 0:nr], m[0:nr, nr:n]
    mstar = m[nr:n, nr:n] - mre.T * mpmath.inverse(mrr) * mre
    li = mpmath.inverse(mpmath.cholesky(mstar))
    lam, y = mpmath.eigsy(li * kk[nr:n, nr:n] * li.T)
    part = mpmath.inverse(mrr) * mre * (li.T * y)
    order = sorted(range(n - nr), key=lambda i: lam[i])
    omega = np.array([float(mpmath.sqrt(lam[i])) for i in order])
    ref = np.array([[abs(float(part[r, i])) for r in range(3)] for i in order])
    s = flexcraft.modal_model(sc, None, solver="structured")
    # Measured: ω within 7e-14, |L| within 1e-12 (before: 2.5e-12 and 8e-11).
    np.testing.assert_allclose(s.omega, omega, rtol=2e-13)
    np.testing.assert_allclose(np.abs(s.participation[:, :3]), ref, rtol=5e-12)
