"""The route search's destroy operators and their adaptive weights."""

from __future__ import annotations

import math
import random
import statistics

import numpy as np

from drake_mapp.activity.fleet.destroy import FIXED, OPERATORS, REACTION, SCORES, SEGMENT, Destroyers
from drake_mapp.testing.fleets import random_fleet


def _world(vehicles=3, packages=12, seed=0):
    """A random fleet's places as a matrix of straight-line flight times (speed 1), and routes dealing the
    packages round the vehicles, each picked up and delivered at once."""
    scenario, lengths, _ = random_fleet(vehicles, packages, seed)
    names = sorted({a for a, _ in lengths})
    index = {n: i for i, n in enumerate(names)}
    times = np.zeros((len(names), len(names)))
    for (a, b), length in lengths.items():
        times[index[a], index[b]] = length
    origins = [index[p.origin] for p in scenario.packages]
    targets = [index[p.destination] for p in scenario.packages]
    routes = [tuple(s for p in range(v, packages, vehicles) for s in (2 * p, 2 * p + 1)) for v in range(vehicles)]
    return scenario, lengths, times, origins, targets, routes


def _straight(scenario, lengths, v, route):
    """The route's flight time straight from the vehicle's start through its stops to its finish (speed 1)."""
    vehicle = scenario.vehicles[v]
    places = [vehicle.start, *(scenario.packages[s >> 1].origin if s % 2 == 0 else scenario.packages[s >> 1].destination
                                for s in route), vehicle.finish]
    return sum(lengths.get((a, b), 0.0) for a, b in zip(places, places[1:], strict=False) if a != b)


def test_every_operator_removes_distinct_packages_within_the_size_rule():
    scenario, lengths, times, origins, targets, routes = _world()
    values = [_straight(scenario, lengths, v, r) for v, r in enumerate(routes)]
    for adaptive, drawn in ((False, {name for name, _ in FIXED}), (True, set(OPERATORS))):
        destroyers = Destroyers(random.Random(0), times, origins, targets, len(routes), adaptive=adaptive)
        seen = set()
        for _ in range(300):
            removed, op = destroyers.remove(routes, values, lambda v, p: 1.0)
            seen.add(OPERATORS[op])
            assert len(set(removed)) == len(removed) and set(removed) <= set(range(12))
            assert 1 <= len(removed) <= 6  # at most half of the 12 packages
        assert seen == drawn


def test_the_worst_removal_takes_the_slowest_routes_costliest_packages_first():
    scenario, lengths, times, origins, targets, routes = _world()
    values = [_straight(scenario, lengths, v, r) for v, r in enumerate(routes)]

    def saving(v, p):  # computed here, apart from the route model
        return values[v] - _straight(scenario, lengths, v, tuple(s for s in routes[v] if s >> 1 != p))

    slowest = max(values)
    worth = {p: saving(v, p) - (slowest - values[v]) for v, r in enumerate(routes) for p in {s >> 1 for s in r}}
    destroyers = Destroyers(random.Random(1), times, origins, targets, len(routes), adaptive=True)
    destroyers.weights = [1.0 if name == "worst" else 0.0 for name in OPERATORS]
    firsts = [destroyers.remove(routes, values, saving)[0][0] for _ in range(200)]
    assert statistics.mode(firsts) == max(worth, key=worth.get)
    ranked = sorted(worth, key=worth.get, reverse=True)
    assert sum(ranked.index(p) < 3 for p in firsts) > 0.6 * len(firsts)  # the skewed draw favours the top


def test_related_removals_take_packages_nearer_each_other_than_random_ones():
    scenario, lengths, times, origins, targets, routes = _world(3, 30, 2)
    values = [1.0, 1.0, 1.0]
    destroyers = Destroyers(random.Random(2), times, origins, targets, len(routes), adaptive=True)

    def spread(name):
        destroyers.weights = [1.0 if n == name else 0.0 for n in OPERATORS]
        found = []
        for _ in range(100):
            removed, _ = destroyers.remove(routes, values, lambda v, p: 0.0)
            pairs = [(p, q) for p in removed for q in removed if p < q]
            if pairs:  # the test's own nearness: flights between the origins and between the destinations
                found.append(statistics.mean(times[origins[p], origins[q]] + times[targets[p], targets[q]]
                                             for p, q in pairs))
        return statistics.mean(found)

    far = spread("random")
    assert spread("related") < 0.8 * far
    assert spread("spread") < 0.9 * far


def test_the_weights_follow_the_scores_of_each_segment():
    _, _, times, origins, targets, _ = _world()
    destroyers = Destroyers(random.Random(3), times, origins, targets, 3, adaptive=True)
    best, rejected = OPERATORS.index("worst"), OPERATORS.index("random")
    for i in range(SEGMENT):
        destroyers.credit(best if i % 2 else rejected, "best" if i % 2 else "rejected")
    assert math.isclose(destroyers.weights[best], (1 - REACTION) + REACTION * SCORES["best"])
    assert destroyers.weights[rejected] < 1.0
    assert all(destroyers.weights[i] == 1.0 for i in range(len(OPERATORS)) if i not in (best, rejected))
    chosen = [destroyers._choose() for _ in range(2000)]
    share = chosen.count(best) / len(chosen)
    assert math.isclose(share, destroyers.weights[best] / sum(destroyers.weights), abs_tol=0.04)
