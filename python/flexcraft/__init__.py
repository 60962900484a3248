"""flexcraft: from the structure of a branched flexible spacecraft to the modal
physical model, the LFS definition and the dynamic portrait.

SI units throughout (kg, m, s, rad, N·m); angles in degrees only in keys ending
in ``_deg``.
"""

from . import examples
from .errors import (
    ClosedLoopWarning,
    ConditioningError,
    FlexcraftError,
    FlexcraftWarning,
    ModelError,
    ModelWarning,
    PlausibilityWarning,
    SolverError,
)
from .lagrange import LagrangeModel, lagrange_model
from .loop import LoopAnalysis, loop_analysis
from .margin_portrait import MarginMinimum, MarginPortrait, load_margin_portrait, margin_portrait
from .lfs import Classification, SpacecraftClassification, classify, classify_spacecraft
from .modal import ModalModel, StepResponse, modal_model
from ._modal_table import read_modes
from .craig_bampton import read_craig_bampton
from .effective_mass import EffectiveMass, effective_mass
from .meffmass import read_meffmass
from .fit import PanelFit, fit_solar_panel
from ._portrait_refine import Approach
from .portrait import Minimum, Portrait, load_portrait, portrait
from .reduction import Reduction, reduce
from . import control, phase
from .phase import DoublePhasePlane, double_phase_plane
from .simulate import Simulation, simulate
from .closed_loop import ClosedLoopSweep, sweep_closed_loop
from .slew import SlewFlight, SlewPlan, plan_slew
from .spacecraft import Spacecraft, load, loads
from .transfer import PartialFractionModel, TransferFunction, modal_from_transfer_function, transfer_function

__version__ = "0.1.0"

__all__ = [
    "Classification",
    "ClosedLoopSweep",
    "ClosedLoopWarning",
    "DoublePhasePlane",
    "EffectiveMass",
    "ConditioningError",
    "FlexcraftError",
    "FlexcraftWarning",
    "LagrangeModel",
    "LoopAnalysis",
    "MarginMinimum",
    "MarginPortrait",
    "ModalModel",
    "Minimum",
    "Approach",
    "PanelFit",
    "PartialFractionModel",
    "PlausibilityWarning",
    "ModelError",
    "ModelWarning",
    "Reduction",
    "Portrait",
    "Simulation",
    "SlewFlight",
    "SlewPlan",
    "SolverError",
    "Spacecraft",
    "SpacecraftClassification",
    "StepResponse",
    "TransferFunction",
    "classify",
    "classify_spacecraft",
    "control",
    "double_phase_plane",
    "effective_mass",
    "examples",
    "fit_solar_panel",
    "lagrange_model",
    "load",
    "load_margin_portrait",
    "load_portrait",
    "loads",
    "loop_analysis",
    "margin_portrait",
    "modal_from_transfer_function",
    "modal_model",
    "phase",
    "portrait",
    "read_craig_bampton",
    "read_meffmass",
    "read_modes",
    "reduce",
    "simulate",
    "sweep_closed_loop",
    "plan_slew",
    "transfer_function",
]
