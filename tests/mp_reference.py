"""A 60-digit reference built from the parameters: a hub with hinged point panels.

Independent of flexcraft's assembly (the matrices are formed here, in mpmath,
from the file's numbers), so it checks the rounding of the whole chain, not
only the eigen-solvers: tests/test_edge_cases.py and tests/test_stiffness_spread.py.
"""

from __future__ import annotations

import mpmath
import numpy as np


def _cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def mp_point_craft(doc, welded=()):
    """ω, k (3 × n) and J of a hub with point panels, from the parameters, with panels ``welded`` rigid.

    Coordinates (θ, x if free, β): a point mass m at r = hinge + arm moves with
    v = ẋ + θ̇ × r + β̇ (a × arm); M = hub + Σ m GᵀG, K = diag(0, c). k_i =
    J φ_iα² over the mass-normalised free-free modes, 1/J = (M⁻¹)_αα − Σ_i φ_iα².
    60 digits plus the decades the hinge stiffnesses spread over.
    """
    panels = doc["hinged_panel"]
    c = [p["stiffness"] for p in panels]
    mpmath.mp.dps = int(60 + np.log10(max(c) / min(c)))
    f = mpmath.mpf
    free = doc["spacecraft"]["translation"] == "free"
    nr = 6 if free else 3
    elastic = [i for i in range(len(panels)) if i not in welded]
    n = nr + len(elastic)
    mass, stiff = mpmath.zeros(n, n), mpmath.zeros(n, n)
    for a in range(3):
        for b in range(3):
            mass[a, b] = f(doc["hub"]["inertia"][a][b])
        if free:
            mass[3 + a, 3 + a] = f(doc["hub"]["mass"])
    for p, panel in enumerate(panels):
        hinge, arm = [f(x) for x in panel["hinge"]], [f(x) for x in panel["arm"]]
        axis = [f(x) for x in panel["hinge_axis"]]
        axis = [x / mpmath.sqrt(sum(y * y for y in axis)) for x in axis]
        r = [hinge[i] + arm[i] for i in range(3)]
        g = mpmath.zeros(3, n)
        for col in range(3):
            e = [f(0)] * 3
            e[col] = f(1)
            g[0, col], g[1, col], g[2, col] = _cross(e, r)
            if free:
                g[col, 3 + col] = f(1)
        if p in elastic:
            q = nr + elastic.index(p)
            g[0, q], g[1, q], g[2, q] = _cross(axis, arm)
            stiff[q, q] = f(panel["stiffness"])
        mass += f(panel["mass"]) * g.T * g
    li = mpmath.inverse(mpmath.cholesky(mass))
    lam, y = mpmath.eigsy(li * stiff * li.T)
    phi, minv = li.T * y, mpmath.inverse(mass)
    modes = sorted(range(n), key=lambda i: lam[i])[nr:]
    j = [1 / (minv[a, a] - sum(phi[a, i] ** 2 for i in modes)) for a in range(3)]
    omega = np.array([float(mpmath.sqrt(lam[i])) for i in modes])
    k = np.array([[float(j[a] * phi[a, i] ** 2) for i in modes] for a in range(3)])
    return omega, k, np.array([float(x) for x in j])
