"""Type stubs of the native module flexcraft._core (Rust, pyo3). Private: use the
typed Python API of the flexcraft package."""

from typing import Any

import numpy as np
import numpy.typing as npt

__version__: str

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
