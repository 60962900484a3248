"""The modal physical model as data, :class:`ModalModel` (ω_i, k_i, J and what
is built from them: responses, α_c, state-space export), and its step response;
:func:`flexcraft.modal_model` computes it from a spacecraft, the partial-fraction
route of :mod:`flexcraft.transfer` from a transfer function."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from . import _inputs
from ._display import Displayed, Report
from .errors import ModelError

__all__ = ["K_NOISE", "ModalModel", "StepResponse"]

#: Relative level below which a k is rounding noise: the participation L comes
#: out to about 1e-13 of its largest entry, so a k that is exactly zero reaches
#: (1e-13)² = 1e-26 of the largest k; this sits a hundredfold above that.
K_NOISE = 1e-24


@dataclass(frozen=True)
class StepResponse:
    """Hub attitude after a constant input from rest (the paper's eq. 22–23).

    Attributes
    ----------
    t : (n_t,) ndarray, s
    rigid : (n_t,) or (n_t, 3) ndarray, rad
        ᾱ(t): the attitude of the whole craft moving as a rigid body.
    modal : (n_t, n_modes) or (n_t, n_modes, 3) ndarray, rad
        α̃_i(t) of each flexure mode.
    total : (n_t,) or (n_t, 3) ndarray, rad
        α(t) = ᾱ(t) + Σ_i α̃_i(t), what the attitude sensor sees.
    """

    t: np.ndarray
    rigid: np.ndarray
    modal: np.ndarray
    total: np.ndarray

    @property
    def flexible(self) -> np.ndarray:
        """α̃(t) = Σ_i α̃_i(t), rad."""
        return self.modal.sum(axis=1)


@dataclass(frozen=True, eq=False)
class ModalModel(Displayed):
    """Modal physical model of one axis, or of all three coupled axes.

    Attributes
    ----------
    axis : {"x", "y", "z"} or None
        The control axis, or ``None`` for the three-axis model.
    omega : (n_modes,) ndarray, rad/s
        Unconstrained (free-free) flexure frequencies ω_i, ascending.
    k : (n_modes,) or (n_modes, 3) ndarray
        Excitability coefficients k_i = J_α L_iα² (dimensionless), per axis in
        the columns of the three-axis model.
    inertia : float or (3, 3) ndarray, kg·m²
        J_α, or the inertia tensor J of the undeformed craft (about the system
        CoM when translation is free).
    participation : (n_modes,) or (n_modes, 3) ndarray, 1/√(kg·m²)
        L_iα: attitude participation of the mass-normalised modes.
    mechanism_k : (n_mech,) or (n_mech, 3) ndarray
        k of zero-stiffness mechanisms (zero-frequency modes), if any.
    mechanism_participation : (n_mech,) or (n_mech, 3) ndarray, 1/√(kg·m²)
        Their attitude participation ℓ (the three-axis model keeps all of it).
    clusters : tuple of (start, stop)
        Groups of equal frequencies; within each, a single-axis model puts all
        participation in the first mode (the others have k = 0 exactly).
    translation : {"free", "locked"}
    name : str
        The spacecraft's name.
    method : str
        How ω and k were obtained (``"eigen"``).
    """

    axis: str | None
    omega: np.ndarray
    k: np.ndarray
    inertia: Any
    participation: np.ndarray
    mechanism_k: np.ndarray
    mechanism_participation: np.ndarray
    clusters: tuple[tuple[int, int], ...]
    translation: str
    name: str
    method: str = "eigen"

    @property
    def n_modes(self) -> int:
        """Number of flexure modes."""
        return int(self.omega.shape[0])

    @property
    def rigid_gain(self) -> Any:
        """g = 1 + Σ mechanism k: the double-integrator gain (1 without mechanisms)."""
        return 1.0 + self.mechanism_k.sum(axis=0)

    def alpha_c(self, f: Any = 1.0) -> np.ndarray:
        """Static flexure deflection α̃_ci = f k_i / ω_i² (the paper's eq. 14), rad.

        Parameters
        ----------
        f : float or (3,) array_like, rad/s²
            Control acceleration Γ_α/J_α (per axis for the three-axis model).

        Returns
        -------
        (n_modes,) or (n_modes, 3) ndarray, rad
        """
        f = _inputs.finite_array(f, "f")
        if f.shape not in (((), (3,)) if self.axis is None else ((),)):
            raise ModelError("f", f"must be a number{' or 3 numbers (x, y, z)' if self.axis is None else ''} "
                                  f"(rad/s²), got shape {f.shape}")
        return f * self.k / (self.omega**2)[:, None] if self.axis is None else f * self.k / self.omega**2

    def _mode_rows(self, f: float = 1.0) -> list[list[Any]]:
        """Table rows: mode number, ω, f (Hz), then k and α_c(f) (one axis) or k per axis."""
        hz = self.omega / (2 * np.pi)
        if self.axis is None:
            return [[i + 1, w, h, *k] for i, (w, h, k) in enumerate(zip(self.omega, hz, self.k))]
        return [[i + 1, w, h, k, a] for i, (w, h, k, a) in enumerate(zip(self.omega, hz, self.k, self.alpha_c(f)))]

    def _report(self, f: float = 1.0) -> Report:
        if self.axis is None:
            title = [f"{self.name}, three axes: {self.n_modes} flexure modes, translation {self.translation}"]
            headers = ["mode", "ω (rad/s)", "f (Hz)", "k_x", "k_y", "k_z"]
            gain = ", ".join(f"{g:.6g}" for g in self.rigid_gain)
        else:
            title = [f"{self.name}, axis {self.axis}: {self.n_modes} flexure modes, J = {self.inertia:.6g} kg·m², "
                     f"translation {self.translation}"]
            headers = ["mode", "ω (rad/s)", "f (Hz)", "k", f"α_c (rad, f={f:g})"]
            gain = f"{self.rigid_gain:.6g}"
        if self.mechanism_k.size:
            title.append(f"  {self.mechanism_k.shape[0]} zero-stiffness mechanism(s), rigid gain g = {gain}")
        return Report(title, headers, self._mode_rows(f))

    def step_response(self, t: Any, f: Any = 1.0, *, torque: Any = None) -> StepResponse:
        """Exact response to a constant input applied at t = 0 from rest.

        ᾱ(t) = g f t²/2 and α̃_i(t) = α̃_ci (1 − cos ω_i t) (eq. 22–23).

        Parameters
        ----------
        t : (n_t,) array_like, s
        f : float, rad/s²
            Control acceleration Γ_α/J_α of a single-axis model.
        torque : float or (3,) array_like, N·m, optional
            The hub torque instead of ``f``; required for the three-axis model.

        Returns
        -------
        StepResponse
        """
        t = _inputs.finite_array(t, "t", ndim=1)
        if self.axis is None:
            if torque is None:
                raise ModelError("torque", "the three-axis model needs a torque vector (N·m)")
            gamma = _inputs.finite_array(torque, "torque")
            if gamma.shape != (3,):
                raise ModelError("torque", f"must have shape (3,), got {gamma.shape}")
            rigid_compliance = np.linalg.inv(self.inertia) + self._mechanism_compliance()
            rigid = np.outer(t**2 / 2, rigid_compliance @ gamma)
            static = (self.participation @ gamma / self.omega**2)[:, None] * self.participation
            modal = (1 - np.cos(np.outer(t, self.omega)))[:, :, None] * static[None, :, :]
        else:
            if torque is not None:
                f = _inputs.finite_array(torque, "torque", ndim=0) / self.inertia
            f = float(_inputs.finite_array(f, "f", ndim=0))
            rigid = self.rigid_gain * f * t**2 / 2
            modal = (1 - np.cos(np.outer(t, self.omega))) * self.alpha_c(f)
        return StepResponse(t=t, rigid=rigid, modal=modal, total=rigid + modal.sum(axis=1))

    def _mechanism_compliance(self) -> np.ndarray:
        # Σ ℓ ℓᵀ over the zero-frequency mechanism modes (attitude rows).
        return self.mechanism_participation.T @ self.mechanism_participation

    def inertia_axes(self) -> np.ndarray:
        """J_α = 1/[J⁻¹]_αα for α = x, y, z (kg·m²), or J_α of a single axis."""
        if self.axis is None:
            return 1.0 / np.diag(np.linalg.inv(self.inertia))
        return np.array([self.inertia])

    def control_modes(self, k_min: Any = None) -> np.ndarray:
        """0-based indices of the modes :meth:`to_state_space` keeps: k at or above ``k_min``.

        Parameters
        ----------
        k_min : float, optional
            Modes whose k is below it are left out (the three-axis model keeps
            a mode when any axis reaches it). Default :data:`K_NOISE` times the
            largest k: the level a k that is exactly zero reaches through
            rounding, so only modes that carry nothing are dropped. ``0`` keeps
            every mode.

        Returns
        -------
        (n_kept,) ndarray of int
        """
        largest = self.k.max(axis=1) if self.k.ndim == 2 else self.k
        if k_min is None:
            k_min = K_NOISE * (float(largest.max()) if largest.size else 0.0)
        k_min = float(_inputs.finite_array(k_min, "k_min", ndim=0))
        return np.flatnonzero(largest >= k_min)

    def to_state_space(
        self, *, damping: Any = 0.0, k_min: Any = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """State-space matrices (A, B, C, D) of the model, input torque, output attitude.

        Single axis: states [ᾱ, ᾱ̇, α̃_1, α̃̇_1, ...], input Γ_α (N·m), output α
        (rad). Three axes: states [θ̄ (3), θ̄̇ (3), η_1, η̇_1, ...] with θ =
        θ̄ + Σ L_i η_i, inputs Γ (3, N·m), outputs θ (3, rad). The flexure
        modes are those :meth:`control_modes` keeps, in ascending ω.

        Parameters
        ----------
        damping : float or (n_modes,) array_like, default 0
            Structural damping ratio ζ_i in [0, 1) of every mode, or one per
            mode of the full model: mode i has the poles −ζ_i ω_i ± jω_i √(1 − ζ_i²).
        k_min : float, optional
            Leave out the modes whose k is below it (see :meth:`control_modes`;
            by default only those whose k is rounding noise).

        Returns
        -------
        A : (n, n) ndarray
        B : (n, m) ndarray
        C : (p, n) ndarray
        D : (p, m) ndarray
            n = 2 + 2 n_kept (one axis) or 6 + 2 n_kept (three axes); m = p = 1 or 3.

        Examples
        --------
        >>> import numpy as np, flexcraft
        >>> m = flexcraft.modal_model(flexcraft.examples.load("geo_comsat"), axis="z")
        >>> a, b, c, d = m.to_state_space(damping=0.005)
        >>> poles = np.linalg.eigvals(a)
        >>> bool(np.all(poles.real <= 0)), a.shape[0] < 2 + 2 * m.n_modes
        (True, True)
        """
        zeta = _inputs.damping_ratios(damping, self.n_modes)
        kept = self.control_modes(k_min)
        omega, zeta = self.omega[kept], zeta[kept]
        n = kept.size
        osc = [np.array([[0.0, 1.0], [-w**2, -2.0 * z * w]]) for w, z in zip(omega, zeta)]
        if self.axis is not None:
            a = _block_diag([np.array([[0.0, 1.0], [0.0, 0.0]]), *osc])
            b = np.zeros((2 + 2 * n, 1))
            b[1, 0] = self.rigid_gain / self.inertia
            b[3::2, 0] = self.k[kept] / self.inertia
            c = np.zeros((1, 2 + 2 * n))
            c[0, 0] = 1.0
            c[0, 2::2] = 1.0
            return a, b, c, np.zeros((1, 1))
        rigid = np.block([[np.zeros((3, 3)), np.eye(3)], [np.zeros((3, 6))]])
        a = _block_diag([rigid, *osc])
        b = np.zeros((6 + 2 * n, 3))
        b[3:6] = np.linalg.inv(self.inertia) + self._mechanism_compliance()
        b[7::2] = self.participation[kept]
        c = np.zeros((3, 6 + 2 * n))
        c[:, :3] = np.eye(3)
        c[:, 6::2] = self.participation[kept].T
        return a, b, c, np.zeros((3, 3))

    def to_control(self, *, damping: Any = 0.0, k_min: Any = None) -> Any:
        """The model as a python-control ``StateSpace`` (see :meth:`to_state_space`).

        Parameters
        ----------
        damping : float or (n_modes,) array_like, default 0
            Structural damping ratio ζ_i of every mode, or one per mode. An
            undamped model has loop-gain peaks of infinite height at every ω_i:
            give the structure's damping (0.001–0.01 is typical) before
            reading margins.
        k_min : float, optional
            Leave out the modes whose k is below it (default: rounding noise,
            see :meth:`control_modes`).

        Returns
        -------
        control.StateSpace
            States ``rigid``, ``rigid_rate``, then ``mode{i}``, ``mode{i}_rate``
            with i the 1-based number of each kept mode in this model's table.

        Raises
        ------
        ImportError
            When python-control is not installed (``pip install flexcraft[control]``).
        """
        try:
            import control
        except ImportError as exc:
            raise ImportError(
                "to_control() needs python-control: pip install control (or flexcraft[control])"
            ) from exc
        a, b, c, d = self.to_state_space(damping=damping, k_min=k_min)
        states = ["rigid", "rigid_rate"] if self.axis else [f"rigid_{a}" for a in "xyz"] + [
            f"rigid_rate_{a}" for a in "xyz"
        ]
        for i in self.control_modes(k_min):
            states += [f"mode{i + 1}", f"mode{i + 1}_rate"]
        inputs = [f"torque_{self.axis}"] if self.axis else [f"torque_{a}" for a in "xyz"]
        outputs = [f"attitude_{self.axis}"] if self.axis else [f"attitude_{a}" for a in "xyz"]
        return control.ss(a, b, c, d, states=states, inputs=inputs, outputs=outputs, name=self.name)


def _block_diag(blocks: list[np.ndarray]) -> np.ndarray:
    n = sum(b.shape[0] for b in blocks)
    out = np.zeros((n, n))
    at = 0
    for b in blocks:
        m = b.shape[0]
        out[at : at + m, at : at + m] = b
        at += m
    return out


def require_single_axis(model: Any, what: str) -> None:
    """Refuse anything but a single-axis :class:`ModalModel` as the argument ``model`` of ``what``."""
    if not isinstance(model, ModalModel):
        raise ModelError(
            "model",
            f"{what} takes a ModalModel, got {type(model).__name__}; "
            "build one with modal_model(sc, axis='x'|'y'|'z')"
            + (" or use classify_spacecraft(sc) for all three axes" if what == "classify" else ""),
        )
    if model.axis is None:
        raise ModelError(
            "model.axis",
            f"{what} takes a single-axis model, got the three-axis one; use modal_model(sc, axis='x'|'y'|'z')"
            + (" or classify_spacecraft(sc) for all three axes" if what == "classify" else ""),
        )
