"""Separation in the air: vehicles whose shortest routes cross at the same moment keep their distance.

The plans are checked from ``plan.json`` alone by :func:`sampled_closest_approach`, a checker written apart
from the resolver: plain numpy Bernstein sums of the exported control points, sampled at a fixed fine step.
"""

from __future__ import annotations

import itertools
import json
import math
from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest
from pydrake.trajectories import BezierCurve, CompositeTrajectory

from drake_mapp.activity.engines.catalogue import IN_PROCESS
from drake_mapp.activity.portfolio.options import PortfolioOptions
from drake_mapp.activity.schedule import ScheduledAction, replay
from drake_mapp.exceptions import ScenarioError
from drake_mapp.flight.separation import (
    DEFAULT_SEPARATION_MARGIN,
    SeparationOptions,
    required_separation,
    separate_flights,
)
from drake_mapp.flight.separation_check import sampled_separation
from drake_mapp.mission import MissionOptions, plan_mission
from drake_mapp.report.files import plan_to_json
from drake_mapp.scenario import scenario_from_dict, scenario_to_dict

OPTIONS = MissionOptions(planner=PortfolioOptions(time_budget_s=2.0))
STEP_S = 1e-3


def _vehicle(name, start, finish):
    return {"name": name, "start": start, "finish": finish, "speed": 1.0, "energy_capacity": 100,
            "initial_energy": 100, "energy_per_length": 1.0, "recharge_rate": 1.0}


def _box(x, y, half=0.5):
    return {"min": [x - half, y - half], "max": [x + half, y + half]}


def crossing_world(separation=None, *, third=False, head_on=False):
    """An open 10 x 10 map: alpha carries west -> east while bravo carries south -> north (or east -> west when
    ``head_on``); with equal lengths, speeds and pickups, their shortest routes meet at the centre at once."""
    rois = {"west": {"kind": "depot", "box": _box(1, 5)}, "east": {"kind": "customer", "box": _box(9, 5)},
            "south": {"kind": "depot", "box": _box(5, 1)}, "north": {"kind": "customer", "box": _box(5, 9)},
            "southwest": {"kind": "depot", "box": _box(2.17, 2.17)},
            "northeast": {"kind": "customer", "box": _box(7.83, 7.83)}}
    vehicles = [_vehicle("alpha", "west", "east")]
    packages = [{"name": "p1", "from": "west", "to": "east"}]
    if head_on:
        vehicles.append(_vehicle("bravo", "east", "west"))
        packages.append({"name": "p2", "from": "east", "to": "west"})
    else:
        vehicles.append(_vehicle("bravo", "south", "north"))
        packages.append({"name": "p2", "from": "south", "to": "north"})
    if third:
        vehicles.append(_vehicle("charlie", "southwest", "northeast"))
        packages.append({"name": "p3", "from": "southwest", "to": "northeast"})
    data = {"name": "crossing", "bounds": {"min": [0, 0], "max": [10, 10]},
            "obstacles": [{"name": "post", "box": {"min": [0.2, 8.8], "max": [0.8, 9.8]}}],
            "regions_of_interest": rois, "vehicles": vehicles, "packages": packages}
    if separation is not None:
        data["separation"] = separation
    return scenario_from_dict(data)


# ---- the independent checker: plan.json only --------------------------------------------------------------


def _bezier_values(control_points: np.ndarray, s: np.ndarray) -> np.ndarray:
    degree = len(control_points) - 1
    basis = np.stack([math.comb(degree, k) * s**k * (1 - s) ** (degree - k) for k in range(degree + 1)], axis=1)
    return basis @ control_points


def _chain_values(pieces, times: np.ndarray) -> np.ndarray:
    values = np.full((len(times), pieces[0][2].shape[1]), np.nan)
    for begin, end, control_points in pieces:
        inside = (times >= begin - 1e-12) & (times <= end + 1e-12)
        values[inside] = _bezier_values(control_points, np.clip((times[inside] - begin) / (end - begin), 0, 1))
    return values


