"""Type stubs of the native module flexcraft._core (Rust, pyo3). Private: use the
typed Python API of the flexcraft package."""

from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

if TYPE_CHECKING:  # the option objects the bindings read by attribute (they import this module)
    from ._loop_spec import Closing, LoopSpec
    from ._native import Chunks, Criterion, RefineTasks, Runs, Tolerances
    from ._sweep import SweepSpec

__version__: str
# "avx512", "avx2" or "portable": the structured route's kernels on this machine.
STRUCTURED_KERNELS: str
# Tolerances of the core's physical checks, which Python's validation shares.
INERTIA_RTOL: float
PERPENDICULAR_RTOL: float
# Largest number of finite elements of one beam.
BEAM_MAX_ELEMENTS: int

class Craft:
    """The core's checked description of one spacecraft (``Spacecraft.native()``)."""

    def __init__(
        self,
        translation: str,
        kinds: list[str],
        offsets: npt.NDArray[np.int64],
        params: npt.NDArray[np.float64],
    ) -> None: ...
    @property
    def translation(self) -> str: ...
    def with_translation(self, translation: str) -> Craft: ...

def layout() -> dict[str, list[tuple[str, list[int]]]]: ...
def lagrange_model(craft: Craft, condensed: bool = False) -> dict[str, Any]: ...
def modal(craft: Craft, cluster_tol: float = 1e-9) -> dict[str, Any]: ...
def structured_modal(
    craft: Craft, cluster_tol: float = 1e-9, solver: str = "auto", shapes: bool = True
) -> dict[str, Any]: ...
def route_costs(craft: Craft, sweep: bool = True) -> tuple[float, float]: ...
def transfer_polynomials(
    omega: npt.NDArray[np.float64], k: npt.NDArray[np.float64], rigid_gain: float
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
def structure_polynomials(
    craft: Craft, axis: int
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], float]: ...
def partial_fractions(
    c: npt.NDArray[np.float64], d: npt.NDArray[np.float64], tolerances: Tolerances
) -> dict[str, Any]: ...
def transfer_function_modes(
    num: npt.NDArray[np.float64], den: npt.NDArray[np.float64], odd_tol: float, tolerances: Tolerances
) -> dict[str, Any]: ...
def portrait(
    craft: Craft,
    sweep: SweepSpec,
    criterion: Criterion,
    allocate: Callable[[int], Mapping[str, npt.NDArray[Any]]],
    chunks: Chunks,
) -> tuple[list[int], int]: ...
def portrait_stages(craft: Craft, sweep: SweepSpec, criterion: Criterion, points: int) -> dict[str, float]: ...
def refine(
    craft: Craft, sweep: SweepSpec, criterion: Criterion, tasks: RefineTasks, *, threads: int | None = None
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], int]: ...

class Plant:
    """The core's plant (see ``flexcraft.phase.Plant.native``)."""

    def __init__(
        self,
        rigid: npt.NDArray[np.float64],
        omega: npt.NDArray[np.float64],
        zeta: npt.NDArray[np.float64],
        input: npt.NDArray[np.float64],
        output: npt.NDArray[np.float64],
    ) -> None: ...
    @property
    def axes(self) -> int: ...
    @property
    def n_modes(self) -> int: ...

class Carry:
    """Where a closed-loop run stopped, to continue it from."""

    @property
    def t(self) -> float: ...

class RunOptions:
    def __init__(
        self, *, max_segments: int = ..., rel_tol: float = 1e-12, max_switches: int = 1000000, max_iter: int = 1000000
    ) -> None: ...

def phase_propagate(
    plant: Plant,
    x0: npt.NDArray[np.float64],
    torques: npt.NDArray[np.float64],
    dt: npt.NDArray[np.float64],
) -> dict[str, Any]: ...
def phase_sample(
    plant: Plant,
    x0: npt.NDArray[np.float64],
    bounds: npt.NDArray[np.float64],
    torques: npt.NDArray[np.float64],
    t_eval: npt.NDArray[np.float64],
) -> npt.NDArray[np.float64]: ...
def phase_outputs(
    plant: Plant,
    states: npt.NDArray[np.float64],
    segments: tuple[
        npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]
    ] | None = None,
) -> dict[str, npt.NDArray[np.float64]]: ...
def control_run(
    plant: Plant,
    law: Any,  # flexcraft.control.Relay, PWPF or PD
    start: npt.NDArray[np.float64] | Carry,
    t_end: float,
    t_eval: npt.NDArray[np.float64] | None = None,
    options: RunOptions | None = None,
) -> dict[str, Any]: ...
def control_sweep(
    craft: Craft,
    sweep: SweepSpec,
    axis: int,
    damping: float,
    law_sets: list[Any],  # flexcraft.control.Relay or PWPF
    runs: Runs,
) -> dict[str, Any]: ...
def loop_analyse(spec: LoopSpec) -> dict[str, Any]: ...
def loop_response(spec: LoopSpec, frequencies: list[float]) -> tuple[list[float], list[float]]: ...
def loop_portrait(
    craft: Craft,
    sweep: SweepSpec,
    axis: int,
    damping: list[float],
    closing: Closing,
    chunks: Chunks,
) -> dict[str, npt.NDArray[Any]]: ...
