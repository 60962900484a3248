"""The dynamic portrait: grid points against standalone models, tracking through
a crossing and a veering, minima at a known decoupling angle, determinism,
streaming to disk and interruption."""

from __future__ import annotations

import os

import numpy as np
import pytest
from craft import hinged_panel, hub, mixed, rotation, solar_panel

import flexcraft
from flexcraft import ModelError, Spacecraft, load_portrait, modal_model, portrait

K_LFS = np.pi**2 / 4


def _mixed():
    return Spacecraft.from_dict(mixed())


def _two_hinges(c2, *, coupled):
    """Locked hub with two point-mass hinged panels: about x and z (decoupled),
    or both about z (coupled through the hub)."""
    first = hinged_panel(hinge=[0.0, 1.0, 0.0], hinge_axis=[1.0, 0.0, 0.0], arm=[0.0, 1.0, 0.0],
                         mass=3.0, inertia=np.zeros((3, 3)).tolist(), stiffness=100.0)
    second_axis = [0.0, 0.0, 1.0]
    second = hinged_panel(hinge=[1.0, 0.0, 0.0], hinge_axis=second_axis, arm=[1.0, 0.0, 0.0],
                          mass=3.0, inertia=np.zeros((3, 3)).tolist(), stiffness=c2)
    if coupled:
        first.update(hinge=[-1.0, 0.0, 0.0], hinge_axis=[0.0, 0.0, 1.0], arm=[-1.0, 0.0, 0.0])
    return Spacecraft.from_dict({
        "spacecraft": {"translation": "locked"},
        "hub": hub(500.0, ((40.0, 0, 0), (0, 45.0, 0), (0, 0, 40.0))),
        "hinged_panel": [first, second],
    })


def _hinge_omega2(c, j0=40.0, m=3.0, a=1.0, d=1.0):
    """Closed form of a point mass on a hinge, hub pinned: ω² = c/(m d²) (J0 + m R²)/J0."""
    r = a + d
    return c / (m * d * d) * (j0 + m * r * r) / j0


# -- every grid point is the standalone model -------------------------------------------


@pytest.mark.parametrize("axis", ["y", None])
def test_every_grid_point_equals_the_standalone_model(axis):
    sc = _mixed()
    sweeps = {"solar_panel[*].drive_angle_deg": [-40.0, 10.0, 75.0],
              "hub.inertia[0][1]": [0.0, 25.0], "platform[0].length": [1.0, 2.0]}
    p = portrait(sc, sweeps, axis=axis, f=0.3, order="frequency", progress=False)
    assert p.shape == (3, 2, 2) and p.dims == tuple(sweeps)
    for idx in np.ndindex(*p.shape):
        values = {path: sweeps[path][i] for path, i in zip(sweeps, idx)}
        m = modal_model(sc.with_values(values), axis)
        # A turned panel keeps its condensation (its m_ee changes only by the
        # rounding of |n|² = 1): agreement to rounding, amplified by conditioning.
        np.testing.assert_allclose(p.omega[idx], m.omega, rtol=1e-10)
        np.testing.assert_allclose(p.k[idx], m.k, rtol=1e-9, atol=1e-14)
        np.testing.assert_allclose(p.alpha_c[idx], m.alpha_c(0.3), rtol=1e-9, atol=1e-14)
        lfs = (m.k >= K_LFS) & (m.omega[:, None] ** 2 <= 2 * m.k) if axis is None else (
            (m.k >= K_LFS) & (m.omega**2 <= 2 * m.k))
        np.testing.assert_array_equal(p.lfs[idx], lfs)
        np.testing.assert_array_equal(p.dominant[idx], np.argmax(m.alpha_c(0.3), axis=0))