def sampled_closest_approach(document: dict, step_s: float = STEP_S) -> float:
    """The least distance between two vehicles flying at once, sampled every ``step_s`` from plan.json."""
    flights = []
    for path in document["paths"]:
        begin = document["schedule"][path["schedule_index"]]["start_s"]
        pieces, time = [], begin
        for segment in path["segments"]:
            pieces.append((time, time + segment["duration_s"], np.array(segment["control_points"], dtype=float)))
            time += segment["duration_s"]
        flights.append((path["vehicle"], begin, time, pieces))
    least = math.inf
    for (first, begin_a, end_a, chain_a), (second, begin_b, end_b, chain_b) in itertools.combinations(flights, 2):
        low, high = max(begin_a, begin_b), min(end_a, end_b)
        if first == second or high - low <= 1e-6:  # one lands as the other leaves: both on the ground then
            continue
        times = np.append(np.arange(low, high, step_s), high)
        gaps = np.linalg.norm(_chain_values(chain_a, times) - _chain_values(chain_b, times), axis=1)
        assert np.isfinite(gaps).all()
        least = min(least, float(gaps.min()))
    return least


def _document(plan) -> dict:
    return json.loads(json.dumps(plan_to_json(plan)))


# ---- missions ------------------------------------------------------------------------------------------------


def test_without_separation_the_crossing_routes_meet_at_the_same_moment():
    plan = plan_mission(crossing_world(separation=0.0), options=OPTIONS)
    assert plan.ok
    assert sampled_closest_approach(_document(plan)) < 1e-2  # the fixture is a real conflict
    assert sampled_separation(_document(plan)).closest < 1e-2
    assert plan.separation.waits == ()


def test_crossing_vehicles_keep_the_separation_apart():
    separation = 1.0
    plan = plan_mission(crossing_world(separation=separation), options=OPTIONS)
    assert plan.ok, plan.iterations[-1].violations
    document = _document(plan)
    assert sampled_closest_approach(document) >= separation - 1e-9
    recorded = document["separation"]
    assert recorded["status"] == "separated"
    assert recorded["closest_approach"]["required"] == separation
    assert recorded["closest_approach"]["distance"] == pytest.approx(sampled_closest_approach(document), abs=2e-3)
    packaged = sampled_separation(document)  # the package's own plan.json checker agrees with this file's
    assert packaged.closest == pytest.approx(sampled_closest_approach(document), abs=2e-3)
    assert set(packaged.vehicles) == {"alpha", "bravo"}
    # One vehicle waits on the ground: straight perpendicular routes at unit speed clear by separation x sqrt(2).
    assert len(recorded["waits"]) == 1
    assert recorded["makespan_cost_s"] == pytest.approx(separation * math.sqrt(2), rel=5e-3)
    assert recorded["makespan_cost_s"] >= separation * math.sqrt(2) - 1e-9
    # the waiting schedule still delivers everything on the flown lengths, battery and goals replayed
    lengths = {(p.origin, p.destination): p.quality.length for p in plan.paths}
    check = replay(plan.scenario, plan.schedule, lengths)
    assert check.ok and check.goals_met, check.violations


def test_three_vehicles_crossing_at_the_centre_are_all_kept_apart():
    separation = 0.8
    plan = plan_mission(crossing_world(separation=separation, third=True), options=OPTIONS)
    assert plan.ok, plan.iterations[-1].violations
    assert sampled_closest_approach(_document(plan)) >= separation - 1e-9
    assert len(plan.separation.conflicts) >= 2
    assert plan.separation.makespan_cost_s > 0


def test_head_on_vehicles_on_one_corridor_do_not_fly_it_together():
    # the project's own planners only: here the fleet optimiser's plan is not proven within the portfolio's gap,
    # so Kairos and Tamer ran to the end of the budget (3.8 s with Tamer's overrun) and UP's engine factory was
    # built for them, with no bearing on how the two flights share the corridor
    in_process = replace(OPTIONS, planner=replace(OPTIONS.planner, engines=IN_PROCESS))
    plan = plan_mission(crossing_world(separation=0.5, head_on=True), options=in_process)
    assert plan.ok, plan.iterations[-1].violations
    document = _document(plan)
    flights = [a for a in plan.schedule if a.action == "navigate"]
    first, second = sorted(flights, key=lambda a: a.start)
    assert second.start >= first.end - 1e-6  # the one route is flown by one vehicle at a time
    assert sampled_closest_approach(document) >= 0.5 - 1e-9


