"""The digest of every input that determines a portrait's values: it names the
files a run can be resumed from (a streamed ``.npz``'s partial folder, a Zarr
store), so a run of other inputs never continues them."""

from __future__ import annotations

import hashlib
import json
from typing import Any

import numpy as np

from ._sweep import SweepSpec


def run_key(sc: Any, spec: SweepSpec, **options: Any) -> str:
    """Hex SHA-256 of the spacecraft, the sweep and the run's other ``options``
    (JSON values: a portrait's axis, f, reference_time and translation; a margin
    portrait's loop and a ``kind`` of its own), not of how the run is split into
    chunks or blocks, which do not change the values."""
    h = hashlib.sha256(json.dumps({
        "spacecraft": sc.to_toml(), "paths": list(spec.paths), "points": spec.points, "t_axis": spec.track,
        "order": spec.order, "mac_min": spec.mac_min, "cluster_tol": spec.cluster_tol, "solver": spec.solver,
        **options,
    }, sort_keys=True).encode())
    for c in spec.columns:
        h.update(np.ascontiguousarray(c, dtype=float).tobytes())
        h.update(b"|")
    return h.hexdigest()
