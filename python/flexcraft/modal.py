"""The modal physical model (the paper's eq. 13): frequencies ω_i and
excitability coefficients k_i of the unconstrained spacecraft.

Per axis α the hub attitude answers the control acceleration f = Γ_α/J_α as

    α(s)/f(s) = g/s² + Σ_i k_i/(s² + ω_i²),

with g = 1 + Σ (mechanism k), which is 1 unless some hinge or link has zero
stiffness. ``modal_model(sc, axis=None)`` gives the coupled three-axis model,
θ(s) = [J_r⁻¹/s² + Σ_i L_i L_iᵀ/(s² + ω_i²)] Γ(s).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from . import _core, _inputs, _plausibility
from ._modal_model import K_NOISE, ModalModel, StepResponse
from .errors import ModelError
from .transfer import structure_modal_model

__all__ = ["K_NOISE", "ModalModel", "StepResponse", "modal_model"]

def _check_frequencies(sc: Any, omega: np.ndarray) -> None:
    """The first modal model of a craft a user built warns on implausible frequencies."""
    if sc.__dict__.pop("_check_frequencies", False):
        concern = _plausibility.frequency_concern(omega)
        _plausibility.warn([concern] if concern else [], sc.name)


def modal_model(
    sc: Any,
    axis: str | None = "x",
    *,
    translation: str | None = None,
    cluster_tol: float = 1e-9,
    method: str = "eigen",
    solver: str = "auto",
) -> ModalModel:
    """Unconstrained modes and excitability coefficients of a spacecraft.

    Parameters
    ----------
    sc : Spacecraft or path
        The spacecraft, or the path of its TOML file.
    axis : {"x", "y", "z"} or None, default "x"
        Control axis of the single-axis model (eq. 13), or ``None`` for the
        coupled three-axis model.
    translation : {"free", "locked"}, optional
        Override the file's setting: ``"free"`` keeps the hub translation (a
        free-floating craft, J about the system CoM), ``"locked"`` pins the hub
        at its CoM (the paper's eq. 2).
    cluster_tol : float, default 1e-9
        Relative gap of ω² below which modes count as one equal-frequency cluster.
    method : {"eigen", "partial_fraction"}, default "eigen"
        ``"eigen"``: the generalized eigenproblem (reliable for any number of
        modes). ``"partial_fraction"``: the paper's eq. 8–12 without
        eigenvectors, C(s) and D(s) from M and K, k_i as residues (single
        axis only; see :mod:`flexcraft.transfer` for where it is reliable);
        returns a :class:`~flexcraft.transfer.PartialFractionModel`.
    solver : {"auto", "dense", "structured"}, default "auto"
        Eigen-solver of the ``"eigen"`` method, same results to 1e-10:
        ``"dense"`` (Cholesky of the hub-free mass, O(n³)), ``"structured"``
        (constrained modes and the secular equation, O(n²); see
        ``docs/structured_solver.md``), ``"auto"`` the one a cost model
        measured on both predicts faster for this craft (``_core.route_costs``,
        ``benches/bench_crossover.py``: structured from about 60 raw elastic
        coordinates on craft of small panels), and structured when the dense route
        cannot resolve a stiffness spread (ω² over more than 1e36, a
        :class:`~flexcraft.errors.ConditioningError` on ``"dense"``;
        ``docs/robustness.md``).

    Returns
    -------
    ModalModel

    Raises
    ------
    ModelError
        Invalid spacecraft or arguments (the message names the field).
    SolverError
        A mass matrix that is not positive definite, or no convergence.

    Warns
    -----
    PlausibilityWarning
        The first model of a spacecraft whose first flexure frequency is far
        outside what structures have (below 1e-3 Hz or above 1e4 Hz), with the
        likely unit slip.

    Examples
    --------
    >>> import flexcraft
    >>> m = flexcraft.modal_model(flexcraft.examples.load("geo_comsat"), axis="z")
    >>> bool(m.omega[0] > 0) and m.k.shape == m.omega.shape
    True
    """
    sc = _inputs.spacecraft(sc)
    ax = _inputs.axis_index(axis)
    craft = sc.native(translation)
    cluster_tol = _inputs.fraction(cluster_tol, "cluster_tol", below_one=True)
    solver = _inputs.solver(solver)
    if method == "partial_fraction":
        if ax is None:
            raise ModelError("method", "the partial-fraction route is per axis: give axis='x', 'y' or 'z'")
        return structure_modal_model(sc, ax, craft.translation, cluster_tol)
    if method != "eigen":
        raise ModelError("method", f"must be 'eigen' or 'partial_fraction', got {method!r}")
    if solver == "dense":
        raw = _core.modal(craft, cluster_tol)
    else:
        raw = _core.structured_modal(craft, cluster_tol, solver, False)
    clusters = tuple((int(a), int(b)) for a, b in raw["clusters"])
    _check_frequencies(sc, raw["omega"])
    if ax is None:
        return ModalModel(
            axis=None,
            omega=raw["omega"],
            k=(raw["participation"][:3].T ** 2) * raw["axis_inertia"],
            inertia=raw["inertia"],
            participation=raw["participation"][:3].T.copy(),
            mechanism_k=raw["axis_mechanism_k"].T.copy(),
            mechanism_participation=raw["mechanisms"][:3].T.copy(),
            clusters=clusters,
            translation=craft.translation,
            name=sc.name,
        )
    return ModalModel(
        axis=_inputs.AXES[ax],
        omega=raw["omega"],
        k=raw["axis_k"][ax].copy(),
        inertia=float(raw["axis_inertia"][ax]),
        participation=raw["axis_participation"][ax].copy(),
        mechanism_k=raw["axis_mechanism_k"][ax].copy(),
        mechanism_participation=np.sqrt(raw["axis_mechanism_k"][ax] / raw["axis_inertia"][ax]),
        clusters=clusters,
        translation=craft.translation,
        name=sc.name,
    )