def test_the_cli_writes_and_prints_the_closest_approach(tmp_path, capsys):
    from drake_mapp.cli import main
    from drake_mapp.scenario import dump_scenario

    scenario_file = dump_scenario(crossing_world(separation=1.0), tmp_path / "crossing.yaml")
    assert main(["plan", str(scenario_file), "--out", str(tmp_path / "out"), "--planner-time", "5"]) == 0
    document = json.loads((tmp_path / "out" / "plan.json").read_text())
    assert document["separation"]["closest_approach"]["required"] == 1.0
    assert sampled_closest_approach(document) >= 1.0 - 1e-9
    assert "closest approach in the air" in capsys.readouterr().out
    # the schedule with its waits is still a plan of the written PDDL problem, by UP's validator
    from unified_planning.io import PDDLReader

    from drake_mapp.activity.engines.registry import validate_plan

    out = tmp_path / "out"
    problem = PDDLReader().parse_problem(str(out / "domain.pddl"), str(out / "problem.pddl"))
    ok, why = validate_plan(problem, PDDLReader().parse_plan_string(problem, (out / "plan.txt").read_text()))
    assert ok, why
    assert document["separation"]["waits"], "the fixture needs a wait"


# ---- the resolver on hand-made flights ---------------------------------------------------------------------------


def _line(start, end, duration):
    return CompositeTrajectory([BezierCurve(0.0, duration, np.array([start, end], dtype=float).T)])


def _open_map(separation):
    return scenario_from_dict({
        "bounds": {"min": [0, 0], "max": [10, 10]}, "separation": separation,
        "regions_of_interest": {n: {"kind": "depot", "box": _box(x, y)} for n, (x, y) in
                                {"a": (1, 5), "b": (9, 5), "c": (5, 1), "d": (5, 9), "m": (5, 5)}.items()},
        "vehicles": [_vehicle("u", "a", "b"), _vehicle("w", "c", "d")]})


def test_closest_approach_matches_the_closed_form_of_two_straight_flights():
    # u: (1,5) -> (9,5) over [0, 8]; w: (5,1) -> (5,9) over [t0, t0 + 8]; at time t the gap is
    # (t - 4, 4 - (t - t0)) whose norm is least at t = 4 + t0 / 2, where it is t0 / sqrt(2).
    scenario = _open_map(separation=2.0)
    for offset in (0.5, 1.7, 2.5):
        schedule = [ScheduledAction(0.0, 8.0, "navigate", ("u", "a", "b")),
                    ScheduledAction(offset, 8.0, "navigate", ("w", "c", "d"))]
        trajectories = {0: _line([1, 5], [9, 5], 8.0), 1: _line([5, 1], [5, 9], 8.0)}
        result = separate_flights(scenario, schedule, trajectories, options=SeparationOptions(resolve=False))
        closest = result.conflicts[0] if result.conflicts else result.closest
        assert closest.distance == pytest.approx(offset / math.sqrt(2), abs=1e-7)
        assert closest.time_s == pytest.approx(4 + offset / 2, abs=1e-4)
        assert closest.lower_bound <= offset / math.sqrt(2) + 1e-12
        assert closest.lower_bound >= offset / math.sqrt(2) - 2.0 * 1e-3 - 1e-12
        assert result.ok == (offset / math.sqrt(2) >= 2.0)


def test_a_vehicle_on_the_ground_is_not_flying():
    # w stands at the centre m (5, 5), picking up, while u flies right over it at t = 4; w leaves at 6.5, when
    # u is 2.5 away and going: no conflict, nobody waits (the place's capacity, not separation, governs ground)
    scenario = _open_map(separation=2.0)
    schedule = [ScheduledAction(0.0, 8.0, "navigate", ("u", "a", "b")),
                ScheduledAction(0.0, 6.5, "pickup", ("w", "parcel", "m")),
                ScheduledAction(6.5, 4.0, "navigate", ("w", "m", "d"))]
    trajectories = {0: _line([1, 5], [9, 5], 8.0), 2: _line([5, 5], [5, 9], 4.0)}
    result = separate_flights(scenario, schedule, trajectories)
    assert result.ok and result.waits == () and result.conflicts == ()
    assert result.closest.distance == pytest.approx(2.5, abs=1e-6)
    assert result.schedule == tuple(schedule)


