"""Properties of the whole pipeline on random and degenerate worlds (drake_mapp.testing.worlds).

For every world: a returned plan flies obstacle-free, in-bounds, C2 paths (checked by
``drake_mapp.trajectory.metrics`` against the obstacle polygons, not the regions) from and to the right
regions and replays with the battery never below zero; a world built unsolvable is refused with a reason
naming the culprit; a solvable world is never called infeasible.

Size: ``DRAKE_MAPP_PROPERTY_WORLDS`` random worlds (default 5, about a second each). For a long run:
``DRAKE_MAPP_PROPERTY_WORLDS=100 pytest tests/test_properties.py``.
"""

from __future__ import annotations

import os

import pytest

from drake_mapp.activity.portfolio.options import PortfolioOptions
from drake_mapp.exceptions import GeometryError, InfeasibleMission
from drake_mapp.mission import MissionOptions, plan_mission
from drake_mapp.scenario.examples import get_example
from drake_mapp.testing.fuzz import check_mission, fuzz_missions
from drake_mapp.testing.worlds import DEGENERATE_WORLDS, WorldOptions, degenerate_world, random_world

WORLDS = int(os.environ.get("DRAKE_MAPP_PROPERTY_WORLDS", "5"))
OPTIONS = MissionOptions(planner=PortfolioOptions(time_budget_s=5.0))
SMALL = WorldOptions(map_size=12.0, obstacle_count=3, clutter=0.12, customers=2, max_regions=15)


def test_random_worlds_are_planned_safely_or_refused_for_the_built_in_reason():
    report = fuzz_missions(WORLDS, seed=100, world_options=SMALL, mission_options=OPTIONS)
    assert report.violations == ()
    assert report.misreported == ()
    assert report.gave_up == 0
    assert report.solved + report.refused_correctly == report.tried == WORLDS
    assert report.solved >= 1 and (WORLDS < 3 or report.refused_correctly >= 1)


@pytest.mark.parametrize("name", list(DEGENERATE_WORLDS))
def test_degenerate_geometry_never_yields_an_unsafe_path(name):
    world = degenerate_world(name)
    outcome, detail = check_mission(world, options=OPTIONS)
    assert outcome != "violation", detail
    if not world.hard:  # a region touching or partly inside an obstacle, obstacles on the border
        assert outcome == "solved", detail
    else:  # the narrow passage or the slit: solved, or a clean GeometryError / SolverFailure
        assert outcome in ("solved", "gave_up"), detail


@pytest.mark.parametrize("seed", [101, 103])
def test_an_optimal_plan_respects_the_worlds_makespan_bound(seed):
    world = random_world(seed, options=SMALL)
    # The exact search alone, so the plan is optimal for the lengths it was given (or the test fails here).
    exact = MissionOptions(planner=PortfolioOptions(engines=("reference",), time_budget_s=20.0))
    plan = plan_mission(world.scenario, options=exact)
    assert plan.ok and plan.activity.reports[-1].status == "optimal", plan.activity.reports
    # The bound holds for an optimal planner whose lengths are within the world's length bounds.
    assert all(plan.lengths[pair] <= world.length_bound[pair] for pair in plan.lengths)
    assert plan.makespan <= world.makespan_bound + 1e-6


def test_unreachable_customer_example_is_refused_naming_the_customer():
    example = get_example("unreachable_customer")
    with pytest.raises((GeometryError, InfeasibleMission)) as caught:
        plan_mission(example.load(), options=OPTIONS)
    assert "c2" in str(caught.value)


def test_two_rooms_example_is_solved_within_its_bound():
    example = get_example("two_rooms")
    plan = plan_mission(example.load(), options=OPTIONS)
    assert plan.ok
    assert plan.makespan <= example.makespan_bound + 1e-6


@pytest.mark.slow
def test_two_vehicle_world_is_planned_safely():
    world = random_world(
        102,
        options=WorldOptions(
            map_size=12.0, obstacle_count=3, clutter=0.12, customers=2, packages=3, vehicles=2, max_regions=15
        ),
    )
    options = MissionOptions(planner=PortfolioOptions(time_budget_s=3.0))
    outcome, detail = check_mission(world, options=options)
    assert outcome == "solved", detail
