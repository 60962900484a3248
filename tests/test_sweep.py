"""The sweep specification: the attributes the binding reads, the tracked-axis
rule, and that every sweeping caller parses a grid through it alike."""

from __future__ import annotations

import dataclasses
import pickle

import numpy as np
import pytest

import flexcraft
from flexcraft import ModelError, paths
from flexcraft._run_key import run_key
from flexcraft._sweep import CLUSTER_TOL, MAC_MIN, SweepSpec, resolved, sweep_spec

WINGS = "solar_panel[0].drive_angle_deg|-solar_panel[1].drive_angle_deg"
LENGTH = "solar_panel[*].lengths[1]"


@pytest.fixture(scope="module")
def sc():
    return flexcraft.examples.load("geo_comsat")


def test_the_attributes_the_binding_reads(sc):
    spec = sweep_spec(sc, {(WINGS.split("|")[0], " " + WINGS.split("|")[1]): [0, 45], LENGTH: [2.0, 3.0, 4.0]})
    assert [f.name for f in dataclasses.fields(SweepSpec)] == [
        "paths", "indices", "scales", "columns", "points", "track", "mac_min", "cluster_tol", "solver"]
    assert spec.paths == (WINGS, LENGTH)  # a tuple key, spaces stripped: the canonical label
    first, second = (paths.resolve(sc, p) for p in WINGS.replace("-", "").split("|"))
    assert spec.indices[0] == (*first, *second) and spec.scales[0] == (1.0,) * len(first) + (-1.0,) * len(second)
    assert spec.indices[1] == tuple(paths.resolve(sc, LENGTH)) and set(spec.scales[1]) == {1.0}
    assert all(isinstance(i, int) for t in spec.indices for i in t)
    assert all(c.dtype == np.float64 and c.ndim == 1 for c in spec.columns)
    assert (spec.shape, spec.n_points, spec.dims, spec.points) == ((2, 3), 6, (WINGS, LENGTH), False)
    assert (spec.track, spec.order, spec.track_dim) == (1, "tracked", LENGTH)
    assert (spec.mac_min, spec.cluster_tol, spec.solver) == (MAC_MIN, CLUSTER_TOL, "auto") == (0.8, 1e-9, "auto")
    np.testing.assert_array_equal(spec.coords[LENGTH], [2.0, 3.0, 4.0])
    with pytest.raises(dataclasses.FrozenInstanceError):
        spec.track = 0  # type: ignore[misc]
    back = pickle.loads(pickle.dumps(spec))  # shipped to Dask workers
    assert back.paths == spec.paths and np.array_equal(back.columns[1], spec.columns[1])


def test_the_tracked_axis_rule(sc):
    grid = {WINGS: [0, 45], LENGTH: [2.0, 3.0]}
    assert sweep_spec(sc, grid, track=WINGS).track == 0
    assert sweep_spec(sc, grid, order="frequency").track is None
    listed = sweep_spec(sc, [{LENGTH: 2.0, WINGS: 0}, {LENGTH: 3.0, WINGS: 10}])
    assert (listed.points, listed.shape, listed.dims, listed.track, listed.track_dim) == (
        True, (2,), ("point",), 0, "point")
    with pytest.raises(ModelError, match="track.*one of the swept paths"):
        sweep_spec(sc, grid, track="hub.mass")
    with pytest.raises(ModelError, match="only used with order='tracked'"):
        sweep_spec(sc, grid, order="frequency", track=LENGTH)
    with pytest.raises(ModelError, match="order.*'frequency' or 'tracked'"):
        sweep_spec(sc, grid, order="shapes")
    for bad, name in ((dict(mac_min=1.5), "mac_min"), (dict(cluster_tol=1.0), "cluster_tol"),
                      (dict(solver="qr"), "solver")):
        with pytest.raises(ModelError, match=name):
            sweep_spec(sc, grid, **bad)


def test_blocks_first_point_and_the_empty_sweep(sc):
    spec = sweep_spec(sc, {WINGS: [0, 30, 60], LENGTH: [2.0, 3.0]})
    part = spec.block((slice(1, 3), slice(0, 1)))
    assert part.shape == (2, 1) and part.track == spec.track and part.indices == spec.indices
    np.testing.assert_array_equal(part.columns[0], [30, 60])
    one = spec.first()
    assert (one.points, one.track, one.shape) == (True, None, (1,))
    assert [float(c[0]) for c in one.columns] == [0.0, 2.0]
    empty = SweepSpec.empty()
    assert (empty.paths, empty.shape, empty.n_points, empty.dims) == ((), (), 1, ())


def test_a_spec_rebuilt_from_stored_columns_has_the_same_run_key(sc):
    # A stored portrait's sweep (paths and columns) gives back the spec it was run with.
    spec = sweep_spec(sc, {WINGS: [0, 30], LENGTH: [2.0, 3.0]}, track=WINGS)
    again = resolved(sc, spec.paths, spec.columns, points=False, track=0)
    options = dict(axis="z", f=1.0, reference_time=1.0, translation=None)
    assert run_key(sc, spec, **options) == run_key(sc, again, **options)
    assert run_key(sc, spec, **options) != run_key(sc, dataclasses.replace(spec, track=1), **options)


@pytest.mark.parametrize("sweeps, message", [
    ({}, "at least one parameter path"),
    ({"solar_panel[0].drive_angel_deg": [0]}, "drive_angle_deg"),  # did-you-mean
    ({LENGTH: []}, "at least one value"),
    ({LENGTH: [1.0], f" {LENGTH}": [2.0]}, "swept twice"),
    ([{LENGTH: 1.0}, {WINGS: 2.0}], "same paths"),
    ("hub.mass", "mapping"),
])
def test_every_sweeping_caller_refuses_a_bad_grid_alike(sc, sweeps, message):
    from flexcraft.control import Relay

    calls = [
        lambda: flexcraft.portrait(sc, sweeps, progress=False),
        lambda: flexcraft.sweep_closed_loop(sc, sweeps, Relay(0.05, 1e-3), axis="z", t_end=1.0, progress=False),
    ]
    for call in calls:
        with pytest.raises(ModelError, match=message):
            call()


def test_a_law_field_swept_twice_is_refused(sc):
    from flexcraft.control import Relay

    with pytest.raises(ModelError, match="law.deadband.*swept twice"):
        flexcraft.sweep_closed_loop(sc, {"law.deadband": [1e-3], " law.deadband": [2e-3]}, Relay(0.05, 1e-3),
                                    axis="z", t_end=1.0, progress=False)