def test_star_sets_every_element_and_points_equal_the_product_grid():
    sc = _mixed()
    values = [0.9, 1.3]
    grid = portrait(sc, {"solar_panel[*].lengths[2]": values}, axis="x", order="frequency", progress=False)
    for i, v in enumerate(values):
        one_by_one = sc.with_values({"solar_panel[0].lengths[2]": v, "solar_panel[1].lengths[2]": v})
        np.testing.assert_allclose(grid.omega[i], modal_model(one_by_one, "x").omega, rtol=1e-12)
    pts = [{"solar_panel[*].lengths[2]": 1.3, "hub.mass": 700.0}, {"solar_panel[*].lengths[2]": 0.9, "hub.mass": 900.0}]
    listed = portrait(sc, pts, axis="x", order="frequency", progress=False)
    assert listed.dims == ("point",) and listed.shape == (2,)
    np.testing.assert_array_equal(listed.coords["hub.mass"], [700.0, 900.0])
    expect = modal_model(sc.with_values(pts[1]), "x")
    np.testing.assert_allclose(listed.omega[1], expect.omega, rtol=1e-12)


# -- tracking --------------------------------------------------------------------------


def test_tracking_follows_a_crossing_of_uncoupled_modes():
    # Panel 1 (about x) is fixed at 100 N·m/rad; panel 2 (about z) sweeps through it.
    sc = _two_hinges(50.0, coupled=False)
    c2 = np.linspace(50.0, 200.0, 61)
    p = portrait(sc, {"hinged_panel[1].stiffness": c2}, axis=None, order="tracked", progress=False)
    # About z the other panel is a rigid 3 kg at 2 m (its hinge turns about x):
    # J0 = 40 + 12 for panel 2; about x panel 2 does not move, J0 = 40 for panel 1.
    w1, w2 = _hinge_omega2(100.0), _hinge_omega2(c2, j0=52.0)
    # At c2 = 50 panel 2 is the lower mode: tracked mode 0 is panel 2 throughout.
    np.testing.assert_allclose(p.omega[:, 0] ** 2, w2, rtol=1e-10)
    np.testing.assert_allclose(p.omega[:, 1] ** 2, w1, rtol=1e-10)
    assert np.all(p.k[:, 0, 0] < 1e-12) and np.all(p.k[:, 0, 2] > 0.1)  # z only
    assert np.all(p.k[:, 1, 2] < 1e-12) and np.all(p.k[:, 1, 0] > 0.1)  # x only
    # The frequency-ordered portrait swaps them after the crossing.
    q = portrait(sc, {"hinged_panel[1].stiffness": c2}, axis=None, order="frequency", progress=False)
    assert q.k[-1, 0, 0] > 0.1 and p.mac[1:].min() > 0.999


def test_tracking_keeps_the_branches_of_a_veering():
    sc = _two_hinges(50.0, coupled=True)
    c2 = np.linspace(50.0, 200.0, 301)
    p = portrait(sc, {"hinged_panel[1].stiffness": c2}, axis="z", order="tracked", progress=False)
    q = portrait(sc, {"hinged_panel[1].stiffness": c2}, axis="z", order="frequency", progress=False)
    np.testing.assert_array_equal(p.omega, q.omega)  # the branches never cross
    gap = p.omega[:, 1] - p.omega[:, 0]
    assert gap.min() > 0.05 * p.omega[:, 1].min()  # they repel: a veering, not a crossing
    # Away from the veering the branches are the uncoupled frequencies' ordering.
    assert np.argmin(gap) not in (0, len(c2) - 1)


def test_tracking_along_one_axis_of_a_2d_grid():
    sc = _two_hinges(50.0, coupled=False)
    c2 = np.linspace(50.0, 200.0, 31)
    masses = [2.0, 3.0, 4.0]
    p = portrait(sc, {"hinged_panel[0].mass": masses, "hinged_panel[1].stiffness": c2},
                 axis="z", order="tracked", track="hinged_panel[1].stiffness", progress=False)
    assert p.track == "hinged_panel[1].stiffness"
    # Tracked mode 0 is panel 2 on every line (its k about z is nonzero throughout).
    assert np.all(p.k[:, :, 0] > 0.1) and np.all(p.k[:, :, 1] < 1e-12)
    assert np.all(np.isnan(p.mac[:, 0])) and np.all(p.mac[:, 1:] > 0.999)


# -- minima ----------------------------------------------------------------------------


def _isotropic_wing():
    """Hub isotropic about x and z, a wing on the y axis: turning the drive angle γ
    turns the whole craft about y, so L(γ) = R_y(γ) L(0) and J(γ) = R J(0) Rᵀ."""
    return Spacecraft.from_dict({
        "hub": hub(900.0, ((350.0, 0, 0), (0, 320.0, 0), (0, 0, 350.0))),
        "solar_panel": [solar_panel(root=(0.0, 1.0, 0.0), drive=0.0, masses=[20.0, 18.0, 9.0, 9.0],
                                    lengths=[2.5, 2.4, 1.0, -1.0])],
    })


