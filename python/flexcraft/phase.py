"""Exact propagation of the modal physical model and the double phase plane
(the paper's section 5).

Propagation: over every interval of constant torque, the rigid mode is a
parabola and each flexure mode a (damped) sinusoid about its static deflection
α̃_ci = f k_i/ω_i² (eq. 16–17, 22–23). The Rust core evaluates these closed forms;
no ODE solver is involved.

Double phase plane: with the rates scaled by the dominant frequency,
β = α̇/ω_d, the rigid trajectory under constant f is the parabola
ᾱ = ᾱ₀ + k_d(β̄² − β̄₀²)/(2α̃_c(u)) (eq. 16), the dominant flexure trajectory the
circle β̃² + (α̃ − α̃_c(u))² = const about (α̃_c(u), 0) (eq. 17), with radius ρ and
phase φ (eq. 18–19). With many modes the composite flexure trajectory is a
noisy ring of width w = χ α̃_cd, χ = Σ_{i≠d} α̃_ci/α̃_cd (eq. 20). The rigid
parabola from rest and the flexure ellipse of the first mode cross at
α* = 2f(k − 1)/ω² (eq. 28). As the paper's option (eq. 21), the M − 1
non-dominant modes can be replaced by one equivalent narrow-band random
process (:func:`equivalent_process`).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
from scipy.special import ndtr, ndtri

from . import _core
from ._inputs import damping_ratios, finite_array, number, plane_mode, whole
from .errors import ModelError

__all__ = [
    "DoublePhasePlane",
    "EquivalentProcess",
    "Propagation",
    "alpha_star",
    "double_phase_plane",
    "equivalent_process",
    "propagate",
    "washout",
]


@dataclass(frozen=True)
class Plant:
    """The model as the Rust core takes it (mass-normalised modal coordinates η).

    Single axis: θ̄̈ = (g/J) Γ, η̈_i + 2ζω_i η̇_i + ω_i² η_i = c_i Γ,
    α̃_i = c_i η_i with c_i = √(k_i/J). Three axes: θ̄̈ = (J⁻¹ + mechanisms) Γ,
    input and output the participation rows L_i.
    """

    axes: int
    rigid: np.ndarray
    omega: np.ndarray
    zeta: np.ndarray
    gain: np.ndarray  # (n, m): input = output

    @cached_property
    def native(self) -> _core.Plant:
        """The core's plant, built once (every propagation and closed-loop call takes it)."""
        return _core.Plant(self.rigid, self.omega, self.zeta, self.gain, self.gain)

    @property
    def n(self) -> int:
        return int(self.omega.shape[0])

    def state_from_user(self, x0: Any) -> np.ndarray:
        """x0 = (α0, α̇0) (single axis), (2, 3) (three axes), or a full state.

        A full single-axis state is [ᾱ, ᾱ̇, α̃_1, α̃̇_1, …] (rad, rad/s), as
        :meth:`ModalModel.to_state_space` with ``k_min=0`` (every mode); a
        full three-axis state is [θ̄ (3), θ̄̇ (3), η_1, η̇_1, …].
        """
        m, n = self.axes, self.n
        size = 2 * m + 2 * n
        if x0 is None:
            return np.zeros(size)
        x = finite_array(x0, "x0")
        if x.shape in ((2,), (2, m)) and (m > 1 or x.shape == (2,)):
            out = np.zeros(size)
            out[: 2 * m] = x.reshape(2, m).ravel()
            return out
        if x.shape != (size,):
            rigid = "(2,)" if m == 1 else "(2, 3)"
            raise ModelError("x0", f"must be {rigid} (rigid attitude and rate) or a full state of {size} values, "
                                   f"got shape {x.shape}")
        if m > 1:
            return x.copy()
        out = x.copy()
        c = self.gain[:, 0]
        modal = x[2:].reshape(n, 2)
        bad = (c == 0) & np.any(modal != 0, axis=1)
        if np.any(bad):
            raise ModelError(f"x0[{2 + 2 * int(np.argmax(bad))}]", "a mode with k = 0 is not observed at the hub: its α̃ must be 0")
        with np.errstate(divide="ignore", invalid="ignore"):
            out[2:] = np.where(c[:, None] != 0, modal / np.where(c == 0, 1, c)[:, None], 0.0).ravel()
        return out

    def sensor(self, states: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Sensor attitude and rate, (n_t, m) each."""
        m = self.axes
        eta, deta = states[:, 2 * m :: 2], states[:, 2 * m + 1 :: 2]
        return states[:, :m] + eta @ self.gain, states[:, m : 2 * m] + deta @ self.gain


def plant(model: Any, damping: Any = 0.0) -> Plant:
    """The core plant of a :class:`ModalModel` with modal damping ζ (scalar or (n,))."""
    n = model.n_modes
    zeta = damping_ratios(damping, n)
    omega = np.asarray(model.omega, dtype=float)
    if model.axis is None:
        rigid = np.linalg.inv(model.inertia) + model._mechanism_compliance()
        gain = np.asarray(model.participation, dtype=float).reshape(n, 3)
        return Plant(3, np.ascontiguousarray(rigid), omega, zeta, np.ascontiguousarray(gain))
    j = float(model.inertia)
    k = np.asarray(model.k, dtype=float)
    if (k < 0).any():
        raise ModelError("model.k", "excitability coefficients must be ≥ 0")
    gain = np.sqrt(k / j).reshape(n, 1)
    return Plant(1, np.array([[float(model.rigid_gain) / j]]), omega, zeta, gain)


@dataclass(frozen=True)
class Propagation:
    """Exact open-loop response at the interval boundaries.

    Attributes
    ----------
    t : (n_int + 1,) ndarray, s
    alpha : (n_int + 1,) or (n_int + 1, 3) ndarray, rad
        Sensor attitude α = ᾱ + Σ α̃_i.
    rate : same shape, rad/s
    state : (2m + 2n,) ndarray, rad and rad/s
        Final state [θ̄, θ̄̇, η_1, η̇_1, …] with m axes and n modes: rigid
        attitude (rad) and rate (rad/s), then the mass-normalised modal
        coordinates η_i (rad·√(kg·m²), α̃_i = c_i η_i) and their rates.
    """

    t: np.ndarray
    alpha: np.ndarray
    rate: np.ndarray
    state: np.ndarray


def propagate(model: Any, torque: Any, dt: Any, *, x0: Any = None, damping: Any = 0.0) -> Propagation:
    """Exact response to piecewise-constant torque (closed form per interval).

    Parameters
    ----------
    model : ModalModel
    torque : (n_int,) or (n_int, 3) array_like, N·m
        Torque held over each interval.
    dt : (n_int,) array_like, s
        Interval lengths (≥ 0).
    x0 : (2,) or (2, 3) array_like, rad and rad/s, optional
        (α0, α̇0) of the rigid mode (rad, rad/s) with the modes at rest, or a
        full state [ᾱ, ᾱ̇, α̃_1, α̃̇_1, …] (rad, rad/s; see
        :meth:`Plant.state_from_user`). Default: rest.
    damping : float or (n_modes,) array_like, default 0
        Modal damping ratios ζ_i in [0, 1).

    Returns
    -------
    Propagation
        Sensor attitude (rad) and rate (rad/s) at the interval boundaries, and
        the final state.

    Examples
    --------
    >>> import numpy as np, flexcraft
    >>> m = flexcraft.modal_model(flexcraft.examples.load("eo_smallsat"), "x")
    >>> p = flexcraft.phase.propagate(m, [m.inertia], [2.0])   # f = 1 rad/s² for 2 s
    >>> bool(np.isclose(p.alpha[-1], 2.0 + np.sum(m.alpha_c() * (1 - np.cos(2 * m.omega)))))
    True
    """
    pl = plant(model, damping)
    dt = finite_array(dt, "dt", ndim=1)
    tq = finite_array(torque, "torque") if len(dt) else np.zeros((0, pl.axes))
    if tq.size != len(dt) * pl.axes or tq.ndim > 2:
        raise ModelError("torque", f"must have shape ({len(dt)},{' 3' if pl.axes == 3 else ''}) for {len(dt)} intervals")
    tq = tq.reshape(len(dt), pl.axes)
    out = _core.phase_propagate(pl.native, pl.state_from_user(x0), np.ascontiguousarray(tq), dt)
    squeeze = (lambda a: a[:, 0]) if pl.axes == 1 else (lambda a: a)
    t = np.concatenate([[0.0], np.cumsum(dt)])
    return Propagation(t=t, alpha=squeeze(out["attitude"]), rate=squeeze(out["rate"]), state=out["state"])


def alpha_star(model: Any, f: float = 1.0, *, mode: int = 0) -> float:
    """Where the rigid parabola α̇² = 2fα (eq. 26) crosses the flexure ellipse
    α̇²/ω² + (α − α_c)² = α_c² (eq. 27): α* = 2f(k − 1)/ω² (eq. 28), rad.

    Only a mode with k > 1 has a crossing at α* > 0.

    Parameters
    ----------
    model : ModalModel
        A single-axis model.
    f : float, rad/s²
        Control acceleration Γ/J.
    mode : int, default 0
        The flexure mode (0: the lowest, as the paper's Fig. 9).

    Returns
    -------
    float, rad
        α*; negative when k < 1 (no crossing on the α > 0 branch).

    Raises
    ------
    ModelError
        A three-axis model, or ``mode`` out of range.

    Examples
    --------
    >>> import numpy as np
    >>> from flexcraft.modal import ModalModel
    >>> m = ModalModel(axis="x", omega=np.array([0.5]), k=np.array([3.0]), inertia=100.0,
    ...                participation=np.array([0.17]), mechanism_k=np.zeros(0),
    ...                mechanism_participation=np.zeros(0), clusters=(), translation="free", name="t")
    >>> round(alpha_star(m, 0.01), 12)   # 2 · 0.01 · (3 − 1) / 0.25
    0.16
    """
    w, k = plane_mode(model, mode)
    return 2.0 * float(finite_array(f, "f", ndim=0)) * (k - 1.0) / w**2


def washout(model: Any, f: float = 1.0) -> dict[str, Any]:
    """The wash-out double phase plane's ring (eq. 20).

    Parameters
    ----------
    model : ModalModel
        A single-axis model with at least one flexure mode.
    f : float, rad/s², default 1
        Control acceleration Γ/J; α̃_ci = f k_i/ω_i² scale with it.

    Returns
    -------
    dict
        ``dominant`` (index d of the largest α̃_c), ``alpha_c`` ((n,) rad),
        ``alpha_c_sum`` (α̃_cΣ), ``chi`` (χ = α̃_cΣ/α̃_cd − 1) and ``width``
        (w = χ α̃_cd, rad).

    Raises
    ------
    ModelError
        A three-axis model, or one without flexure modes.
    """
    if model.axis is None:
        raise ModelError("model", "the double phase plane is per axis: use modal_model(sc, axis=...)")
    if model.n_modes == 0:
        raise ModelError("model", "has no flexure mode")
    ac = np.abs(model.alpha_c(f))
    d = int(np.argmax(ac))
    chi = float(ac.sum() / ac[d] - 1.0) if ac[d] > 0 else 0.0
    return {"dominant": d, "alpha_c": ac, "alpha_c_sum": float(ac.sum()), "chi": chi, "width": chi * float(ac[d])}


@dataclass(frozen=True)
class DoublePhasePlane:
    """A simulation in the paper's scaled double phase plane (β = α̇/ω_d).

    Attributes
    ----------
    omega_d : float, rad/s
        Frequency of the dominant mode d (the scaling).
    dominant : int
    t : (n_t,) ndarray, s
    rigid, rigid_beta : (n_t,) ndarray, rad
        ᾱ and β̄ = ᾱ̇/ω_d.
    flex, flex_beta : (n_t,) ndarray, rad
        α̃_d and β̃_d = α̃̇_d/ω_d of the dominant mode.
    composite, composite_beta : (n_t,) ndarray, rad
        Σ α̃_i and Σ α̃̇_i/ω_d: the wash-out trajectory.
    centre : (n_t,) ndarray, rad
        α̃_cd(u(t)) = k_d f(t)/ω_d², the centre of the current circle (eq. 17).
    rho, phi : (n_t,) ndarray
        Radius (rad) and clockwise phase (rad) about the centre (eq. 18–19).
    composite_centre : (n_t,) ndarray, rad
        Σ α̃_ci(u(t)), the centre of the composite ring.
    composite_rho : (n_t,) ndarray, rad
        Radius of the composite trajectory about it.
    chi : float, dimensionless
        χ = Σ_{i≠d} α̃_ci/α̃_cd (eq. 20).
    width : float, rad
        w = χ α̃_cd at the largest |f| of the run (eq. 20); 0 for a run
        without torque.
    law : object
        The law flown (its switching lines are drawn for a relay), or None.
    """

    omega_d: float
    dominant: int
    t: np.ndarray
    rigid: np.ndarray
    rigid_beta: np.ndarray
    flex: np.ndarray
    flex_beta: np.ndarray
    composite: np.ndarray
    composite_beta: np.ndarray
    centre: np.ndarray
    rho: np.ndarray
    phi: np.ndarray
    composite_centre: np.ndarray
    composite_rho: np.ndarray
    chi: float
    width: float
    law: Any = None

    @property
    def mean_radius(self) -> float:
        """Statistical mean radius of the noisy ring, rad."""
        return float(np.mean(self.composite_rho))


#: Samples per period of the fastest drawn mode (a circle of 40 chords is
#: within 0.3 % of its radius), and the most samples a resampled plane takes.
SAMPLES_PER_PERIOD, MAX_SAMPLES = 40, 400_000

#: Modes drawn in the wash-out ring: α̃_ci above this fraction of α̃_cd.
DRAWN = 1e-2


def double_phase_plane(sim: Any, model: Any, *, mode: int | None = None,
                       samples_per_period: int = SAMPLES_PER_PERIOD) -> DoublePhasePlane:
    """The double phase plane of a single-axis :class:`Simulation`.

    The plane is sampled at ``samples_per_period`` points per period of the
    fastest drawn mode (the mode shown and every mode with α̃_ci ≥ 1 % of
    α̃_cd): a run sampled more coarsely is re-evaluated exactly from its
    initial state and torque history (at most 400,000 samples), except a PD
    run, whose own samples are used.

    Parameters
    ----------
    sim : Simulation
        From :func:`flexcraft.simulate` on ``model`` (or on the truth model).
    model : ModalModel
        The single-axis model flown (gives J, ω, k).
    mode : int, optional
        The mode whose circle is drawn (default: the dominant one, largest α̃_c).
    samples_per_period : int, default 40
        Samples per period of the fastest drawn mode.

    Returns
    -------
    DoublePhasePlane
    """
    ring = washout(model)
    d = ring["dominant"] if mode is None else mode
    w, k = plane_mode(model, d)
    if sim.modal.ndim != 2 or sim.modal.shape[1] != model.n_modes:
        raise ModelError("sim", f"must be a single-axis simulation of this model ({model.n_modes} modes)")
    spp = whole(samples_per_period, "samples_per_period", 4, MAX_SAMPLES)
    drawn = (ring["alpha_c"] >= DRAWN * ring["alpha_c"][ring["dominant"]]) | (np.arange(model.n_modes) == d)
    t, rigid, rigid_rate, modal, modal_rate, torque = _fine(sim, model, 2 * np.pi / np.max(model.omega[drawn]) / spp)
    f = torque / float(model.inertia)
    centre = k * f / w**2
    flex, flex_beta = modal[:, d], modal_rate[:, d] / w
    csum = np.outer(f, model.k / model.omega**2).sum(axis=1)
    comp, comp_beta = modal.sum(axis=1), modal_rate.sum(axis=1) / w
    fmax = float(np.max(np.abs(f))) if f.size else 0.0
    ring_f = washout(model, fmax if fmax > 0 else 1.0)
    scale = 1.0 if fmax > 0 else 0.0
    return DoublePhasePlane(
        omega_d=w,
        dominant=d,
        t=t,
        rigid=rigid,
        rigid_beta=rigid_rate / w,
        flex=flex,
        flex_beta=flex_beta,
        composite=comp,
        composite_beta=comp_beta,
        centre=centre,
        rho=np.hypot(flex_beta, flex - centre),
        # Clockwise-increasing phase of eq. 19: tan φ = −β̃/(α̃ − α̃_c).
        phi=np.arctan2(-flex_beta, flex - centre),
        composite_centre=csum,
        composite_rho=np.hypot(comp_beta, comp - csum),
        chi=ring_f["chi"],
        width=ring_f["width"] * scale,
        law=sim.law,
    )


def _fine(sim: Any, model: Any, step: float) -> tuple[np.ndarray, ...]:
    """(t, ᾱ, ᾱ̇, α̃, α̃̇, Γ) of a run at most ``step`` s apart: the run's own samples
    when they are that fine (or it cannot be re-evaluated), else the exact
    closed form from its initial state over its constant-torque segments."""
    from .control import PD

    t = np.asarray(sim.t, dtype=float)
    coarse = t.size < 2 or np.max(np.diff(t)) > step
    if not coarse or isinstance(sim.law, PD) or np.size(sim.initial_state) == 0:
        return t, sim.rigid, sim.rigid_rate, sim.modal, sim.modal_rate, np.asarray(sim.torque, dtype=float)
    n = int(min(MAX_SAMPLES, np.ceil((t[-1] - t[0]) / step) + 1))
    fine = np.linspace(t[0], t[-1], n)
    pl = plant(model, sim.damping)
    seg = np.reshape(sim.segment_torque, (-1, 1))
    states = _core.phase_sample(pl.native, sim.initial_state, sim.bounds, seg, fine)
    gain = pl.gain[:, 0]
    held = seg[np.clip(np.searchsorted(sim.bounds, fine, side="right") - 1, 0, len(seg) - 1), 0]
    return fine, states[:, 0], states[:, 1], states[:, 2::2] * gain, states[:, 3::2] * gain, held


@dataclass(frozen=True)
class EquivalentProcess:
    """The equivalent narrow-band random process of eq. 21 and one sample path.

    The M − 1 non-dominant modes oscillate about their centres as the
    composite x(t) = Σ_{i≠d} a_i cos(ω_i t + φ_i), a_i = |α̃_ci(f)|. It is
    replaced by α_r(t) = A_r(t) cos[ω̄ t + φ_r(t)] = Re Z(t) with
    Z(t) = c Σ_j e^{i(ν_j t + θ_j)} (a Rice sum of K components):

    - phases θ_j uniform on [0, 2π), so α_r is a zero-mean, nearly Gaussian
      process of variance σ² = Σ a_i²/2, the composite's time-mean square;
    - frequencies ν_j normal with the composite's power-weighted mean
      ω̄ = Σ a_i² ω_i / Σ a_i² and spread σ_ω (standard deviation of ω_i
      under the weights a_i²), truncated to ν > 0 and drawn stratified (one
      draw in each of K equal-probability strata, so the drawn mean and
      spread are close to ω̄ and σ_ω even for small K);
    - component amplitude c = σ √(2/K), so the envelope A_r(t) = |Z(t)| is
      Rayleigh-distributed with scale σ (mean σ√(π/2), mean square 2σ²),
      as is the composite's envelope for many modes of incommensurate
      frequencies.

    The instantaneous frequency ω_r(t) = d arg Z/dt wanders about ω̄ with
    correlation time about 1/σ_ω: the process is narrow-band when σ_ω ≪ ω̄.

    Attributes
    ----------
    dominant : int
        Index d of the dominant mode (largest α̃_c), left out.
    omega_d : float, rad/s
        Frequency of the dominant mode (the β scaling).
    modes : (M − 1,) ndarray of int
        Indices of the replaced modes.
    amplitudes : (M − 1,) ndarray, rad
        a_i = |α̃_ci(f)| of the replaced modes.
    omega : (M − 1,) ndarray, rad/s
        Their frequencies ω_i.
    variance : float
        σ² = Σ a_i²/2, rad squared.
    sigma : float, rad
        Rayleigh scale σ of the envelope.
    mean_frequency : float, rad/s
        ω̄, the power-weighted mean of ω_i.
    frequency_spread : float, rad/s
        σ_ω, the power-weighted standard deviation of ω_i.
    frequencies : (K,) ndarray, rad/s
        The drawn component frequencies ν_j.
    phases : (K,) ndarray, rad
        The drawn component phases θ_j.
    component_amplitude : float, rad
        c = σ √(2/K).
    t : (n_samples,) ndarray, s
        Times of the sample path.
    alpha : (n_samples,) ndarray, rad
        α_r(t).
    beta : (n_samples,) ndarray, rad
        β_r(t) = α̇_r(t)/ω_d (scaled as the double phase plane).
    envelope : (n_samples,) ndarray, rad
        A_r(t) = |Z(t)|.
    frequency : (n_samples,) ndarray, rad/s
        ω_r(t) = d arg Z/dt (NaN where A_r = 0).
    phase : (n_samples,) ndarray, rad
        φ_r(t) = arg Z(t) − ω̄ t, wrapped to (−π, π].
    """

    dominant: int
    omega_d: float
    modes: np.ndarray
    amplitudes: np.ndarray
    omega: np.ndarray
    variance: float
    sigma: float
    mean_frequency: float
    frequency_spread: float
    frequencies: np.ndarray
    phases: np.ndarray
    component_amplitude: float
    t: np.ndarray
    alpha: np.ndarray
    beta: np.ndarray
    envelope: np.ndarray
    frequency: np.ndarray
    phase: np.ndarray

    def at(self, t: Any) -> tuple[np.ndarray, np.ndarray]:
        """The same sample path at other times.

        Parameters
        ----------
        t : array_like, s
            Times (any shape).

        Returns
        -------
        alpha : ndarray, rad
            α_r(t), shape of ``t``.
        beta : ndarray, rad
            β_r(t) = α̇_r(t)/ω_d, shape of ``t``.
        """
        z, dz = _rice(self, finite_array(t, "t"))
        return z.real, dz.real / self.omega_d


def _rice(p: EquivalentProcess | tuple[float, np.ndarray, np.ndarray], t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Z(t) and Ż(t) of the Rice sum (complex, shape of t)."""
    c, nu, th = (p.component_amplitude, p.frequencies, p.phases) if isinstance(p, EquivalentProcess) else p
    e = np.exp(1j * (np.multiply.outer(t, nu) + th))
    return c * e.sum(axis=-1), c * (e * (1j * nu)).sum(axis=-1)


def equivalent_process(model: Any, f: float = 1.0, *, seed: Any = None, n_samples: int = 16384,
                       duration: float | None = None, components: int = 64) -> EquivalentProcess:
    """Replace the M − 1 non-dominant modes by one equivalent narrow-band
    random process α_r(t) = A_r(t) cos[ω̄ t + φ_r(t)] (eq. 21).

    The distributions (see :class:`EquivalentProcess`): uniform phases,
    normal frequencies of the composite's power-weighted mean ω̄ and spread
    σ_ω, envelope Rayleigh with the composite's variance σ² = Σ a_i²/2,
    a_i = |α̃_ci(f)| = |f| k_i/ω_i².

    Parameters
    ----------
    model : ModalModel
        A single-axis model with at least two flexure modes.
    f : float, rad/s², default 1
        Control acceleration Γ/J (the α̃_ci scale with it).
    seed : int or numpy.random.Generator, optional
        Seed of the draws (same seed, same process).
    n_samples : int, default 16384
        Number of times of the returned sample path (≥ 2).
    duration : float, s, optional
        Length of the sample path from t = 0. Default: 200 correlation times
        2π/σ_ω (200 periods 2π/ω̄ when σ_ω = 0).
    components : int, default 64
        Number K of terms of the Rice sum (≥ 1; the envelope is Rayleigh as
        K grows).

    Returns
    -------
    EquivalentProcess
        The process's parameters and one sample path.

    Raises
    ------
    ModelError
        A three-axis model, fewer than two modes, non-dominant modes that do
        not move (all α̃_ci = 0), or bad sampling arguments.

    Examples
    --------
    >>> import numpy as np
    >>> from flexcraft.modal import ModalModel
    >>> k = np.array([3.0, 0.5, 0.4])
    >>> m = ModalModel(axis="x", omega=np.array([0.5, 2.0, 2.5]), k=k, inertia=100.0,
    ...                participation=np.sqrt(k / 100), mechanism_k=np.zeros(0),
    ...                mechanism_participation=np.zeros(0), clusters=(), translation="free", name="t")
    >>> p = equivalent_process(m, 0.01, seed=1)
    >>> bool(np.isclose(p.variance, ((0.005 / 4) ** 2 + (0.004 / 6.25) ** 2) / 2))
    True
    """
    ring = washout(model, f)
    if model.n_modes < 2:
        raise ModelError("model", "has one flexure mode: there are no non-dominant modes to replace")
    n_samples = whole(n_samples, "n_samples", 2, 10**8)
    n_c = whole(components, "components", 1, 10**6)
    d = ring["dominant"]
    keep = np.delete(np.arange(model.n_modes), d)
    a = ring["alpha_c"][keep]
    w = np.asarray(model.omega, dtype=float)[keep]
    with np.errstate(over="ignore"):
        power = a**2
    if not np.all(np.isfinite(power)) or not np.isfinite(power.sum()):
        raise ModelError("f", f"is too large: α̃_c² overflows double precision (f = {f!r} rad/s²)")
    if not np.sum(power) > 0:
        raise ModelError("model", "the non-dominant modes have α̃_c = 0 (k = 0 or f = 0): nothing to replace")
    weights = power / power.sum()
    mean = float(weights @ w)
    spread = float(np.sqrt(max(weights @ (w - mean) ** 2, 0.0)))
    var = float(power.sum() / 2)
    sigma = float(np.sqrt(var))
    if duration is None:
        duration = 200 * 2 * np.pi / (spread if spread > 0 else mean)
    duration = number(duration, "duration", "> 0")
    try:
        rng = np.random.default_rng(seed)
    except (TypeError, ValueError):
        raise ModelError("seed", f"must be an integer ≥ 0 or a numpy.random.Generator, got {seed!r}") from None
    # Stratified draws of the normal truncated to ν > 0: one uniform draw in
    # each of K equal-probability strata, mapped through the inverse CDF.
    lo = float(ndtr(-mean / spread)) if spread > 0 else 0.0
    u = lo + (1.0 - lo) * (np.arange(n_c) + rng.uniform(size=n_c)) / n_c
    nu = mean + spread * ndtri(u) if spread > 0 else np.full(n_c, mean)
    th = rng.uniform(0.0, 2 * np.pi, n_c)
    c = sigma * np.sqrt(2.0 / n_c)
    t = np.linspace(0.0, duration, n_samples)
    z, dz = _rice((c, nu, th), t)
    env = np.abs(z)
    with np.errstate(divide="ignore", invalid="ignore"):
        inst = np.where(env > 0, (np.conj(z) * dz).imag / env**2, np.nan)
    return EquivalentProcess(
        dominant=d,
        omega_d=float(model.omega[d]),
        modes=keep,
        amplitudes=a,
        omega=w,
        variance=var,
        sigma=sigma,
        mean_frequency=mean,
        frequency_spread=spread,
        frequencies=nu,
        phases=th,
        component_amplitude=c,
        t=t,
        alpha=z.real,
        beta=dz.real / float(model.omega[d]),
        envelope=env,
        frequency=inst,
        phase=np.angle(z * np.exp(-1j * mean * t)),
    )
