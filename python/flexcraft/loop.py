"""The attitude loop of a flexible spacecraft, one axis: margins, how every
flexible mode is stabilised, closed-loop damping.

The loop is L = C·G with the plant of the modal physical model,
G(s) = (1/J)[g/s² + Σ k_i/(s² + 2ζ_iω_i s + ω_i²)] (optionally with first-order
actuator and sensor lags), negative feedback (Γ = −C α). With ``sample_time``
the controller runs at period T behind a zero-order hold with a computation
delay; the plant is then discretised exactly, mode by mode in closed form, and
the margins are taken on the unit circle up to π/T. A mode above π/T shows at
its alias (``mode_aliased_frequency``).

Method (all in the Rust core): closed-loop poles by Aberth–Ehrlich iteration on
D(x)(1 + L(x)) from the open-loop poles (no expanded polynomial); crossings of
|L| = 1 and of the negative real axis on a frequency grid dense around every
lightly damped pole and zero, refined by root finding; the modulus and disk
margins minimised between grid points by Brent's method. A flexible mode is
*gain-stabilised* when its loop-gain peak is below 0 dB (its attenuation is the
distance), *phase-stabilised* when the peak reaches 0 dB but its closed-loop
pole is stable (the loop phase there keeps it away from −180°), *unstable*
when its closed-loop pole is.

>>> import flexcraft
>>> from flexcraft.control import LinearController
>>> m = flexcraft.modal_model(flexcraft.examples.load("geo_comsat"), axis="z")
>>> c = LinearController.from_bandwidth(m.inertia, 0.05, 0.7, rolloff=(2, 0.5))
>>> a = flexcraft.loop_analysis(m, c, sample_time=0.1)
>>> a.stable, list(a.mode_class[:3])         # the second mode's loop is unstable
(False, ['gain', 'unstable', 'gain'])
>>> notched = LinearController.from_bandwidth(m.inertia, 0.05, 0.7, rolloff=(2, 0.5),
...                                           notches=[(1.1, 0.1, 0.3)])
>>> b = flexcraft.loop_analysis(m, notched, sample_time=0.1)
>>> b.stable, round(b.phase_margin_deg), b.mode_class[1]
(True, 50, 'gain')
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._display import Displayed, Report
from ._loop_spec import DEFAULT_DAMPING, LoopSpec

__all__ = ["CLASSES", "LoopAnalysis", "loop_analysis"]

#: Mode classes, indexed by the core's class codes.
CLASSES = ("gain", "phase", "unstable")


@dataclass(frozen=True, eq=False)
class LoopAnalysis(Displayed):
    """Margins and flexible-mode stabilisation of one axis's loop.

    Attributes
    ----------
    stable : bool
        Every closed-loop pole in the open left half plane (inside the unit circle when sampled).
    closed_loop_poles : (n,) complex ndarray, rad/s
        s-plane (rad/s), or z-plane (dimensionless) when sampled.
    gain_margins : (n_gm, 2) ndarray, dB ratio and rad/s
        Every phase crossover (arg L = −180°): gain margin (dB, > 0 when the loop
        gain may grow by that much) and frequency (rad/s).
    phase_margins : (n_pm, 2) ndarray, deg and rad/s
        Every gain crossover (|L| = 1): phase margin (deg, in [−180, 180)) and frequency (rad/s).
    gain_margin_db : float, dB ratio
        The gain margin closest to 0 dB (∞ without phase crossover).
    gain_margin_frequency : float, rad/s
        Its frequency (NaN without phase crossover).
    phase_margin_deg : float, deg
        The phase margin smallest in magnitude (∞ without gain crossover).
    phase_margin_frequency : float, rad/s
        Its frequency (NaN without gain crossover).
    delay_margin : float, s
        The smallest extra delay that destabilises the loop: min of
        (phase margin mod 360°)/ω over the gain crossovers (0 when unstable).
    modulus_margin : float, dimensionless
        min |1 + L|.
    modulus_frequency : float, rad/s
        Where.
    disk_margin : float, dimensionless
        Symmetric disk margin α = min 2|1 + L|/|1 − L| (Seiler, Packard and
        Gahinet 2020; 0 when unstable).
    disk_frequency : float, rad/s
        Where.
    mode_frequency : (n_modes,) ndarray, rad/s
        Open-loop damped frequency ω_i√(1 − ζ_i²).
    mode_aliased_frequency : (n_modes,) ndarray, rad/s
        Where the loop sees it (folded into [0, π/T] when sampled).
    mode_peak_frequency : (n_modes,) ndarray, rad/s
        Frequency of the loop-gain peak near each mode.
    mode_peak_gain_db : (n_modes,) ndarray, dB ratio
        |L| there (−∞ for a mode not in the loop: k = 0, or k ≤ 1e-14·max(g, k_i),
        the modal solution's rounding).
    mode_phase_deg : (n_modes,) ndarray, deg
        arg L there (NaN for a mode not in the loop).
    mode_class : (n_modes,) ndarray of str
        ``"gain"``, ``"phase"`` or ``"unstable"``.
    mode_attenuation_db : (n_modes,) ndarray, dB ratio
        −peak gain for gain-stabilised modes (NaN otherwise).
    mode_phase_distance_deg : (n_modes,) ndarray, deg
        Distance of the peak's phase to −180° for phase-stabilised modes (NaN otherwise).
    mode_cl_pole : (n_modes,) complex ndarray, rad/s
        Closed-loop pole matched to each mode (s, rad/s; or z, dimensionless, when
        sampled; upper half plane).
    mode_cl_frequency : (n_modes,) ndarray, rad/s
        Its natural frequency (in the mode's own band when sampled).
    mode_cl_damping : (n_modes,) ndarray, dimensionless
        Its damping ratio.
    sample_time : float or None, s
    delay : float, s
    damping : (n_modes,) ndarray, dimensionless
        Structural ζ of the plant.
    name : str
    axis : str
    spec : LoopSpec
        The loop as the core takes it (for :meth:`frequency_response`).
    """

    stable: bool
    closed_loop_poles: np.ndarray
    gain_margins: np.ndarray
    phase_margins: np.ndarray
    gain_margin_db: float
    gain_margin_frequency: float
    phase_margin_deg: float
    phase_margin_frequency: float
    delay_margin: float
    modulus_margin: float
    modulus_frequency: float
    disk_margin: float
    disk_frequency: float
    mode_frequency: np.ndarray
    mode_aliased_frequency: np.ndarray
    mode_peak_frequency: np.ndarray
    mode_peak_gain_db: np.ndarray
    mode_phase_deg: np.ndarray
    mode_class: np.ndarray
    mode_cl_pole: np.ndarray
    mode_cl_frequency: np.ndarray
    mode_cl_damping: np.ndarray
    sample_time: float | None
    delay: float
    damping: np.ndarray
    name: str
    axis: str
    spec: LoopSpec = field(repr=False)

    @property
    def mode_attenuation_db(self) -> np.ndarray:
        return np.where(self.mode_class == "gain", -self.mode_peak_gain_db, np.nan)

    @property
    def mode_phase_distance_deg(self) -> np.ndarray:
        d = 180.0 - np.abs(self.mode_phase_deg)
        return np.where(self.mode_class == "phase", d, np.nan)

    @property
    def disk_gain_margin_db(self) -> float:
        """The gain range ±this (dB) the symmetric disk margin guarantees (∞ for α ≥ 2)."""
        a = self.disk_margin
        return float("inf") if a >= 2 else float(20 * np.log10((2 + a) / (2 - a)))

    @property
    def disk_phase_margin_deg(self) -> float:
        """The phase range ±this (deg) the symmetric disk margin guarantees."""
        return float(np.degrees(2 * np.arctan(self.disk_margin / 2)))

    @property
    def nyquist_frequency(self) -> float | None:
        """π/T (rad/s) when sampled."""
        return None if self.sample_time is None else float(np.pi / self.sample_time)

    def frequency_response(self, frequencies: Any) -> np.ndarray:
        """L(iω), or L(e^{iωT}) when sampled, at ``frequencies`` (rad/s): complex ndarray."""
        return self.spec.response(frequencies)

    def to_dict(self) -> dict[str, Any]:
        """The results as JSON-ready values (complex numbers as [re, im])."""
        def cx(a: np.ndarray) -> list[list[float]]:
            return [[float(z.real), float(z.imag)] for z in np.ravel(a)]

        def fl(a: Any) -> Any:
            a = np.asarray(a, float)
            return [None if not np.isfinite(x) else float(x) for x in a] if a.ndim else (
                None if not np.isfinite(a) else float(a))

        return {
            "name": self.name, "axis": self.axis, "sample_time": self.sample_time, "delay": self.delay,
            "stable": self.stable, "closed_loop_poles": cx(self.closed_loop_poles),
            "gain_margins": [fl(r) for r in self.gain_margins], "phase_margins": [fl(r) for r in self.phase_margins],
            "gain_margin_db": fl(self.gain_margin_db), "gain_margin_frequency": fl(self.gain_margin_frequency),
            "phase_margin_deg": fl(self.phase_margin_deg), "phase_margin_frequency": fl(self.phase_margin_frequency),
            "delay_margin": fl(self.delay_margin), "modulus_margin": fl(self.modulus_margin),
            "modulus_frequency": fl(self.modulus_frequency), "disk_margin": fl(self.disk_margin),
            "disk_frequency": fl(self.disk_frequency), "damping": fl(self.damping),
            "mode_frequency": fl(self.mode_frequency), "mode_aliased_frequency": fl(self.mode_aliased_frequency),
            "mode_peak_frequency": fl(self.mode_peak_frequency), "mode_peak_gain_db": fl(self.mode_peak_gain_db),
            "mode_phase_deg": fl(self.mode_phase_deg), "mode_class": [str(c) for c in self.mode_class],
            "mode_cl_pole": cx(self.mode_cl_pole), "mode_cl_frequency": fl(self.mode_cl_frequency),
            "mode_cl_damping": fl(self.mode_cl_damping),
        }

    def _report(self) -> Report:
        sampled = "continuous" if self.sample_time is None else (
            f"sampled at T = {self.sample_time:g} s (π/T = {np.pi / self.sample_time:.4g} rad/s), "
            f"delay {self.delay:g} s")
        title = [f"{self.name}: attitude loop about {self.axis}, {sampled}: "
                 f"{'stable' if self.stable else 'UNSTABLE'}",
                 f"  gain margin {self.gain_margin_db:.4g} dB at {self.gain_margin_frequency:.4g} rad/s, "
                 f"phase margin {self.phase_margin_deg:.4g}° at {self.phase_margin_frequency:.4g} rad/s",
                 f"  delay margin {self.delay_margin:.4g} s, modulus margin {self.modulus_margin:.4g}, "
                 f"disk margin {self.disk_margin:.4g} (±{self.disk_gain_margin_db:.3g} dB, "
                 f"±{self.disk_phase_margin_deg:.3g}°)"]
        headers = ["mode", "ω (rad/s)", "seen at (rad/s)", "peak (dB)", "phase (°)", "class", "margin",
                   "CL ω (rad/s)", "CL ζ"]
        rows = []
        for i in range(len(self.mode_frequency)):
            cls = str(self.mode_class[i])
            margin = (f"{self.mode_attenuation_db[i]:.3g} dB" if cls == "gain" else
                      f"{self.mode_phase_distance_deg[i]:.3g}°" if cls == "phase" else "—")
            rows.append([i + 1, float(self.mode_frequency[i]), float(self.mode_aliased_frequency[i]),
                         float(self.mode_peak_gain_db[i]), float(self.mode_phase_deg[i]), cls, margin,
                         float(self.mode_cl_frequency[i]), float(self.mode_cl_damping[i])])
        notes = ["  margin: attenuation below 0 dB (gain-stabilised) or phase distance to −180° (phase-stabilised)"]
        return Report(title, headers, rows, notes)


def loop_analysis(
    model: Any,
    controller: Any,
    *,
    damping: Any = DEFAULT_DAMPING,
    sample_time: float | None = None,
    delay: float = 0.0,
    sensor_lag: float | None = None,
    actuator_lag: float | None = None,
) -> LoopAnalysis:
    """Analyse the attitude loop of one axis closed by ``controller``.

    Parameters
    ----------
    model : ModalModel
        Single-axis modal model (``modal_model(sc, axis=...)``).
    controller : LinearController or python-control TransferFunction/StateSpace
        C in L = C·G (negative feedback). A continuous controller with
        ``sample_time`` is discretised by Tustin's map (notches prewarped);
        a discrete one runs at its own ``dt``.
    damping : float or (n_modes,) array_like, default 0.005
        Structural damping ratio ζ of the flexible modes, 0 < ζ < 1 (ζ = 0 is
        refused: undamped poles on the stability boundary leave the margins
        undefined).
    sample_time : float, s, optional
        Control period T: the loop is sampled, zero-order hold.
    delay : float, s, default 0
        Computation delay (whole or fractional periods; needs ``sample_time``).
    sensor_lag, actuator_lag : float, s, optional
        First-order lag time constants (unequal when both are given).

    Returns
    -------
    LoopAnalysis

    Raises
    ------
    ModelError
        Bad model, controller or option (an improper loop, ζ outside (0, 1), a
        notch above π/T, ...).
    SolverError
        When the closed-loop poles do not converge.
    """
    spec = LoopSpec.build(model, controller, damping=damping, sample_time=sample_time, delay=delay,
                          sensor_lag=sensor_lag, actuator_lag=actuator_lag)
    r = spec.analyse()
    gm = np.array(r["gain_margins"], float).reshape(-1, 2)
    pm = np.array(r["phase_margins"], float).reshape(-1, 2)
    gm_i = int(np.argmin(np.abs(gm[:, 0]))) if gm.size else None
    pm_i = int(np.argmin(np.abs(pm[:, 0]))) if pm.size else None
    wd = spec.omega * np.sqrt(1 - spec.damping**2)
    aliased = wd if spec.closing.sample_time is None else _alias(wd, spec.closing.sample_time)
    return LoopAnalysis(
        stable=bool(r["stable"]),
        closed_loop_poles=np.asarray(r["poles"][0]) + 1j * np.asarray(r["poles"][1]),
        gain_margins=gm, phase_margins=pm,
        gain_margin_db=float(gm[gm_i, 0]) if gm_i is not None else float("inf"),
        gain_margin_frequency=float(gm[gm_i, 1]) if gm_i is not None else float("nan"),
        phase_margin_deg=float(pm[pm_i, 0]) if pm_i is not None else float("inf"),
        phase_margin_frequency=float(pm[pm_i, 1]) if pm_i is not None else float("nan"),
        delay_margin=float(r["delay_margin"]),
        modulus_margin=float(r["modulus_margin"][0]), modulus_frequency=float(r["modulus_margin"][1]),
        disk_margin=float(r["disk_margin"][0]), disk_frequency=float(r["disk_margin"][1]),
        mode_frequency=wd, mode_aliased_frequency=aliased,
        mode_peak_frequency=np.asarray(r["mode_peak_frequency"]),
        mode_peak_gain_db=np.asarray(r["mode_peak_gain_db"]),
        mode_phase_deg=np.asarray(r["mode_phase_deg"]),
        mode_class=np.array([CLASSES[c] for c in r["mode_class"]], dtype=object),
        mode_cl_pole=np.asarray(r["mode_pole"][0]) + 1j * np.asarray(r["mode_pole"][1]),
        mode_cl_frequency=np.asarray(r["mode_cl_frequency"]),
        mode_cl_damping=np.asarray(r["mode_cl_damping"]),
        sample_time=spec.closing.sample_time, delay=spec.closing.delay, damping=spec.damping,
        name=str(getattr(model, "name", "")), axis=str(model.axis), spec=spec,
    )


def _alias(w: np.ndarray, t: float) -> np.ndarray:
    """Frequencies folded into [0, π/T]."""
    band = 2 * np.pi / t
    r = np.mod(w, band)
    return np.minimum(r, band - r)
