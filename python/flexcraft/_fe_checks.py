"""Checks an engineer runs on a modal model from finite-element output.

Shared by :mod:`flexcraft.craig_bampton` and :mod:`flexcraft.meffmass`: the
decomposition of a 6 × 6 rigid mass matrix into mass, centre of mass and
inertia (which fails when the matrix is not a rigid body's), near-repeated
modes, and a plausibility test of the units. Errors are
:class:`~flexcraft.errors.ModelError`, doubts :class:`~flexcraft.errors.ModelWarning`;
both name the source (``where``).
"""

from __future__ import annotations

import warnings

import numpy as np

from flexcraft.errors import ModelError, ModelWarning

# A rigid body's 6 × 6 mass matrix has three equal translational masses and a
# skew coupling block; FE mass matrices meet that to rounding (1e-10 on the
# outboard model), a wrong coordinate system or scalar masses on some DOF by far more.
RIGID_RTOL = 1e-6
# Two modes closer than this relative spacing mix under small model changes:
# their individual participation is not robust, their sum is.
REPEATED_RTOL = 1e-3
# Mass over the cube of the appendage's size (largest radius of gyration about
# the centre of mass, or its distance from the attachment point): deployed
# booms reach 1e-3 kg/m³, the densest metal 2.3e4. A length unit off by 1000
# moves it by 1e9.
DENSITY_RANGE = (1e-5, 2.3e4)


def skew(c: np.ndarray) -> np.ndarray:
    """[c]×, the 3 × 3 matrix with [c]× u = c × u."""
    return np.array([[0.0, -c[2], c[1]], [c[2], 0.0, -c[0]], [-c[1], c[0], 0.0]])


def mass_properties(m_bb: np.ndarray, where: str) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass, centre of mass and inertia about it from a rigid mass matrix about P.

    Parameters
    ----------
    m_bb : (6, 6) ndarray
        Over (Tx, Ty, Tz, Rx, Ry, Rz) about P: ``[[m I, -m [c]×], [m [c]×, I_c - m [c]×²]]``.
    where : str
        The source, for messages.

    Returns
    -------
    mass : float
    center_of_mass : (3,) ndarray
        P to the centre of mass.
    inertia : (3, 3) ndarray
        About the centre of mass.

    Raises
    ------
    ModelError
        If the matrix is not a rigid body's to ``RIGID_RTOL``: three equal
        masses, a skew coupling, an inertia about the centre of mass with no
        negative principal moment.
    """
    m_bb = np.asarray(m_bb, dtype=float)
    if m_bb.shape != (6, 6) or not np.all(np.isfinite(m_bb)):
        raise ModelError(where, f"the rigid mass matrix must be 6 × 6 and finite, got shape {m_bb.shape}")
    masses = np.diag(m_bb)[:3]
    mass = float(np.mean(masses))
    if not mass > 0 or np.ptp(masses) > RIGID_RTOL * mass:
        raise ModelError(
            where,
            f"the rigid mass matrix is not a rigid body's: its translational masses are {masses.tolist()} "
            "(they must be equal and > 0; check the boundary's coordinate systems and the units)",
        )
    cx = m_bb[3:, :3] / mass
    c = np.array([cx[2, 1], cx[0, 2], cx[1, 0]])
    inertia = m_bb[3:, 3:] + mass * skew(c) @ skew(c)
    rebuilt = np.block([[mass * np.eye(3), -mass * skew(c)], [mass * skew(c), inertia - mass * skew(c) @ skew(c)]])
    d = np.sqrt(np.abs(np.diag(m_bb)))
    err = np.max(np.abs(m_bb - rebuilt) / np.maximum(np.outer(d, d), 1e-300))
    if err > RIGID_RTOL:
        raise ModelError(
            where,
            f"the rigid mass matrix is not a rigid body's (off by {err:.2e} of its diagonal): its "
            "translation-rotation coupling must be skew and symmetric between the two blocks",
        )
    # The inertia about the centre of mass is a difference (about P minus m c²):
    # its rounding is relative to the inertia about P, and a point mass's comes
    # out a few ulps negative.
    lam, vec = np.linalg.eigh(0.5 * (inertia + inertia.T))
    scale = float(np.max(np.abs(np.diag(m_bb)[3:])))
    if lam[0] < -RIGID_RTOL * scale:
        raise ModelError(where, f"the rigid mass matrix is not a rigid body's: its inertia about the centre of "
                                f"mass has a negative principal moment {lam[0]:.6g}")
    return mass, c, (vec * np.maximum(lam, 0.0)) @ vec.T


def repeated_groups(frequencies_hz: np.ndarray, rtol: float = REPEATED_RTOL) -> list[list[int]]:
    """Groups of mode indices (sorted frequencies, 0-based) closer than ``rtol`` to a neighbour."""
    f = np.asarray(frequencies_hz, dtype=float)
    order = np.argsort(f, kind="stable")
    groups: list[list[int]] = []
    for a, b in zip(order[:-1], order[1:]):
        if f[b] - f[a] <= rtol * f[b]:
            if groups and groups[-1][-1] == a:
                groups[-1].append(int(b))
            else:
                groups.append([int(a), int(b)])
    return groups


def warn_repeated(frequencies_hz: np.ndarray, where: str) -> None:
    """Warn, naming ``where``, when modes are near-repeated."""
    groups = repeated_groups(frequencies_hz)
    if groups:
        listed = ", ".join("–".join(str(i + 1) for i in g) for g in groups)
        warnings.warn(
            f"{where}: near-repeated modes (within {REPEATED_RTOL:.1%}): {listed}; each one's "
            "participation is not robust to small model changes, the group's sum is",
            ModelWarning,
            stacklevel=3,
        )


def density(mass: float, center_of_mass: np.ndarray, inertia: np.ndarray) -> float | None:
    """Mass over the cube of the appendage's size, kg/m³ (None for a point at P)."""
    gyration = np.sqrt(max(float(np.max(np.linalg.eigvalsh(inertia))), 0.0) / mass)
    size = max(gyration, float(np.linalg.norm(center_of_mass)))
    return mass / size**3 if size > 0 else None


def warn_implausible(mass: float, center_of_mass: np.ndarray, inertia: np.ndarray, where: str) -> None:
    """Warn when mass and size (SI) make no physical sense together: a unit is likely wrong."""
    rho = density(mass, center_of_mass, inertia)
    if rho is not None and not DENSITY_RANGE[0] <= rho <= DENSITY_RANGE[1]:
        size = (mass / rho) ** (1 / 3)
        warnings.warn(
            f"{where}: a {mass:.4g} kg appendage {size:.4g} m in size (largest of the radius of "
            f"gyration and the centre-of-mass distance) has an implausible density {rho:.3g} kg/m³ "
            f"(expected {DENSITY_RANGE[0]:g} to {DENSITY_RANGE[1]:g}): check the declared units",
            ModelWarning,
            stacklevel=3,
        )
