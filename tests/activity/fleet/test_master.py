"""The column generation bound (activity/fleet/master.py) against brute force on tiny fleets: never above the
optimum, with and without recharges, identical and different vehicles; the columns are real routes."""

from __future__ import annotations

import dataclasses
import math
import random
import time

from drake_mapp.activity.fleet.master import MasterBound
from drake_mapp.activity.fleet.optimiser import FleetOptions, optimise_fleet
from drake_mapp.testing.brute_force import fleet_optimum, vehicle_optimum
from drake_mapp.testing.builders import tiny_mission
from drake_mapp.testing.fleets import random_fleet


def test_the_bound_never_exceeds_the_brute_force_optimum_and_is_often_close():
    feasible = close = 0
    for seed in range(5):
        rng = random.Random(seed)
        vehicles, packages = rng.choice([(2, 2), (2, 3), (3, 2)])
        scenario, lengths = tiny_mission(3000 + seed, vehicles=vehicles, packages=packages, stations=rng.choice([1, 2]))
        if seed % 4 == 1:  # identical vehicles but for their names: one kind of n
            first = scenario.vehicles[0]
            scenario = dataclasses.replace(
                scenario, vehicles=tuple(dataclasses.replace(first, name=f"twin{i}") for i in range(vehicles)))
        if seed % 3 == 2:  # batteries that never need a station
            scenario = dataclasses.replace(scenario, vehicles=tuple(
                dataclasses.replace(v, energy_capacity=1e4, initial_energy=1e4) for v in scenario.vehicles))
        truth = fleet_optimum(scenario, lengths, max_stops=2)
        if math.isinf(truth):
            continue
        feasible += 1
        master = MasterBound(scenario, lengths, neighbours=rng.choice([0, 3]))
        found = master.run(0.0, truth * 1.2, None, tolerance=0.01)
        assert found.value <= truth + 1e-7, (seed, found.value, truth, found.tried)
        close += found.value >= 0.9 * truth
        for column in found.columns:  # the search's elementary columns: real routes, never faster than optimal
            if not column.elementary or column.relaxed:
                continue
            members = master.kinds[column.kind]
            picked = [scenario.packages[p] for p in sorted(column.counts())]
            alone = vehicle_optimum(scenario, scenario.vehicles[members[0]], picked, lengths, max_stops=2)
            assert alone <= column.duration + 1e-6, (seed, column, alone)
    assert feasible >= 4
    assert close >= feasible // 2  # a bound that means something, not just zero


def test_the_optimiser_keeps_the_column_bound_and_it_stays_below_the_optimum():
    """A 2 x 6 mission with recharges made 'big' (exact_load 2): after the route search, the column bound runs,
    is reported and kept, and never passes the optimum the threshold search then proves."""
    scenario, lengths, _ = random_fleet(2, 6, 1)
    options = FleetOptions(time_limit_s=None, exact_load=2, pad_clearance_s=0, relaxation_share=0, route_iterations=60)
    found = optimise_fleet(scenario, lengths, options=options)
    stats = found.reports[0]  # every package in every ng memory: close to the optimum (120.17 against 120.33)
    assert found.status == "optimal" and stats.column_bound > 0.97 * found.lower_bound
    assert stats.column_bound <= found.lower_bound + 1e-9


def test_with_a_deadline_and_without_the_cheap_columns_the_bound_stays_below_the_optimum():
    """Under a deadline (labelling makespans capped at a third of the time left, undecided ones only a ceiling
    for a while) and with the cheap columns off, the bound never passes the brute-force optimum either."""
    checked = 0
    for seed in range(3):
        scenario, lengths = tiny_mission(3100 + seed, vehicles=2, packages=3, stations=1)
        truth = fleet_optimum(scenario, lengths, max_stops=2)
        if math.isinf(truth):
            continue
        for moves in (True, False):
            found = MasterBound(scenario, lengths, moves=moves).run(0.0, truth * 1.3, time.monotonic() + 3.0)
            assert found.value <= truth + 1e-7, (seed, moves, found.value, truth, found.tried)
            checked += 1
    assert checked >= 4


def test_smoothed_prizes_and_the_loose_labelling_keep_the_bound_below_the_optimum():
    """Farley's bound holds for any prizes, so the smoothed prizes' proofs are proofs, and the loose labelling
    only adds columns: with both on (the default) or off, the bound never passes the brute-force optimum, and
    with them it is as close as without on most tiny fleets."""
    checked = same = 0
    for seed in range(3):
        scenario, lengths = tiny_mission(3200 + seed, vehicles=2, packages=3, stations=1 + seed % 2)
        truth = fleet_optimum(scenario, lengths, max_stops=2)
        if math.isinf(truth):
            continue
        values = {}
        for smoothing, loose in ((0.0, False), (0.5, True)):
            master = MasterBound(scenario, lengths, smoothing=smoothing, loose=loose)
            values[smoothing, loose] = found = master.run(0.0, truth * 1.2, None, tolerance=0.01)
            assert found.value <= truth + 1e-7, (seed, smoothing, loose, found.value, truth, found.tried)
        checked += 1
        same += values[0.5, True].value >= values[0.0, False].value * 0.99
    assert checked >= 2 and same >= checked - 1
