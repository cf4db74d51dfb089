"""The route search: anytime and monotone, plans the replay accepts, no flight to a place where nothing happens."""

from __future__ import annotations

import math

from drake_mapp.activity.capacity import serialise_places
from drake_mapp.activity.fleet.assembly import without_idle_visits
from drake_mapp.activity.fleet.neighbourhood import RouteSearch
from drake_mapp.activity.fleet.optimiser import FleetOptions, optimise_fleet
from drake_mapp.activity.fleet.oracle import VehicleOracle
from drake_mapp.activity.fleet.routes import RouteModel
from drake_mapp.activity.schedule import replay
from drake_mapp.testing.fleets import random_fleet


def _idle(schedule, scenario):
    """Landings followed by another flight of the same vehicle, away from its finish (nothing done there)."""
    finish = {v.name: v.finish for v in scenario.vehicles}
    found = []
    for name in finish:
        own = sorted((a for a in schedule if a.vehicle == name), key=lambda a: a.start)
        for this, after in zip(own, own[1:], strict=False):
            if this.action == after.action == "navigate" and this.parameters[2] != finish[name]:
                found.append((name, this.parameters[1], this.parameters[2], after.parameters[2]))
    return found


def test_more_iterations_never_give_worse_routes_and_a_resumed_walk_is_the_longer_walk():
    """Seeded and counted in iterations: 30 iterations, then 60 more resumed (as the fleet optimiser does after the
    column bound), are the first 30 and the whole of a fresh 90-iteration walk, and no worse than the 30."""
    scenario, lengths, _ = random_fleet(2, 12, 0)
    search = RouteSearch(RouteModel(scenario, lengths), seed=0)
    first = search.run(iterations=30)
    resumed = search.resume(iterations=60)
    model = RouteModel(scenario, lengths)
    whole = RouteSearch(model, seed=0).run(iterations=90)
    assert first.iterations == 30 and resumed.iterations == whole.iterations == 90
    assert resumed.routes == whole.routes and resumed.value == whole.value
    assert first.improvements == tuple(x for x in whole.improvements if x[0] <= 30)  # the same walk
    assert whole.value <= first.value + 1e-9 and resumed.with_turns <= first.with_turns + 1e-9
    # the routes are a plan: the replay (apart from the route model) accepts them, once vehicles take turns
    parts = [a for v, route in enumerate(whole.routes) for a in model.schedule(v, route)]
    assert max(a.end for a in parts) <= whole.value + 0.001 * len(parts)
    checked = replay(scenario, serialise_places(scenario, parts).schedule, lengths)
    assert checked.ok, checked.violations


def test_the_optimiser_with_more_time_is_never_worse_and_reports_its_bound():
    scenario, lengths, _ = random_fleet(2, 14, 1)  # 7 packages a vehicle: the route search's missions
    # both budgets reach the route search; the longer run continues the walk. At 0.75 s and load 8 the route search
    # sometimes had no time left for an iteration; at 1 s and load 8, 0-2 iterations (once no plan at all)
    budgets = (1.5, 2.0)
    plans = [optimise_fleet(scenario, lengths, options=FleetOptions(time_limit_s=budget)) for budget in budgets]
    for plan in plans:
        assert plan.replay.ok, plan.replay.violations
        assert plan.lower_bound is not None and 0 < plan.lower_bound <= plan.makespan
        assert plan.reports[0].route_iterations > 0
    assert plans[1].makespan <= plans[0].makespan + 1e-6


def test_no_plan_flies_to_a_place_where_nothing_happens_where_the_old_chunking_did():
    scenario, lengths, _ = random_fleet(2, 20, 0, recharge=False)
    oracle = VehicleOracle(scenario, lengths, None, FleetOptions(time_limit_s=None), None)
    mask = 0xE5264  # nine packages for uav1, three at a time: a chunk ends at c3 and the next leaves it at once
    chunked, value = oracle._one_at_a_time(1, mask)
    assert _idle(chunked, scenario), "the old few-at-a-time plan no longer flies anywhere in vain"
    model = RouteModel(scenario, lengths)
    mended, mended_value = without_idle_visits(model, 1, chunked, value, "makespan")
    assert not _idle(mended, scenario) and mended_value < value
    assert sum(a.action in ("pickup", "deliver") for a in mended) == 2 * bin(mask).count("1")
    plan = optimise_fleet(scenario, lengths, options=FleetOptions(time_limit_s=1.0))
    assert plan.replay.ok and not _idle(plan.schedule, scenario)
    assert math.isfinite(plan.makespan)