def test_minima_locate_the_decoupling_drive_angle_beyond_the_grid():
    sc = _isotropic_wing()
    angles = np.linspace(3.0, 173.0, 18)  # 90 is not a grid point
    p = portrait(sc, {"solar_panel[0].drive_angle_deg": angles}, axis="z", order="tracked", progress=False)
    m0 = modal_model(sc, None)
    expect = []
    for g in np.radians(angles):
        r = rotation([0.0, 1.0, 0.0], g)
        ell = m0.participation @ r.T
        expect.append(ell[:, 2] ** 2 / np.linalg.inv(r @ m0.inertia @ r.T)[2, 2])
    np.testing.assert_allclose(p.k, expect, rtol=1e-9, atol=1e-12)
    k0 = modal_model(sc, "z").k
    bending = [i for i in range(p.n_modes) if k0[i] > 1e-6]
    assert bending, "the wing's bending modes couple with yaw at γ = 0"
    found = p.minima("alpha_c")
    assert sorted(m.mode for m in found) == bending
    for m in found:
        assert m.uncontrollable and m.refined
        assert abs(m.coords["solar_panel[0].drive_angle_deg"] - 90.0) < 1e-5
        assert m.value < 1e-12 * p.alpha_c.max()
    k_min = p.minima("k", mode=bending[0], refine=False)
    assert [m.grid_index for m in k_min] == [(9,)] and not k_min[0].refined  # 93°, the grid's nearest


@pytest.mark.parametrize("tol", [-1e-9, 1.0, 2.0, float("nan")])
def test_a_cluster_tolerance_outside_zero_one_is_refused_as_by_modal_model(tol):
    # The portrait's modal options are checked as modal_model's (they were accepted silently).
    sc = _isotropic_wing()
    for call in (lambda: modal_model(sc, cluster_tol=tol),
                 lambda: portrait(sc, {"solar_panel[0].drive_angle_deg": [0.0, 45.0]}, progress=False, cluster_tol=tol)):
        with pytest.raises(ModelError, match=r"cluster_tol.*\[0, 1\)"):
            call()


def test_minima_in_frequency_order_follow_the_branches_as_tracked_ones_without_crossings():
    # Frequency order works too: the i-th frequency branch is continuous, and with no
    # crossing on the grid it is the tracked mode.
    sc = _isotropic_wing()
    angles = np.linspace(3.0, 173.0, 18)
    f = portrait(sc, {"solar_panel[0].drive_angle_deg": angles}, axis="z", order="frequency",
                 progress=False).minima()
    t = portrait(sc, {"solar_panel[0].drive_angle_deg": angles}, axis="z", order="tracked", progress=False).minima()
    assert [(m.mode, m.grid_index) for m in f] == [(m.mode, m.grid_index) for m in t] != []
    for a, b in zip(f, t):
        assert a.coords["solar_panel[0].drive_angle_deg"] == pytest.approx(b.coords["solar_panel[0].drive_angle_deg"],
                                                                           abs=1e-5)


ANGLE = "solar_panel[0].drive_angle_deg|-solar_panel[1].drive_angle_deg"


@pytest.mark.parametrize("order", ["tracked", "frequency"])
@pytest.mark.parametrize("stop, count", [(360.0, 37), (350.0, 36)])
def test_a_minimum_at_the_end_of_a_full_turn_is_found(order, stop, count):
    """geo_comsat's mode 1 has a minimum of α_c at 1.76°, between the grid's 350° and 10°
    (its wrap): a sweep over a full turn finds it, as does a sweep where it is interior."""
    sc = flexcraft.examples.load("geo_comsat")
    p = portrait(sc, {ANGLE: np.linspace(0.0, stop, count)}, axis="z", order=order, progress=False)
    wrapped = [m for m in p.minima() if m.grid_index[0] == 0]
    assert [m.mode for m in wrapped] == [0]
    assert not [m for m in p.minima(periodic=False) if m.grid_index[0] == 0]
    q = portrait(sc, {ANGLE: np.linspace(-180.0, 180.0, 37)}, axis="z", order=order, progress=False)
    interior = [m for m in q.minima() if m.mode == 0 and abs(m.coords[ANGLE]) < 10.0]
    assert len(interior) == 1
    assert wrapped[0].coords[ANGLE] == pytest.approx(interior[0].coords[ANGLE], abs=1e-4)
    assert wrapped[0].value == pytest.approx(interior[0].value, rel=1e-6)
    # Both grids hold the same angles (mod 360°): the same minima, once each (a closed
    # sweep's last point repeats its first).
    assert len(p.minima()) == len(q.minima())


