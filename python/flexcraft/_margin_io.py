"""Files of margin portraits: the arrays' names and shapes, the metadata (with
the loop's options, so a loaded portrait can still solve off the grid), and
reading an ``.npz`` back, memory-mapped or whole. The streaming of a run into
such a file is :class:`flexcraft._portrait_io.Store`'s, as for portraits."""

from __future__ import annotations

from typing import Any

import numpy as np

from ._linear_controller import LinearController
from ._portrait_io import read_npz
from .errors import ModelError

FORMAT = "flexcraft-margin-portrait-1"
#: Grid-shaped results (the first group) and per-mode results (grid + (n_modes,)).
SCALARS = ("stable", "gain_margin_db", "gain_margin_frequency", "phase_margin_deg", "phase_margin_frequency",
           "delay_margin", "modulus_margin", "modulus_frequency", "disk_margin", "unstable_poles", "crossovers")
PER_MODE = ("mode_class", "mode_peak_gain_db", "mode_phase_deg", "mode_cl_frequency", "mode_cl_damping")
ARRAYS = SCALARS + PER_MODE
_INTEGER = {"stable": np.bool_, "unstable_poles": np.int64, "crossovers": np.int64, "mode_class": np.int8}
#: The stored dtype of every array.
DTYPES: dict[str, Any] = {name: _INTEGER.get(name, np.float64) for name in ARRAYS}


def controller_to_json(controller: Any) -> dict[str, Any]:
    """A controller as JSON: a LinearController's fields, or a python-control
    LTI's transfer function (numerator, denominator, dt), both exactly rebuilt
    by :func:`controller_from_json`."""
    if isinstance(controller, LinearController):
        return {"kind": "linear", "kp": controller.kp, "kd": controller.kd, "ki": controller.ki,
                "rolloff": None if controller.rolloff is None else list(controller.rolloff),
                "notches": [[n.frequency, n.depth, n.width] for n in controller.notches]}
    import control

    tf = control.tf(controller)
    dt = tf.dt
    return {"kind": "transfer_function", "num": np.asarray(tf.num[0][0], float).tolist(),
            "den": np.asarray(tf.den[0][0], float).tolist(), "dt": dt if isinstance(dt, bool) or dt is None else
            float(dt)}


def controller_from_json(d: dict[str, Any]) -> Any:
    if d["kind"] == "linear":
        rolloff = None if d["rolloff"] is None else (int(d["rolloff"][0]), float(d["rolloff"][1]))
        return LinearController(d["kp"], d["kd"], d["ki"], rolloff=rolloff, notches=[tuple(n) for n in d["notches"]])
    import control

    return control.tf(d["num"], d["den"], d["dt"])


def options_to_json(options: dict[str, Any]) -> dict[str, Any]:
    """The loop's options of a margin portrait as JSON (the controller as above)."""
    out = dict(options)
    out["controller"] = controller_to_json(options["controller"])
    out["damping"] = np.asarray(options["damping"], dtype=float).tolist()
    return out


def options_from_json(d: dict[str, Any]) -> dict[str, Any]:
    return {**d, "controller": controller_from_json(d["controller"])}


def read(path: str, *, mmap: bool) -> tuple[dict[str, Any], dict[str, np.ndarray], dict[str, np.ndarray]]:
    """Metadata, coordinates and arrays of a margin portrait ``.npz``."""
    meta, arrays, coords = read_npz(path, ARRAYS, mmap=mmap, not_zip="not a flexcraft margin portrait: expected an "
                                    ".npz file written by MarginPortrait.save or margin_portrait(out=...)")
    if (meta or {}).get("format") != FORMAT:
        raise ModelError(path, f"not a flexcraft margin portrait (format {(meta or {}).get('format')!r}); a "
                               "dynamic portrait reads with flexcraft.load_portrait")
    missing = [name for name, arr in arrays.items() if arr is None]
    if missing:
        raise ModelError(path, f"a margin portrait without {', '.join(missing)}: the file is damaged")
    return meta, coords, arrays
