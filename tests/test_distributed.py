"""The Dask backend against the local one on a two-worker local cluster: every
value of every array, tracked and frequency order, product grids and point
lists, gathered, streamed to .npz, written to Zarr (interrupted and resumed),
lazy xarray datasets; worker failures, progress, chunk validation, the CLI."""

from __future__ import annotations

import json
import time

import numpy as np
import pytest

distributed = pytest.importorskip("distributed")
pytest.importorskip("xarray")
zarr = pytest.importorskip("zarr")

import dask.array as da  # noqa: E402

import flexcraft  # noqa: E402
from craft import hinged_panel, hub  # noqa: E402
from flexcraft import ModelError, load_portrait, portrait  # noqa: E402
from flexcraft import distributed as fd  # noqa: E402
from flexcraft._portrait_zarr import DONE  # noqa: E402
from flexcraft.cli import main  # noqa: E402

ARRAYS = ("omega", "k", "alpha_c", "lfs", "dominant", "mac")
WINGS = "solar_panel[0].drive_angle_deg|-solar_panel[1].drive_angle_deg"


@pytest.fixture(scope="module")
def client():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as c:
        yield c


@pytest.fixture(scope="module")
def sc():
    return flexcraft.examples.load("geo_comsat")


def grid():
    return {"hub.mass": np.linspace(800.0, 1200.0, 5), WINGS: np.linspace(0.0, 180.0, 13)}


def assert_same(a, b):
    """Every array bit for bit (NaN where NaN), and the metadata."""
    assert (a.dims, a.axis, a.order, a.track, a.name, a.translation) == (b.dims, b.axis, b.order, b.track,
                                                                          b.name, b.translation)
    for p in a.coords:
        np.testing.assert_array_equal(a.coords[p], b.coords[p])
    for name in ARRAYS:
        x, y = getattr(a, name), getattr(b, name)
        assert (x is None) == (y is None), name
        if x is not None:
            x, y = np.asarray(x), np.asarray(y)
            assert x.dtype == y.dtype and x.shape == y.shape, name
            np.testing.assert_array_equal(x, y, err_msg=name)


def crossing():
    """A pinned hub with point-mass hinged panels about x and about z: their modes
    cross (uncoupled) as the second stiffness sweeps, on every line of the grid."""
    panel = dict(inertia=np.zeros((3, 3)).tolist(), mass=3.0)
    return flexcraft.Spacecraft.from_dict({
        "spacecraft": {"translation": "locked"},
        "hub": hub(500.0, ((40.0, 0, 0), (0, 45.0, 0), (0, 0, 40.0))),
        "hinged_panel": [
            hinged_panel(hinge=[0.0, 1.0, 0.0], hinge_axis=[1.0, 0.0, 0.0], arm=[0.0, 1.0, 0.0], stiffness=100.0,
                         **panel),
            hinged_panel(hinge=[1.0, 0.0, 0.0], hinge_axis=[0.0, 0.0, 1.0], arm=[1.0, 0.0, 0.0], stiffness=50.0,
                         **panel),
        ],
    }), {"hinged_panel[0].mass": [2.0, 3.0, 4.0], "hinged_panel[1].stiffness": np.linspace(50.0, 200.0, 31)}


@pytest.mark.parametrize(("axis", "chunks"), [
    ("z", (2, 4)),  # blocks cut both axes, ragged at the ends
    ("x", 7),       # 7 points per block: 7 grid rows of 13
])
def test_every_value_equals_the_local_backend(client, sc, axis, chunks):
    local = portrait(sc, grid(), axis=axis, f=0.3, order="frequency", progress=False)
    dask = portrait(sc, grid(), axis=axis, f=0.3, order="frequency", progress=False, backend="dask", client=client,
                    chunks=chunks)
    assert_same(local, dask)


@pytest.mark.parametrize(("axis", "track", "chunks"), [
    (None, None, 70),                           # two whole tracked lines per block
    ("z", None, {"hinged_panel[0].mass": 1}),  # one line per block
    ("x", "hinged_panel[0].mass", (-1, 4)),     # tracked along the first axis
])
def test_tracked_modes_equal_the_local_backend(client, axis, track, chunks):
    craft, sweeps = crossing()
    local = portrait(craft, sweeps, axis=axis, order="tracked", track=track, progress=False)
    dask = portrait(craft, sweeps, axis=axis, order="tracked", track=track, progress=False, backend="dask",
                    client=client, chunks=chunks)
    assert_same(local, dask)
    if track is None:  # the tracking had work to do: it differs from frequency order after the crossing
        frequency = portrait(craft, sweeps, axis=axis, order="frequency", progress=False)
        assert not np.array_equal(frequency.omega, local.omega)