@pytest.mark.parametrize("stop, count", [(360.0, 37), (350.0, 36)])
def test_a_descending_sweep_finds_the_minima_of_the_ascending_one(stop, count):
    """The wrap of a sweep that runs backwards joins its first point to the one a
    step before it, on the other side of the period: the same minima, refined to the
    same angles (mod 360°)."""
    sc = flexcraft.examples.load("geo_comsat")
    up, down = (portrait(sc, {ANGLE: np.linspace(a, b, count)}, axis="z", progress=False).minima()
                for a, b in ((0.0, stop), (stop, 0.0)))

    def key(m):
        return m.mode, m.coords[ANGLE] % 360.0

    up, down = sorted(up, key=key), sorted(down, key=key)
    assert [m.mode for m in up] == [m.mode for m in down] and 0 in [m.mode for m in up]
    for a, b in zip(up, down):
        assert a.coords[ANGLE] % 360.0 == pytest.approx(b.coords[ANGLE] % 360.0, abs=1e-4)
        assert a.uncontrollable == b.uncontrollable  # these minima are zeros of α_c: values are rounding


def test_periodic_declared_by_the_user():
    sc = flexcraft.examples.load("geo_comsat")
    p = portrait(sc, {"solar_panel[*].lengths[1]": np.linspace(5.0, 10.0, 6)}, axis="z", progress=False)
    with pytest.raises(ModelError, match="periodic"):
        p.minima(periodic=True)  # not an angle: the period must be given
    with pytest.raises(ModelError, match="full period"):
        p.minima(periodic=2.0)


def test_minima_valid_arguments():
    sc = _isotropic_wing()
    t = portrait(sc, {"solar_panel[0].drive_angle_deg": [0.0, 45.0, 90.0]}, axis=None, order="tracked",
                 progress=False)
    with pytest.raises(ModelError, match="control_axis"):
        t.minima("k")
    with pytest.raises(ModelError, match="quantity"):
        t.minima("mass", control_axis="z")
    with pytest.raises(ModelError, match="mode"):
        t.minima("k", mode=99, control_axis="z")


# -- determinism, chunks, threads --------------------------------------------------------


def test_results_identical_for_any_thread_count_and_chunk_size():
    sc = _mixed()
    sweeps = {"solar_panel[*].drive_angle_deg": np.linspace(-60, 60, 9), "hinged_panel[0].stiffness": np.linspace(100, 500, 7)}
    runs = [portrait(sc, sweeps, axis=None, order="tracked", track="solar_panel[*].drive_angle_deg",
                     threads=t, chunk=c, progress=False) for t, c in ((1, 4096), (2, 5), (2, 4096))]
    for other in runs[1:]:
        for name in ("omega", "k", "alpha_c", "lfs", "dominant", "significance_margin", "lfs_margin"):
            np.testing.assert_array_equal(getattr(runs[0], name), getattr(other, name))
        np.testing.assert_array_equal(np.isnan(runs[0].mac), np.isnan(other.mac))
        np.testing.assert_array_equal(np.nan_to_num(runs[0].mac), np.nan_to_num(other.mac))