def test_the_least_wait_is_found_and_the_waiting_vehicle_s_later_actions_move_with_it():
    scenario = _open_map(separation=2.0)
    schedule = [ScheduledAction(0.0, 8.0, "navigate", ("u", "a", "b")),
                ScheduledAction(0.0, 8.0, "navigate", ("w", "c", "d")),
                ScheduledAction(8.0, 2.0, "deliver", ("w", "parcel", "d"))]
    trajectories = {0: _line([1, 5], [9, 5], 8.0), 1: _line([5, 1], [5, 9], 8.0)}
    result = separate_flights(scenario, schedule, trajectories)
    # leaving together they meet at (5, 5); one waits separation x sqrt(2), to within the tolerance
    assert result.ok and len(result.conflicts) == 1 and len(result.waits) == 1
    wait = result.waits[0]
    assert wait.seconds == pytest.approx(2.0 * math.sqrt(2), rel=3e-3)
    assert wait.seconds >= 2.0 * math.sqrt(2) - 1e-9
    assert result.schedule[wait.schedule_index].start == pytest.approx(wait.seconds)
    # u waits, not w: w's delivery would move with it and the makespan grow by the whole wait
    assert wait.vehicle == "u"
    assert result.makespan_cost_s == pytest.approx(8.0 + wait.seconds - 10.0)
    assert result.strategies_tried >= 2
    assert result.closest.lower_bound >= 2.0


def test_a_trajectory_that_does_not_fit_its_action_is_refused():
    scenario = _open_map(separation=1.0)
    schedule = [ScheduledAction(0.0, 8.0, "navigate", ("u", "a", "b"))]
    with pytest.raises(ValueError, match="retime"):
        separate_flights(scenario, schedule, {0: _line([1, 5], [9, 5], 5.0)})
    with pytest.raises(ValueError, match="no trajectory"):
        separate_flights(scenario, schedule, {})


# ---- the scenario field ------------------------------------------------------------------------------------------


def test_default_separation_is_the_radii_plus_a_margin_of_the_map():
    scenario = crossing_world()
    assert scenario.separation is None
    margin = DEFAULT_SEPARATION_MARGIN * math.hypot(10, 10)
    assert required_separation(scenario, "alpha", "bravo") == pytest.approx(margin)
    assert margin > 0
    with_radii = SimpleNamespace(separation=None, bounds_min=scenario.bounds_min, bounds_max=scenario.bounds_max,
                                 vehicle=lambda name: SimpleNamespace(radius={"alpha": 0.3, "bravo": 0.2}[name]))
    assert required_separation(with_radii, "alpha", "bravo") == pytest.approx(0.5 + margin)
    assert required_separation(crossing_world(separation=1.5), "alpha", "bravo") == 1.5


def test_separation_round_trips_and_a_bad_value_is_named():
    scenario = crossing_world(separation=1.25)
    assert scenario_from_dict(scenario_to_dict(scenario)).separation == 1.25
    assert "separation" not in scenario_to_dict(crossing_world())
    with pytest.raises(ScenarioError, match="separation"):
        crossing_world(separation=-1.0)
    with pytest.raises(ScenarioError, match="separation"):
        crossing_world(separation="far")


def _random_chain(rng, pieces, duration):
    """Random Bezier pieces end to end (continuous, velocity jumps at the joints allowed)."""
    curves, start, point = [], 0.0, rng.uniform(0, 10, 2)
    for _ in range(pieces):
        degree = int(rng.integers(1, 7))
        points = np.vstack([point, rng.uniform(0, 10, (degree, 2))])
        curves.append(BezierCurve(start, start + duration / pieces, points.T))
        start, point = start + duration / pieces, points[-1]
    return CompositeTrajectory(curves)


