"""The result of a closed-loop run, :class:`Simulation`: time histories,
totals and the capture verdict (:func:`flexcraft.simulate` makes it)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._display import Displayed, Report
from ._inputs import finite_array
from .errors import ModelError

__all__ = ["Simulation"]

G0 = 9.80665  # m/s², standard gravity for the specific impulse


@dataclass(frozen=True)
class Simulation(Displayed):
    """Time histories and totals of a closed-loop run.

    Shapes are given for a single-axis model; a three-axis model adds a
    trailing axis of 3.

    Attributes
    ----------
    t : (n_t,) ndarray, s
    alpha : (n_t,) ndarray, rad
        Sensor attitude α = ᾱ + Σ α̃_i.
    rate : (n_t,) ndarray, rad/s
    torque : (n_t,) ndarray, N·m
        Torque applied at each sample (right-continuous).
    rigid, rigid_rate : (n_t,) ndarray, rad and rad/s
        ᾱ (rad) and ᾱ̇ (rad/s) of the rigid mode.
    modal, modal_rate : (n_t, n_modes) ndarray
        α̃_i(t) and α̃̇_i(t) of every flexure mode (rad, rad/s).
    switch_times : (n_sw,) ndarray, s
        Instants where the torque changes (thruster on or off).
    firings : int
        Thruster firings (off → on), all axes; 0 for continuous laws.
    impulse : float or (3,) ndarray, N·m·s
        ∫|Γ| dt per axis.
    bounds : (n_seg + 1,) ndarray, s
        Boundaries of the constant-torque segments (exact history); for a PD
        law, the boundaries of its linear and saturated arcs.
    segment_torque : (n_seg,) or (n_seg, 3) ndarray, N·m
        Torque of each segment (for PD, only meaningful on saturated arcs).
    energy : (n_t,) ndarray, J
        Kinetic + strain energy of the (undamped part of the) model.
    work : (n_t,) ndarray, J
        Work done by the torque since t = 0, ∫Γ·α̇ dt (exact).
    modal_energy : (n_modes,) ndarray, J
        Residual flexible energy ½(η̇² + ω²η²) of every mode at t_end.
    model_name : str
        Name of the model the law ran on (the truth model when given).
    state : (2m + 2n,) ndarray, rad and rad/s
        Final state at t_end, [θ̄, θ̄̇, η_1, η̇_1, …] with m axes and n modes:
        rigid attitude (rad) and rate (rad/s), then the mass-normalised modal
        coordinates η_i (α̃_i = c_i η_i, so rad·√(kg·m²)) and their rates.
    capture_band : None, or (m,) ndarray, rad
        The band capture is judged against: ``simulate``'s ``band``, else a
        relay's dead band; None for other laws.
    capture_time : float or None, s
        First output time from which α stays within ±capture_band (every
        axis) to t_end, judged on the samples ``t``, for a final stay longer
        than any earlier passage through the band; None otherwise (or without
        a band).
    outcome : str or None
        ``"captured"``; for a run that has not: ``"converging"``, ``"limit
        cycle"`` or ``"diverging"`` (excursions beyond the band shrinking,
        steady or growing: see ``growth``), ``"undecided"`` (fewer than four
        excursions); None without a band.
    growth : float or None, dimensionless
        Largest excess |α| − band over the last quarter of the excursions
        beyond the band, over that of the quarter before (> 1.02: diverging,
        < 0.9: converging); None unless classed.
    pulses : (n_pulses,) ndarray, N·m·s
        Impulse of every thruster pulse (on-off laws; all axes, by start time).
    law : object
        The law flown (None for a result built outside :func:`simulate`).
    initial_state : (2m + 2n,) ndarray, rad and rad/s
        State at t = 0, laid out as ``state``: with ``bounds``,
        ``segment_torque`` and ``damping`` it gives the exact response at any
        time (not for a PD law, whose torque is not piecewise constant).
    damping : (n_modes,) ndarray
        Modal damping ratios ζ_i flown.
    """

    t: np.ndarray
    alpha: np.ndarray
    rate: np.ndarray
    torque: np.ndarray
    rigid: np.ndarray
    rigid_rate: np.ndarray
    modal: np.ndarray
    modal_rate: np.ndarray
    switch_times: np.ndarray
    firings: int
    impulse: Any
    bounds: np.ndarray
    segment_torque: np.ndarray
    energy: np.ndarray
    work: np.ndarray
    modal_energy: np.ndarray
    model_name: str = ""
    state: np.ndarray = field(default_factory=lambda: np.zeros(0))
    capture_band: Any = None
    capture_time: float | None = None
    outcome: str | None = None
    growth: float | None = None
    pulses: np.ndarray = field(default_factory=lambda: np.zeros(0))
    law: Any = None
    initial_state: np.ndarray = field(default_factory=lambda: np.zeros(0))
    damping: np.ndarray = field(default_factory=lambda: np.zeros(0))

    def _report(self) -> Report:
        one = np.ndim(self.impulse) == 0
        title = [f"{self.model_name or 'model'}: closed loop over {self.bounds[-1]:g} s, {self.switch_times.size} "
                 f"switches, {self.firings} firings, impulse {np.sum(self.impulse):.6g} N·m·s"]
        if not self.t.size:  # no output times: the totals only
            return Report(title, [], [], [self._capture_line()])
        point = self.pointing()
        rows = [[name, *np.atleast_1d(v)] for name, v in
                (("max |α| (rad)", point["max"]), ("rms α (rad)", point["rms"]), ("impulse (N·m·s)", self.impulse))]
        headers = ["", *(["value"] if one else ["x", "y", "z"])]
        return Report(title, headers, rows, [self._capture_line()])

    def _capture_line(self) -> str:
        """One line saying whether, when and how the run captured."""
        if self.capture_band is None:
            return "capture: no band (give simulate(..., band=...))"
        band = "±" + "/".join(f"{b:.3g}" for b in self.capture_band) + " rad"
        if self.capture_time is not None:
            return f"captured in {band} at t = {self.capture_time:.6g} s"
        why = f" (excursions ×{self.growth:.3g})" if self.growth is not None else ""
        return f"not captured in {band} by t = {self.bounds[-1]:.6g} s: {self.outcome}{why}"

    def pointing(self, *, after: float = 0.0) -> dict[str, Any]:
        """Pointing-error statistics of α over t ≥ ``after``: max |α|, RMS, mean (rad)."""
        sel = self.t >= after
        if not np.any(sel):
            raise ModelError("after", f"must be ≤ t_end ({self.t[-1]} s), got {after}")
        a = self.alpha[sel]
        return {"max": np.max(np.abs(a), axis=0), "rms": np.sqrt(np.mean(a**2, axis=0)), "mean": np.mean(a, axis=0)}

    def propellant(self, *, arm: float, isp: float) -> Any:
        """Propellant mass (kg) for thrusters at moment ``arm`` (m) with specific impulse ``isp`` (s).

        A couple of two thrusters at ±arm/2 or one at arm: thrust F = Γ/arm,
        mass flow F/(Isp g0), so m = impulse/(arm Isp g0).
        """
        arm = float(finite_array(arm, "arm"))
        isp = float(finite_array(isp, "isp"))
        if arm <= 0 or isp <= 0:
            raise ModelError("arm" if arm <= 0 else "isp", "must be > 0")
        return np.asarray(self.impulse) / (arm * isp * G0)
