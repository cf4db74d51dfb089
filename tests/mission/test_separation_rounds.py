"""Separation the planner knows about: conflicts learned from a flown plan become flight exclusions, the
activities are planned again, and the better separated schedule is kept.

Both schedules (post hoc and planner-aware) are checked from ``plan.json`` by
:func:`~drake_mapp.flight.separation_check.sampled_separation` (plain Bernstein sums sampled every millisecond,
no code shared with the resolver) and replayed with battery and goals.
"""

from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np
import pytest
from pydrake.trajectories import BezierCurve, CompositeTrajectory

from drake_mapp.activity.airspace import Airspace, FlightExclusion
from drake_mapp.activity.capacity import serialise_places
from drake_mapp.activity.fleet.optimiser import FleetOptions, optimise_fleet
from drake_mapp.activity.portfolio.options import PortfolioOptions
from drake_mapp.activity.schedule import ScheduledAction, replay
from drake_mapp.flight.separation import SeparationOptions, separate_flights
from drake_mapp.flight.separation_check import sampled_separation
from drake_mapp.mission import MissionOptions, plan_mission
from drake_mapp.mission.separation_rounds import POST_HOC, learn_exclusions
from drake_mapp.report.files import plan_to_json
from drake_mapp.scenario import scenario_from_dict
from drake_mapp.testing.oracles import schedule_faults

OPTIONS = MissionOptions(planner=PortfolioOptions(time_budget_s=5.0))
SEPARATION = 0.5


def _box(x, y, half=0.5):
    return {"min": [x - half, y - half], "max": [x + half, y + half]}


def _vehicle(name, start, finish=None):
    return {"name": name, "start": start, "finish": finish or start, "speed": 1.0, "energy_capacity": 100,
            "initial_energy": 100, "energy_per_length": 1.0, "recharge_rate": 1.0, "capacity": 2}


def shuttle_world(separation=SEPARATION):
    """One corridor, west (1, 5) to east (9, 5): alpha lives at west, bravo at east, and a package goes each way.

    The capacity-free optimum has each vehicle carry the package at its own end and fly back (17 s), so they
    meet head on, twice; the post-hoc waits serialise the corridor (25 s). Told that the two directions may
    not be flown at once, the fleet optimiser has one vehicle carry both packages out and back (18 s).
    """
    return scenario_from_dict({
        "name": "shuttle", "bounds": {"min": [0, 0], "max": [10, 10]}, "separation": separation,
        "obstacles": [{"name": "post", "box": {"min": [0.2, 8.8], "max": [0.8, 9.8]}}],
        "regions_of_interest": {"west": {"kind": "depot", "box": _box(1, 5)},
                                "east": {"kind": "depot", "box": _box(9, 5)}},
        "vehicles": [_vehicle("alpha", "west"), _vehicle("bravo", "east")],
        "packages": [{"name": "p1", "from": "west", "to": "east"}, {"name": "p2", "from": "east", "to": "west"}],
        "actions": {"pickup_duration": 0.5, "deliver_duration": 0.5}})


def _document(plan) -> dict:
    return json.loads(json.dumps(plan_to_json(plan)))


def _separated_and_replayed(plan, separation):
    document = _document(plan)
    checked = sampled_separation(document, step_s=1e-3)
    assert checked.closest is None or checked.closest >= separation - 1e-9, checked
    lengths = {(p.origin, p.destination): p.quality.length for p in plan.paths}
    check = replay(plan.scenario, plan.schedule, lengths)
    assert check.ok and check.goals_met, check.violations
    return document


def test_the_planner_aware_round_beats_the_post_hoc_waits_and_both_are_separated():
    scenario = shuttle_world()
    post_hoc = plan_mission(scenario, options=replace(OPTIONS, separation=SeparationOptions(planner_rounds=0)))
    aware = plan_mission(scenario, options=OPTIONS)
    assert post_hoc.ok and aware.ok
    assert post_hoc.separation_rounds is None
    post_hoc_document = _separated_and_replayed(post_hoc, SEPARATION)
    assert post_hoc_document["separation_resolution"] is None  # as `plan --separation-rounds 0` writes it
    assert post_hoc_document["separation"]["makespan_cost_s"] > 1.0
    document = _separated_and_replayed(aware, SEPARATION)
    # the post-hoc waits cost makespan (the corridor is flown one way at a time), the planner-aware plan less
    assert post_hoc.separation.makespan_cost_s > 1.0
    assert aware.makespan < post_hoc.makespan - 1.0
    # one vehicle carries both packages: no two vehicles are ever in the air together
    assert len({a.vehicle for a in aware.schedule if a.action == "navigate"}) == 1
    assert sampled_separation(document).closest is None
    record = document["separation_resolution"]
    assert record["winner"] == "planner-aware round 1"
    assert record["post_hoc_makespan_s"] == pytest.approx(post_hoc.makespan, abs=1e-6)
    assert record["planner_aware_makespan_s"] == pytest.approx(aware.makespan, abs=1e-6)
    labels = [r["label"] for r in record["resolutions"]]
    assert labels[0] == POST_HOC and "planner-aware round 1" in labels
    assert record["exclusions"] and {tuple(record["exclusions"][0]["first"]),
                                     tuple(record["exclusions"][0]["second"])} == {("west", "east"), ("east", "west")}
    assert any(it["flight_exclusions"] for it in document["iterations"])


