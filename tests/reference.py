"""An independent reference model of a branched flexible spacecraft.

Written from the physics (docs/theory.rst sections 1-5, the paper's eq. 2-13) and sharing
no code with :mod:`flexcraft`, so that the package's Rust core can be cross-checked
against it. Three routes, each independent of the others where it can be:

- :func:`reference_matrices` builds the Lagrange model ``M q'' + K q = C Gamma``
  from a parsed spacecraft file. ``M`` comes from each body's velocity evaluated as
  a *function* of the generalized velocities (one unit velocity at a time), as the
  bilinear form of the kinetic energy ``T = 1/2 sum(m v.v + w.I w)``; ``K`` comes
  from the element potential energies written literally as in the paper, by
  polarization of the quadratic form.
- :func:`reference_modes` gives the modal physical model (omega_i, k_i) per axis:
  massless combinations removed by static condensation, the hub-free generalized
  eigenproblem solved with :func:`scipy.linalg.eigh`, equal-frequency clusters
  grouped so that their total k is compared, not the basis-dependent split.
- :func:`sympy_hinged_matrices` derives M and K of a free-floating (or pinned) hub
  carrying hinged rigid panels with :mod:`sympy.physics.mechanics` (exact rotation
  kinematics, Lagrange's equations, then linearization at rest).

Conventions (docs/guide/conventions.rst):
generalized coordinates ``[theta_x, theta_y, theta_z, (x, y, z if translation is
free), q...]``, elements in canonical order (every ``solar_panel`` in file order,
then every ``platform``, then every ``hinged_panel``), SI units, body frame at the
hub centre of mass.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np
import scipy.linalg as sla

__all__ = [
    "ReferenceModes",
    "condense",
    "link_frame",
    "reference_matrices",
    "reference_modes",
    "sympy_hinged_matrices",
]


# ---------------------------------------------------------------------------
# Geometry helpers
# ---------------------------------------------------------------------------


def _unit(v: Sequence[float]) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def _rotate(v: np.ndarray, axis: np.ndarray, angle: float) -> np.ndarray:
    """Right-handed rotation of ``v`` about the unit ``axis`` (Rodrigues)."""
    return (
        v * np.cos(angle)
        + np.cross(axis, v) * np.sin(angle)
        + axis * np.dot(axis, v) * (1.0 - np.cos(angle))
    )


def link_frame(axis: Sequence[float]) -> np.ndarray:
    """Right-handed link frame ``(e_x, e_y, e_z)`` of a platform's elastic link.

    The file gives only the link direction ``e_z``; ``e_x`` is the spacecraft
    axis least aligned with ``e_z`` (the first one on a tie), made orthogonal to
    ``e_z``, and ``e_y = e_z x e_x``. A link along +z gets (x, y, z), along +x
    gets (y, z, x), along +y gets (x, -z, y). This is the package's convention:
    the bending stiffness is isotropic, so the choice changes no frequency or
    excitability, but it does change the platform's rows of M and K.

    Parameters
    ----------
    axis : (3,) array_like
        Link direction, any length.

    Returns
    -------
    (3, 3) ndarray
        Rows ``e_x, e_y, e_z``, orthonormal, ``e_x x e_y = e_z``.
    """
    ez = _unit(axis)
    guide = np.eye(3)[int(np.argmin(np.abs(ez)))]
    ex = _unit(guide - np.dot(guide, ez) * ez)
    return np.array([ex, np.cross(ez, ex), ez])


# ---------------------------------------------------------------------------
# Bodies and elements
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class _Body:
    """A point mass or rigid body carried by one element.

    ``shape`` and ``rotation`` are (3, n_local): CoM displacement and small
    rotation per unit local elastic coordinate; ``first`` is the index of the
    element's first coordinate in the full generalized coordinate vector.
    """

    mass: float
    inertia: np.ndarray
    position: np.ndarray
    shape: np.ndarray
    rotation: np.ndarray
    first: int


@dataclass(frozen=True)
class _Element:
    labels: list[str]
    bodies: list[_Body]
    # Potential energy as a function of the element's own coordinates, J.
    potential: Callable[[np.ndarray], float]


def _solar_panel(p: dict, first: int, prefix: str) -> _Element:
    """The paper's 4-mass lumped solar panel (Fig. 2), coordinates (q1..q4, gamma~)."""
    root = np.asarray(p["root"], float)
    a = _unit(p["axis"])
    n = _rotate(_unit(p["normal"]), a, np.radians(p.get("drive_angle_deg", 0.0)))
    w = np.cross(a, n)
    m1, m2, m3, m4 = (float(v) for v in p["masses"])
    r1, r2, r3, r4 = (float(v) for v in p["lengths"])
    l = r1 + r2
    tip = root + l * a
    positions = [root + r1 * a, tip, tip + r3 * w, tip + r4 * w]
    # Rows: deflection of each mass along n per unit (q1, q2, q3, q4, gamma~).
    deflection = np.array(
        [
            [r1, 0.0, 0.0, 0.0, 0.0],
            [l, r2, 0.0, 0.0, 0.0],
            [l, r2, r3, 0.0, r3],
            [l, r2, 0.0, r4, r4],
        ]
    )
    bodies = [
        _Body(m, np.zeros((3, 3)), pos, np.outer(n, row), np.zeros((3, 5)), first)
        for m, pos, row in zip((m1, m2, m3, m4), positions, deflection)
    ]
    b1, b2, b3, b4 = (float(B) / abs(r) for B, r in zip(p["bending"], p["lengths"]))
    c_gamma = float(p["torsion"])

    def potential(q: np.ndarray) -> float:
        q1, q2, q3, q4, g = q
        bend = 6.0 * b1 * b2 / (4.0 * b1 + 21.0 * b2)
        return (
            bend * ((b1 / b2 + 1.0) * q1**2 + q2**2 - q1 * q2)
            + 1.5 * (b3 * q3**2 + b4 * q4**2)
            + 0.5 * c_gamma * g**2
        )

    labels = [f"{prefix}.{c}" for c in ("q1", "q2", "q3", "q4", "gamma")]
    return _Element(labels, bodies, potential)


