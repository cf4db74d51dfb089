"""The big missions' phases (activity/fleet/big.py): the route search gets the time the column bound left (converged,
or with its labelling capped), the plan only improves, and the bound never passes the brute-force optimum."""

from __future__ import annotations

import math
import time

from drake_mapp.activity.fleet.master import MasterBound
from drake_mapp.activity.fleet.optimiser import FleetOptions, optimise_fleet
from drake_mapp.testing.brute_force import fleet_optimum
from drake_mapp.testing.builders import tiny_mission
from drake_mapp.testing.fleets import random_fleet


def _mission(seed):
    scenario, lengths = tiny_mission(3100 + seed, vehicles=2, packages=3, stations=1)
    return scenario, lengths, fleet_optimum(scenario, lengths, max_stops=2)


def test_the_route_search_gets_the_time_the_column_bound_left():
    """The route search's own share is next to nothing (a few microseconds): whatever iterations it made came from
    the column bound's share, which ended long before its 1.8 s. The plan only improved, the bound stays valid."""
    checked = 0
    for seed in range(3):
        scenario, lengths, truth = _mission(seed)
        if math.isinf(truth):
            continue
        checked += 1
        options = FleetOptions(time_limit_s=3.0, exact_load=1, relaxation_share=0, route_share=1e-6,
                               column_share=0.6, pad_clearance_s=0)
        found = optimise_fleet(scenario, lengths, options=options)
        stats = found.reports[0]
        assert 0 < stats.column_bound <= truth + 1e-7, (seed, stats.column_bound, truth)
        assert found.lower_bound <= truth + 1e-7 <= found.makespan + 1e-6
        assert stats.column_time_s < 1.35 and stats.returned_s > 0.45  # the bound was done early ...
        assert stats.route_iterations > 20  # ... and the route search went on (its own share: an iteration or two)
        assert found.makespan <= stats.first_value + 0.001 * len(found.schedule)  # (the schedule's epsilons)
        if checked == 2:
            break
    assert checked == 2


def test_the_labelling_stops_once_a_makespan_takes_longer_than_its_cap():
    """With a cap no labelling makespan can meet, the run ends with the grid bisection's bound (valid) at once;
    without it, the labelling's bound is at least that."""
    for seed in range(3):
        scenario, lengths, truth = _mission(seed)
        if math.isinf(truth):
            continue
        grid = MasterBound(scenario, lengths).run(0.0, truth * 1.2, time.monotonic() + 30, tolerance=0.01,
                                                  label_s=0.0)
        assert grid.time_s < 10 and grid.value <= truth + 1e-7
        assert all(verdict != "open" or horizon <= truth * 1.2 for horizon, verdict in grid.tried)
        full = MasterBound(scenario, lengths).run(0.0, truth * 1.2, None, tolerance=0.01)
        assert grid.value - 1e-9 <= full.value <= truth + 1e-7, (seed, grid.value, full.value, truth)


def test_the_pooled_relaxation_stands_in_when_the_column_bound_proves_nothing():
    """No time for the column bound: the pooled relaxation, whose time had gone to the route search, runs after
    all, and its bound (at most the optimum) is kept."""
    scenario, lengths, truth = _mission(0)
    assert math.isfinite(truth)
    options = FleetOptions(time_limit_s=2.0, exact_load=1, route_share=0.2, column_share=1e-9, pad_clearance_s=0)
    found = optimise_fleet(scenario, lengths, options=options)
    stats = found.reports[0]
    assert stats.column_bound == 0 and 0 < stats.relaxation_bound <= truth + 1e-7
    assert stats.relaxation_bound <= found.lower_bound <= truth + 1e-7 <= found.makespan + 1e-6


def test_the_route_search_gets_the_time_the_threshold_search_cannot_use_on_a_big_mission():
    """2 x 14 (7 packages a vehicle): the threshold search's families are not enumerated in a second. With a slice
    of the time it stops and the route search resumes to the end: more iterations of the same walk, a plan no
    worse, a valid bound, and the time limit kept."""
    scenario, lengths, _ = random_fleet(2, 14, 1)
    runs = []
    for share in (0.9, 0.01):  # 0.9: the threshold search until the deadline, as before; 0.01: a slice
        options = FleetOptions(time_limit_s=2.5, route_share=0.3, column_share=0.05, threshold_share=share)
        runs.append(optimise_fleet(scenario, lengths, options=options))
    whole, sliced = runs
    for plan in runs:
        assert plan.replay.ok, plan.replay.violations
        assert 0 < plan.lower_bound <= plan.makespan
        assert plan.solve_time_s < 2.5 + 1.0
    assert sliced.reports[0].route_iterations > whole.reports[0].route_iterations
    assert sliced.makespan <= whole.makespan + 1e-6