def test_the_cli_prints_which_resolution_won_and_its_plan_is_a_plan_of_the_pddl(tmp_path, capsys, monkeypatch):
    from unified_planning.io import PDDLReader

    from drake_mapp.activity.engines.registry import validate_plan
    from drake_mapp.cli import main
    from drake_mapp.scenario import dump_scenario

    scenario_file = dump_scenario(shuttle_world(), tmp_path / "shuttle.yaml")
    out = tmp_path / "out"
    assert main(["plan", str(scenario_file), "--out", str(out), "--planner-time", "5"]) == 0
    assert "separation resolved planner-aware round 1" in capsys.readouterr().out
    document = json.loads((out / "plan.json").read_text())
    assert document["separation_resolution"]["winner"] == "planner-aware round 1"
    problem = PDDLReader().parse_problem(str(out / "domain.pddl"), str(out / "problem.pddl"))
    ok, why = validate_plan(problem, PDDLReader().parse_plan_string(problem, (out / "plan.txt").read_text()))
    assert ok, why
    # --separation-rounds 0 plans with the waits after the fact only: what such a plan is and writes is the
    # first test's post-hoc plan; here, that the option reaches plan_mission (stopped there, nothing planned)
    import drake_mapp.mission as mission

    class Stopped(Exception):
        pass

    def stop(scenario, *, options, **_):
        raise Stopped(options)

    monkeypatch.setattr(mission, "plan_mission", stop)
    with pytest.raises(Stopped) as stopped:
        main(["plan", str(scenario_file), "--out", str(tmp_path / "post"), "--separation-rounds", "0"])
    assert stopped.value.args[0].separation.planner_rounds == 0
    assert stopped.value.args[0].separation == replace(OPTIONS.separation, planner_rounds=0)


def test_a_planner_aware_round_without_a_plan_keeps_the_post_hoc_schedule(monkeypatch):
    import drake_mapp.mission.loop as loop
    from drake_mapp.activity.schedule import ActivityPlan

    planned = loop.plan_activities

    def no_plan_with_exclusions(*args, airspace=None, **kwargs):
        if airspace:
            return ActivityPlan(status="unsolved", schedule=(), makespan=math.inf, engine="")
        return planned(*args, **kwargs)

    monkeypatch.setattr(loop, "plan_activities", no_plan_with_exclusions)
    plan = plan_mission(shuttle_world(), options=OPTIONS)
    assert plan.ok and plan.separation_rounds.winner == POST_HOC
    assert plan.makespan == pytest.approx(plan.separation_rounds.post_hoc_makespan_s)
    assert plan.separation_rounds.planner_aware_makespan_s is None
    assert "planner-aware round: no plan" in plan.iterations[-1].violations[0]
    _separated_and_replayed(plan, SEPARATION)


def test_a_planner_aware_round_that_gains_nothing_leaves_the_post_hoc_plan():
    # crossing at right angles: the planner can only wait as the resolver does, so the tie keeps post hoc
    def depot(x, y):
        return {"kind": "depot", "box": _box(x, y)}

    scenario = scenario_from_dict({
        "name": "crossing", "bounds": {"min": [0, 0], "max": [10, 10]}, "separation": 1.0,
        "obstacles": [{"name": "post", "box": {"min": [0.2, 8.8], "max": [0.8, 9.8]}}],
        "regions_of_interest": {"west": depot(1, 5), "east": depot(9, 5), "south": depot(5, 1), "north": depot(5, 9)},
        "vehicles": [_vehicle("alpha", "west", "east"), _vehicle("bravo", "south", "north")],
        "packages": [{"name": "p1", "from": "west", "to": "east"}, {"name": "p2", "from": "south", "to": "north"}]})
    plan = plan_mission(scenario, options=OPTIONS)
    assert plan.ok
    rounds = plan.separation_rounds
    assert rounds is not None and rounds.winner == POST_HOC
    assert plan.makespan == pytest.approx(rounds.post_hoc_makespan_s)
    assert rounds.planner_aware_makespan_s >= rounds.post_hoc_makespan_s - 1e-6
    _separated_and_replayed(plan, 1.0)