def test_point_lists_and_default_chunks(client, sc, tmp_path):
    rng = np.random.default_rng(3)
    pts = [{"hub.mass": m, "platform[0].length": L} for m, L in zip(rng.uniform(800, 1200, 700),
                                                                       rng.uniform(1.0, 3.0, 700))]
    local = portrait(sc, pts, axis="y", progress=False)
    assert_same(local, portrait(sc, pts, axis="y", progress=False, backend="dask", client=client))
    assert_same(local, portrait(sc, pts, axis="y", progress=False, backend="dask", client=client, chunks=64))
    zarr_out = str(tmp_path / "points.zarr")
    assert_same(local, portrait(sc, pts, axis="y", progress=False, backend="dask", client=client, chunks=100,
                                out=zarr_out))
    assert fd.open_dataset(zarr_out)["hub.mass"].dims == ("point",)


def test_spacecraft_travels_once_per_worker(client, sc):
    seen = []

    def look(done, total):
        if not seen:  # while the run is on: what the cluster holds, what each chunk needs
            held = {str(k): set(v) for k, v in client.who_has().items() if str(k).startswith("_Job-")}
            needs = client.run_on_scheduler(lambda dask_scheduler: {
                str(ts.key): {str(d.key) for d in ts.dependencies}
                for ts in dask_scheduler.tasks.values() if str(ts.key).startswith("flexcraft-portrait-")})
            seen.append((held, needs))

    portrait(sc, grid(), axis="z", backend="dask", client=client, chunks=5, progress=look)
    held, needs = seen[0]
    (job, workers), = held.items()  # one copy of the job (spacecraft, values, options) ...
    assert workers == set(client.scheduler_info()["workers"])  # ... on every worker
    assert needs and all(deps == {job} for deps in needs.values())  # chunks carry only their index


def test_npz_out_streams_the_gathered_blocks(client, sc, tmp_path):
    out = tmp_path / "p.npz"
    p = portrait(sc, grid(), axis=None, progress=False, backend="dask", client=client, chunks=7, out=out)
    assert isinstance(p.omega, np.memmap)
    assert_same(portrait(sc, grid(), axis=None, progress=False), load_portrait(out))


def test_progress_reports_every_chunk(client, sc):
    calls = []
    portrait(sc, grid(), axis="z", backend="dask", client=client, chunks=(2, -1), progress=lambda *a: calls.append(a))
    # 5 masses in blocks of 2 rows of 13: 26, 26, 13 points, in any order.
    assert len(calls) == 3 and all(total == 65 for _, total in calls)
    done = [d for d, _ in calls]
    assert done[-1] == 65 and sorted(np.diff([0, *done]).tolist()) == [13, 26, 26]


def test_worker_failure_is_the_local_error_at_the_same_grid_point(client, sc):
    sweeps = {"hub.mass": [1000.0, 900.0, 950.0], "solar_panel[*].lengths[1]": [5.0, 6.0, 0.0, 7.0]}
    with pytest.raises(ModelError) as local:
        portrait(sc, sweeps, order="frequency", progress=False)
    with pytest.raises(ModelError) as remote:
        portrait(sc, sweeps, order="frequency", progress=False, backend="dask", client=client, chunks=(1, 2))
    # The point (0, 2) sits at position 0 of block (0, 1): numbered 2 in the grid.
    assert "at grid point 2 (" in str(local.value)
    assert (remote.value.path, str(remote.value)) == (local.value.path, str(local.value))
    point = {"hub.mass": 1000.0, "solar_panel[*].lengths[1]": 0.0}
    assert (local.value.grid_index, local.value.point) == (remote.value.grid_index, remote.value.point) == (2, point)


class Stop(Exception):
    pass


def idle(client):
    for _ in range(100):
        if sum(client.run(lambda dask_worker: dask_worker.state.executing_count).values()) == 0:
            return
        time.sleep(0.05)
    raise AssertionError("the workers stay busy")


