"""The fleet optimiser (and the exact search over assignments) against brute force; capacity of places; the
fallback to UP engines."""

from __future__ import annotations

import dataclasses
import functools
import math
import random

import numpy as np
import pytest

from drake_mapp.activity.exact import search as reference
from drake_mapp.activity.exact.search import optimal_plan
from drake_mapp.activity.fleet.optimiser import FleetOptions, optimise_fleet
from drake_mapp.activity.model.problem import build_mission_model
from drake_mapp.activity.portfolio.options import PortfolioOptions
from drake_mapp.activity.portfolio.supervisor import plan_activities
from drake_mapp.activity.schedule import replay
from drake_mapp.scenario import scenario_from_dict
from drake_mapp.testing.brute_force import fleet_optimum
from drake_mapp.testing.builders import box as _box
from drake_mapp.testing.builders import tiny_mission
from drake_mapp.testing.oracles import schedule_faults


def test_the_fleet_optimiser_agrees_with_brute_force_and_its_bound_never_exceeds_the_optimum():
    for seed in range(40):
        rng = random.Random(seed)
        vehicles, packages = rng.choice([(2, 2), (2, 3), (3, 2)])
        objective = "energy" if seed % 4 == 3 else "makespan"
        scenario, lengths = tiny_mission(
            500 + seed, vehicles=vehicles, packages=packages, stations=1, station_capacity=vehicles
        )
        truth = fleet_optimum(scenario, lengths, objective=objective, max_stops=2)
        # the brute force knows no pads: the planner without the clearance between a landing and a take-off
        plan = optimise_fleet(scenario, lengths,
                              options=FleetOptions(objective=objective, time_limit_s=None, pad_clearance_s=0.0))
        if math.isinf(truth):
            assert plan.status == "infeasible", seed
            continue
        assert plan.status == "optimal", (seed, plan.reports)
        assert plan.lower_bound <= truth + 1e-7, seed
        assert plan.lower_bound == pytest.approx(truth, abs=1e-6), seed
        assert not (faults := schedule_faults(scenario, plan.schedule, lengths)), (seed, faults)
        assert plan.objective_value >= truth - 1e-7 and plan.gap < 0.01
        if objective == "makespan":  # the exact search (every assignment) agrees too
            exact = optimal_plan(scenario, lengths, epsilon=0.001)
            assert exact.status == "optimal" and exact.lower_bound == pytest.approx(truth, abs=1e-6), seed
            assert not schedule_faults(scenario, exact.schedule, lengths)
            assert truth - 1e-7 <= exact.makespan <= truth + 0.05
        # stopped early, the bound still holds and the plan is still a plan
        early = optimise_fleet(
            scenario, lengths, options=FleetOptions(objective=objective, relative_gap=0.5, improve=False)
        )
        assert early.lower_bound <= truth + 1e-7 and early.objective_value >= truth - 1e-7, seed
        assert not schedule_faults(scenario, early.schedule, lengths)


def _one_charger(capacity=None):
    """Two empty vehicles beside one station; each must charge there before its delivery."""
    vehicle = {"speed": 1.0, "energy_capacity": 40, "initial_energy": 2, "energy_per_length": 1.0, "recharge_rate": 2.0}
    station = {"kind": "recharge", "box": _box(0, 0)} | ({} if capacity is None else {"capacity": capacity})
    scenario = scenario_from_dict(
        {
            "bounds": {"min": [-20, -20], "max": [20, 20]},
            "regions_of_interest": {
                "s": station,
                "west": {"kind": "depot", "box": _box(-1, 0)},
                "east": {"kind": "depot", "box": _box(1, 0)},
                "far_w": {"kind": "customer", "box": _box(-10, 0)},
                "far_e": {"kind": "customer", "box": _box(10, 0)},
            },
            "vehicles": [
                {"name": "uav_w", "start": "west", "finish": "west", **vehicle},
                {"name": "uav_e", "start": "east", "finish": "east", **vehicle},
            ],
            "packages": [{"name": "pw", "from": "west", "to": "far_w"}, {"name": "pe", "from": "east", "to": "far_e"}],
        }
    )
    points = {"s": (0, 0), "west": (-1, 0), "east": (1, 0), "far_w": (-10, 0), "far_e": (10, 0)}
    lengths = {(a, b): float(np.hypot(*np.subtract(points[a], points[b]))) for a in points for b in points if a != b}
    return scenario, lengths


def _recharges(schedule):
    return sorted((a.start, a.end, a.vehicle) for a in schedule if a.action == "recharge")


