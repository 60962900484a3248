"""flexcraft: from the structure of a branched flexible spacecraft to the modal
physical model, the LFS definition and the dynamic portrait.

SI units throughout (kg, m, s, rad, N·m); angles in degrees only in keys ending
in ``_deg``.
"""

from . import examples
from .errors import FlexcraftError, ModelError, SolverError
from .lagrange import LagrangeModel, lagrange_model
from .modal import ModalModel, StepResponse, modal_model
from .spacecraft import Spacecraft, load, loads

__version__ = "0.1.0"

__all__ = [
    "FlexcraftError",
    "LagrangeModel",
    "ModalModel",
    "ModelError",
    "SolverError",
    "Spacecraft",
    "StepResponse",
    "examples",
    "lagrange_model",
    "load",
    "loads",
    "modal_model",
]
