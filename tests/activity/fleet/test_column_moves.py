"""The column bound's cheap pricing (activity/fleet/column_moves.py): the routes it gives are real plans of their
packages (an independent replay accepts them, brute force is never slower), within the horizon, and worth more
than the price they had to beat."""

from __future__ import annotations

import dataclasses
import math
import random

from drake_mapp.activity.fleet.column_moves import ColumnMoves, elementary
from drake_mapp.activity.fleet.routes import RouteModel
from drake_mapp.testing.brute_force import vehicle_optimum
from drake_mapp.testing.builders import tiny_mission
from drake_mapp.testing.oracles import schedule_faults


def test_elementary_drops_second_pickups_and_packages_of_no_prize():
    assert elementary((0, 1, 2, 0, 3, 1)) == (0, 1, 2, 3)
    assert elementary((0, 2, 1, 3, 4, 5), [1.0, 0.0, 2.0]) == (0, 1, 4, 5)
    assert elementary(()) == ()


def test_its_routes_are_real_plans_within_the_horizon_worth_more_than_the_price():
    found = 0
    for seed in range(8):
        rng = random.Random(seed)
        scenario, lengths = tiny_mission(4000 + seed, vehicles=1, packages=4, stations=rng.choice([1, 2]))
        model = RouteModel(scenario, lengths, epsilon=0.0)
        moves, optimum = ColumnMoves(model), {}  # brute force, by set of packages
        full = model.value(0, tuple(s for p in range(4) for s in (2 * p, 2 * p + 1)))
        alone = model.value(0, (0, 1))
        if not (math.isfinite(full) and math.isfinite(alone)):
            continue
        for _ in range(3):
            prizes = [rng.choice([0.0, rng.uniform(0.1, 2.0)]) for _ in range(4)]
            horizon = rng.uniform(alone, full * 1.1)
            price = rng.uniform(0.0, 1.5)
            starts = [(0, 1), (0, 2, 1, 3, 0, 1), ()]  # the second picks package 0 up twice
            for stops, duration, prize in moves.improve(0, starts, prizes, price, horizon):
                found += 1
                picked = sorted({s >> 1 for s in stops})
                assert len(stops) == 2 * len(picked)  # each package picked up once and delivered
                assert abs(prize - sum(prizes[p] for p in picked)) < 1e-9 and prize > price
                assert duration <= horizon + 1e-9 and abs(duration - model.value(0, stops)) < 1e-9
                part = dataclasses.replace(scenario, packages=tuple(scenario.packages[p] for p in picked))
                renamed = {p: i for i, p in enumerate(picked)}  # the part's own package numbers
                own = tuple(2 * renamed[s >> 1] + (s & 1) for s in stops)
                schedule = RouteModel(part, lengths, epsilon=0.0).schedule(0, own)
                assert not schedule_faults(part, schedule, lengths), (seed, stops)
                assert max(a.end for a in schedule) <= duration + 1e-6
                if tuple(picked) not in optimum:
                    optimum[tuple(picked)] = vehicle_optimum(
                        scenario, scenario.vehicles[0], [scenario.packages[p] for p in picked], lengths, max_stops=2)
                assert optimum[tuple(picked)] <= duration + 1e-6, (seed, stops, optimum[tuple(picked)], duration)
    assert found >= 10  # it does find columns