def _platform(p: dict, first: int, prefix: str) -> _Element:
    """Rigid body on a massless elastic link, coordinates (q_x, q_y, phi_x, phi_y, phi_z)."""
    ex, ey, ez = link_frame(p["axis"])
    L = float(p["length"])
    offset = np.asarray(p.get("offset", [0.0, 0.0, 0.0]), float)
    position = np.asarray(p["attach"], float) + L * ez + offset
    # A tip rotation phi moves the CoM by phi x offset.
    shape = np.column_stack(
        [ex, ey, np.cross(ex, offset), np.cross(ey, offset), np.cross(ez, offset)]
    )
    rotation = np.column_stack([np.zeros(3), np.zeros(3), ex, ey, ez])
    inertia = np.asarray(p["inertia"], float)
    body = _Body(float(p["mass"]), inertia, position, shape, rotation, first)
    EI, GJ = float(p["bending"]), float(p["torsion"])

    def potential(q: np.ndarray) -> float:
        qx, qy, fx, fy, fz = q
        # Euler-Bernoulli cantilever tip: phi_y is the slope of q_x, -phi_x that of q_y.
        xz = 12.0 * qx**2 - 12.0 * L * qx * fy + 4.0 * L**2 * fy**2
        yz = 12.0 * qy**2 + 12.0 * L * qy * fx + 4.0 * L**2 * fx**2
        return 0.5 * EI / L**3 * (xz + yz) + 0.5 * GJ / L * fz**2

    labels = [f"{prefix}.{c}" for c in ("qx", "qy", "phix", "phiy", "phiz")]
    return _Element(labels, [body], potential)


