"""Type stubs of the native module flexcraft._core (Rust, pyo3). Private: use the
typed Python API of the flexcraft package."""

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
import numpy.typing as npt

__version__: str
# Raw elastic coordinates from which solver="auto" takes the structured route.
STRUCTURED_FROM: int
# "avx512", "avx2" or "portable": the structured route's kernels on this machine.
STRUCTURED_KERNELS: str
# Tolerances of the core's physical checks, which Python's validation shares.
INERTIA_RTOL: float
PERPENDICULAR_RTOL: float
# Largest number of finite elements of one beam.
BEAM_MAX_ELEMENTS: int

def layout() -> dict[str, list[tuple[str, list[int]]]]: ...
def lagrange_model(
    translation: str,
    kinds: list[str],
    offsets: npt.NDArray[np.int64],
    params: npt.NDArray[np.float64],
    condensed: bool = False,
) -> dict[str, Any]: ...
def modal(
    translation: str,
    kinds: list[str],
    offsets: npt.NDArray[np.int64],
    params: npt.NDArray[np.float64],
    cluster_tol: float = 1e-9,
) -> dict[str, Any]: ...
def structured_modal(
    translation: str,
    kinds: list[str],
    offsets: npt.NDArray[np.int64],
    params: npt.NDArray[np.float64],
    cluster_tol: float = 1e-9,
    solver: str = "auto",
    shapes: bool = True,
) -> dict[str, Any]: ...
def transfer_polynomials(
    omega: npt.NDArray[np.float64], k: npt.NDArray[np.float64], rigid_gain: float
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
def structure_polynomials(
    translation: str,
    kinds: list[str],
    offsets: npt.NDArray[np.int64],
    params: npt.NDArray[np.float64],
    axis: int,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], float]: ...
def partial_fractions(
    c: npt.NDArray[np.float64],
    d: npt.NDArray[np.float64],
    *,
    cluster_tol: float,
    precision: float,
    rtol: float,
    k_tol: float,
) -> dict[str, Any]: ...
def transfer_function_modes(
    num: npt.NDArray[np.float64],
    den: npt.NDArray[np.float64],
    *,
    odd_tol: float,
    cluster_tol: float,
    precision: float,
    rtol: float,
    k_tol: float,
) -> dict[str, Any]: ...
def portrait(
    translation: str,
    kinds: list[str],
    offsets: npt.NDArray[np.int64],
    params: npt.NDArray[np.float64],
    targets: list[list[int]],
    scales: list[list[float]],
    names: list[str],
    columns: list[list[float]],
    points: bool,
    axes: list[int],
    allocate: Callable[[int], Mapping[str, npt.NDArray[Any]]],
    done: Callable[[int, int], Any],
    *,
    f: float = 1.0,
    reference_time: float = 1.0,
    track: int | None = None,
    mac_min: float = 0.8,
    cluster_tol: float = 1e-9,
    chunk: int = 2048,
    threads: int | None = None,
    solver: str = "auto",
    start: int = 0,
) -> tuple[list[int], int]: ...
def refine(
    translation: str,
    kinds: list[str],
    offsets: npt.NDArray[np.int64],
    params: npt.NDArray[np.float64],
    targets: list[list[int]],
    scales: list[list[float]],
    names: list[str],
    what: str,
    points: npt.NDArray[np.float64],
    quantity_name: str,
    ranks: npt.NDArray[np.int64],
    tol: npt.NDArray[np.float64],
    *,
    ends: npt.NDArray[np.float64] | None = None,
    axis: int = 0,
    follow: str = "frequency",
    f: float = 1.0,
    reference_time: float = 1.0,
    mac_min: float = 0.8,
    cluster_tol: float = 1e-9,
    threads: int | None = None,
    solver: str = "auto",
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
    translation: str,
    kinds: list[str],
    offsets: npt.NDArray[np.int64],
    params: npt.NDArray[np.float64],
    targets: list[list[int]],
    scales: list[list[float]],
    names: list[str],
    columns: list[list[float]],
    points: bool,
    axis: int,
    law_sets: list[Any],  # flexcraft.control.Relay or PWPF
    x0: tuple[float, float],
    t_end: float,
    bands: list[float],
    *,
    damping: float = 0.0,
    samples: int = 2001,
    rel_tol: float = 1e-12,
    max_switches: int = 1000000,
    cluster_tol: float = 1e-9,
    threads: int | None = None,
) -> dict[str, Any]: ...

_Roots = tuple[list[float], list[float]]

def loop_analyse(
    inertia: float,
    rigid_gain: float,
    omega: list[float],
    k: list[float],
    damping: list[float],
    gain: float,
    zeros: _Roots,
    poles: _Roots,
    *,
    sample_time: float | None = None,
    delay: float = 0.0,
    actuator_lag: float = 0.0,
    sensor_lag: float = 0.0,
) -> dict[str, Any]: ...
def loop_response(
    inertia: float,
    rigid_gain: float,
    omega: list[float],
    k: list[float],
    damping: list[float],
    gain: float,
    zeros: _Roots,
    poles: _Roots,
    frequencies: list[float],
    *,
    sample_time: float | None = None,
    delay: float = 0.0,
    actuator_lag: float = 0.0,
    sensor_lag: float = 0.0,
) -> tuple[list[float], list[float]]: ...
def loop_portrait(
    translation: str,
    kinds: list[str],
    offsets: npt.NDArray[np.int64],
    params: npt.NDArray[np.float64],
    targets: list[list[int]],
    scales: list[list[float]],
    names: list[str],
    columns: list[list[float]],
    points: bool,
    axis: int,
    damping: list[float],
    gain: float,
    zeros: _Roots,
    poles: _Roots,
    done: Callable[[int, int], Any],
    *,
    sample_time: float | None = None,
    delay: float = 0.0,
    actuator_lag: float = 0.0,
    sensor_lag: float = 0.0,
    chunk: int = 4096,
    threads: int | None = None,
    cluster_tol: float = 1e-9,
) -> dict[str, npt.NDArray[Any]]: ...
