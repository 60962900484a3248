"""The free-floating hub with hinged rigid panels against an independent
multibody derivation (sympy.physics.mechanics, exact rotations linearised at
rest, in tests/reference.py): matrices and modal model to 1e-8."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg

import flexcraft
from reference import sympy_hinged_matrices

HUB_INERTIA = [[900.0, 10.0, -5.0], [10.0, 800.0, 3.0], [-5.0, 3.0, 600.0]]
PANELS = [
    {"hinge": [1.1, 0.2, -0.3], "hinge_axis": [0.0, 1.0, 0.2], "arm": [1.5, 0.1, 0.2], "mass": 100.0,
     "inertia": [[40.0, 1.0, 0.0], [1.0, 75.0, -2.0], [0.0, -2.0, 108.3]], "stiffness": 300.0},
    {"hinge": [-0.9, 0.5, 0.4], "hinge_axis": [0.3, 0.0, 1.0], "arm": [-1.2, 0.4, 0.3], "mass": 60.0,
     "inertia": [[20.0, 0.0, 2.0], [0.0, 30.0, 0.0], [2.0, 0.0, 40.0]], "stiffness": 500.0},
]


@pytest.mark.parametrize("translation", ["free", "locked"])
def test_hinged_panels_agree_with_sympy_lagrange(translation):
    ms, ks = sympy_hinged_matrices(1000.0, HUB_INERTIA, PANELS, translation)
    sc = flexcraft.Spacecraft.from_dict(
        {"spacecraft": {"translation": translation}, "hub": {"mass": 1000.0, "inertia": HUB_INERTIA},
         "hinged_panel": PANELS})
    lag = flexcraft.lagrange_model(sc)
    np.testing.assert_allclose(lag.mass, ms, rtol=0, atol=1e-12 * np.abs(ms).max())
    np.testing.assert_allclose(lag.stiffness, ks, rtol=0, atol=1e-12 * np.abs(ks).max())

    # Modes of the sympy matrices by scipy: free-free problem K φ = ω² M φ.
    n_rigid = 6 if translation == "free" else 3
    w2 = scipy.linalg.eigh(ks, ms, eigvals_only=True)[n_rigid:]
    m3 = flexcraft.modal_model(sc, None)
    np.testing.assert_allclose(m3.omega, np.sqrt(w2), rtol=1e-8)
    # Attitude compliance at high frequency: [M⁻¹]_θθ = J⁻¹ + Σ L Lᵀ (1 + Σk identity).
    compliance = np.linalg.inv(ms)[:3, :3]
    np.testing.assert_allclose(np.linalg.inv(m3.inertia) + m3.participation.T @ m3.participation,
                               compliance, rtol=1e-8, atol=1e-8 * np.abs(compliance).max())