def _hinged_panel(p: dict, first: int, prefix: str) -> _Element:
    """Rigid panel on a torsion-spring hinge, one coordinate beta."""
    h = _unit(p["hinge_axis"])
    arm = np.asarray(p["arm"], float)
    body = _Body(
        float(p["mass"]),
        np.asarray(p["inertia"], float),
        np.asarray(p["hinge"], float) + arm,
        np.cross(h, arm)[:, None],
        h[:, None],
        first,
    )
    c = float(p["stiffness"])
    return _Element([f"{prefix}.beta"], [body], lambda q: 0.5 * c * q[0] ** 2)


_BUILDERS = (
    ("solar_panel", _solar_panel),
    ("platform", _platform),
    ("hinged_panel", _hinged_panel),
)


# ---------------------------------------------------------------------------
# Lagrange model
# ---------------------------------------------------------------------------


def _hessian_of_quadratic(f: Callable[[np.ndarray], float], n: int) -> np.ndarray:
    """Hessian of a quadratic form with f(0) = 0, by polarization (exact up to rounding)."""
    e = np.eye(n)
    diag = np.array([f(e[i]) for i in range(n)])
    H = np.diag(2.0 * diag)
    for i in range(n):
        for j in range(i + 1, n):
            H[i, j] = H[j, i] = f(e[i] + e[j]) - diag[i] - diag[j]
    return H


