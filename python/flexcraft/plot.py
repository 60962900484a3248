"""Figures an engineer would put in a design review.

Every function is ``f(result, *, ax=None, **style) -> Axes``: it draws on the
given axes or on a new figure, never calls ``plt.show()``, and returns the axes
(:func:`closed_loop_history` takes and returns its three panels).
matplotlib is imported only when a figure is drawn. Save with
``ax.figure.savefig(path)``.
"""

from ._plots.phase import double_phase_plane, lfs_phase, time_history, washout_plane
from ._plots.loop import loop_bode, margin_map, mode_damping, nichols, nyquist
from ._plots.lfs import classification_chart, mode_ranking, reduction_response, rigid_vs_flexible
from ._plots.portrait import dynamic_portrait, portrait_lines, portrait_map
from ._plots.response import closed_loop_history, step_response
from ._plots.slew import slew_plane

__all__ = [
    "classification_chart",
    "closed_loop_history",
    "double_phase_plane",
    "dynamic_portrait",
    "lfs_phase",
    "loop_bode",
    "margin_map",
    "mode_damping",
    "mode_ranking",
    "nichols",
    "nyquist",
    "portrait_lines",
    "portrait_map",
    "reduction_response",
    "rigid_vs_flexible",
    "slew_plane",
    "step_response",
    "time_history",
    "washout_plane",
]
