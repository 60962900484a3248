"""Write reflector_modes.csv: the cantilevered modes of a deployable reflector
(a 4 m boom with a 30 kg dish at its tip), as an FE tool would export them.

The "FE model" here is flexcraft's own Hermite beam element held at its root
(hub translation and rotation locked out by giving the hub a huge mass), so the
example is reproducible: ``python docs/examples/make_reflector_modes.py``.
Participation factors are those of the mass-normalised cantilevered modes
about the attachment point, rows Tx, Ty, Tz, Rx, Ry, Rz (NASTRAN's convention).
"""

from __future__ import annotations

import pathlib

import numpy as np
import scipy.linalg

import flexcraft

BOOM = {
    "root": [0.0, 0.0, 0.0], "axis": [0.0, 0.0, 1.0], "normal": [1.0, 0.0, 0.0],
    "length": 4.0, "mass_per_length": 2.5, "bending": 2.0e4, "bending_2": 2.0e4,
    "tip_mass": 30.0, "tip_inertia": [[12.0, 0, 0], [0, 12.0, 0], [0, 0, 20.0]], "elements": 24,
}


def _lagrange() -> flexcraft.LagrangeModel:
    sc = flexcraft.Spacecraft.from_dict({"hub": {"mass": 1.0, "inertia": np.eye(3).tolist()}, "beam": [BOOM]})
    return flexcraft.lagrange_model(sc, translation="free")


def boom_matrices() -> tuple[np.ndarray, np.ndarray]:
    """Mass and stiffness of the boom's elastic coordinates, root clamped (SI)."""
    lag = _lagrange()
    e = slice(6, lag.mass.shape[0])
    return lag.mass[e, e], lag.stiffness[e, e]


def cantilever_modes(n_modes: int = 6) -> tuple[np.ndarray, np.ndarray]:
    """Frequencies (Hz) and participation (6 × n_modes) of the clamped boom."""
    lag = _lagrange()
    e = slice(6, lag.mass.shape[0])
    mass, stiffness = boom_matrices()
    w2, phi = scipy.linalg.eigh(stiffness, mass)
    phi = phi[:, :n_modes]
    coupling = lag.mass[:6, e] @ phi  # rows θx, θy, θz, x, y, z
    participation = np.vstack([coupling[3:], coupling[:3]])
    return np.sqrt(w2[:n_modes]) / (2 * np.pi), participation


def main() -> None:
    freq, part = cantilever_modes()
    lines = ["# Cantilevered modes of the reflector boom (make_reflector_modes.py), about the",
             "# attachment point, appendage frame; participation in kg^0.5 and kg^0.5*m.",
             "mode,frequency_hz,Tx,Ty,Tz,Rx,Ry,Rz"]
    for i, (f, p) in enumerate(zip(freq, part.T), start=1):
        lines.append(",".join([str(i), repr(float(f)), *(repr(float(x)) for x in p)]))
    path = pathlib.Path(__file__).with_name("reflector_modes.csv")
    path.write_text("\n".join(lines) + "\n")
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