# ---- the pieces ------------------------------------------------------------------------------------------------


def _line(start, end, duration):
    return CompositeTrajectory([BezierCurve(0.0, duration, np.array([start, end], dtype=float).T)])


def test_the_learned_window_is_the_closed_form_of_two_straight_crossing_flights():
    # u: (1,5) -> (9,5) from 0; w: (5,1) -> (5,9) from d; least gap |d| / sqrt(2): they conflict for |d| < s sqrt 2
    separation = 1.0
    scenario = replace(shuttle_world(), separation=separation)
    schedule = [ScheduledAction(0.0, 8.0, "navigate", ("alpha", "west", "east")),
                ScheduledAction(0.3, 8.0, "navigate", ("bravo", "south", "north"))]
    trajectories = {0: _line([1, 5], [9, 5], 8.0), 1: _line([5, 1], [5, 9], 8.0)}
    found = separate_flights(scenario, schedule, trajectories, options=SeparationOptions(resolve=False))
    assert len(found.conflicts) == 1
    (window,) = learn_exclusions(scenario, schedule, trajectories, found.conflicts)
    assert (window.first, window.second) == (("west", "east"), ("south", "north"))
    edge = separation * math.sqrt(2)
    assert window.lower_s == pytest.approx(-edge, abs=3e-3) and window.lower_s <= -edge + 1e-9
    assert window.upper_s == pytest.approx(edge, abs=3e-3) and window.upper_s >= edge - 1e-9
    # learning the same conflict again changes nothing; the reverse orientation is the same exclusion
    assert learn_exclusions(scenario, schedule, trajectories, found.conflicts, (window,)) == (window,)
    flipped = FlightExclusion(first=window.second, second=window.first, lower_s=-window.upper_s,
                              upper_s=-window.lower_s)
    assert learn_exclusions(scenario, schedule, trajectories, found.conflicts, (flipped,)) == (flipped,)


def test_serialise_places_keeps_flights_out_of_the_windows_of_other_vehicles():
    scenario = shuttle_world()
    exclusion = FlightExclusion(first=("west", "east"), second=("east", "west"), lower_s=-8.0, upper_s=8.0)
    schedule = [ScheduledAction(0.0, 8.0, "navigate", ("alpha", "west", "east")),
                ScheduledAction(8.0, 0.5, "deliver", ("alpha", "p1", "east")),
                ScheduledAction(0.0, 0.5, "pickup", ("bravo", "p2", "east")),
                ScheduledAction(0.5, 8.0, "navigate", ("bravo", "east", "west")),
                ScheduledAction(8.5, 0.5, "deliver", ("bravo", "p2", "west"))]
    taken = serialise_places(scenario, schedule, airspace=[exclusion])
    flights = {a.vehicle: a for a in taken.schedule if a.action == "navigate"}
    # checked by hand, not by Airspace: bravo's flight starts no less than 8 s after alpha's (alpha left first)
    assert flights["bravo"].start - flights["alpha"].start >= 8.0 - 1e-9
    assert taken.makespan == pytest.approx(8.0 + 8.0 + 0.5)
    # bravo's delivery moved with its flight; nothing else did
    deliver = next(a for a in taken.schedule if a.vehicle == "bravo" and a.action == "deliver")
    assert deliver.start >= flights["bravo"].end - 1e-9
    assert [a for a in taken.schedule if a.vehicle == "alpha"] == schedule[:2]
    assert Airspace([exclusion]).violations(schedule) and not Airspace([exclusion]).violations(taken.schedule)
    # the same vehicle may fly both edges at once-excluded offsets: exclusions are between two vehicles
    own = [ScheduledAction(0.0, 8.0, "navigate", ("alpha", "west", "east")),
           ScheduledAction(8.001, 8.0, "navigate", ("alpha", "east", "west"))]
    assert serialise_places(scenario, own, airspace=[exclusion]).schedule == tuple(own)


