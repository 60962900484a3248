"""Independent routes for the attitude-loop tests: the plant as a python-control
state space built from (J, g, ω, k, ζ), closed loops from ``control.feedback``,
and margins from a dense frequency sweep of python-control's own evaluation,
refined by Brent's method."""

from __future__ import annotations

import control
import numpy as np
from scipy.optimize import brentq, minimize_scalar

from flexcraft.modal import ModalModel


def axis_model(inertia: float, omega, k, *, name: str = "test") -> ModalModel:
    """A single-axis ModalModel from (J, ω, k), with no mechanism."""
    omega, k = np.asarray(omega, float), np.asarray(k, float)
    return ModalModel(axis="z", omega=omega, k=k, inertia=float(inertia), participation=np.sqrt(k / inertia),
                      mechanism_k=np.zeros(0), mechanism_participation=np.zeros(0), clusters=(),
                      translation="free", name=name)


def plant_ss(model: ModalModel, damping, *, lags=()) -> control.StateSpace:
    """G(s) = (1/J)[g/s² + Σ k/(s² + 2ζωs + ω²)] (times 1/(τs + 1) per lag) as a state space."""
    n = model.n_modes
    z = np.broadcast_to(np.asarray(damping, float), (n,))
    a = np.zeros((2 + 2 * n, 2 + 2 * n))
    a[0, 1] = 1.0
    for i, (w, zi) in enumerate(zip(model.omega, z)):
        a[2 + 2 * i, 3 + 2 * i] = 1.0
        a[3 + 2 * i, 2 + 2 * i] = -w * w
        a[3 + 2 * i, 3 + 2 * i] = -2 * zi * w
    b = np.zeros((2 + 2 * n, 1))
    b[1, 0] = model.rigid_gain / model.inertia
    b[3::2, 0] = model.k / model.inertia
    c = np.zeros((1, 2 + 2 * n))
    c[0, 0] = 1.0
    c[0, 2::2] = 1.0
    g = control.ss(a, b, c, 0.0)
    for tau in lags:
        g = g * control.ss([[-1 / tau]], [[1 / tau]], [[1.0]], 0.0)
    return g


def dense_grid(features, low, high, n=20000):
    """Log grid with dense clusters around lightly damped features (ω, σ)."""
    w = [np.geomspace(low, high, n)]
    for f, s in features:
        w.append(f + s * np.linspace(-30, 30, 241))
    w = np.concatenate(w)
    return np.unique(w[(w > low) & (w <= high)])


def dense_margins(loop, grid, dt=None):
    """Every crossing of a python-control loop on ``grid``, refined by brentq:
    (phase crossovers [(gm_db, w)], gain crossovers [(pm_deg, w)], modulus (min, w),
    symmetric disk margin (min 2|1 + L|/|1 − L|, w))."""
    def ev(w):
        x = 1j * w if dt is None else np.exp(1j * w * dt)
        return complex(loop(x))

    vals = np.array([ev(w) for w in grid]) if len(grid) < 3000 else loop(
        1j * grid if dt is None else np.exp(1j * grid * dt))
    vals = np.asarray(vals).ravel()
    mag = np.log(np.abs(vals))
    gm, pm = [], []
    for i in np.nonzero(np.sign(mag[:-1]) != np.sign(mag[1:]))[0]:
        w = brentq(lambda x: np.log(abs(ev(x))), grid[i], grid[i + 1], xtol=1e-14, rtol=1e-14)
        pm.append((np.remainder(np.degrees(np.angle(ev(w))), 360) - 180, w))
    im = vals.imag
    end = len(grid) - 1 if dt is not None else len(grid)
    for i in np.nonzero(np.sign(im[: end - 1]) * np.sign(im[1:end]) < 0)[0]:
        w = brentq(lambda x: ev(x).imag, grid[i], grid[i + 1], xtol=1e-14, rtol=1e-14)
        if ev(w).real < 0:
            gm.append((-20 * np.log10(abs(ev(w))), w))
    if dt is not None and vals[-1].real < 0:
        gm.append((-20 * np.log10(abs(vals[-1])), grid[-1]))
    return gm, pm, refined_min(grid, np.abs(1 + vals), lambda x: abs(1 + ev(x))), refined_min(
        grid, 2 * np.abs(1 + vals) / np.abs(1 - vals), lambda x: 2 * abs(1 + ev(x)) / abs(1 - ev(x)))


def refined_min(grid, values, f):
    """The grid minimum of ``values`` refined by bounded Brent between its neighbours."""
    j = int(np.argmin(values))
    lo, hi = grid[max(j - 1, 0)], grid[min(j + 1, len(grid) - 1)]
    res = minimize_scalar(f, bounds=(lo, hi), method="bounded", options={"xatol": 1e-12 * hi})
    return (res.fun, res.x) if res.fun < values[j] else (values[j], grid[j])
