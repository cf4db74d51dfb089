"""The pricing search (activity/fleet/pricing.py) against brute force on tiny missions: its bound is never below
the most prize any real route within the horizon collects, and its elementary routes are real plans."""

from __future__ import annotations

import dataclasses
import itertools
import math
import random

from drake_mapp.activity.fleet.pricing import Pricer
from drake_mapp.activity.fleet.routes import RouteModel
from drake_mapp.testing.brute_force import vehicle_optimum
from drake_mapp.testing.builders import tiny_mission
from drake_mapp.testing.oracles import schedule_faults


def test_the_bound_is_never_below_the_best_real_route_and_its_routes_are_real():
    checked = tight = 0
    for seed in range(10):
        rng = random.Random(seed)
        scenario, lengths = tiny_mission(2000 + seed, vehicles=1, packages=3, stations=rng.choice([1, 2]))
        vehicle = scenario.vehicles[0]
        alone = _every_set_optimum(scenario, vehicle, lengths)
        finite = [value for value in alone.values() if math.isfinite(value)]
        if len(finite) < 2:
            continue
        pricer = Pricer(scenario, lengths, None, vehicle, neighbours=rng.choice([0, 2]))
        model = RouteModel(scenario, lengths, epsilon=0.0)
        for _ in range(3):
            prizes = [rng.choice([0.0, rng.uniform(0.1, 3.0)]) for _ in range(3)]
            horizon = rng.uniform(min(finite), max(finite) * 1.1)
            truth = max(sum(prizes[p] for p in subset) for subset, value in alone.items() if value <= horizon)
            priced = pricer.price(prizes, horizon)
            assert priced.exact
            assert priced.bound >= truth - 1e-9, (seed, prizes, horizon, priced.bound, truth)
            grid = pricer.relaxed(prizes, horizon)  # the completion bound alone: weaker, never below
            assert grid.bound >= priced.bound - 1e-9, (seed, grid.bound, priced.bound)
            for route in grid.routes:
                assert route.duration <= horizon + 1e-9 and route.prize <= grid.bound + 1e-9
            checked += 1
            tight += abs(priced.bound - truth) < 1e-9
            for route in priced.routes:
                assert route.duration <= horizon + 1e-9
                picked = tuple(sorted({s >> 1 for s in route.stops}))
                assert route.prize == sum(prizes[s >> 1] for s in route.stops if not s & 1)
                if not route.elementary:
                    continue
                # a real plan of those packages: never faster than their brute-force optimum, and it replays
                assert alone[picked] <= route.duration + 1e-6, (seed, route, alone[picked])
                if math.isfinite(model.value(0, route.stops)):
                    assert route.duration <= model.value(0, route.stops) + 1e-6
                    part = dataclasses.replace(scenario, packages=tuple(scenario.packages[p] for p in picked))
                    assert not schedule_faults(part, model.schedule(0, route.stops), lengths)
    assert checked >= 15 and tight >= checked // 2  # the relaxation is mostly exact on tiny missions


def test_a_horizon_shorter_than_flying_home_collects_nothing():
    scenario, lengths = tiny_mission(2100, vehicles=1, packages=2, stations=1)
    vehicle = scenario.vehicles[0]
    home = 0.0 if vehicle.start == vehicle.finish else lengths[vehicle.start, vehicle.finish] / vehicle.speed
    priced = Pricer(scenario, lengths, None, vehicle).price([1.0, 1.0], max(0.0, home - 1e-3))
    assert priced.exact and priced.bound == 0 and not priced.routes


def test_packages_between_the_same_places_carried_together_stay_within_both_bounds():
    """Two or three packages between the same two places, a vehicle that may carry two of them at once: both
    bounds are never below the best real route's prize (a grid DP that merged them into one job once failed)."""
    checked = 0
    for seed in range(6):
        rng = random.Random(seed)
        scenario, lengths = tiny_mission(2200 + seed, vehicles=1, packages=3, stations=1)
        first = scenario.packages[0]
        same = rng.choice([1, 2])  # packages 1 (and 2) between package 0's places
        packages = tuple(dataclasses.replace(p, origin=first.origin, destination=first.destination)
                         if 0 < i <= same else p for i, p in enumerate(scenario.packages))
        scenario = dataclasses.replace(scenario, packages=packages)
        vehicle = dataclasses.replace(scenario.vehicles[0], capacity=2)
        scenario = dataclasses.replace(scenario, vehicles=(vehicle,))
        alone = _every_set_optimum(scenario, vehicle, lengths)
        finite = [value for value in alone.values() if math.isfinite(value)]
        if len(finite) < 3:
            continue
        pricer = Pricer(scenario, lengths, None, vehicle, neighbours=2)
        for _ in range(3):
            prizes = [rng.uniform(0.1, 3.0) for _ in range(3)]
            horizon = rng.uniform(min(finite), max(finite) * 1.1)
            truth = max(sum(prizes[p] for p in subset) for subset, value in alone.items() if value <= horizon)
            grid, priced = pricer.relaxed(prizes, horizon), pricer.price(prizes, horizon)
            assert priced.exact and priced.bound >= truth - 1e-9, (seed, prizes, horizon, priced.bound, truth)
            assert grid.bound >= priced.bound - 1e-9, (seed, grid.bound, priced.bound)
            checked += 1
    assert checked >= 9


def _every_set_optimum(scenario, vehicle, lengths) -> dict[tuple[int, ...], float]:
    """Every set of the three packages: the brute-force optimum of the vehicle delivering exactly them."""
    alone = {}
    for size in range(4):
        for subset in itertools.combinations(range(3), size):
            chosen = [scenario.packages[p] for p in subset]
            alone[subset] = vehicle_optimum(scenario, vehicle, chosen, lengths, max_stops=2)
    return alone


def test_the_loose_labelling_finds_real_routes_within_the_exact_bound_and_claims_none():
    """The heuristic labelling (most promising label first, dominance blind to the memories) proves nothing:
    its routes are within the horizon, worth what they pick up, never above the exact labelling's bound, and
    it finds the best route's prize on most tiny missions."""
    checked = found = 0
    for seed in range(6):
        rng = random.Random(seed)
        scenario, lengths = tiny_mission(2400 + seed, vehicles=1, packages=3, stations=rng.choice([1, 2]))
        vehicle = scenario.vehicles[0]
        pricer = Pricer(scenario, lengths, None, vehicle, neighbours=rng.choice([0, 2]))
        for _ in range(3):
            prizes = [rng.uniform(0.1, 3.0) for _ in range(3)]
            horizon = rng.uniform(20.0, 120.0)
            exact, loose = pricer.price(prizes, horizon), pricer.price(prizes, horizon, loose=True)
            assert exact.exact and (not loose.exact or loose.labels == 0)  # exact only by the completion bound
            for route in loose.routes:
                assert route.duration <= horizon + 1e-9 and route.prize <= exact.bound + 1e-9
                assert route.prize == sum(prizes[s >> 1] for s in route.stops if not s & 1)
            checked += 1
            found += bool(loose.routes) and abs(loose.routes[0].prize - exact.bound) < 1e-9
    assert checked == 18 and found >= checked // 2