def test_the_fleet_optimiser_sees_what_an_exclusion_costs():
    scenario = shuttle_world()
    lengths = {("west", "east"): 8.0, ("east", "west"): 8.0}
    free = optimise_fleet(scenario, lengths, options=FleetOptions(time_limit_s=5.0))
    assert free.status == "optimal" and free.makespan == pytest.approx(17.0, abs=0.01)
    exclusion = FlightExclusion(first=("west", "east"), second=("east", "west"), lower_s=-8.0, upper_s=8.0)
    aware = optimise_fleet(scenario, lengths, options=FleetOptions(time_limit_s=5.0), airspace=[exclusion])
    assert aware.makespan == pytest.approx(18.0, abs=0.01)
    assert aware.lower_bound <= aware.makespan and not schedule_faults(scenario, aware.schedule, lengths)
    assert not Airspace([exclusion]).violations(aware.schedule)
    assert len({a.vehicle for a in aware.schedule if a.action == "navigate"}) == 1


def test_bad_exclusions_and_rounds_are_named():
    with pytest.raises(ValueError, match="lower_s < upper_s"):
        FlightExclusion(first=("a", "b"), second=("c", "d"), lower_s=1.0, upper_s=1.0)
    with pytest.raises(ValueError, match="edge"):
        FlightExclusion(first=("a",), second=("c", "d"), lower_s=0.0, upper_s=1.0)
    with pytest.raises(ValueError, match="planner_rounds"):
        SeparationOptions(planner_rounds=-1)


@pytest.mark.parametrize(("vehicles", "packages", "seed"), [(2, 4, 2), (3, 5, 2)])
def test_on_random_worlds_the_kept_schedule_is_never_above_the_post_hoc_one(vehicles, packages, seed):
    from drake_mapp.testing.worlds import WorldOptions, random_world

    world = WorldOptions(vehicles=vehicles, customers=packages, obstacle_count=6, recharge_stations=1)
    scenario = random_world(seed, options=world).scenario
    separation = 0.02 * float(np.linalg.norm(np.subtract(scenario.bounds_max, scenario.bounds_min)))
    post_hoc = plan_mission(scenario, options=replace(OPTIONS, separation=SeparationOptions(planner_rounds=0)))
    kept = plan_mission(scenario, options=OPTIONS, cover=post_hoc.cover)
    assert post_hoc.ok and kept.ok
    assert kept.makespan <= post_hoc.makespan + 1e-6
    for plan in (post_hoc, kept):
        _separated_and_replayed(plan, separation)
    assert kept.separation_rounds is not None, "the fixture needs post-hoc waits that cost makespan"
    assert kept.separation_rounds.post_hoc_makespan_s == pytest.approx(post_hoc.makespan, abs=1e-6)


def test_without_planned_waits_packs_each_vehicle_and_still_takes_turns_at_a_full_place():
    from drake_mapp.mission.separation_rounds import without_planned_waits

    data = {"name": "station", "bounds": {"min": [0, 0], "max": [10, 10]},
            "regions_of_interest": {"west": {"kind": "depot", "box": _box(1, 5)},
                                    "east": {"kind": "depot", "box": _box(9, 5)},
                                    "pad": {"kind": "recharge", "box": _box(5, 9)}},
            "vehicles": [_vehicle("alpha", "west"), _vehicle("bravo", "east")], "packages": []}
    scenario = scenario_from_dict(data)
    schedule = [ScheduledAction(0.0, 4.0, "recharge", ("alpha", "pad")),
                ScheduledAction(9.0, 8.0, "navigate", ("alpha", "west", "east")),  # waited 5 s for an exclusion
                ScheduledAction(4.001, 3.0, "recharge", ("bravo", "pad")),  # took its turn at the pad
                ScheduledAction(12.0, 8.0, "navigate", ("bravo", "east", "west"))]  # waited 5 s
    packed = without_planned_waits(scenario, schedule)
    by_vehicle = {name: [a for a in packed if a.vehicle == name] for name in ("alpha", "bravo")}
    assert [a.action for a in by_vehicle["alpha"]] == ["recharge", "navigate"]
    assert by_vehicle["alpha"][1].start == pytest.approx(4.001)  # the exclusion's wait is gone
    # bravo still waits for the pad (one vehicle at a time), then flies at once
    assert by_vehicle["bravo"][0].start >= by_vehicle["alpha"][0].end - 1e-9
    assert by_vehicle["bravo"][1].start == pytest.approx(by_vehicle["bravo"][0].end + 0.001)
    assert max(a.end for a in packed) < max(a.end for a in schedule)
