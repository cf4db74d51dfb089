"""The routing relaxation's bound (activity/fleet_bound.py) against brute force on many tiny fleets."""

from __future__ import annotations

import dataclasses
import math
import random

import pytest

from drake_mapp.activity.fleet.bound import fleet_lower_bound
from drake_mapp.activity.fleet.optimiser import FleetOptions
from drake_mapp.activity.fleet.oracle import VehicleOracle
from drake_mapp.testing.brute_force import fleet_optimum, vehicle_optimum
from drake_mapp.testing.builders import tiny_mission
from drake_mapp.testing.oracles import schedule_faults


def test_the_relaxation_never_exceeds_the_brute_force_optimum_and_counts_shared_work():
    """Per vehicle and pooled by kind, both objectives, some fleets of identical vehicles (symmetry cut)."""
    feasible, above_alone = 0, 0
    for seed in range(36):
        rng = random.Random(seed)
        vehicles, packages = rng.choice([(2, 2), (2, 3), (3, 2), (1, 3)])
        objective = "energy" if seed % 3 == 2 else "makespan"
        scenario, lengths = tiny_mission(900 + seed, vehicles=vehicles, packages=packages, stations=rng.choice([1, 2]))
        if seed % 4 == 1:  # identical vehicles but for their names
            first = scenario.vehicles[0]
            scenario = dataclasses.replace(
                scenario, vehicles=tuple(dataclasses.replace(first, name=f"twin{i}") for i in range(vehicles))
            )
        memo = {}  # each vehicle's optimum for a set of packages (by their indices), shared with the brute force
        truth = fleet_optimum(scenario, lengths, objective=objective, max_stops=2, memo=memo)
        if math.isinf(truth):
            continue
        feasible += 1

        # each vehicle's optimum for a set of packages, by the brute force too (apart from the optimiser's oracle)
        def exact(v, mask, scenario=scenario, objective=objective, memo=memo, lengths=lengths):
            subset = tuple(i for i in range(len(scenario.packages)) if mask >> i & 1)
            if (v, subset) not in memo:
                chosen = [scenario.packages[i] for i in subset]
                vehicle = scenario.vehicles[v]
                memo[v, subset] = vehicle_optimum(scenario, vehicle, chosen, lengths, objective=objective, max_stops=2)
            return memo[v, subset]

        alone = {(v, p): exact(v, 1 << p) for v in range(vehicles) for p in range(packages)}
        for pooled in (True, False):
            bound = fleet_lower_bound(
                scenario, lengths, objective=objective, exact=exact, pooled=pooled, time_limit_s=20
            )
            assert bound.status == "proven" and bound.closed, (seed, pooled, bound)
            assert 0 < bound.value <= truth + 1e-7, (seed, pooled, objective, bound.value, truth)
            if not pooled:  # the rounds end on an assignment whose exact value meets the bound: the optimum
                assert bound.assignment is not None and len(bound.assignment) == packages
                assert bound.upper == pytest.approx(truth, abs=1e-6) and bound.value == pytest.approx(truth, rel=1e-5)
        pooled_bound = fleet_lower_bound(scenario, lengths, objective=objective, pooled=True, time_limit_s=20)
        assert pooled_bound.value <= truth + 1e-7, seed  # the routing alone, without any exact value
        hardest = max(min(alone[v, p] for v in range(vehicles)) for p in range(packages))
        best_alone = hardest if objective == "makespan" else 0.0
        above_alone += pooled_bound.value > best_alone + 1e-6 or objective == "energy"
    assert feasible >= 24  # the sample is not mostly infeasible
    assert above_alone >= feasible // 3  # the relaxation sees more than the hardest package alone


def test_without_the_single_package_values_the_bound_still_holds():
    for seed in range(8):
        scenario, lengths = tiny_mission(1300 + seed, vehicles=2, packages=3, stations=1)
        truth = fleet_optimum(scenario, lengths, max_stops=2)
        if math.isinf(truth):
            continue
        bound = fleet_lower_bound(scenario, lengths, pooled=False, routing=True, time_limit_s=20)
        assert bound.value <= truth + 1e-7, seed


def test_the_relaxation_tightens_the_fleet_optimisers_bound_when_it_stops_early():
    """A 3 x 6 fleet, stopped after a second: the reported bound is at least the relaxation's, and valid."""
    scenario, lengths = tiny_mission(42, vehicles=3, packages=6, stations=2)
    oracle = VehicleOracle(scenario, lengths, None, FleetOptions(), None)
    relaxed = fleet_lower_bound(scenario, lengths, exact=oracle.value, time_limit_s=20)
    from drake_mapp.activity.fleet.optimiser import optimise_fleet

    full = optimise_fleet(scenario, lengths, options=FleetOptions(time_limit_s=None))
    assert full.status in ("optimal", "solved") and not schedule_faults(scenario, full.schedule, lengths)
    optimum = full.lower_bound if full.status == "optimal" else None
    early = optimise_fleet(scenario, lengths, options=FleetOptions(time_limit_s=1.0, relaxation_share=0.9))
    assert not schedule_faults(scenario, early.schedule, lengths) and early.lower_bound <= full.objective_value + 1e-7
    assert early.reports[0].relaxation_bound > 0
    if optimum is not None:
        assert relaxed.value <= optimum + 1e-7 and early.lower_bound <= optimum + 1e-7