def reference_matrices(
    doc: dict, translation: str | None = None
) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """Mass and stiffness matrices of the linear Lagrange model (paper eq. 3).

    Parameters
    ----------
    doc : dict
        A parsed spacecraft file (``tomllib.load``), docs/guide/spacecraft.rst.
    translation : {"free", "locked"} or None
        ``"free"`` keeps the hub translation (x, y, z) as coordinates,
        ``"locked"`` pins the hub at its centre of mass (the paper's eq. 2).
        None takes ``doc["spacecraft"]["translation"]``, default ``"free"``.

    Returns
    -------
    M : (n, n) ndarray
        Mass matrix, kg, kg·m, kg·m² by coordinate kind.
    K : (n, n) ndarray
        Stiffness matrix (block-diagonal over elements, zero rigid block).
    labels : list of str
        n coordinate names: ``theta_x..z``, ``x, y, z`` when free, then
        ``"<kind>[<index>].<coordinate>"`` per element in canonical order, e.g.
        ``"solar_panel[1].gamma"``, ``"platform[0].phiz"``, ``"hinged_panel[2].beta"``.
    """
    if translation is None:
        translation = doc.get("spacecraft", {}).get("translation", "free")
    if translation not in ("free", "locked"):
        raise ValueError(f"translation must be 'free' or 'locked', got {translation!r}")
    free = translation == "free"
    n_rigid = 6 if free else 3
    labels = ["theta_x", "theta_y", "theta_z"] + (["x", "y", "z"] if free else [])

    elements: list[tuple[int, _Element]] = []
    first = n_rigid
    for key, build in _BUILDERS:
        for index, p in enumerate(doc.get(key, [])):
            element = build(p, first, f"{key}[{index}]")
            elements.append((first, element))
            labels += element.labels
            first += len(element.labels)
    n = first

    hub = doc["hub"]
    # The hub: at the origin, with no elastic coordinates of its own.
    none = np.zeros((3, 0))
    J0 = np.asarray(hub["inertia"], float)
    bodies = [_Body(float(hub["mass"]), J0, np.zeros(3), none, none, 0)]
    for _, element in elements:
        bodies += element.bodies

    def velocities(body: _Body, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        # First-order velocity of the body's CoM and its angular velocity, for a
        # generalized velocity u: rotation of the hub about its CoM, hub
        # translation, then the body's own elastic motion.
        theta_dot = u[:3]
        v = np.cross(theta_dot, body.position)
        if free:
            v = v + u[3:6]
        local = u[body.first : body.first + body.shape.shape[1]]
        return v + body.shape @ local, theta_dot + body.rotation @ local

    M = np.zeros((n, n))
    unit = np.eye(n)
    for body in bodies:
        # Columns: the body's velocity and angular velocity per unit generalized velocity.
        V = np.empty((3, n))
        W = np.empty((3, n))
        for j in range(n):
            V[:, j], W[:, j] = velocities(body, unit[j])
        # Bilinear form of T: M_ij = m v(e_i).v(e_j) + w(e_i).I w(e_j).
        M += body.mass * V.T @ V + W.T @ body.inertia @ W

    K = np.zeros((n, n))
    for start, element in elements:
        size = len(element.labels)
        block = _hessian_of_quadratic(element.potential, size)
        K[start : start + size, start : start + size] = block
    return M, K, labels


# ---------------------------------------------------------------------------
# Modal physical model
# ---------------------------------------------------------------------------


def condense(M: np.ndarray, K: np.ndarray, n_rigid: int, *, rcond: float = 1e-9):
    """Remove the massless elastic combinations by static condensation.

    A combination z of elastic coordinates with ``z^T M_ee z = 0`` moves no body,
    so it carries no inertia force and no external force: it follows the others
    statically, ``N^T K q = 0``.

    Parameters
    ----------
    M, K : (n, n) ndarray
        Lagrange model; the first ``n_rigid`` coordinates are rigid.
    n_rigid : int
        3 (hub pinned) or 6 (free-floating).
    rcond : float
        Relative threshold, on the diagonally scaled elastic mass block, below
        which an eigenvalue counts as massless.

    Returns
    -------
    Mc, Kc : (n_rigid + m, n_rigid + m) ndarray
        Condensed model over the rigid coordinates and m = n - n_rigid - n_massless
        new elastic coordinates.
    T : (n, n_rigid + m) ndarray
        Map from condensed to original coordinates, ``q = T eta``.
    """
    Mee = M[n_rigid:, n_rigid:]
    d = np.diag(Mee).copy()
    # Diagonal scaling makes the threshold independent of units and of the
    # spread between hub inertias and appendage masses.
    s = np.where(d > 0.0, 1.0 / np.sqrt(np.where(d > 0.0, d, 1.0)), 1.0)
    Y = sla.null_space(s[:, None] * Mee * s[None, :], rcond=rcond)
    n_e = Mee.shape[0]
    if Y.shape[1] == 0:
        C = np.eye(n_e)
    else:
        N, _ = np.linalg.qr(s[:, None] * Y)
        # Orthonormal complement of the massless directions.
        T_e = sla.null_space(N.T)
        Kee = K[n_rigid:, n_rigid:]
        KNN = N.T @ Kee @ N
        if np.linalg.eigvalsh(KNN).min() <= 0.0:
            raise np.linalg.LinAlgError(
                "a massless combination has no stiffness: its motion is indeterminate"
            )
        C = T_e - N @ np.linalg.solve(KNN, N.T @ Kee @ T_e)
    T = sla.block_diag(np.eye(n_rigid), C)
    return T.T @ M @ T, T.T @ K @ T, T


@dataclass(frozen=True)
class ReferenceModes:
    """Modal physical model over all three attitude axes (docs/theory.rst sections 3-4).

    Attributes
    ----------
    omega : (n,) ndarray
        Hub-free natural frequencies, rad/s, ascending (0 for mechanisms).
    participation : (n, 3) ndarray
        Attitude part of ``L_i = M_rr^-1 M_re phi_i`` with ``phi^T M* phi = 1``,
        1/sqrt(kg·m²).
    k : (n, 3) ndarray
        Excitability coefficients ``k_ia = J_a L_ia^2`` per axis (dimensionless).
    inertia : (3,) ndarray
        ``J_a = 1/[J^-1]_aa``, kg·m² (about the system CoM when translation is free).
    hub_free_inertia : (3,) ndarray
        ``J_hf,a = 1/[M_c^-1]_aa``, the inertia moving with the hub at infinite
        frequency, kg·m².
    clusters : tuple of (m,) int ndarray
        Index groups of equal frequencies, in ascending order, covering all modes.
    """

    omega: np.ndarray
    participation: np.ndarray
    k: np.ndarray
    inertia: np.ndarray
    hub_free_inertia: np.ndarray
    clusters: tuple

    def cluster_k(self, axis: int) -> np.ndarray:
        """Total k of each cluster about ``axis`` (0, 1, 2); (n_clusters,).

        Unlike the split within a cluster, the total does not depend on the
        basis the eigensolver happened to pick.
        """
        return np.array([self.k[c, axis].sum() for c in self.clusters])

    def cluster_omega(self) -> np.ndarray:
        """Mean frequency of each cluster, rad/s; (n_clusters,)."""
        return np.array([self.omega[c].mean() for c in self.clusters])


def _clusters(omega: np.ndarray, rtol: float, atol: float) -> tuple:
    groups: list[list[int]] = []
    for i, w in enumerate(omega):
        if groups and w - omega[groups[-1][-1]] <= rtol * w + atol:
            groups[-1].append(i)
        else:
            groups.append([i])
    return tuple(np.array(g) for g in groups)


def reference_modes(
    M: np.ndarray,
    K: np.ndarray,
    n_rigid: int,
    *,
    cluster_rtol: float = 1e-6,
    cluster_atol: float = 1e-9,
) -> ReferenceModes:
    """Modal physical model (omega_i, k_i per axis) of a Lagrange model.

    Parameters
    ----------
    M, K : (n, n) ndarray
        Lagrange model, rigid coordinates first, attitude (theta_x, theta_y,
        theta_z) as the first three.
    n_rigid : int
        Number of rigid coordinates: 3 (hub pinned) or 6 (free-floating).
    cluster_rtol, cluster_atol : float
        Consecutive frequencies closer than ``rtol*omega + atol`` (rad/s) form one
        cluster.

    Returns
    -------
    ReferenceModes

    Raises
    ------
    numpy.linalg.LinAlgError
        A massless combination without stiffness, or negative stiffness.

    Notes
    -----
    Eliminating the rigid accelerations from ``M_rr r'' + M_re e'' = Gamma``,
    ``M_er r'' + M_ee e'' + K_ee e = 0`` gives ``M* e'' + K_ee e = -M_er M_rr^-1
    Gamma``; with ``e = phi eta`` the hub attitude is
    ``theta = [J^-1/s^2 + sum L_i L_i^T/(s^2 + omega_i^2)] Gamma``.
    """
    Mc, Kc, _ = condense(M, K, n_rigid)
    r, e = slice(0, n_rigid), slice(n_rigid, None)
    Mrr_inv = np.linalg.inv(Mc[r, r])
    M_star = Mc[e, e] - Mc[e, r] @ Mrr_inv @ Mc[r, e]
    Kee = Kc[e, e]
    lam, phi = sla.eigh(Kee, M_star)
    scale = max(np.abs(lam).max(initial=0.0), 1.0)
    if lam.min(initial=0.0) < -1e-9 * scale:
        raise np.linalg.LinAlgError(f"negative stiffness: omega^2 = {lam.min():.3e}")
    omega = np.sqrt(np.clip(lam, 0.0, None))
    L = Mrr_inv @ Mc[r, e] @ phi
    participation = L[:3].T
    inertia = 1.0 / np.diag(Mrr_inv)[:3]
    k = inertia[None, :] * participation**2
    hub_free = 1.0 / np.diag(np.linalg.inv(Mc))[:3]
    clusters = _clusters(omega, cluster_rtol, cluster_atol)
    return ReferenceModes(omega, participation, k, inertia, hub_free, clusters)


# ---------------------------------------------------------------------------
# Symbolic multibody derivation (sympy.physics.mechanics)
# ---------------------------------------------------------------------------


def sympy_hinged_matrices(
    hub_mass: float,
    hub_inertia: Sequence[Sequence[float]],
    panels: Sequence[dict],
    translation: str = "free",
) -> tuple[np.ndarray, np.ndarray]:
    """M and K of a hub with hinged rigid panels, from Lagrange's equations in sympy.

    The hub orientation uses exact body-fixed x-y-z angles and each panel an exact
    rotation about its hinge axis; the kinetic energy is that of the rigid bodies
    with these kinematics, and the linearized equations at rest give M and K.

    Parameters
    ----------
    hub_mass : float
        kg.
    hub_inertia : (3, 3) array_like
        About the hub CoM, kg·m².
    panels : sequence of dict
        ``hinged_panel`` tables as in a spacecraft file (``hinge``,
        ``hinge_axis``, ``arm``, ``mass``, ``inertia``, ``stiffness``).
    translation : {"free", "locked"}
        Whether the hub CoM translates.

    Returns
    -------
    M, K : (n, n) ndarray
        Over ``[theta_x, theta_y, theta_z, (x, y, z), beta_1, ...]``.
    """
    import sympy as sp
    from sympy.physics import mechanics as me

    theta = me.dynamicsymbols("theta_x theta_y theta_z")
    xyz = me.dynamicsymbols("x y z") if translation == "free" else []
    beta = list(me.dynamicsymbols(f"beta0:{len(panels)}")) if panels else []
    q = list(theta) + list(xyz) + beta

    def exact(value):
        # Exact rationals keep the symbolic algebra free of rounding.
        return sp.nsimplify(float(value), rational=True)

    def vector(frame, v):
        return exact(v[0]) * frame.x + exact(v[1]) * frame.y + exact(v[2]) * frame.z

    def dyadic(frame, I):
        axes = (frame.x, frame.y, frame.z)
        return sum(
            (exact(I[i][j]) * me.outer(axes[i], axes[j]) for i in range(3) for j in range(3)),
            me.Dyadic(0),
        )

    N = me.ReferenceFrame("N")
    B = me.ReferenceFrame("B")
    B.orient_body_fixed(N, theta, "xyz")
    origin = me.Point("O")
    origin.set_vel(N, 0)
    shift = sum((s * a for s, a in zip(xyz, (N.x, N.y, N.z))), me.Vector(0))
    hub_cm = origin.locatenew("C0", shift)
    hub_cm.set_vel(N, hub_cm.pos_from(origin).dt(N))
    bodies = [me.RigidBody("hub", hub_cm, B, exact(hub_mass), (dyadic(B, hub_inertia), hub_cm))]
    potential = sp.Integer(0)
    for i, p in enumerate(panels):
        h = _unit(p["hinge_axis"])
        P = me.ReferenceFrame(f"P{i}")
        P.orient_axis(B, vector(B, h), beta[i])
        hinge = hub_cm.locatenew(f"H{i}", vector(B, p["hinge"]))
        hinge.v2pt_theory(hub_cm, N, B)
        # At beta = 0 the panel frame coincides with the hub's, so the arm and the
        # inertia given in spacecraft axes have the same components in P.
        cm = hinge.locatenew(f"G{i}", vector(P, p["arm"]))
        cm.v2pt_theory(hinge, N, P)
        bodies.append(
            me.RigidBody(f"panel{i}", cm, P, exact(p["mass"]), (dyadic(P, p["inertia"]), cm))
        )
        potential += sp.Rational(1, 2) * exact(p["stiffness"]) * beta[i] ** 2

    qd = [s.diff() for s in q]
    at_rest = {s: 0 for s in q}
    # Lagrange's equations linearized at rest: the mass matrix is the Hessian of T
    # in the velocities with the coordinates at rest (the q-derivatives of T are
    # quadratic in the velocities and drop out), the stiffness that of V.
    kinetic = sum(
        (me.msubs(body.kinetic_energy(N), at_rest) for body in bodies), sp.Integer(0)
    )
    M = sp.hessian(sp.expand(kinetic), qd)
    K = sp.hessian(potential, q)
    return np.array(M.evalf(), dtype=float), np.array(K.evalf(), dtype=float)
