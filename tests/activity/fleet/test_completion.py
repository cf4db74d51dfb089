"""The pricing's completion bound (activity/fleet/completion.py) against brute force on tiny missions: from the
start it is never below the most prize a real route within the horizon collects, nor below the labelling's
bound, and its relaxed routes stay within the horizon and the bound."""

from __future__ import annotations

import itertools
import math
import random

import numpy as np

from drake_mapp.activity.fleet.completion import picks_each_once
from drake_mapp.activity.fleet.pricing import Pricer
from drake_mapp.testing.brute_force import vehicle_optimum
from drake_mapp.testing.builders import tiny_mission
from drake_mapp.testing.fleets import random_fleet


def test_the_completion_bound_is_never_below_the_best_real_route_nor_the_labelling():
    checked = 0
    for seed in range(6):
        rng = random.Random(seed)
        scenario, lengths = tiny_mission(2300 + seed, vehicles=1, packages=3, stations=rng.choice([1, 2]))
        vehicle = scenario.vehicles[0]
        alone = {subset: vehicle_optimum(scenario, vehicle, [scenario.packages[p] for p in subset], lengths,
                                         max_stops=2)
                 for size in range(4) for subset in itertools.combinations(range(3), size)}
        finite = [value for value in alone.values() if math.isfinite(value)]
        if len(finite) < 2:
            continue
        pricer = Pricer(scenario, lengths, None, vehicle, neighbours=2)
        for _ in range(3):
            prizes = [rng.choice([0.0, rng.uniform(0.1, 3.0)]) for _ in range(3)]
            horizon = rng.uniform(min(finite), max(finite) * 1.1)
            truth = max(sum(prizes[p] for p in subset) for subset, value in alone.items() if value <= horizon)
            grid = pricer.relaxed(prizes, horizon)
            ahead = pricer._completion(prizes, horizon)  # the bound of the first label: at the start, empty
            first = ahead(0.0, float(vehicle.initial_energy), pricer.start, 0)
            assert grid.bound >= truth - 1e-9 and first >= truth - 1e-9, (seed, prizes, horizon, grid.bound, truth)
            assert grid.bound >= pricer.price(prizes, horizon).bound - 1e-9
            for route in grid.routes:
                assert route.duration <= horizon + 1e-9 and route.prize <= grid.bound + 1e-9
                assert route.prize == sum(prizes[s >> 1] for s in route.stops if not s & 1)
                assert route.elementary == picks_each_once(route.stops)
            checked += 1
    assert checked >= 9


def test_picks_each_once_tells_a_second_pickup():
    assert picks_each_once((0, 1, 2, 3)) and picks_each_once(())
    assert not picks_each_once((0, 1, 0, 1)) and not picks_each_once((0, 2, 3, 1, 2, 3))


def test_the_grid_table_solves_its_recursion_at_every_state_and_step_the_late_ones_too():
    """The DP steps only the states some move reaches (and the start) and finishes the others (the stations, a
    package carried where no move leaves one) when first asked. Once all are finished, each value is the most of
    going home and each move's prize plus the value where it ends, as many steps earlier as it takes: checked
    state by state and step by step, with every package prized and with some at 0 (fewer states reached)."""
    scenario, lengths, _ = random_fleet(2, 8, 0)
    vehicle = scenario.vehicles[0]
    pricer = Pricer(scenario, lengths, None, vehicle)
    rng = random.Random(5)
    for horizon, share in ((45.0, 1.0), (90.0, 0.6)):
        prizes = [rng.uniform(0.1, 2.0) if rng.random() < share else 0.0 for _ in range(8)]
        ahead = pricer._completion(prizes, horizon)
        assert set(pricer.stations) <= ahead.pending  # no move ends at a station
        asked = {s: ahead(1.0, 30.0, s, 0) for s in pricer.stations}  # finished when first asked
        for state in sorted(ahead.pending):
            ahead._finish(state)
        table, (dst, prize), back, steps = ahead.table, ahead.moves[:2], ahead.back, ahead.steps
        src = np.repeat(np.arange(table.shape[0]), ahead.ends - ahead.cuts)
        before = np.arange(steps)[None, :] - back[:, None]
        moves = np.where(before >= 0, prize[:, None] + table[dst[:, None], np.maximum(before, 0)], -np.inf)
        expect = np.full(table.shape, -np.inf)
        np.maximum.at(expect, src, moves)
        for place in range(ahead.n):
            expect[place, ahead.home[place]:] = np.maximum(expect[place, ahead.home[place]:], 0.0)
        assert np.array_equal(expect, table)
        budget = ahead.limit - 1.0 + 30.0 / ahead.rate
        for station, value in asked.items():
            assert value == table[station, min(math.floor(budget / ahead.step), steps - 1)]
