"""Recombining pooled routes (activity/fleet/recombine.py): the MILP's plan is the best choice of pooled routes (as a
search over every choice finds), delivers each package once, and the replay accepts it."""

from __future__ import annotations

import math

from drake_mapp.activity.capacity import serialise_places
from drake_mapp.activity.fleet.neighbourhood import RouteSearch
from drake_mapp.activity.fleet.recombine import RoutePool, mask_of, recombine
from drake_mapp.activity.fleet.routes import RouteModel
from drake_mapp.activity.schedule import replay
from drake_mapp.testing.fleets import random_fleet


def _filled_pool(vehicles, packages, seed, iterations=80):
    scenario, lengths, _ = random_fleet(vehicles, packages, seed)
    model = RouteModel(scenario, lengths)
    pool = RoutePool(model)
    found = RouteSearch(model, seed=seed, pool=pool).run(iterations=iterations)
    return scenario, lengths, model, pool, found


def _every_choice(pool, vehicles, count):
    """The least makespan over every choice of one pooled route per vehicle that delivers each package once
    (a depth-first search over the vehicles, apart from the MILP)."""
    full = (1 << count) - 1
    own = [[(value, mask) for (kind, mask), (value, _) in pool.best.items() if kind == pool.model.kinds[v]]
           for v in range(vehicles)]
    best = math.inf

    def walk(v, covered, worst):
        nonlocal best
        if worst >= best:
            return
        if v == vehicles:
            if covered == full:
                best = worst
            return
        for value, mask in own[v]:
            if not covered & mask:
                walk(v + 1, covered | mask, max(worst, value))

    walk(0, 0, 0.0)
    return best


def _delivers_each_once(routes, count):
    picked = sorted(s >> 1 for route in routes for s in route if not s & 1)
    dropped = sorted(s >> 1 for route in routes for s in route if s & 1)
    return picked == dropped == list(range(count))


def test_the_recombined_plan_is_the_best_choice_of_pooled_routes_and_the_replay_accepts_it():
    checked = 0
    for seed in range(4):
        scenario, lengths, model, pool, found = _filled_pool(3, 6, seed)
        truth = _every_choice(pool, 3, 6)
        got = recombine(pool, time_limit_s=30.0)
        assert got is not None and math.isfinite(truth)
        assert abs(got.value - truth) < 1e-6, (seed, got.value, truth)
        assert got.value <= found.value + 1e-9  # the walk's own routes are a choice in the pool
        assert _delivers_each_once(got.routes, 6)
        assert abs(max(model.value(v, r) for v, r in enumerate(got.routes)) - got.value) < 1e-9
        schedule = [a for v, route in enumerate(got.routes) for a in model.schedule(v, route)]
        checked_plan = replay(scenario, serialise_places(scenario, schedule).schedule, lengths)
        assert checked_plan.ok, checked_plan.violations
        # below the best choice there is none
        assert recombine(pool, below=truth, time_limit_s=30.0) is None
        checked += 1
    assert checked == 4


def test_a_cover_shares_no_package_once_unshared_and_is_no_worse_than_the_partition():
    for seed in range(3):
        _, _, model, pool, _ = _filled_pool(3, 9, seed, iterations=60)
        partition = recombine(pool, time_limit_s=30.0)
        cover = recombine(pool, time_limit_s=30.0, cover=True)
        assert partition is not None and cover is not None
        assert _delivers_each_once(cover.routes, 9)
        assert cover.value <= partition.value + 1e-9, (seed, cover.value, partition.value)
        assert abs(max(model.value(v, r) for v, r in enumerate(cover.routes)) - cover.value) < 1e-9


def test_the_pool_keeps_the_best_route_of_each_set():
    scenario, lengths, _ = random_fleet(2, 4, 0)
    model = RouteModel(scenario, lengths)
    pool = RoutePool(model)
    slow, fast = (0, 2, 1, 3), (0, 1, 2, 3)  # packages 0 and 1 carried together, or one after the other
    values = {route: model.value(0, route) for route in (slow, fast)}
    assert all(math.isfinite(x) for x in values.values()) and values[slow] != values[fast]
    for route in (slow, fast, slow):
        pool.add(0, route)
    best = min(values, key=values.get)
    assert pool.best[model.kinds[0], mask_of(best)] == (values[best], best)
    assert pool.best[model.kinds[0], 0][1] == ()  # an idle vehicle is always a choice


def test_a_walk_with_a_pool_is_the_same_walk_and_its_plan_no_worse():
    """The route search recombines its pool every hundred iterations beside the walk (twice here): the walk is the
    one it makes without a pool, and the plan it gives is the better of the walk's best and the recombined one."""
    scenario, lengths, _ = random_fleet(3, 9, 1)
    plain = RouteSearch(RouteModel(scenario, lengths), seed=3)
    model = RouteModel(scenario, lengths)
    pooled = RouteSearch(model, seed=3, pool=RoutePool(model))
    alone, both = plain.run(iterations=200), pooled.run(iterations=200)
    assert pooled._walk.best_routes == plain._walk.best_routes and pooled.rng.random() == plain.rng.random()
    assert both.value <= alone.value + 1e-9
    # each improvement reported is a new best of the search's, the walk's or the pool's: they only go down
    assert all(later[1] < earlier[1] for earlier, later in zip(both.improvements, both.improvements[1:], strict=False))
    assert _delivers_each_once(both.routes, 9)
    assert abs(max(model.value(v, r) for v, r in enumerate(both.routes)) - both.value) < 1e-9
