"""Brute-force optima of tiny missions, written apart from the planners they check.

Every order of the pickups and deliveries (each pickup before its delivery, never more on board than the
vehicle carries), every choice of recharge stops (up to ``max_stops`` visits to any stations, wherever the
vehicle carries nothing), and for the fleet every assignment of packages to vehicles. Between consecutive
stops a vehicle flies the shortest chain of flights (time and energy both grow with length), found by a
plain Floyd-Warshall over the table here.

How much to charge needs no enumeration: the rate is constant, so charging costs the same time wherever it
happens; with the stops fixed, the least energy to charge is ``max(0, flown - initial)``, and the plan is
possible exactly when the flights before the first stop need at most the initial energy and the flights
between two stops (or after the last) at most a full battery (charge at each stop just what the next
stretch needs: never more than a full battery, nothing left unused).
"""

from __future__ import annotations

import itertools
import math

from drake_mapp.scenario import Scenario


def _orders(packages, capacity):
    """Every sequence of (kind, index) events, pickup before delivery, load within capacity."""
    events = [("pickup", i) for i in range(len(packages))] + [("deliver", i) for i in range(len(packages))]
    for order in itertools.permutations(events):
        picked, load, fine = set(), 0, True
        for kind, i in order:
            if kind == "pickup":
                picked.add(i)
                load += 1
                if load > capacity:
                    fine = False
                    break
            else:
                if i not in picked:
                    fine = False
                    break
                load -= 1
        if fine:
            yield order


def _stop_choices(gaps: int, stations, max_stops: int):
    """For each empty gap, a tuple of stations visited there, at most max_stops visits in all."""
    per_gap = [()]
    for count in range(1, max_stops + 1):
        per_gap += list(itertools.product(stations, repeat=count))

    def rest(gaps: int, left: int):  # (the product's order, only the choices within the visits left)
        if gaps == 0:
            yield ()
            return
        for visits in per_gap:
            if len(visits) <= left:
                for tail in rest(gaps - 1, left - len(visits)):
                    yield (visits, *tail)

    yield from rest(gaps, max_stops)


def _shortest_chains(lengths):
    names = sorted({a for a, _ in lengths} | {b for _, b in lengths})
    best = {(a, b): (0.0 if a == b else lengths.get((a, b), math.inf)) for a in names for b in names}
    for k in names:
        for a in names:
            for b in names:
                if best[a, k] + best[k, b] < best[a, b]:
                    best[a, b] = best[a, k] + best[k, b]
    return best


def vehicle_optimum(scenario: Scenario, vehicle, packages, lengths, *, objective="makespan", max_stops=3):
    """The least makespan (or energy flown) of one vehicle delivering ``packages``, or inf."""
    stations = [r.name for r in scenario.regions_of_interest if r.kind == "recharge"]
    per_length = vehicle.energy_per_length
    lengths = _shortest_chains(lengths)

    def flight(a, b):
        return (0.0, 0.0) if a == b else (lengths[a, b] / vehicle.speed, per_length * lengths[a, b])

    best = math.inf
    for order in _orders(packages, vehicle.capacity):
        places = [packages[i].origin if kind == "pickup" else packages[i].destination for kind, i in order]
        work = sum(scenario.actions.pickup if kind == "pickup" else scenario.actions.deliver for kind, _ in order)
        # gaps where nothing is on board: before the first event and after each event that empties the vehicle
        load, empty_after = 0, [-1]
        for index, (kind, _) in enumerate(order):
            load += 1 if kind == "pickup" else -1
            if load == 0:
                empty_after.append(index)
        for choice in _stop_choices(len(empty_after), stations, max_stops):
            route = [("start", vehicle.start)]
            stops_at = dict(zip(empty_after, choice, strict=True))
            for s in stops_at.get(-1, ()):
                route.append(("stop", s))
            for index, place in enumerate(places):
                route.append(("event", place))
                for s in stops_at.get(index, ()):
                    route.append(("stop", s))
            route.append(("finish", vehicle.finish))
            seconds, flown, stretch, stretches = work, 0.0, 0.0, []
            for (_, a), (kind, b) in zip(route, route[1:], strict=False):
                t, e = flight(a, b)
                seconds, flown, stretch = seconds + t, flown + e, stretch + e
                if kind == "stop":
                    stretches.append(stretch)
                    stretch = 0.0
            stretches.append(stretch)
            first_ok = stretches[0] <= vehicle.initial_energy + 1e-9
            if not first_ok or any(s > vehicle.energy_capacity + 1e-9 for s in stretches[1:]):
                continue
            charge = max(0.0, flown - vehicle.initial_energy)
            value = seconds + charge / vehicle.recharge_rate if objective == "makespan" else flown
            best = min(best, value)
    return best


def fleet_optimum(scenario: Scenario, lengths, *, objective="makespan", max_stops=3, memo: dict | None = None):
    """The least makespan (slowest vehicle) or total energy over every assignment (places never full).
    ``memo``: filled with each vehicle's optimum by (vehicle, package indices), for a caller's own look-ups."""
    vehicles, packages = scenario.vehicles, scenario.packages
    memo = {} if memo is None else memo

    def alone(v, subset):
        if (v, subset) not in memo:
            chosen = [packages[i] for i in subset]
            memo[v, subset] = vehicle_optimum(
                scenario, vehicles[v], chosen, lengths, objective=objective, max_stops=max_stops
            )
        return memo[v, subset]

    best = math.inf
    for owners in itertools.product(range(len(vehicles)), repeat=len(packages)):
        values = [alone(v, tuple(i for i, o in enumerate(owners) if o == v)) for v in range(len(vehicles))]
        best = min(best, max(values) if objective == "makespan" else sum(values))
    return best
