"""The flexcraft error hierarchy.

Every error flexcraft raises on purpose derives from :class:`FlexcraftError`, and
each subclass also derives from the builtin an engineer would catch anyway, so
``except ValueError`` keeps working around code that validates its inputs:

- :class:`ModelError` (a :class:`ValueError`): an invalid spacecraft description
  or parameter, with the exact path of the offending value.
- :class:`SolverError` (a :class:`numpy.linalg.LinAlgError`): a numerical
  failure, such as a mass matrix that is not positive definite or an eigensolver
  that does not converge.
- :class:`ModelWarning` (a :class:`FlexcraftWarning`): a valid but doubtful
  model, such as finite-element output whose units make no physical sense.

Input that is legal but unlike any spacecraft (a file written in millimetres)
is accepted with a :class:`PlausibilityWarning` (a :class:`ModelWarning`)
naming the likely unit slip.

Missing files are not wrapped: :class:`FileNotFoundError` stays what it is.
"""

from __future__ import annotations

import numpy as np

__all__ = ["ClosedLoopWarning", "ConditioningError", "FlexcraftError", "FlexcraftWarning", "ModelError",
           "ModelWarning", "PlausibilityWarning", "SolverError"]


class FlexcraftError(Exception):
    """Base class of every error flexcraft raises on purpose.

    Attributes
    ----------
    grid_index : int or None
        For the error of one point of a sweep (a portrait, a margin or
        closed-loop sweep): the point's flat row-major index in the grid (its
        position in a list of points). None otherwise.
    point : dict of str to float or None
        That point's parameter values, swept path → value.

    Examples
    --------
    >>> import flexcraft
    >>> sc = flexcraft.examples.load("geo_comsat")
    >>> try:
    ...     flexcraft.portrait(sc, {"hub.mass": [900.0, -1.0]}, progress=False)
    ... except flexcraft.ModelError as err:
    ...     print(err.grid_index, err.point, err.path)
    1 {'hub.mass': -1.0} hub.mass
    """

    grid_index: int | None = None
    point: dict[str, float] | None = None

    def _at_point(self, grid_index: int, point: dict[str, float]) -> None:
        # Called by the native module; instance attributes pickle with the error.
        self.grid_index = int(grid_index)
        self.point = dict(point)

    def _where(self) -> str:
        if self.grid_index is None:
            return ""
        values = ", ".join(f"{name} = {value!r}" for name, value in (self.point or {}).items())
        return f" at grid point {self.grid_index} ({values})"

    def __str__(self) -> str:
        return super().__str__() + self._where()


class FlexcraftWarning(UserWarning):
    """Base class of every warning flexcraft issues: something legal but worth
    a look (a likely unit slip, a resumed run), never a wrong answer.

    Filter them as a family, e.g. ``warnings.simplefilter("error", FlexcraftWarning)``.
    """


class ClosedLoopWarning(FlexcraftWarning):
    """A closed-loop run that diverges or limit-cycles outside its band without
    capturing, or fires thruster pulses below the minimum impulse bit
    (:func:`flexcraft.simulate`'s ``min_impulse_bit``).

    Examples
    --------
    >>> issubclass(ClosedLoopWarning, UserWarning)
    True
    """


class ModelError(FlexcraftError, ValueError):
    """An invalid spacecraft description or model parameter.

    Parameters
    ----------
    path : str or None
        Where the offending value sits, in the file's own terms, e.g.
        ``"solar_panel[1].masses[2]"``, ``"hub.inertia"`` or a file name for a
        TOML syntax error. ``None`` when the error concerns no single value.
    reason : str
        What is wrong and what is expected, e.g. ``"must be > 0, got -3"``.

    Attributes
    ----------
    path : str or None
        As given.
    reason : str
        As given.

    Examples
    --------
    >>> err = ModelError("solar_panel[1].masses[2]", "must be > 0, got -3")
    >>> str(err)
    'solar_panel[1].masses[2]: must be > 0, got -3'
    >>> str(ModelError(None, "no elements"))
    'no elements'
    >>> isinstance(err, ValueError)
    True
    """

    def __init__(self, path: str | None, reason: str) -> None:
        # Both go to Exception.args so that the error pickles and copies intact.
        super().__init__(path, reason)
        self.path = path
        self.reason = reason

    def __str__(self) -> str:
        text = self.reason if self.path is None else f"{self.path}: {self.reason}"
        return text + self._where()


class ModelWarning(FlexcraftWarning):
    """A model that is valid but doubtful: units that make no physical sense,
    near-repeated modes. The message names the source and what to check.

    Examples
    --------
    >>> issubclass(ModelWarning, FlexcraftWarning)
    True
    """


class SolverError(FlexcraftError, np.linalg.LinAlgError):
    """A numerical failure: a matrix that is not positive definite, no convergence.

    Parameters
    ----------
    message : str
        What failed, where, and how to fix it, e.g. ``"the condensed mass matrix
        is not positive definite (leading minor of order 3)"``.

    Examples
    --------
    >>> import numpy as np
    >>> isinstance(SolverError("no convergence after 30 iterations"),
    ...            np.linalg.LinAlgError)
    True
    """


class ConditioningError(SolverError):
    """The data do not determine the answer to a useful accuracy.

    Raised, for example, when the coefficients of a transfer function cannot fix
    its modes (too many or too closely spaced frequencies for the precision of
    the coefficients): the call says so instead of returning garbage.

    Examples
    --------
    >>> issubclass(ConditioningError, SolverError)
    True
    """


class PlausibilityWarning(ModelWarning):
    """A valid spacecraft whose values are far from any real one, likely a unit slip.

    Issued when a spacecraft is built (its overall size, mass, and each rigid
    body's inertia against m·size²) and by its first modal model (the first
    flexure frequency); the message names the value and the likely slip (mm
    instead of m, kg·mm² instead of kg·m², ...). The input is still accepted:
    silence the warning with ``warnings.simplefilter("ignore",
    PlausibilityWarning)`` for a craft that really is unusual.

    Examples
    --------
    >>> issubclass(PlausibilityWarning, FlexcraftWarning) and issubclass(PlausibilityWarning, UserWarning)
    True
    """