def test_zarr_run_interrupted_then_resumed(client, sc, tmp_path):
    out = str(tmp_path / "p.zarr")
    local = portrait(sc, grid(), axis=None, order="tracked", progress=False)
    kw = dict(axis=None, order="tracked", backend="dask", client=client, out=out)

    def interrupt(done, total):
        raise Stop

    with pytest.raises(Stop):
        portrait(sc, grid(), progress=interrupt, chunks=13, **kw)  # 5 blocks of one line each
    with pytest.raises(ModelError, match="unfinished"):
        fd.open_dataset(out)
    idle(client)  # cancelled tasks already running finish their writes
    seen = []
    resumed = portrait(sc, grid(), progress=lambda d, t: seen.append(d), **kw)
    first_run = seen[0]  # reported first: the points already written when the resumed run started
    assert 13 <= first_run < 65 and first_run % 13 == 0
    assert np.diff(seen).tolist() == [13] * ((65 - first_run) // 13) and seen[-1] == 65
    assert isinstance(resumed.omega, da.Array)  # lazy over the store
    assert_same(local, resumed)
    # A block whose arrays were written but whose done marker was not is computed again.
    zarr.open_array(store=out, path="omega", mode="r+")[2] = -1.0
    zarr.open_array(store=out, path=DONE, mode="r+")[2, 0] = False
    seen.clear()
    portrait(sc, grid(), progress=lambda d, t: seen.append(d), **kw)
    again = fd.load_zarr(out, lazy=False)
    assert seen == [52, 65] and isinstance(again.omega, np.ndarray)
    assert_same(local, again)
    ds = fd.open_dataset(out)
    assert list(ds["axis"].values) == ["x", "y", "z"] and "flexcraft_progress" not in ds
    np.testing.assert_array_equal(ds.k.sel(axis="z").values, local.k[..., 2])


def test_zarr_store_of_another_portrait_is_refused(client, sc, tmp_path):
    out = str(tmp_path / "p.zarr")
    # Frequency order: chunks of 10 and 20 points then differ (tracked ones hold whole lines of 13).
    options = dict(axis="z", order="frequency", progress=False, backend="dask", client=client, out=out)
    portrait(sc, grid(), chunks=20, **options)
    with pytest.raises(ModelError, match="another spacecraft, grid or options"):
        portrait(sc, grid(), f=2.0, **options)
    with pytest.raises(ModelError, match="was started with chunks"):
        portrait(sc, grid(), chunks=10, **options)
    (tmp_path / "plain.zarr").mkdir()
    with pytest.raises(ModelError, match="not a flexcraft Zarr portrait"):
        portrait(sc, grid(), axis="z", progress=False, backend="dask", client=client, out=str(tmp_path / "plain.zarr"))


def test_lazy_dataset_computes_the_local_values(client, sc):
    ds = fd.dataset(sc, grid(), axis=None, order="tracked", chunks={"hub.mass": 2})
    assert all(isinstance(ds[v].data, da.Array) for v in ds.data_vars)
    assert ds.omega.data.chunks[0] == (2, 2, 1) and ds.k.dims == ("hub.mass", WINGS, "mode", "axis")
    local = portrait(sc, grid(), axis=None, order="tracked", progress=False)
    computed = ds.compute()
    for name in ARRAYS:
        np.testing.assert_array_equal(computed[name].values, getattr(local, name), err_msg=name)
    np.testing.assert_array_equal(computed[WINGS].values, local.coords[WINGS])


@pytest.mark.parametrize(("chunks", "message"), [
    (0, "must be >= 1 points"),
    ((2,), "one size per grid axis"),
    ({"hub.masss": 2}, "'hub.masss' is not a grid axis"),
    ((2, 0), r"chunks\['solar_panel\[0\]"),
    ((2, 5), "tracked along this axis"),
    ("big", "points per chunk"),
])
def test_bad_chunks_name_the_remedy(client, sc, chunks, message):
    with pytest.raises(ModelError, match=message):
        portrait(sc, grid(), order="tracked", progress=False, backend="dask", client=client, chunks=chunks)


def test_backend_and_client_options(client, sc, monkeypatch):
    with pytest.raises(ModelError, match="must be 'local' or 'dask'"):
        portrait(sc, grid(), progress=False, backend="spark")
    with pytest.raises(ModelError, match="backend='dask' only"):
        portrait(sc, grid(), progress=False, chunks=4)
    with pytest.raises(ModelError, match="one of the two"):
        with fd.client_for():
            pass

    def none():
        raise ValueError("No clients found")

    monkeypatch.setattr(distributed, "get_client", none)
    with pytest.raises(ModelError, match="no Dask client is running"):
        portrait(sc, grid(), progress=False, backend="dask")


def test_cli_runs_on_a_scheduler_address(client, capsys, tmp_path):
    sweep = ["--sweep", "hub.mass=800:1200:3", "--sweep", "platform[0].length=1:3:4", "--axis", "z", "--json"]
    assert main(["portrait", "geo_comsat", *sweep]) == 0
    local = json.loads(capsys.readouterr().out)
    save = str(tmp_path / "cli.zarr")
    assert main(["portrait", "geo_comsat", *sweep, "--scheduler", client.scheduler.address, "--save", save]) == 0
    remote = json.loads(capsys.readouterr().out)
    assert remote == local
    assert fd.load_zarr(save).shape == (3, 4)
    assert main(["portrait", "geo_comsat", *sweep, "--scheduler", "x", "--workers", "2"]) == 2
    assert "one of the two" in capsys.readouterr().err


def test_load_portrait_opens_both_formats(client, sc, tmp_path):
    sweeps = grid()
    mem = portrait(sc, sweeps, axis="z", order="tracked", progress=False)
    mem.save(tmp_path / "p.npz")
    portrait(sc, sweeps, axis="z", order="tracked", progress=False, backend="dask", client=client,
             out=str(tmp_path / "p.zarr"))
    for name in ("p.npz", "p.zarr"):
        for mmap in (False, True):
            back = load_portrait(tmp_path / name, mmap=mmap)
            assert_same(back, mem)
            assert back.spacecraft.to_toml() == sc.to_toml()
