"""Exact single-axis PD closed loop with torque saturation and a wheel momentum limit.

Used by :func:`flexcraft.simulate` for a :class:`~flexcraft.control.PD` law.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm

from . import _core
from .control import PD, per_axis
from .errors import ModelError, SolverError
from .phase import Plant
from ._progress import Progress
from ._simulation import Simulation


@dataclass
class _Expo:
    """S(t) = p₀ + p₁t + p₂t² + Re Σ a_j e^{λ_j t} over one arc (local time t)."""

    poly: np.ndarray
    amp: np.ndarray
    lam: np.ndarray

    def value(self, t: float) -> float:
        p = self.poly
        return float(p[0] + t * (p[1] + t * p[2]) + np.real(np.sum(self.amp * np.exp(self.lam * t))))

    def slope(self, t: float) -> float:
        return float(self.poly[1] + 2 * self.poly[2] * t + np.real(np.sum(self.amp * self.lam * np.exp(self.lam * t))))

    def bound2(self, t: float, t_max: float) -> float:
        """|S''| ≤ 2|p₂| + Σ|a||λ|² e^{Re λ τ} for τ in [t, t_max]."""
        grow = np.where(self.lam.real > 0, t_max, t)
        return float(2 * abs(self.poly[2]) + np.sum(np.abs(self.amp) * np.abs(self.lam) ** 2 * np.exp(self.lam.real * grow)))

    def scale(self, t: float) -> float:
        return float(np.sum(np.abs(self.poly) * [1, t, t * t]) + np.sum(np.abs(self.amp * np.exp(self.lam * t))))


def _first_root(signals: list[_Expo], t_max: float, rel_tol: float = 1e-12) -> tuple[float, int] | None:
    """First zero of any positive signal in [0, t_max] (the safe-step rule of the core's ``first_event``)."""
    t = 0.0
    for _ in range(1_000_000):
        h = np.inf
        for idx, s in enumerate(signals):
            v, d = s.value(t), s.slope(t)
            tol = rel_tol * s.scale(t)
            zone = tol if t > 0 else 1e3 * tol
            if v <= -zone or (abs(v) <= zone and (d <= 0 or t > 0)):
                return t, idx
            m2 = s.bound2(t, t_max)
            if abs(v) <= zone:
                h = min(h, d / m2 if m2 > 0 else np.inf)
                continue
            den = -d + np.sqrt(d * d + 2 * m2 * v)
            h = min(h, 2 * v / den if den > 0 else np.inf)
        if t >= t_max:
            return None
        t = min(t + h, t_max)
    raise SolverError("PD saturation-event search: no convergence after 1000000 steps")


def _closed_loop(pl: Plant, kp: float, kd: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Eigen-decomposition (λ, V, V⁻¹) of the linear closed loop z' = F z, F = A − B g,
    g = kp C_α + kd C_α̇, and F itself."""
    n = pl.n
    size = 2 + 2 * n
    a = np.zeros((size, size))
    a[0, 1] = 1.0
    for i, (w, z) in enumerate(zip(pl.omega, pl.zeta)):
        a[2 + 2 * i, 3 + 2 * i] = 1.0
        a[3 + 2 * i, 2 + 2 * i] = -(w**2)
        a[3 + 2 * i, 3 + 2 * i] = -2 * z * w
    b = np.zeros(size)
    b[1] = pl.rigid[0, 0]
    b[3::2] = pl.gain[:, 0]
    c_att = np.zeros(size)
    c_att[0] = 1.0
    c_att[2::2] = pl.gain[:, 0]
    c_rate = np.zeros(size)
    c_rate[1] = 1.0
    c_rate[3::2] = pl.gain[:, 0]
    g = kp * c_att + kd * c_rate
    with np.errstate(all="ignore"):
        closed = a - np.outer(b, g)
        norm = np.linalg.norm(closed, 1)
    # eig resolves a pole only to ε‖F‖₁: the flexible poles, which a stiff loop
    # clamps towards the hub-fixed frequencies (≥ ω₁/√(1 + Σk)), must stay far
    # above that. A gain beyond it (or one that overflows F) is refused from the
    # inputs; the decomposition's own overflow (whether a warning fires depends
    # on the CPU and the BLAS) is checked on its results.
    clamped = np.min(pl.omega) / np.sqrt(1 + np.sum(pl.gain[:, 0] ** 2) / pl.rigid[0, 0]) if n else np.inf
    # The gain named is the one whose term dominates F.
    name, value, unit = (("kp", kp, "N·m/rad") if kp * np.linalg.norm(c_att) >= kd * np.linalg.norm(c_rate)
                         else ("kd", kd, "N·m·s/rad"))
    refused = ModelError(name, f"{value:g} {unit} gives a closed loop (‖F‖₁ = {norm:.3g} 1/s) too stiff for "
                               "double precision to resolve the flexible modes: a gain far outside any physical "
                               "range (check the units)")
    if not np.isfinite(norm) or np.finfo(float).eps * norm > _RESOLVED * clamped:
        raise refused
    with np.errstate(all="ignore"):
        lam, vec = np.linalg.eig(closed)
        lam, vec = lam.astype(complex), vec.astype(complex)  # refined pairs may leave the real axis
        _refine(closed, lam, vec)
        inv = np.linalg.inv(vec)
    if not all(np.all(np.isfinite(x)) for x in (lam, vec, inv)):
        raise refused
    return lam, vec, inv, g, closed


#: Fraction of the lowest hub-fixed frequency the eigen-solver's absolute error
#: ε‖F‖₁ may reach. On a 690 kg·m² craft with a 2 rad/s hub-fixed mode this
#: refuses kp above about 4e14 N·m/rad (a 7e5 rad/s loop); its decomposition
#: still came out right, after refinement, at 1e18 and went wrong at 1e20.
_RESOLVED = 1e-3



#: A linear arc whose modal amplitudes w = V⁻¹z₀ (unit eigenvectors) exceed
#: this multiple of its state (‖w‖₁ > 10‖z₀‖₁) is propagated by the matrix
#: exponential: V e^{Λt} w would lose ‖w‖₁·cond(V)·ε of it to cancellation
#: (a nearly defective loop, e.g. both rigid poles near 0 for a tiny kd, or a
#: slow pole and a fast one sharing a large rigid rate for a tiny kp).
_CANCEL = 10.0


def _states(lam: np.ndarray, vec: np.ndarray, inv: np.ndarray, f: np.ndarray, z0: np.ndarray, taus: np.ndarray,
            batch: int = 256) -> np.ndarray:
    """States (n_τ, size) of a linear arc from z0 at local times ``taus``: V e^{Λτ} V⁻¹ z0,
    or e^{Fτ} z0 (batched matrix exponentials) when the modal form would cancel (``_CANCEL``)."""
    w = inv @ z0
    if np.sum(np.abs(w)) <= _CANCEL * np.sum(np.abs(z0)):
        return np.real((vec[None, :, :] * (np.exp(np.outer(taus, lam)) * w)[:, None, :]).sum(axis=2))
    out = np.empty((len(taus), len(z0)))
    for lo in range(0, len(taus), batch):
        out[lo : lo + batch] = expm(taus[lo : lo + batch, None, None] * f) @ z0
    return out


#: Eigenpairs are refined when |λ| or the residual ‖(F − λ)x‖ (unit x) is below,
#: respectively above, these fractions of ‖F‖.
_SLOW, _RESIDUAL = 1e-6, 1e-13


def _refine(f: np.ndarray, lam: np.ndarray, vec: np.ndarray, steps: int = 3) -> None:
    """Newton-refine, in place, the eigenpairs (λ, x) of F that ``eig`` got wrong.

    For a tiny kp the closed loop is graded (the θ̄ column is of order kp):
    LAPACK's balancing then returns eigenvectors of the flexible poles with
    residuals of 1e-3 of ‖F‖, and the slow pole λ ≈ −kp/kd with only the
    absolute accuracy ε‖F‖ (its eigenvector no longer matches it, which
    spoils the rigid attitude through the 1/λ of its integral). Newton's
    iteration on (F − λ)x = 0, x_p = 1 (p: the largest component) restores
    both: the slow pair is graded like F, so its residual is computed at the
    scale of λ and it converges to full relative accuracy.
    """
    size = f.shape[0]
    norm = np.linalg.norm(f, 1)
    unit = vec / np.linalg.norm(vec, axis=0)
    resid = np.linalg.norm(f @ unit - unit * lam, axis=0)
    for j in np.nonzero((np.abs(lam) < _SLOW * norm) | (resid > _RESIDUAL * norm))[0]:
        x, mu = vec[:, j].astype(complex), complex(lam[j])
        p = int(np.argmax(np.abs(x)))
        x = x / x[p]
        jac = np.zeros((size + 1, size + 1), complex)
        jac[size, p] = 1.0
        for _ in range(steps):
            jac[:size, :size] = f - mu * np.eye(size)
            jac[:size, size] = -x
            try:
                d = np.linalg.solve(jac, np.append(mu * x - f @ x, 0.0))
            except np.linalg.LinAlgError:  # a defective pair: keep eig's
                break
            x, mu = x + d[:size], mu + d[size]
        vec[:, j] = x / np.linalg.norm(x)
        lam[j] = mu


def _open_signal(pl: Plant, state: np.ndarray, torque: float, wp: float, wd: float) -> _Expo:
    """wp α(t) + wd α̇(t) over an arc of constant torque (closed form of eq. 16–17)."""
    acc = pl.rigid[0, 0] * torque
    th, om = state[0], state[1]
    poly = np.array([wp * th + wd * om, wp * om + wd * acc, 0.5 * wp * acc])
    c = pl.gain[:, 0]
    w, zeta = pl.omega, pl.zeta
    sg, wdm = zeta * w, w * np.sqrt(1 - zeta**2)
    s = c * torque / w**2
    x, v = state[2::2], state[3::2]
    y = x - s
    bb = (v + sg * y) / wdm
    ra, rb = v, -(sg * v + w**2 * y) / wdm
    poly[0] += wp * np.sum(c * s)
    amp = c * ((wp * y + wd * ra) - 1j * (wp * bb + wd * rb))
    return _Expo(poly, amp.astype(complex), (-sg + 1j * wdm).astype(complex))


def run_pd(pl: Plant, law: PD, state0: np.ndarray, t_end: float, t_eval: np.ndarray, name: str, chunk: int,
           bar: Progress) -> Simulation:
    """Exact single-axis PD with torque saturation and a wheel momentum limit.

    The loop is a sequence of arcs: *linear* (Γ = −kp α − kd α̇, solved through
    the refined eigen-decomposition of the closed loop, or its matrix
    exponential when that is nearly defective), *saturated* (Γ = ±limit) and
    *blocked* (the wheel is full, Γ = 0); each is a closed form, and the arc
    ends are located by the same safe-step search as the relay's switches.
    """
    if pl.axes != 1:
        raise ModelError("law", "PD runs on a single-axis model; for three axes use Sampled with a PD callable")
    kp, kd, lim = (float(per_axis(v, 1, name)[0]) for v, name in
                   ((law.kp, "kp"), (law.kd, "kd"), (law.torque_limit, "torque_limit")))
    hmax = np.inf if law.momentum_limit is None else float(per_axis(law.momentum_limit, 1, "momentum_limit")[0])
    lam, vec, inv, g, f = _closed_loop(pl, kp, kd)
    arcs: list[tuple[float, float, str, float, np.ndarray, float]] = []  # (t0, t1, kind, torque, state, h0)
    t, state, h = 0.0, state0.astype(float), 0.0
    demand0 = -float(g @ state)
    kind, tq = _arc_kind(demand0, lim)
    switches: list[float] = []
    while t < t_end:
        horizon = t_end - t
        if kind == "linear":
            w = inv @ state
            amp = (-(g @ vec) * w).astype(complex)  # demand d(t) = Re Σ amp e^{λt}
            dem = _Expo(np.zeros(3), amp, lam)
            wheel = _wheel(h, amp, lam, t_end)
            # The wheel levels carry a 1e-9 margin: an arc that resumes at a full
            # wheel then starts off its level instead of tangent to it.
            full = hmax * (1 + 1e-9)
            sigs = [_shift(dem, -1, lim), _shift(dem, 1, lim), _shift(wheel, -1, full), _shift(wheel, 1, full)]
            nxt = ["sat+", "sat-", "block+", "block-"]
        else:
            dem = _open_signal(pl, state, tq, -kp, -kd)
            hs = _Expo(np.array([h, -tq, 0.0]), np.zeros(0, complex), np.zeros(0, complex))
            # Γ > 0 empties the wheel towards −H (ḣ = −Γ), Γ < 0 fills it towards +H.
            if kind == "sat+":
                sigs, nxt = [_shift(dem, 1, -lim), _shift(hs, 1, hmax)], ["linear", "block-"]
            elif kind == "sat-":
                sigs, nxt = [_shift(dem, -1, -lim), _shift(hs, -1, hmax)], ["linear", "block+"]
            else:
                # Blocked at +H (a demand < 0 would fill it more) or −H: resume when
                # the demand has turned by a hair (1e-9 of its scale), so the new
                # linear arc starts moving away from the full wheel, not tangent to it.
                eps = 1e-9 * dem.scale(0.0)
                sigs, nxt = [_shift(dem, -1 if kind == "block+" else 1, eps)], ["resume"]
        keep = [bool(np.isfinite(s.poly[0])) for s in sigs]
        sigs = [s for s, k in zip(sigs, keep) if k]
        nxt = [n for n, k in zip(nxt, keep) if k]
        ev = _first_root(sigs, horizon)
        dt = horizon if ev is None else ev[0]
        arcs.append((t, t + dt, kind, tq, state.copy(), h))
        state, h = _advance(pl, kind, tq, state, h, dt, (lam, vec, inv, g, f))
        t = t_end if ev is None else t + dt
        if ev is not None:
            switches.append(t)
            kind, tq = _arc_kind(-float(g @ state), lim, hint=nxt[ev[1]])
        if len(arcs) % chunk == 0:
            bar.update(t)
        if len(switches) > 1_000_000:
            raise SolverError("PD arcs chatter (more than 1000000 arc changes)")
    return _pd_result(pl, arcs, state, t_eval, np.array(switches), (lam, vec, inv, g, f), name)


# Below this |λ|·t_end a closed-loop pole is treated by its Taylor limit: the
# truncation error (|λ|t)²/6 is then below the rounding of the exact form.
_SLOW_POLE = 1e-8


def _wheel(h: float, amp: np.ndarray, lam: np.ndarray, t_end: float) -> _Expo:
    """Wheel momentum h(t) = h₀ − ∫₀ᵗ Re Σ amp e^{λτ} dτ over a linear arc.

    A pole with |λ|·t_end ≥ 1e-8 contributes (amp/λ)(1 − e^{λt}); a slower one
    (λ → 0, e.g. a negligible kp) its limit −amp(t + λt²/2), which avoids the
    0/0 and the cancellation of two huge terms.
    """
    slow = np.abs(lam) * t_end < _SLOW_POLE
    fast_amp = amp[~slow] / lam[~slow]
    poly = np.array([h + float(np.real(np.sum(fast_amp))), -float(np.real(np.sum(amp[slow]))),
                     -0.5 * float(np.real(np.sum(amp[slow] * lam[slow])))])
    return _Expo(poly, -fast_amp, lam[~slow])


def _phi1(lam: np.ndarray, t: float) -> np.ndarray:
    """(e^{λt} − 1)/λ elementwise (expm1: no cancellation), and its series
    t (1 + λt/2) where |λt| < 1e-8 (error below (λt)²/6 ≤ 2e-17): at λ = 0, and
    at a subnormal λ (kd = 1e-308), whose complex division overflowed to NaN."""
    x = lam * t
    small = np.abs(x) < 1e-8
    return np.where(small, t * (1 + x / 2), np.expm1(x) / np.where(small, 1.0, lam))


def _shift(s: _Expo, sign: float, level: float) -> _Expo:
    poly = sign * s.poly
    poly[0] += level
    return _Expo(poly, sign * s.amp, s.lam)


def _arc_kind(demand: float, lim: float, hint: str = "") -> tuple[str, float]:
    """The arc that starts with torque demand ``demand`` after the event ``hint``."""
    if hint in ("block+", "block-"):
        return hint, 0.0
    if hint in ("sat+", "sat-"):
        return hint, (lim if hint == "sat+" else -lim)
    if hint != "linear" and abs(demand) > lim:  # the start, or leaving a full wheel
        return ("sat+", lim) if demand > 0 else ("sat-", -lim)
    return "linear", 0.0


def _advance(pl: Plant, kind: str, tq: float, state: np.ndarray, h: float, dt: float, loop: tuple):
    if kind == "linear":
        lam, vec, inv, g, f = loop
        w = inv @ state
        new = _states(lam, vec, inv, f, state, np.array([dt]))[0]
        amp = -(g @ vec) * w
        # h = −∫Γ dt with Γ = Re Σ amp e^{λt}.
        return new, h - float(np.real(np.sum(amp * _phi1(lam, dt))))
    out = _core.phase_propagate(pl.native, state, np.array([[tq]]), np.array([dt]))["state"]
    return out, h - tq * dt


def _pd_result(pl: Plant, arcs: list, final: np.ndarray, t_eval: np.ndarray, switches: np.ndarray, loop: tuple,
               name: str) -> Simulation:
    """Sample the PD arcs at t_eval; exact work ∫Γ α̇ dt per arc."""
    lam, vec, inv, g, f = loop
    size = 2 + 2 * pl.n
    c_rate = np.zeros(size)
    c_rate[1] = 1.0
    c_rate[3::2] = pl.gain[:, 0]
    states = np.zeros((len(t_eval), size))
    torque = np.zeros(len(t_eval))
    work = np.zeros(len(t_eval))
    bounds = np.array([a[0] for a in arcs] + [arcs[-1][1]])
    idx = np.clip(np.searchsorted(bounds, t_eval, side="right") - 1, 0, len(arcs) - 1)
    done = 0.0
    impulse = 0.0
    seg_torque = np.zeros(len(arcs))
    for j, (t0, t1, kind, tq, z0, _h) in enumerate(arcs):
        sel = np.nonzero(idx == j)[0]
        taus = np.append(t_eval[sel] - t0, t1 - t0)
        if kind == "linear":
            w = inv @ z0
            zs = _states(lam, vec, inv, f, z0, taus)
            p, q = -(g @ vec) * w, (c_rate @ vec) * w
            lsum = lam[:, None] + lam[None, :]
            pq = p[:, None] * q[None, :]
            works = np.array([np.real(np.sum(pq * _phi1(lsum, tau))) for tau in taus])
            tqs = -(zs @ g)
            impulse += _abs_integral(p, lam, t1 - t0)
        else:
            zs = _core.phase_sample(pl.native, z0, np.array([t0, t1]), np.array([[tq]]), np.append(t_eval[sel], t1))
            att = zs[:, 0] + zs[:, 2::2] @ pl.gain[:, 0]
            att0 = z0[0] + z0[2::2] @ pl.gain[:, 0]
            works = tq * (att - att0)
            tqs = np.full(len(taus), tq)
            impulse += abs(tq) * (t1 - t0)
            seg_torque[j] = tq
        states[sel], torque[sel], work[sel] = zs[:-1], tqs[:-1], done + works[:-1]
        done += works[-1]
    out = _core.phase_outputs(pl.native, states)
    eta, deta = final[2::2], final[3::2]
    return Simulation(
        t=t_eval, alpha=out["alpha"][:, 0], rate=out["rate"][:, 0], torque=torque, rigid=states[:, 0],
        rigid_rate=states[:, 1], modal=out["modal"][:, :, 0], modal_rate=out["modal_rate"][:, :, 0],
        switch_times=switches, firings=0, impulse=float(impulse),
        bounds=bounds, segment_torque=seg_torque, energy=out["energy"], work=work,
        modal_energy=0.5 * (deta**2 + (pl.omega * eta) ** 2), model_name=name, state=final,
    )


def _abs_integral(p: np.ndarray, lam: np.ndarray, length: float, n: int = 2048) -> float:
    """∫|Γ| dt over a linear arc, Γ = Re Σ p e^{λt} (Simpson on a fine grid of the closed form)."""
    tau = np.linspace(0.0, length, 2 * n + 1)
    y = np.abs(np.real(np.exp(np.outer(tau, lam)) @ p))
    return float(length / (6 * n) * (y[0] + y[-1] + 4 * y[1:-1:2].sum() + 2 * y[2:-1:2].sum()))