@pytest.mark.parametrize("axis, order", [(None, "tracked"), ("z", "frequency")])
def test_the_cores_margins_are_those_of_lfs_margins_to_the_bit(axis, order):
    # The core writes the LFS margins with every point's rows (the first axis
    # tracked out of grid order goes through the scatter): the same operations
    # as flexcraft.lfs.margins on the stored ω and k, so the same bits.
    from flexcraft.lfs import margins

    sweeps = {"solar_panel[*].drive_angle_deg": np.linspace(-60, 60, 6), "hinged_panel[0].stiffness": np.linspace(100, 500, 5)}
    p = portrait(_mixed(), sweeps, axis=axis, order=order, track="solar_panel[*].drive_angle_deg" if order == "tracked" else None,
                 reference_time=0.7, progress=False, chunk=4)
    expected = margins(p.omega, p.k, 0.7, per_axis=axis is None)
    assert (p.lfs_margin >= 0).any() and (p.lfs_margin < 0).any()
    for name, values in expected.items():
        np.testing.assert_array_equal(getattr(p, name).view(np.int64), values.view(np.int64), err_msg=name)


def test_the_stage_costs_count_every_point_and_time_each_stage():
    # The benches' breakdown: the first 45 of 54 points (three 20-point chunks,
    # the last short), all by the dense pipeline; a soft hinge (a mode far
    # below the others, for the soft-mode refinement) goes to the general solution.
    from flexcraft import _core
    from flexcraft._native import Criterion
    from flexcraft._sweep import sweep_spec

    sc = _mixed()
    grid = {"solar_panel[*].drive_angle_deg": np.linspace(-60, 60, 9), "hinged_panel[0].stiffness": np.linspace(100, 500, 6)}
    spec = sweep_spec(sc, grid, order="tracked", solver="dense")
    st = _core.portrait_stages(sc.native(None), spec, Criterion.of(None), 45)
    assert (st["dense"], st["general"]) == (45, 0)
    assert all(0 < st[name] < 1e-2 for name in ("assembly", "reduction", "eigen", "extraction"))
    soft = sweep_spec(sc, {"hinged_panel[0].stiffness": np.array([1e-4, 100.0])}, order="frequency", solver="dense")
    st = _core.portrait_stages(sc.native(None), soft, Criterion.of(None), 5)
    assert (st["dense"], st["general"]) == (1, 1)


def test_tracking_across_the_grid_order_puts_every_point_in_its_place():
    # Tracking along the first of two axes visits the grid out of row-major order
    # (the core writes through a scatter): each point still holds its own modes,
    # the frequency-order values permuted.
    sc = _mixed()
    sweeps = {"solar_panel[*].drive_angle_deg": np.linspace(-60, 60, 6), "hinged_panel[0].stiffness": np.linspace(100, 500, 5)}
    plain = portrait(sc, sweeps, axis=None, progress=False, chunk=4)
    tracked = portrait(sc, sweeps, axis=None, order="tracked", track="solar_panel[*].drive_angle_deg",
                       progress=False, chunk=4)
    # (k from the shapes a tracked run computes: equal to rounding.)
    np.testing.assert_array_equal(np.sort(tracked.omega, axis=-1), plain.omega)
    order = np.argsort(tracked.omega, axis=-1, kind="stable")
    k = np.take_along_axis(tracked.k, order[..., None], axis=-2)
    np.testing.assert_allclose(k, plain.k, rtol=1e-10, atol=1e-14 * plain.k.max())
    assert np.isnan(tracked.mac[0]).all() and not np.isnan(tracked.mac[1:]).any()


def test_progress_callback_sees_every_chunk():
    seen = []
    portrait(_mixed(), {"hub.mass": np.linspace(700, 900, 10)}, chunk=3, progress=lambda d, n: seen.append((d, n)))
    assert seen == [(3, 10), (6, 10), (9, 10), (10, 10)]


def test_progress_line_on_stderr_without_tqdm(monkeypatch, capsys):
    import sys

    monkeypatch.setitem(sys.modules, "tqdm.auto", None)  # import fails: no tqdm
    portrait(_mixed(), {"hub.mass": np.linspace(700, 900, 10)}, chunk=4)
    err = capsys.readouterr().err
    assert "portrait: 4/10 points" in err and err.rstrip().endswith("portrait: 10/10 points (100 %)")
    portrait(_mixed(), {"hub.mass": np.linspace(700, 900, 3)}, chunk=4)  # one chunk: no progress
    assert capsys.readouterr().err == ""


# -- files -----------------------------------------------------------------------------