def test_two_vehicles_wanting_the_one_charger_take_turns_and_the_replay_checks_it():
    shared, lengths = _one_charger(capacity=2)  # the same mission with a station that takes both
    together = optimise_fleet(shared, lengths)
    first, second = _recharges(together.schedule)
    assert first[2] != second[2] and second[0] < first[1]  # without the limit they charge at once
    single, _ = _one_charger()  # the default: one vehicle charging at a time
    # the replay (apart from the planners) refuses the overlapping schedule at a one-vehicle station
    refused = replay(single, together.schedule, lengths)
    assert not refused.ok and any("s takes 1 vehicle" in v for v in refused.violations), refused.violations
    for plan in (optimise_fleet(single, lengths), optimal_plan(single, lengths, epsilon=0.001)):
        assert not (faults := schedule_faults(single, plan.schedule, lengths)), faults
        first, second = _recharges(plan.schedule)
        assert second[0] >= first[1] - 1e-9, (first, second)  # one after the other
        assert plan.makespan > together.makespan  # taking turns costs time ...
        assert plan.status == "solved"  # ... so the capacity-free optimum no longer proves it
        assert plan.lower_bound <= together.makespan + 1e-9 <= plan.makespan and plan.gap > 0
    # the planning model knows the limit too: the validator refuses a plan whose second vehicle starts
    # charging while the first still is (two starts at the very same instant pass Kairos' validator, which
    # reads them in one state; the replay above refuses those)
    from drake_mapp.activity.engines.registry import validate_plan

    model = build_mission_model(single, lengths)
    assert "place_capacity" in str(model.problem)
    overlap = [dataclasses.replace(a, start=a.start + 0.5) if a.vehicle == "uav_e" else a for a in together.schedule]
    assert not validate_plan(model.problem, model.plan_from_schedule(overlap))[0]
    turns = optimise_fleet(single, lengths)
    assert validate_plan(model.problem, model.plan_from_schedule(turns.schedule))[0]


def test_the_portfolio_runs_the_fleet_optimiser_and_keeps_its_bound():
    scenario, lengths = _one_charger()
    plan = plan_activities(scenario, lengths, options=PortfolioOptions(engines=("fleet",), time_budget_s=20))
    assert plan.status == "solved" and plan.engine == "fleet" and not schedule_faults(scenario, plan.schedule, lengths)
    assert plan.lower_bound is not None and 0 <= plan.gap < 1
    assert plan.lower_bound <= plan.makespan


def test_a_plan_proven_within_the_gap_spares_the_up_engines_and_zero_runs_them():
    scenario, lengths = _one_charger()  # turns at the charger: the fleet optimiser proves a gap, not the optimum
    engines = ("fleet", "kairos")  # the fleet optimiser's search closes in 0.1 s; kairos, run, runs to the budget
    close = plan_activities(scenario, lengths,
                            options=PortfolioOptions(engines=engines, time_budget_s=1, stop_within_gap=0.3))
    assert close.engine == "fleet" and 0 < close.gap <= 0.3  # measured 21.4 %
    assert close.reports[1].status == "not-run" and "stop_within_gap" in close.reports[1].message
    strict = plan_activities(scenario, lengths,
                             options=PortfolioOptions(engines=engines, time_budget_s=1, stop_within_gap=0.0))
    assert strict.reports[1].status != "not-run" and strict.makespan <= close.makespan + 1e-9
    with pytest.raises(ValueError, match="stop_within_gap"):
        PortfolioOptions(stop_within_gap=1.0)


def test_when_the_exact_search_hits_its_cap_the_up_engines_take_over(monkeypatch):
    scenario, lengths = _one_charger(capacity=2)
    # the real cap on assignments, lowered so that 2^2 assignments exceed it
    monkeypatch.setattr(reference, "optimal_plan", functools.partial(reference.optimal_plan, max_assignments=3))
    plan = plan_activities(  # kairos, an anytime engine, runs to the budget; its first plan came at 0.4-0.8 s
        scenario, lengths, options=PortfolioOptions(engines=("reference", "kairos"), time_budget_s=3)
    )
    first = plan.reports[0]
    assert first.engine == "reference" and first.status == "timeout" and "exceed 3" in first.message
    assert plan.status == "solved" and plan.engine == "kairos" and not schedule_faults(scenario, plan.schedule, lengths)


def test_identical_vehicles_are_branched_on_once_and_still_give_the_optimum():
    scenario, lengths = tiny_mission(7, vehicles=2, packages=3, station_capacity=2)
    twin = dataclasses.replace(scenario.vehicles[0], name="twin")
    twins = dataclasses.replace(scenario, vehicles=(scenario.vehicles[0], twin))
    plan = optimise_fleet(twins, lengths, options=FleetOptions(time_limit_s=None))
    truth = fleet_optimum(twins, lengths, max_stops=2)
    assert plan.status == "optimal" and plan.lower_bound == pytest.approx(truth, abs=1e-6)
    assert not schedule_faults(twins, plan.schedule, lengths)
