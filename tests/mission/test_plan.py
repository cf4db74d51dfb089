"""The whole mission: a consistent plan on the paper scenario, and the loop repairing a broken first plan."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from drake_mapp.activity.schedule import replay
from drake_mapp.mission import MissionOptions, as_flown, plan_mission
from drake_mapp.scenario import load_scenario
from drake_mapp.scenario.examples import example_path
from drake_mapp.testing.builders import FAST_PLANNER, corridor_world
from drake_mapp.trajectory.metrics import evaluate_path


def flown_lengths(plan) -> dict[tuple[str, str], float]:
    """Arc length of every flown path, by dense sampling of its Bezier segments (not the stage's quadrature)."""
    lengths = {}
    for flown in plan.paths:
        trajectory = flown.smooth.trajectory
        times = np.linspace(trajectory.start_time(), trajectory.end_time(), 20_001)
        points = np.array([trajectory.value(t).ravel() for t in times])
        lengths[(flown.origin, flown.destination)] = float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum())
    return lengths


@pytest.fixture(scope="module")
def paper_plan():
    scenario = load_scenario(example_path("paper_delivery"))
    return plan_mission(scenario, options=MissionOptions(planner=FAST_PLANNER))


def test_paper_mission_is_consistent_when_replayed_with_the_smooth_lengths(paper_plan):
    assert paper_plan.ok, paper_plan.iterations[-1].violations
    lengths = dict(paper_plan.lengths)
    lengths.update(flown_lengths(paper_plan))
    check = replay(paper_plan.scenario, paper_plan.schedule, lengths)
    assert check.ok, check.violations
    assert check.goals_met
    reserve = MissionOptions().energy_reserve * paper_plan.scenario.vehicle("quad0").energy_capacity
    assert min(e for trace in check.energy.values() for _, e in trace) >= reserve - 1e-6 > 0.0
    delivered = {a.parameters[1] for a in paper_plan.schedule if a.action == "deliver"}
    assert delivered == {p.name for p in paper_plan.scenario.packages}


def test_paper_mission_flies_every_navigate_on_an_obstacle_free_c2_path(paper_plan):
    navigates = [a for a in paper_plan.schedule if a.action == "navigate"]
    assert len(paper_plan.paths) == len(navigates) > 0
    speed = paper_plan.scenario.vehicle("quad0").speed
    sampled = flown_lengths(paper_plan)
    for flown in paper_plan.paths:
        quality = evaluate_path(flown.smooth, paper_plan.scenario, start_roi=flown.origin,
                                goal_roi=flown.destination)
        assert quality.obstacle_free and quality.inside_bounds and quality.c2_continuous, flown
        assert quality.starts_in_roi and quality.ends_in_roi
        action = paper_plan.schedule[flown.schedule_index]
        assert action.parameters == (flown.vehicle, flown.origin, flown.destination)
        # the schedule's navigate lasts as long as its smooth path takes at cruise speed
        assert action.duration == pytest.approx(sampled[(flown.origin, flown.destination)] / speed, rel=1e-4)
        assert flown.smooth.total_duration_s == pytest.approx(action.duration, rel=1e-9)
        assert quality.length >= flown.linear.length - 1e-6  # no smooth path beats the shortest polyline


def test_consecutive_flights_join_where_the_vehicle_stands(paper_plan):
    ends = [(p.smooth.trajectory.value(p.smooth.trajectory.start_time()).ravel(),
             p.smooth.trajectory.value(p.smooth.trajectory.end_time()).ravel()) for p in paper_plan.paths]
    for (_, end), (start, _) in itertools.pairwise(ends):
        np.testing.assert_allclose(start, end, atol=1e-6)


def test_a_tight_battery_breaks_the_linear_plan_and_the_loop_repairs_it():
    probe = plan_mission(corridor_world(100.0), options=MissionOptions(planner=FAST_PLANNER))
    linear = probe.distances.length("depot", "customer")
    smooth = probe.lengths[("depot", "customer")]
    assert smooth > linear * 1.001  # the corner makes the smooth flight measurably longer
    # Enough energy for the straight-line polyline, not for the smooth path.
    scenario = corridor_world(round(linear * 1.0002, 6))
    plan = plan_mission(scenario, options=MissionOptions(first_lengths="linear", energy_reserve=0.0,
                                                         planner=FAST_PLANNER))
    first = plan.iterations[0]
    assert any("below zero" in v for v in first.violations), first
    assert ("depot", "customer") in first.replanned_pairs
    assert plan.ok and len(plan.iterations) >= 2
    assert not plan.iterations[-1].violations
    assert any(a.action == "recharge" for a in plan.schedule)  # the repair: recharge on the way
    lengths = dict(plan.lengths)
    lengths.update(flown_lengths(plan))
    check = replay(scenario, plan.schedule, lengths)
    assert check.ok and min(e for _, e in check.energy["quad0"]) >= 0.0