def test_save_load_csv_round_trip(tmp_path):
    sc = _isotropic_wing()
    p = portrait(sc, {"solar_panel[0].drive_angle_deg": np.linspace(0, 90, 5)}, axis="z", order="tracked",
                 progress=False)
    p.save(tmp_path / "p.npz")
    for mmap in (False, True):
        q = load_portrait(tmp_path / "p.npz", mmap=mmap)
        for name in ("omega", "k", "alpha_c", "lfs", "dominant", "mac"):
            np.testing.assert_array_equal(getattr(q, name), getattr(p, name))
        assert (q.dims, q.track, q.axis, q.order, q.name) == (p.dims, p.track, p.axis, p.order, p.name)
        assert q.spacecraft == sc
    p.to_csv(tmp_path / "p.csv")
    header = (tmp_path / "p.csv").read_text().splitlines()[0].split(",")
    table = np.loadtxt(tmp_path / "p.csv", delimiter=",", skiprows=1)
    assert header[:3] == ["solar_panel[0].drive_angle_deg", "omega_0", "k_0"]
    np.testing.assert_array_equal(table[:, 0], p.coords["solar_panel[0].drive_angle_deg"])
    np.testing.assert_array_equal(table[:, header.index("alpha_c_2")], p.alpha_c[:, 2])
    two_d = portrait(sc, {"hub.mass": [800, 900], "solar_panel[0].drive_angle_deg": [0, 9]}, progress=False)
    with pytest.raises(ModelError, match="1-D"):
        two_d.to_csv(tmp_path / "q.csv")


def test_streaming_to_disk_matches_memory(tmp_path):
    sc = _mixed()
    sweeps = {"hub.mass": np.linspace(700, 900, 6), "solar_panel[*].drive_angle_deg": np.linspace(0, 50, 4)}
    mem = portrait(sc, sweeps, axis=None, progress=False)
    out = tmp_path / "big.npz"
    disk = portrait(sc, sweeps, axis=None, out=out, chunk=5, progress=False)
    assert isinstance(disk.k, np.memmap)
    for name in ("omega", "k", "alpha_c", "lfs", "dominant"):
        np.testing.assert_array_equal(getattr(disk, name), getattr(mem, name))
    assert sorted(os.listdir(tmp_path)) == ["big.npz"]


def test_interrupted_sweep_leaves_no_file(tmp_path):
    out = tmp_path / "p.npz"
    out.write_bytes(b"previous results")

    def stop(done, total):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        portrait(_mixed(), {"hub.mass": np.linspace(700, 900, 10)}, out=out, chunk=3, progress=stop)
    assert sorted(os.listdir(tmp_path)) == ["p.npz"] and out.read_bytes() == b"previous results"
    with pytest.raises(FileNotFoundError):
        portrait(_mixed(), {"hub.mass": [700.0]}, out=tmp_path / "missing" / "p.npz")
    assert sorted(os.listdir(tmp_path)) == ["p.npz"]


def test_to_xarray():
    xr = pytest.importorskip("xarray")
    p = portrait(_mixed(), {"hub.mass": [700.0, 900.0]}, axis=None, progress=False)
    ds = p.to_xarray()
    assert isinstance(ds, xr.Dataset) and ds["k"].dims == ("hub.mass", "mode", "axis")


# -- errors ----------------------------------------------------------------------------


def test_bad_input_names_the_field():
    sc = _mixed()
    with pytest.raises(ModelError, match="did you mean 'drive_angle_deg'"):
        portrait(sc, {"solar_panel[*].drive_angel_deg": [0.0]})
    with pytest.raises(ModelError, match=r"solar_panel\[0\]\.masses\[1\]: must be > 0.*at grid point 1"):
        portrait(sc, {"solar_panel[*].masses[1]": [5.0, -1.0]}, progress=False)
    with pytest.raises(ModelError, match="number of flexure modes changes"):
        portrait(sc, {"hinged_panel[0].stiffness": [300.0, 0.0]}, progress=False)
    with pytest.raises(ModelError, match="track"):
        portrait(sc, {"hub.mass": [1.0, 2.0]}, order="tracked", track="hub.inertia[0][0]")
    with pytest.raises(ModelError, match="order"):
        portrait(sc, {"hub.mass": [1.0]}, order="sorted")
    with pytest.raises(ModelError, match="finite"):
        portrait(sc, {"hub.mass": [1.0, np.nan]})
    with pytest.raises(ModelError, match="same paths"):
        portrait(sc, [{"hub.mass": 1.0}, {"hub.inertia[0][0]": 2.0}])
    with pytest.raises(ModelError, match="same parameter"):
        portrait(sc, {"solar_panel[*].torsion": [1.0], "solar_panel[0].torsion": [2.0]})


