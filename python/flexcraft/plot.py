"""Figures an engineer would put in a design review.

Every function is ``f(result, *, ax=None, **style) -> Axes``: it draws on the
given axes or on a new figure, never calls ``plt.show()``, and returns the axes.
matplotlib is imported only when a figure is drawn. Save with
``ax.figure.savefig(path)``.
"""

from ._plots.lfs import classification_chart, mode_ranking, reduction_response, rigid_vs_flexible
from ._plots.portrait import dynamic_portrait, portrait_lines, portrait_map
from ._plots.response import step_response

__all__ = [
    "classification_chart",
    "dynamic_portrait",
    "mode_ranking",
    "portrait_lines",
    "portrait_map",
    "reduction_response",
    "rigid_vs_flexible",
    "step_response",
]
