"""Vibration-free rest-to-rest slews with on-off jets (the paper's gas-jet laws
that leave the flexure modes at rest).

A slew of angle θ with thrusters of torque Γ is a pulse train u(t) ∈ {−1, 0, +1}
(torque uΓ). With f = Γ/J and g the rigid gain, the rigid mode obeys ᾱ̈ = g f u
and flexure mode i (undamped, eq. 13) α̃̈_i + ω_i² α̃_i = k_i f u. A step Δ of u
at t_j sets the mode swinging by α_ci Δ (1 − cos ω_i(t − t_j)) about its static
deflection (α_ci = f k_i/ω_i², eq. 14), so once the jets are off for good the
mode oscillates with amplitude

    A_i = α_ci |Z_i|,   Z_i = Σ_j Δ_j e^{jω_i t_j}

(the residual of the pulse train). A planned slew makes Z_i = 0 for every kept
mode: in the double phase plane the flexure point, circling the centres
α_ci u(t), is brought back to the origin at the last switch.

**The pulse trains.** The plan is antisymmetric about the half time h = T/2,
u(T − t) = −u(t): P accelerating pulses on [t_0 = 0, t_1], [t_2, t_3], …,
[t_{2P−2}, t_{2P−1}] (coasts between them, t_{2P−1} ≤ h) and their mirror
images braking. The final rate is then zero by construction, the final angle
is θ = g f Σ_k (−1)^k (h − t_k)², and, since every step at t_k has its twin
of the same sign at T − t_k,

    Z_i = 2 e^{jω_i h} Σ_k (−1)^k cos ω_i (h − t_k):

one real equation per mode. With 2P unknowns (t_1 … t_{2P−1}, h) and n + 1
equations, P = ⌈(n + 1)/2⌉ pulses cancel n modes; the remaining freedom (and
the choice among the discrete families of solutions: pulse widths or pulse
spacings in whole modal periods) is spent on the objective, minimum time or
minimum propellant (on-time) within a time limit. Each candidate comes from a
constrained solve (SLSQP) started at one of many seeded points and is then
polished by Gauss–Newton (minimum-norm steps) on the closed-form residual to
machine precision.

One mode, by hand: either the pulse width or the spacing of the accelerating
and braking pulses is a whole number of periods, a = 2πm/ω, and then
T = a + θ/(g f a); the minimum-time plan takes the best m. The unplanned
rigid time-optimal bang-bang (:func:`bang_bang`, T₀ = 2√(θ/(g f))) leaves
A_i = 4 α_ci sin²(ω_i T₀/4).

**Flying a plan.** :meth:`SlewPlan.fly` flies it on any model (typically the
full one, when the plan kept only the significant modes) with the exact closed
form of :mod:`flexcraft.simulate` at the exact switching instants, or through
:func:`flexcraft.simulate` with ``OpenLoop`` samples on a thruster clock of
period T_s (the switches rounded to it), and reports every mode's residual
amplitude.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ._inputs import finite_array, mode_indices, whole
from .errors import ModelError, SolverError

__all__ = ["SlewFlight", "SlewPlan", "bang_bang", "fly_slew", "plan_slew", "residual_amplitude"]

OBJECTIVES = ("time", "propellant")
# A candidate counts as solved when every equation holds to this (dimensionless).
_SOLVED = 1e-12
# Thruster-clock ticks a flown slew may hold (one torque sample each).
_MAX_TICKS = 10_000_000


@dataclass(frozen=True)
class SlewPlan:
    """A rest-to-rest on-off slew: switching instants and thrust levels.

    Attributes
    ----------
    angle : float, rad
        Slew angle θ (signed).
    torque : float, N·m
        Thrust level Γ of the jets (> 0).
    bounds : (n_seg + 1,) ndarray, s
        Segment boundaries, 0 … T.
    levels : (n_seg,) ndarray of int
        Thrust level u ∈ {−1, 0, +1} of every segment (torque uΓ).
    duration : float, s
        T, when the jets stop for good.
    on_time : float, s
        Total firing time Σ|u| Δt.
    impulse : float, N·m·s
        Γ × on_time (propellant = impulse/(arm · Isp · g₀)).
    firings : int
        Jet firings (off → on, or a reversal).
    modes : (n_kept,) ndarray of int
        Indices (into the planning model) of the modes the plan cancels.
    omega : (n_kept,) ndarray, rad/s
        Their frequencies.
    alpha_c : (n_kept,) ndarray, rad
        Their α_ci = f k_i/ω_i², the amplitude one switch of the jets excites
        (the uncancelled scale).
    residual : (n_kept,) ndarray, rad
        Design residual amplitude α_ci |Z_i| of the closed form (≈ 1e-15 α_ci).
    objective : str
        ``"time"``, ``"propellant"`` or ``"rigid"`` (the unplanned bang-bang).
    rigid_time : float, s
        T₀ = 2√(θ/(g f)), the rigid time-optimal duration.
    """

    angle: float
    torque: float
    bounds: np.ndarray
    levels: np.ndarray
    duration: float
    on_time: float
    impulse: float
    firings: int
    modes: np.ndarray
    omega: np.ndarray
    alpha_c: np.ndarray
    residual: np.ndarray
    objective: str
    rigid_time: float

    @property
    def switch_times(self) -> np.ndarray:
        """Instants (s) where the thrust level changes, including the first firing at 0 and the cut-off at T."""
        u = np.concatenate([[0], self.levels, [0]])
        return self.bounds[np.diff(u) != 0]

    def torque_at(self, t: Any) -> np.ndarray:
        """Torque (N·m) at times t (right-continuous; 0 outside [0, T))."""
        t = np.asarray(t, dtype=float)
        k = np.searchsorted(self.bounds, t, side="right") - 1
        inside = (k >= 0) & (k < len(self.levels))
        return np.where(inside, self.levels[np.clip(k, 0, len(self.levels) - 1)] * self.torque, 0.0)

    def fly(self, model: Any, **options: Any) -> SlewFlight:
        """Fly the plan on ``model``: :func:`fly_slew` (same options)."""
        return fly_slew(self, model, **options)


def residual_amplitude(bounds: Any, levels: Any, omega: Any, alpha_c: Any) -> np.ndarray:
    """Residual amplitudes α_c |Σ_j Δ_j e^{jω t_j}| (rad) of undamped modes after a pulse train.

    Parameters
    ----------
    bounds : (n_seg + 1,) array_like, s
    levels : (n_seg,) array_like
        Thrust level of each segment (0 after the last).
    omega, alpha_c : (n,) array_like
        Frequencies (rad/s) and α_c (rad) of the modes.

    Returns
    -------
    (n,) ndarray, rad
    """
    b = np.asarray(bounds, dtype=float)
    u = np.concatenate([[0.0], np.asarray(levels, dtype=float), [0.0]])
    steps = np.diff(u)
    z = np.exp(1j * np.outer(np.asarray(omega, dtype=float), b)) @ steps
    return np.abs(np.asarray(alpha_c, dtype=float)) * np.abs(z)


# -- the planning problem -----------------------------------------------------------


@dataclass(frozen=True)
class _Problem:
    """Dimensionless planning problem: times in units of τ₀ = √(θ/(g f))."""

    nu: np.ndarray  # ω_i τ₀ of the modes to cancel
    pulses: int
    on_min: float  # minimum pulse, in τ₀
    eta_max: float  # half-duration limit, in τ₀ (inf: none)

    @property
    def signs(self) -> np.ndarray:
        return (-1.0) ** np.arange(2 * self.pulses)

    def split(self, x: np.ndarray) -> tuple[np.ndarray, float]:
        """Switch times s_0 = 0, s_1, … s_{2P−1} and the half time η."""
        return np.concatenate([[0.0], x[:-1]]), float(x[-1])

    def equations(self, x: np.ndarray) -> np.ndarray:
        s, eta = self.split(x)
        d = self.signs
        modes = np.cos(np.outer(self.nu, eta - s)) @ d
        return np.append(modes, d @ (eta - s) ** 2 - 1.0)

    def jacobian(self, x: np.ndarray) -> np.ndarray:
        s, eta = self.split(x)
        d = self.signs
        sn = np.sin(np.outer(self.nu, eta - s)) * self.nu[:, None] * d  # (n, 2P): −∂/∂η of each term
        jm = np.hstack([sn[:, 1:], -sn.sum(axis=1, keepdims=True)])
        ja = np.append(-2 * d[1:] * (eta - s[1:]), 2 * d @ (eta - s))
        return np.vstack([jm, ja])

    def order(self, x: np.ndarray) -> np.ndarray:
        """Inequalities ≥ 0: pulses ≥ on_min, coasts ≥ 0, the last switch ≤ η, η ≤ η_max."""
        s, eta = self.split(x)
        gaps = np.diff(np.append(s, eta))
        need = np.where(np.arange(len(gaps)) % 2 == 0, self.on_min, 0.0)
        out = gaps - need
        return out if not np.isfinite(self.eta_max) else np.append(out, self.eta_max - eta)

    def order_jacobian(self, x: np.ndarray) -> np.ndarray:
        n = len(x)
        j = np.zeros((n, n))
        for r in range(n):  # gap r = x_r − x_{r−1} (x_{−1} = s_0 = 0)
            j[r, r] = 1.0
            if r > 0:
                j[r, r - 1] = -1.0
        if np.isfinite(self.eta_max):
            j = np.vstack([j, np.eye(n)[-1] * -1.0])
        return j

    def cost(self, x: np.ndarray, objective: str) -> float:
        s, eta = self.split(x)
        return 2 * eta if objective == "time" else float(-2 * self.signs @ s)

    def cost_gradient(self, x: np.ndarray, objective: str) -> np.ndarray:
        g = np.zeros(len(x))
        if objective == "time":
            g[-1] = 2.0
        else:
            g[:-1] = -2 * self.signs[1:]
        return g

    def start(self, rng: np.random.Generator, objective: str) -> np.ndarray:
        # Half-durations up to a longest modal period beyond the rigid optimum
        # (pulse widths and spacings come in whole periods), or up to the limit.
        longest = 2 * np.pi / float(np.min(self.nu)) if len(self.nu) else 1.0
        top = 1.0 + max(1.5, longest) if objective == "time" or not np.isfinite(self.eta_max) else self.eta_max
        eta = rng.uniform(1.0, max(top, 1.0 + 1e-3))
        return np.append(np.sort(rng.uniform(0.0, eta, 2 * self.pulses - 1)), eta)

    def polish(self, x: np.ndarray, iterations: int = 30) -> np.ndarray:
        """Gauss–Newton with minimum-norm steps onto F(x) = 0 (quadratic convergence)."""
        for _ in range(iterations):
            f = self.equations(x)
            if np.max(np.abs(f)) < 1e-15:
                break
            step = np.linalg.lstsq(self.jacobian(x), f, rcond=None)[0]
            x = x - step
        return x


def _solve(prob: _Problem, objective: str, starts: int, seed: int) -> np.ndarray | None:
    """The best solved, ordered candidate over the seeded starts (None if none)."""
    from scipy.optimize import minimize

    rng = np.random.default_rng(seed)
    cons = [
        {"type": "eq", "fun": prob.equations, "jac": prob.jacobian},
        {"type": "ineq", "fun": prob.order, "jac": prob.order_jacobian},
    ]
    best, best_cost = None, np.inf
    free = 2 * prob.pulses - len(prob.nu) - 1  # degrees of freedom left to the objective
    for _ in range(starts):
        # Onto the solution set first (cheap, quadratic), then along it to the objective.
        x0 = prob.start(rng, objective)
        x = prob.polish(x0)
        if not _solved(prob, x):
            if not np.max(np.abs(prob.equations(x))) <= _SOLVED:
                continue
            # A solution with its switches out of order (or a pulse too short):
            # the constrained solve from the same start looks for an ordered one.
            res = minimize(prob.cost, x0, args=(objective,), jac=prob.cost_gradient, constraints=cons,
                           method="SLSQP", options={"maxiter": 100, "ftol": 1e-10})
            x = prob.polish(np.asarray(res.x, dtype=float))
            if not _solved(prob, x):
                continue
        if free > 0 or np.isfinite(prob.eta_max):
            res = minimize(prob.cost, x, args=(objective,), jac=prob.cost_gradient, constraints=cons,
                           method="SLSQP", options={"maxiter": 100, "ftol": 1e-10})
            moved = prob.polish(np.asarray(res.x, dtype=float))
            x = moved if _solved(prob, moved) else x
        c = prob.cost(x, objective)
        if c < best_cost - 1e-12:
            best, best_cost = x, c
    return best


def _solved(prob: _Problem, x: np.ndarray) -> bool:
    """Every equation holds and the switches are in order (pulses ≥ the minimum).

    Order to rounding only: the profile sorts the switches, so a pulse of
    width −1e-10 that the equations counted would leave that much residual
    (modes at ω and exactly 3ω: 1.4e-9 of α_c when −1e-9 was accepted).
    """
    return bool(np.all(np.isfinite(x)) and np.max(np.abs(prob.equations(x))) <= _SOLVED
                and np.min(prob.order(x)) >= -1e-13)


def _profile(s: np.ndarray, eta: float) -> tuple[np.ndarray, np.ndarray]:
    """Bounds and levels of the antisymmetric train from the first-half switches (dimensionless)."""
    # Round-off can leave two switches 1e-16 out of order: keep them sorted.
    s = np.minimum(np.maximum.accumulate(s), eta)
    first = np.append(s, eta)
    bounds = np.concatenate([first, (2 * eta - first[::-1])[1:]])
    half = np.where(np.arange(len(s)) % 2 == 0, 1.0, 0.0)
    levels = np.concatenate([half, -half[::-1]])
    keep = np.diff(bounds) > 0
    bounds = np.append(bounds[:-1][keep], bounds[-1])
    levels = levels[keep]
    # Merge equal neighbours (a coast or a middle of zero length).
    same = np.append(False, levels[1:] == levels[:-1])
    return np.delete(bounds, np.nonzero(same)[0]), levels[~same]


def _check_inputs(model: Any, angle: Any, torque: Any) -> tuple[float, float, float, float]:
    if getattr(model, "axis", None) is None:
        raise ModelError("model", "a slew is planned about one axis: use modal_model(sc, axis='x'|'y'|'z')")
    theta = float(finite_array(angle, "angle", ndim=0))
    gamma = float(finite_array(torque, "torque", ndim=0))
    if theta == 0:
        raise ModelError("angle", "must be non-zero (rad)")
    if gamma <= 0:
        raise ModelError("torque", f"must be > 0 N·m (the thrust level of the jets), got {gamma}")
    f = gamma / float(model.inertia)
    g = float(model.rigid_gain)
    return theta, gamma, f, float(np.sqrt(abs(theta) / (g * f)))


def _plan(model: Any, theta: float, gamma: float, f: float, tau0: float, modes: np.ndarray,
          bounds: np.ndarray, levels: np.ndarray, objective: str) -> SlewPlan:
    levels = (np.sign(theta) * levels).astype(int)
    seg = np.diff(bounds)
    on = float(np.sum(np.abs(levels) * seg))
    u = np.concatenate([[0], levels, [0]])
    firings = int(np.sum((u[1:] != u[:-1]) & (u[1:] != 0)))
    omega = np.asarray(model.omega, dtype=float)[modes]
    ac = np.abs(np.asarray(model.alpha_c(f), dtype=float))[modes]
    return SlewPlan(
        angle=theta, torque=gamma, bounds=bounds, levels=levels, duration=float(bounds[-1]), on_time=on,
        impulse=gamma * on, firings=firings, modes=modes, omega=omega, alpha_c=ac,
        residual=residual_amplitude(bounds, levels, omega, ac), objective=objective, rigid_time=2 * tau0,
    )


def bang_bang(model: Any, angle: float, torque: float) -> SlewPlan:
    """The unplanned rigid time-optimal slew: full thrust for T₀/2, full reverse for T₀/2.

    Parameters
    ----------
    model : ModalModel
        Single-axis model (J, rigid gain, modes).
    angle : float, rad
    torque : float, N·m

    Returns
    -------
    SlewPlan
        ``objective="rigid"``, ``modes`` empty (it cancels none).
    """
    theta, gamma, f, tau0 = _check_inputs(model, angle, torque)
    bounds = np.array([0.0, tau0, 2 * tau0])
    return _plan(model, theta, gamma, f, tau0, np.zeros(0, dtype=int), bounds, np.array([1.0, -1.0]), "rigid")


def plan_slew(
    model: Any,
    angle: float,
    torque: float,
    *,
    modes: Any = None,
    threshold: float = 0.1,
    objective: str = "time",
    t_max: float | None = None,
    pulses: int | None = None,
    min_pulse: float = 0.0,
    starts: int = 64,
    seed: int = 0,
) -> SlewPlan:
    """Plan a vibration-free rest-to-rest slew with on-off jets.

    Parameters
    ----------
    model : ModalModel
        Single-axis model to plan on (the full one, or a reduced one).
    angle : float, rad
        Slew angle θ (non-zero; its sign gives the direction).
    torque : float, N·m
        Thrust level Γ of the jets (> 0).
    modes : sequence of int, optional
        Indices of the modes to cancel. Default: the significant ones kept by
        :func:`flexcraft.reduce` (α_ci > ``threshold`` · α_cd) at f = Γ/J.
    threshold : float, default 0.1
        Reduction threshold used when ``modes`` is not given.
    objective : {"time", "propellant"}, default "time"
        Minimum duration T, or minimum on-time (propellant) with T ≤ ``t_max``.
    t_max : float, s, optional
        Duration limit (required for ``"propellant"``; optional for ``"time"``).
    pulses : int, optional
        Accelerating pulses P (the braking ones mirror them). Default
        ⌈(n + 1)/2⌉ for n modes, the fewest that can cancel them.
    min_pulse : float, s, default 0
        Minimum on-time of an accelerating pulse (the jets' minimum impulse bit).
    starts : int, default 64
        Seeded starting points of the constrained solve (more finds better
        optima among the discrete families of solutions).
    seed : int, default 0
        Seed of the starting points (the plan is deterministic).

    Returns
    -------
    SlewPlan

    Raises
    ------
    ModelError
        Bad argument (a three-axis model, zero angle, a propellant objective
        without ``t_max``, a mode index out of range, too few pulses).
    SolverError
        No start reached a plan: give more ``pulses``, a larger ``t_max`` or
        more ``starts``.

    Examples
    --------
    >>> import flexcraft
    >>> m = flexcraft.modal_model(flexcraft.examples.load("eo_smallsat"), "x")
    >>> plan = flexcraft.plan_slew(m, 0.1, 0.5)
    >>> bool(plan.residual.max() < 1e-12 * plan.alpha_c.max())
    True
    """
    theta, gamma, f, tau0 = _check_inputs(model, angle, torque)
    if objective not in OBJECTIVES:
        raise ModelError("objective", f"must be one of {OBJECTIVES}, got {objective!r}")
    if modes is None:
        from .reduction import reduce

        kept = np.asarray(reduce(model, threshold=threshold, f=f).kept, dtype=int) if model.n_modes else np.zeros(0, int)
    else:
        kept = mode_indices(modes, "modes", model.n_modes)
    omega = np.asarray(model.omega, dtype=float)[kept]
    n = len(kept)
    # Each pulse adds two switch times to the solve: 1000 is far beyond any plan.
    p = int(np.ceil((n + 1) / 2)) if pulses is None else whole(pulses, "pulses", 1, 1000)
    if 2 * p < n + 1:
        raise ModelError("pulses", f"{n} modes need at least {max(1, int(np.ceil((n + 1) / 2)))} pulses, got {pulses}")
    if objective == "propellant" and t_max is None:
        raise ModelError("t_max", "minimum propellant needs a duration limit (s): ever longer coasts use ever less")
    eta_max = np.inf
    if t_max is not None:
        t_max = float(finite_array(t_max, "t_max", ndim=0))
        if t_max <= 2 * tau0:
            raise ModelError("t_max", f"must exceed the rigid time-optimal duration T₀ = {2 * tau0:.6g} s, got {t_max}")
        eta_max = t_max / (2 * tau0)
    on_min = float(finite_array(min_pulse, "min_pulse", ndim=0)) / tau0
    if on_min < 0:
        raise ModelError("min_pulse", f"must be ≥ 0 s, got {min_pulse}")
    starts, seed = whole(starts, "starts", 1, 100_000), whole(seed, "seed", 0)
    prob = _Problem(nu=omega * tau0, pulses=p, on_min=on_min, eta_max=eta_max)
    x = _solve(prob, objective, starts, seed)
    if x is None:
        raise SolverError(f"no vibration-free plan found for {n} modes with {p} pulses from {starts} starts: "
                          "allow more pulses, a longer t_max or more starts")
    s, eta = prob.split(x)
    bounds, levels = _profile(s, eta)
    return _plan(model, theta, gamma, f, tau0, kept, bounds * tau0, levels, objective)


# -- flying a plan -----------------------------------------------------------------


@dataclass(frozen=True)
class SlewFlight:
    """A plan flown on a model.

    Attributes
    ----------
    plan : SlewPlan
    simulation : Simulation
        Time histories over [0, t_end] (t_end ≥ T: the coast after the slew).
    residual : (n_modes,) ndarray, rad
        Amplitude √(α̃_i² + (α̃̇_i/ω_i)²) of every mode of the flown model at t_end.
    omega : (n_modes,) ndarray, rad/s
        Frequencies of the flown model.
    alpha_c : (n_modes,) ndarray, rad
        α_ci of the flown model at f = Γ/J (the amplitude one switch excites).
    final_angle, final_rate : float
        Rigid ᾱ (rad) and ᾱ̇ (rad/s) at t_end.
    modal_energy : (n_modes,) ndarray, J
        Residual flexible energy per mode.
    period : float or None, s
        The thruster clock the plan was flown on (None: exact instants).
    """

    plan: SlewPlan
    simulation: Any
    residual: np.ndarray
    omega: np.ndarray
    alpha_c: np.ndarray
    final_angle: float
    final_rate: float
    modal_energy: np.ndarray
    period: float | None

    @property
    def relative_residual(self) -> np.ndarray:
        """residual/α_c per mode (0 where α_c = 0)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(self.alpha_c > 0, self.residual / np.where(self.alpha_c > 0, self.alpha_c, 1), 0.0)


def fly_slew(
    plan: SlewPlan,
    model: Any,
    *,
    t_end: float | None = None,
    t_eval: Any = None,
    damping: Any = 0.0,
    period: float | None = None,
) -> SlewFlight:
    """Fly a slew plan on a single-axis model and measure what vibration it leaves.

    Parameters
    ----------
    plan : SlewPlan
    model : ModalModel
        The model flown, typically the full one (all modes) when the plan
        cancelled only the significant ones. Same axis and inertia scale.
    t_end : float, s, optional
        End of the run (≥ T); default 1.25 T.
    t_eval : (n_t,) array_like, s, optional
        Output times; default 2001 equally spaced.
    damping : float or (n_modes,), default 0
        Modal damping ratios of the flown model.
    period : float, s, optional
        Fly through :func:`flexcraft.simulate` with an ``OpenLoop`` law on a
        thruster clock of this period, the switches rounded to its ticks.
        Default: the exact switching instants (closed form per segment).

    Returns
    -------
    SlewFlight
    """
    from .control import OpenLoop
    from .phase import plant
    from .simulate import assemble, simulate

    if getattr(model, "axis", None) is None:
        raise ModelError("model", "fly the slew on a single-axis model")
    T = plan.duration
    t_end = 1.25 * T if t_end is None else float(finite_array(t_end, "t_end", ndim=0))
    if t_end < T:
        raise ModelError("t_end", f"must be ≥ the slew duration {T:.6g} s, got {t_end}")
    t_eval = np.linspace(0.0, t_end, 2001) if t_eval is None else finite_array(t_eval, "t_eval", ndim=1)
    if period is None:
        pl = plant(model, damping)
        bounds = plan.bounds if t_end == T else np.append(plan.bounds, t_end)
        seg = np.append(plan.levels, [0] * (len(bounds) - 1 - len(plan.levels))) * plan.torque
        sw = plan.switch_times
        sim = assemble(pl, pl.state_from_user(None), bounds, seg[:, None].astype(float), t_eval,
                       sw[sw < t_end], plan.firings, getattr(model, "name", ""))
    else:
        period = float(finite_array(period, "period", ndim=0))
        if not period * _MAX_TICKS >= t_end:
            raise ModelError("period", f"must be ≥ t_end/{_MAX_TICKS:.0e} = {t_end / _MAX_TICKS:.3g} s "
                                       f"(one torque sample per tick), got {period}")
        ticks = np.arange(0.0, t_end, period)
        # Each tick holds the level the plan has at the tick's mid-point: switches round to the nearest tick.
        samples = plan.torque_at(ticks + period / 2)
        sim = simulate(model, OpenLoop(samples, period=period), t_end=t_end, t_eval=t_eval, damping=damping)
    state = sim.state
    eta, deta = state[2::2], state[3::2]
    c = np.sqrt(np.asarray(model.k, dtype=float) / float(model.inertia))
    w = np.asarray(model.omega, dtype=float)
    residual = c * np.hypot(eta, deta / w) if model.n_modes else np.zeros(0)
    return SlewFlight(
        plan=plan, simulation=sim, residual=residual, omega=w,
        alpha_c=np.abs(np.asarray(model.alpha_c(plan.torque / float(model.inertia)), dtype=float)),
        final_angle=float(state[0]), final_rate=float(state[1]), modal_energy=sim.modal_energy, period=period,
    )