def test_linked_paths_share_one_axis_with_signs():
    sc = _mixed()
    key = "solar_panel[0].drive_angle_deg|-solar_panel[1].drive_angle_deg"
    p = portrait(sc, {key: [20.0, 35.0]}, axis="x", progress=False)
    assert p.dims == (key,)
    same = portrait(sc, {("solar_panel[0].drive_angle_deg", "-solar_panel[1].drive_angle_deg"): [20.0, 35.0]},
                    axis="x", progress=False)
    np.testing.assert_array_equal(p.k, same.k)
    m = modal_model(sc.with_values({"solar_panel[0].drive_angle_deg": 35.0, "solar_panel[1].drive_angle_deg": -35.0}), "x")
    np.testing.assert_allclose(p.k[1], m.k, rtol=1e-9, atol=1e-14)


def test_geo_comsat_yaw_portrait_is_lfs_near_the_nominal_angle():
    sc = flexcraft.examples.load("geo_comsat")
    nominal = sc.solar_panels[0].drive_angle_deg
    assert sc.solar_panels[1].drive_angle_deg == -nominal  # mirror-image wings
    key = "solar_panel[0].drive_angle_deg|-solar_panel[1].drive_angle_deg"
    p = portrait(sc, {key: [nominal, 90.0]}, axis="z", order="tracked", progress=False)
    m = modal_model(sc, "z")
    np.testing.assert_allclose(p.k[0], m.k, rtol=1e-10, atol=1e-14)
    assert p.lfs[0].any() and not p.lfs[1].any()


def test_structured_and_dense_routes_agree_on_a_large_craft():
    sc = flexcraft.examples.load("station")
    key = "hub.inertia[2][2]"
    values = np.array([0.9, 0.99]) * sc.hub.inertia[2][2]
    dense = portrait(sc, {key: values}, axis="z", solver="dense", progress=False)
    fast = portrait(sc, {key: values}, axis="z", solver="structured", progress=False)
    assert sc.n_elastic >= 100 and dense.n_modes == fast.n_modes
    np.testing.assert_allclose(fast.omega, dense.omega, rtol=1e-9)
    np.testing.assert_allclose(fast.k, dense.k, rtol=1e-6, atol=1e-9 * dense.k.max())
    tracked = portrait(sc, {key: values}, axis="z", order="tracked", progress=False)
    # Tracking only permutes each point's modes (identical appendages form
    # clusters whose shapes are a basis choice: those keep frequency order).
    np.testing.assert_allclose(np.sort(tracked.omega, axis=-1), fast.omega, rtol=1e-11)
    assert np.nanmedian(tracked.mac) > 0.99
    with pytest.raises(ModelError, match="solver"):
        portrait(sc, {key: values}, solver="fast")


def test_a_failing_point_travels_as_data():
    """err.grid_index and err.point say which point failed, with the reason
    unchanged; the error pickles with them (as a Dask worker sends it)."""
    import pickle

    sweeps = {"hub.mass": [800.0, 900.0], "solar_panel[0].masses[1]": [2.0, -1.0]}
    with pytest.raises(ModelError) as caught:
        portrait(_mixed(), sweeps, progress=False)
    err = caught.value
    assert (err.grid_index, err.point) == (1, {"hub.mass": 800.0, "solar_panel[0].masses[1]": -1.0})
    assert err.path == "solar_panel[0].masses[1]" and "grid point" not in err.reason
    assert str(err).endswith("at grid point 1 (hub.mass = 800.0, solar_panel[0].masses[1] = -1.0)")
    back = pickle.loads(pickle.dumps(err))
    assert (type(back), str(back), back.grid_index, back.point) == (ModelError, str(err), 1, err.point)
    with pytest.raises(ModelError) as plain:
        Spacecraft.from_dict({**mixed(), "hub": {"mass": -1.0}})
    assert plain.value.grid_index is None and plain.value.point is None