def test_smooth_paths_too_long_for_the_battery_are_blamed_not_the_mission():
    """Enough energy for the linear path and no station: the smooth path around the corner needs more, so the
    plan fails at the smooth paths (a SolverFailure naming them), never as an infeasible mission."""
    import dataclasses

    from drake_mapp.exceptions import InfeasibleMission, SolverFailure

    probe = plan_mission(corridor_world(100.0), options=MissionOptions(planner=FAST_PLANNER))
    linear = probe.distances.length("depot", "customer")
    assert probe.lengths[("depot", "customer")] > linear * 1.001
    tight = corridor_world(round(linear * 1.0002, 6))
    vehicle = dataclasses.replace(tight.vehicles[0], energy_capacity=tight.vehicles[0].initial_energy)
    tight = dataclasses.replace(tight, vehicles=(vehicle,),
                                regions_of_interest=tuple(r for r in tight.regions_of_interest if r.kind != "recharge"))
    with pytest.raises(SolverFailure) as failure:
        plan_mission(tight, options=MissionOptions(energy_reserve=0.0, planner=FAST_PLANNER), cover=probe.cover)
    assert failure.value.stage == "smooth paths" and "linear lengths pass" in failure.value.reason
    assert not isinstance(failure.value, InfeasibleMission)
    # a battery short even for the linear path is an infeasible mission, as before
    short = dataclasses.replace(tight, vehicles=(dataclasses.replace(vehicle, initial_energy=linear * 0.9,
                                                                     energy_capacity=linear * 0.9),))
    with pytest.raises(InfeasibleMission):
        plan_mission(short, options=MissionOptions(energy_reserve=0.0, planner=FAST_PLANNER), cover=probe.cover)


def test_as_flown_stretches_navigates_and_shifts_the_rest_of_that_vehicle():
    from drake_mapp.activity.schedule import ScheduledAction

    scenario = corridor_world(100.0)
    schedule = (ScheduledAction(0.0, 10.0, "navigate", ("quad0", "depot", "customer")),
                ScheduledAction(10.0, 2.0, "deliver", ("quad0", "parcel", "customer")))
    flown = as_flown(scenario, schedule, {("depot", "customer"): 12.5})
    assert flown[0].duration == pytest.approx(12.5)
    assert flown[1].start == pytest.approx(12.5) and flown[1].duration == 2.0


def test_bad_mission_options_are_refused_with_the_valid_choices():
    with pytest.raises(ValueError, match="bezier, misocp, gcs"):
        MissionOptions(method="spline")
    with pytest.raises(ValueError, match="'smooth' or 'linear'"):
        MissionOptions(first_lengths="straight")


def test_no_reserve_reproduces_the_papers_zero_margin_and_a_reserve_keeps_it():
    scenario = corridor_world(16.0)  # the flight needs about 14.4: enough, but not with 5 held back
    bare = plan_mission(scenario, options=MissionOptions(energy_reserve=0.0, planner=FAST_PLANNER))
    kept = plan_mission(scenario, options=MissionOptions(energy_reserve=0.05, planner=FAST_PLANNER))
    assert bare.ok and kept.ok
    assert min(e for _, e in kept.replay.energy["quad0"]) >= 5.0 - 1e-6
    assert not any(a.action == "recharge" for a in bare.schedule)
    assert any(a.action == "recharge" for a in kept.schedule) and kept.makespan > bare.makespan


@pytest.mark.parametrize("radius", [2.0, 20.0])
def test_a_turning_radius_is_met_by_every_flown_path_or_the_mission_is_refused_for_it(radius):
    from dataclasses import replace

    from drake_mapp.exceptions import InfeasibleMission

    base = corridor_world(100.0)
    scenario = replace(base, vehicles=tuple(replace(v, min_turning_radius=radius) for v in base.vehicles))
    try:
        plan = plan_mission(scenario)
    except InfeasibleMission as error:
        assert radius == 20.0 and "turning radius" in error.reason  # no path round the block turns that wide
        return
    assert plan.ok and radius == 2.0
    for flown in plan.paths:
        quality = evaluate_path(flown.smooth, scenario, min_turning_radius=radius)
        assert quality.max_curvature <= 1.0 / radius and quality.turning_radius_ok


def test_the_geometry_is_handed_over_once_before_the_activities_are_planned():
    stages, calls = [], []
    plan = plan_mission(corridor_world(100.0), options=MissionOptions(planner=FAST_PLANNER),
                        progress=lambda name, _: stages.append(name),
                        on_geometry=lambda geometry: calls.append((dict(geometry), list(stages))))
    assert len(calls) == 1
    geometry, before = calls[0]
    assert all(geometry[key] is getattr(plan, key) for key in ("scenario", "cover", "graph", "distances"))
    assert "linear paths" in before  # the last geometric stage is done ...
    assert not any(name.startswith(("smooth paths", "activity plan")) for name in before)  # ... nothing after it
    assert any(name.startswith("activity plan") for name in stages)
