"""The column generation bound (activity/fleet/master.py) against brute force on tiny fleets: never above the
optimum, with and without recharges, identical and different vehicles; the columns are real routes."""

from __future__ import annotations

import dataclasses
import math
import random

from drake_mapp.activity.fleet.master import MasterBound
from drake_mapp.activity.fleet.optimiser import FleetOptions, optimise_fleet
from drake_mapp.testing.brute_force import fleet_optimum, vehicle_optimum
from drake_mapp.testing.builders import tiny_mission
from drake_mapp.testing.fleets import random_fleet


def test_the_bound_never_exceeds_the_brute_force_optimum_and_is_often_close():
    feasible = close = 0
    for seed in range(16):
        rng = random.Random(seed)
        vehicles, packages = rng.choice([(2, 2), (2, 3), (3, 3)])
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
        found = master.run(0.0, truth * 1.2, None, tolerance=0.001)
        assert found.value <= truth + 1e-7, (seed, found.value, truth, found.tried)
        close += found.value >= 0.9 * truth
        for column in found.columns:  # the search's elementary columns: real routes, never faster than optimal
            if not column.elementary or column.relaxed:
                continue
            members = master.kinds[column.kind]
            picked = [scenario.packages[p] for p in sorted(column.counts())]
            alone = vehicle_optimum(scenario, scenario.vehicles[members[0]], picked, lengths, max_stops=2)
            assert alone <= column.duration + 1e-6, (seed, column, alone)
    assert feasible >= 10
    assert close >= feasible // 2  # a bound that means something, not just zero


def test_the_optimiser_keeps_the_column_bound_on_a_big_mission_and_it_stays_below_its_plan():
    """A 2 x 14 mission (above exact_load a vehicle): the column bound is reported, kept, below the plan, and
    well above the routing relaxation's (0.67 of the plan on this mission)."""
    scenario, lengths, _ = random_fleet(2, 14, 0, recharge=False)
    options = FleetOptions(time_limit_s=3.0, relaxation_share=0.0, route_share=0.3, column_share=0.6)
    found = optimise_fleet(scenario, lengths, options=options)
    stats = found.reports[0]
    assert stats.column_bound > 0.75 * found.makespan and found.lower_bound >= stats.column_bound - 1e-9
    assert found.lower_bound <= found.makespan
