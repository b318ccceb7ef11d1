"""Issue 21, defect 11: the speed-scheduled critical-speed search. A design that fails at one speed is
not a loss of stability: the search records it and goes on (the grid with its next speed, the
bisection with a neighbouring one), and reports it apart from the critical speed. And the failure
seen, the LQG design at 422.4 km/h, was the SI-scaled Riccati solve, which now designs."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from railcar.controllers import CONTROLLERS, SkyhookDesigner
from railcar.errors import DesignError
from railcar.evaluation import DEFAULT_HARDWARE
from railcar.studies import robustness
from railcar.studies.designs import design_controller, evaluation_plant
from railcar.studies.robustness import CRITICAL_GRID_STEP_M_S, CRITICAL_SEARCH_M_S, closed_loop_critical_speed
from railcar.units import kmh_to_m_s, m_s_to_kmh

#: The bisection's tolerance, m/s (its default): two searches that bracket one sign change to it agree
#: to it.
BISECTION_TOLERANCE_M_S = 0.05
#: Speeds are compared after a km/h round trip (m/s -> km/h -> m/s): a few ulps.
SPEED_RTOL = 1e-12


def search_grid() -> np.ndarray:
    """The grid of the search, as its docstring states it: a step of at most 20 km/h from 50 km/h to
    the fastest plausible speed (150 m/s)."""
    low, high = CRITICAL_SEARCH_M_S
    assert m_s_to_kmh(low) == pytest.approx(50.0) and high == pytest.approx(150.0)
    return np.linspace(low, high, int(np.ceil((high - low) / CRITICAL_GRID_STEP_M_S)) + 1)


def closed_loop_matrix(controller, plant) -> np.ndarray:
    """``u = K(s) y`` closed around ``plant``, assembled here from the two realisations (no feedthrough
    in ``plant``'s measurement)."""
    real = controller.realization
    return np.block([[plant.A + plant.B @ real.D @ plant.C, plant.B @ real.C], [real.B @ plant.C, real.A]])


# --------------------------------------------------------------------------- the bisection alone
def test_the_bisection_steps_past_a_speed_it_cannot_design():
    """A sign change at 100.3 m/s, the design failing at the first midpoint: the bisection tries a
    neighbouring speed and still brackets 100.3 to its tolerance."""
    crossing, tried = 100.3, []

    def abscissa(speed):
        tried.append(speed)
        return None if speed == 100.0 else speed - crossing

    found, (low, high) = robustness._bisect(abscissa, 95.0, 105.0)
    assert tried[0] == 100.0 and tried[1] != 100.0
    assert low <= crossing <= high and high - low <= BISECTION_TOLERANCE_M_S
    assert abs(found - crossing) <= BISECTION_TOLERANCE_M_S / 2
    # nothing in the bracket designs: the bracket it was given, not a made-up crossing
    assert robustness._bisect(lambda speed: None, 95.0, 105.0) == (100.0, (95.0, 105.0))


# --------------------------------------------------------------------------- the search, analytic loop
@pytest.fixture
def analytic_loop(monkeypatch):
    """A scheduled search on an analytic loop: largest real part ``speed - crossing`` (unstable above
    the crossing), and a design that fails at the speeds in ``failing`` (m/s)."""
    state = {"crossing": kmh_to_m_s(333.3), "failing": []}

    def design(name, vehicle, speed, hardware, design_track=None):
        if any(np.isclose(speed, bad, rtol=SPEED_RTOL) for bad in state["failing"]):
            raise DesignError(f"stub: no design at {speed} m/s")
        return "designed"

    monkeypatch.setattr(robustness, "design_controller", design)
    monkeypatch.setattr(robustness, "_abscissa", lambda controller, name, vehicle, speed, hardware:
                        speed - state["crossing"])
    return state


def test_a_design_failure_at_one_grid_speed_does_not_end_the_search(analytic_loop):
    grid = search_grid()
    analytic_loop["failing"] = [grid[5]]  # 148 km/h, far below the crossing
    found = closed_loop_critical_speed("lqg@wheelset", None, DEFAULT_HARDWARE, scheduled=True)
    assert found["critical_speed_km_h"] == pytest.approx(333.3, abs=m_s_to_kmh(BISECTION_TOLERANCE_M_S))
    low, high = found["critical_bracket_km_h"]
    assert low <= 333.3 <= high
    assert [entry["speed_km_h"] for entry in found["design_failures"]] == pytest.approx([m_s_to_kmh(grid[5])])
    assert "stub: no design" in found["design_failures"][0]["error"]
    assert "design_fails_at_km_h" not in found


def test_the_search_reports_where_nothing_could_be_judged(analytic_loop):
    grid = search_grid()
    analytic_loop["failing"] = list(grid[:3])  # the three lowest speeds, then the loop is stable to the top
    analytic_loop["crossing"] = 1e3
    found = closed_loop_critical_speed("lqg@wheelset", None, DEFAULT_HARDWARE, scheduled=True)
    assert found["critical_speed_km_h"] is None and found["stable_up_to_km_h"] == pytest.approx(540.0)
    assert len(found["design_failures"]) == 3
    analytic_loop["failing"] = list(grid)
    nothing = closed_loop_critical_speed("lqg@wheelset", None, DEFAULT_HARDWARE, scheduled=True)
    assert nothing["critical_speed_km_h"] is None and nothing["design_fails_at_km_h"] == pytest.approx(50.0)
    assert len(nothing["design_failures"]) == len(grid)


# --------------------------------------------------------------------------- a real loop, a stub designer
def skyhook_failing_at(failing_speed_m_s: float) -> type:
    """The skyhook designer, failing at exactly one speed (m/s) as a design may."""

    @dataclasses.dataclass
    class SkyhookFailingAt(SkyhookDesigner):
        def design(self, plant):
            if np.isclose(plant.speed_m_s, failing_speed_m_s, rtol=SPEED_RTOL):
                raise DesignError(f"stub: the skyhook design fails at {plant.speed_m_s} m/s")
            return super().design(plant)

    return SkyhookFailingAt


def _search_with_failure(monkeypatch, vehicle, failing_speed_m_s):
    stub = dataclasses.replace(CONTROLLERS["skyhook"], designer_class=skyhook_failing_at(failing_speed_m_s))
    monkeypatch.setitem(CONTROLLERS, "skyhook", stub)
    return closed_loop_critical_speed("skyhook@wheelset", vehicle, DEFAULT_HARDWARE, scheduled=True)


@pytest.mark.parametrize("where", ["grid", "bisection"])
def test_a_registered_design_failing_at_one_speed_is_reported_apart_from_the_critical_speed(
        monkeypatch, default_vehicle, where):
    """The skyhook designer of the registry replaced by one that fails at exactly one speed: a grid
    speed below the crossing, or the bisection's first midpoint. The search finds the critical speed
    it finds without the failure (to the bisection's tolerance), records the failure, and the loop
    closed here is stable 1 km/h below the speed found and unstable 1 km/h above."""
    reference = closed_loop_critical_speed("skyhook@wheelset", default_vehicle, DEFAULT_HARDWARE, scheduled=True)
    assert reference.get("design_failures", []) == [] and reference["critical_speed_km_h"] is not None
    crossing = kmh_to_m_s(reference["critical_speed_km_h"])
    grid = search_grid()
    above = int(np.searchsorted(grid, crossing))
    failing = grid[above - 3] if where == "grid" else 0.5 * (grid[above - 1] + grid[above])
    found = _search_with_failure(monkeypatch, default_vehicle, failing)
    assert found["critical_speed_km_h"] is not None, found
    assert [entry["speed_km_h"] for entry in found["design_failures"]] == pytest.approx([m_s_to_kmh(failing)])
    assert kmh_to_m_s(found["critical_speed_km_h"]) == pytest.approx(crossing, abs=BISECTION_TOLERANCE_M_S)
    for offset, stable in ((-1.0, True), (1.0, False)):
        speed = kmh_to_m_s(found["critical_speed_km_h"] + offset)
        controller = design_controller("skyhook@wheelset", default_vehicle, speed, DEFAULT_HARDWARE)
        plant = evaluation_plant("skyhook@wheelset", default_vehicle, speed, DEFAULT_HARDWARE)
        assert bool(np.max(np.linalg.eigvals(closed_loop_matrix(controller, plant)).real) < 0) is stable


# --------------------------------------------------------------------------- the real LQG at 422.4 km/h
@pytest.mark.parametrize("case", ["lqg@wheelset", "lqg@bogie"])
def test_the_scheduled_lqg_designs_at_422_4_km_h_and_its_loop_is_stable(default_vehicle, case):
    """The grid speed the search stopped at (the 20th: 422.4 km/h), and the speeds either side at
    which it designed: the LQG designs at each, and each loop, closed here, is stable."""
    grid = search_grid()
    assert m_s_to_kmh(grid[19]) == pytest.approx(422.4)
    for speed in (grid[19], kmh_to_m_s(420.0), kmh_to_m_s(422.0), kmh_to_m_s(425.0), kmh_to_m_s(430.0)):
        controller = design_controller(case, default_vehicle, float(speed), DEFAULT_HARDWARE)
        plant = evaluation_plant(case, default_vehicle, float(speed), DEFAULT_HARDWARE)
        assert np.max(np.linalg.eigvals(closed_loop_matrix(controller, plant)).real) < 0


@pytest.mark.slow
def test_the_scheduled_lqg_search_runs_to_the_top_without_a_design_failure(default_vehicle):
    """The whole scheduled LQG search (it stopped at 422.4 km/h): no design fails, and the loop it
    reports stable is stable, closed here, at the top of the search."""
    found = closed_loop_critical_speed("lqg@wheelset", default_vehicle, DEFAULT_HARDWARE, scheduled=True)
    assert "design_fails_at_km_h" not in found, found
    assert found["design_failures"] == []
    top = float(search_grid()[-1])
    if found["critical_speed_km_h"] is None:
        assert found["stable_up_to_km_h"] == pytest.approx(m_s_to_kmh(top))
        controller = design_controller("lqg@wheelset", default_vehicle, top, DEFAULT_HARDWARE)
        plant = evaluation_plant("lqg@wheelset", default_vehicle, top, DEFAULT_HARDWARE)
        assert np.max(np.linalg.eigvals(closed_loop_matrix(controller, plant)).real) < 0