@pytest.mark.parametrize("seed", range(10))
def test_the_certified_bound_holds_on_random_curved_flights(seed):
    rng = np.random.default_rng(seed)
    scenario = _open_map(separation=1.0)
    durations = rng.uniform(3, 9, 2)
    offset = float(rng.uniform(0, 2))
    schedule = [ScheduledAction(0.0, float(durations[0]), "navigate", ("u", "a", "b")),
                ScheduledAction(offset, float(durations[1]), "navigate", ("w", "c", "d"))]
    trajectories = {0: _random_chain(rng, 3, durations[0]), 1: _random_chain(rng, 2, durations[1])}
    result = separate_flights(scenario, schedule, trajectories, options=SeparationOptions(resolve=False))
    closest = min(result.conflicts or (result.closest,), key=lambda a: a.distance)
    # dense sampling, apart from the stage: the minimum lies between the certified bound and the reported distance
    times = np.linspace(offset, min(durations[0], offset + durations[1]), 100_001)
    first = trajectories[0].vector_values(times).T
    second = trajectories[1].vector_values(times - offset).T
    sampled = float(np.linalg.norm(first - second, axis=1).min())
    assert closest.lower_bound <= sampled + 1e-12
    assert closest.distance <= sampled + 1e-6
    assert closest.lower_bound >= closest.distance - 1e-3 * 1.0 - 1e-12
    assert result.ok == (closest.lower_bound >= 1.0)


def test_five_vehicles_leaving_one_point_in_3d_are_separated_and_checked_densely():
    # five flights out of one point at once, in 3D, fanned 72 degrees apart and climbing: every pair starts at
    # distance 0; with five vehicles the resolver tries first come first served, each vehicle first in turn, swaps
    names = [f"v{i}" for i in range(5)]
    rois = {"hub": {"kind": "depot", "box": {"min": [4.5, 4.5, 0.5], "max": [5.5, 5.5, 1.5]}}}
    schedule, trajectories = [], {}
    for i, name in enumerate(names):
        angle = 2 * math.pi * i / 5
        end = [5 + 4 * math.cos(angle), 5 + 4 * math.sin(angle), 1 + i]
        rois[f"r{i}"] = {"kind": "customer", "box": {"min": [c - 0.4 for c in end], "max": [c + 0.4 for c in end]}}
        schedule.append(ScheduledAction(0.0, 5.0, "navigate", (name, "hub", f"r{i}")))
        trajectories[i] = _line([5, 5, 1], end, 5.0)
    scenario = scenario_from_dict({
        "dimension": 3, "bounds": {"min": [0, 0, 0], "max": [10, 10, 10]}, "separation": 1.5,
        "regions_of_interest": rois, "vehicles": [_vehicle(n, "hub", f"r{i}") for i, n in enumerate(names)]})
    result = separate_flights(scenario, schedule, trajectories)
    assert result.ok and result.strategies_tried <= 1 + 5 + SeparationOptions().max_swaps
    assert len(result.conflicts) == 10  # every pair leaves together
    starts = [a.start for a in result.schedule]
    for i, j in itertools.combinations(range(5), 2):
        low, high = max(starts[i], starts[j]), min(starts[i], starts[j]) + 5.0
        if high - low <= 1e-6:
            continue
        times = np.linspace(low, high, 20_001)
        first = trajectories[i].vector_values(np.clip(times - starts[i], 0, 5)).T
        second = trajectories[j].vector_values(np.clip(times - starts[j], 0, 5)).T
        assert np.linalg.norm(first - second, axis=1).min() >= 1.5 - 1e-9, (i, j)
    assert sum(w.seconds for w in result.waits) > 0


def test_waits_that_the_caller_refuses_lose_to_those_it_accepts():
    # leaving together, u waiting is cheapest (w has a delivery after); told that u must not wait (say its
    # place is needed), the resolver makes w wait instead
    scenario = _open_map(separation=2.0)
    schedule = [ScheduledAction(0.0, 8.0, "navigate", ("u", "a", "b")),
                ScheduledAction(0.0, 8.0, "navigate", ("w", "c", "d")),
                ScheduledAction(8.0, 2.0, "deliver", ("w", "parcel", "d"))]
    trajectories = {0: _line([1, 5], [9, 5], 8.0), 1: _line([5, 1], [5, 9], 8.0)}
    assert separate_flights(scenario, schedule, trajectories).waits[0].vehicle == "u"
    result = separate_flights(scenario, schedule, trajectories, admissible=lambda waited: waited[0].start == 0.0)
    assert result.ok and [w.vehicle for w in result.waits] == ["w"]
    assert result.schedule[0].start == 0.0 and result.makespan > 10.0 + 2.0
