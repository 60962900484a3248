"""``solver="auto"`` takes the route its cost model predicts cheaper, and answers
exactly as that route chosen explicitly does."""

from __future__ import annotations

import numpy as np
import pytest

import flexcraft
from craft import hub, solar_panel
from flexcraft import Spacecraft, _core


def panels(count: int) -> Spacecraft:
    """A free hub with ``count`` distinct solar panels (five raw elastic coordinates each)."""
    items = []
    for i in range(count):
        a = 2 * np.pi * i / count
        c, s = float(np.cos(a)), float(np.sin(a))
        items.append(solar_panel(name=f"p{i}", root=[c, s, 0.0], axis=[c, s, 0.0], normal=[0.0, 0.0, 1.0],
                                 drive=10.0 * i, torsion=300.0 + 7.0 * i))
    return Spacecraft.from_dict({"spacecraft": {"translation": "free"}, "hub": hub(), "solar_panel": items})


def predicted(sc: Spacecraft, *, sweep: bool) -> str:
    dense, structured = _core.route_costs(sc.native(), sweep=sweep)
    return "structured" if structured < dense else "dense"


@pytest.mark.parametrize("count", [2, 8, 16])
def test_a_modal_solution_takes_the_predicted_route_and_equals_it(count):
    sc = panels(count)
    route = predicted(sc, sweep=False)
    auto = _core.structured_modal(sc.native(), 1e-9, "auto", False)
    assert auto["solver"] == route
    chosen = _core.structured_modal(sc.native(), 1e-9, route, False)
    np.testing.assert_array_equal(auto["omega"], chosen["omega"])
    np.testing.assert_array_equal(auto["participation"], chosen["participation"])


def test_the_model_predicts_dense_for_small_craft_and_structured_for_large_ones():
    # Both sides of the crossover, for one modal solution and a portrait point:
    # the dense route's n³ overtakes the structured route's n² in between.
    assert predicted(panels(2), sweep=False) == predicted(panels(2), sweep=True) == "dense"
    assert predicted(panels(32), sweep=False) == predicted(panels(32), sweep=True) == "structured"
    d_small, s_small = _core.route_costs(panels(8).native())
    d_large, s_large = _core.route_costs(panels(16).native())
    assert d_large / d_small > s_large / s_small > 1


@pytest.mark.parametrize("count", [2, 8])
@pytest.mark.parametrize("order", ["frequency", "tracked"])
def test_a_portrait_under_auto_equals_the_predicted_route_and_not_the_other(count, order):
    sc = panels(count)
    route = predicted(sc, sweep=True)
    sweep = {"hub.mass": np.linspace(700.0, 900.0, 12)}

    def run(solver):
        return flexcraft.portrait(sc, sweep, axis="z", order=order, progress=False, solver=solver, threads=1)

    auto, chosen = run("auto"), run(route)
    other = run("structured" if route == "dense" else "dense")
    np.testing.assert_array_equal(auto.omega, chosen.omega)
    np.testing.assert_array_equal(auto.k, chosen.k)
    # The two routes agree only to rounding, so equality above names the route.
    np.testing.assert_allclose(auto.omega, other.omega, rtol=1e-10)
    assert not np.array_equal(auto.omega, other.omega)
