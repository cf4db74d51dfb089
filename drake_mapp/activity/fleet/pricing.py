"""Pricing for the column generation bound: the most prize one vehicle can collect within a makespan.

Takes a scenario, the path lengths (optionally the energy table) and one vehicle (the representative of a
vehicle kind); :meth:`Pricer.price` takes a prize per package (the duals of the set-covering master,
:mod:`~drake_mapp.activity.fleet.master`) and a horizon T, and gives back a :class:`Pricing`: an upper bound on
the prize of every route of that vehicle that ends within T (each package's prize counted once per pickup),
and the best routes it met (stops ``2 p`` / ``2 p + 1`` as in :mod:`~drake_mapp.activity.fleet.routes`).

The search is a labelling (a resource-constrained longest path) over the model the exact single-vehicle search
solves (:mod:`~drake_mapp.activity.exact.search`): flights of length / speed, pickups and deliveries of the
scenario's durations, at most ``capacity`` on board, recharge only at a station with nothing on board, at the
recharge rate, up to the battery's capacity, with the same lazy recharge amounts (``headroom``: how much more
the vehicle could have charged at its last station; a flight the battery cannot cover draws its shortfall from
it, at shortfall / rate seconds). A label is (time, prize, energy, headroom, memory) at a place with a set of
packages on board; it dominates another at the same place and load when it is no later, has no less prize, no
less energy, no less energy + headroom and remembers no more. Three relaxations keep it a bound, never below the
true best (so the master's bound stays valid):

- between two stops the vehicle flies the cheapest chain of flights, its time and its energy each the least
  over all chains (:func:`~drake_mapp.activity.tables.cheapest_energy`); with nothing on board it may stop at any
  station in between, so every chain the real vehicle flies (through stations where it charges) is here too;
- elementarity is relaxed to ng-routes: a package may be picked up again unless it is in the label's memory,
  which after a pickup of p keeps what it held among p's ``neighbours`` nearest packages, and p (a real route
  never picks a package up twice, so it is always among them);
- station capacity, pad clearance and flight exclusions (they only add waits) are dropped.

Packages of no prize are never picked up (dropping one from a route keeps it a route, no later, same prize),
so the bound is exact for ng-routes when the search ends; past ``max_labels`` it stops and says so
(``exact=False``: no bound is claimed).
"""

from __future__ import annotations

import heapq
import itertools
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass

from drake_mapp.activity.fleet.completion import Completion, PricedRoute, picks_each_once
from drake_mapp.activity.tables import Lengths, cheapest_energy, vehicle_flights
from drake_mapp.scenario import Scenario, Vehicle

_EPS = 1e-9


@dataclass(frozen=True)
class Pricing:
    """What one pricing search proved and met."""

    bound: float
    """No route of the vehicle within the horizon collects more prize (when the search stopped early: the
    completion bound's, inf without one)."""
    routes: tuple[PricedRoute, ...]
    """The best routes met, most prize first (at most ``keep``; each within the horizon)."""
    exact: bool
    """The search ended: ``bound`` is the most prize of an ng-route (and at least the floor)."""
    labels: int


class Pricer:
    """The pricing search for one vehicle (its kind's representative) of a scenario."""

    def __init__(self, scenario: Scenario, lengths: Lengths, energies: Lengths | None, vehicle: Vehicle, *,
                 neighbours: int = 8, step: float = 0.5):
        names = list(scenario.roi_names)
        self.index = {name: i for i, name in enumerate(names)}
        times, spent = vehicle_flights(vehicle, lengths, energies)
        chain_t, chain_e = cheapest_energy(times, names), cheapest_energy(spent, names)
        n = len(names)
        self.time = [[0.0 if a == b else chain_t[names[a], names[b]] for b in range(n)] for a in range(n)]
        self.energy = [[0.0 if a == b else chain_e[names[a], names[b]] for b in range(n)] for a in range(n)]
        self.vehicle = vehicle
        self.step = step  # seconds a step of the completion bound's grid
        self.start, self.finish = self.index[vehicle.start], self.index[vehicle.finish]
        self.stations = [self.index[r.name] for r in scenario.regions_of_interest if r.kind == "recharge"]
        self.station_set = set(self.stations)
        self.origin = [self.index[p.origin] for p in scenario.packages]
        self.destination = [self.index[p.destination] for p in scenario.packages]
        self.service = (scenario.actions.pickup, scenario.actions.deliver)
        count = len(scenario.packages)
        self.memory = []  # after a pickup of p the memory keeps only these packages (p's nearest, and p)
        for p in range(count):
            def apart(q, p=p):
                return (self.time[self.origin[p]][self.origin[q]] + self.time[self.destination[p]][self.destination[q]])
            nearest = sorted((q for q in range(count) if q != p), key=apart)[:neighbours]
            self.memory.append(sum(1 << q for q in (p, *nearest)))
        self._rest: dict[tuple[int, int], float] = {}
        rates = [spent[k] / times[k] for k in times if times[k] > 0]
        self.per_second = max(rates, default=0.0)  # the most energy a second of flight takes
        self.free = False  # set per horizon: no route within it can empty the battery (energy is then left out)
        self._last: tuple[tuple, Completion] | None = None

    def rest(self, place: int, onboard: int) -> float:
        """The least time to deliver what is on board and reach the finish (no recharge: a lower bound)."""
        key = (place, onboard)
        if key not in self._rest:
            carried = [p for p in range(len(self.origin)) if onboard >> p & 1]
            best = math.inf
            for order in itertools.permutations(carried):
                here, clock = place, 0.0
                for p in order:
                    clock += self.time[here][self.destination[p]] + self.service[1]
                    here = self.destination[p]
                best = min(best, clock + self.time[here][self.finish])
            self._rest[key] = best
        return self._rest[key]

    def fly(self, label, target: int):
        """(time, energy, headroom) after flying from the label's place to ``target``; None if the battery
        and its headroom cannot cover it."""
        clock, _, energy, headroom, _, place = label[:6]
        if self.free:
            return clock + self.time[place][target], energy, headroom
        need = self.energy[place][target]
        shortfall = need - energy
        if shortfall > 0:
            if shortfall > headroom + _EPS:
                return None
            return clock + shortfall / self.vehicle.recharge_rate + self.time[place][target], 0.0, headroom - shortfall
        return clock + self.time[place][target], energy - need, headroom

    def _completion(self, prizes: Sequence[float], horizon: float) -> Completion:
        """The completion bound for these prizes and horizon (the last one is kept: the master asks the grid
        and the labelling about the same prizes)."""
        key = (tuple(float(prize) for prize in prizes), float(horizon))
        if self._last is None or self._last[0] != key:
            # a battery that no route within the horizon can empty is left out (every label has the same energy)
            self.free = self.vehicle.initial_energy >= self.per_second * horizon + _EPS
            self._last = key, Completion(self, prizes, [p for p, prize in enumerate(prizes) if prize > _EPS],
                                          horizon * (1 + 1e-12) + _EPS)
        self.free = self._last[1].free
        return self._last[1]

    def relaxed(self, prizes: Sequence[float], horizon: float, *, keep: int = 8) -> Pricing:
        """The completion bound alone (a grid DP, fast, weaker than :meth:`price`; see
        :class:`~drake_mapp.activity.fleet.completion.Completion`) and its relaxed routes of the most prize (from
        its ``keep`` best first moves)."""
        ahead = self._completion(prizes, horizon)
        return Pricing(ahead.bound, tuple(ahead.routes(keep)), ahead.table is not None, 0)

    def price(self, prizes: Sequence[float], horizon: float, *, max_labels: int = 200_000, keep: int = 8,
              stop: float | None = None, floor: float = 0.0, loose: bool = False) -> Pricing:
        """The most prize a route within ``horizon`` seconds collects, and the best routes met (see the module);
        past ``max_labels`` labels or the time ``stop`` (monotonic seconds) it gives up its bound (``exact=False``).

        ``floor``: routes of at most this prize are of no interest; labels that cannot pass it (nor the
        ``keep``-th best route met) by the completion bound (:class:`~drake_mapp.activity.fleet.completion.
        Completion`) are cut, and the bound is then at least ``floor``.

        ``loose``: a heuristic to find columns fast, proving nothing (``exact=False``, unless the completion bound
        alone cannot pass the floor): the most promising label first (its prize and completion bound), dominance
        blind to the memories, done once ``keep`` routes above the floor are met or after ``max_labels``."""
        vehicle, capacity = self.vehicle, self.vehicle.capacity
        battery = vehicle.energy_capacity
        worth = [p for p, prize in enumerate(prizes) if prize > _EPS]
        limit = horizon * (1 + 1e-12) + _EPS
        cut = floor
        stations, station_set, finish = self.stations, self.station_set, self.finish
        ahead = self._completion(prizes, horizon)
        if ahead.bound <= floor + _EPS:  # nothing can pass the floor: no search needed
            return Pricing(max(ahead.bound, floor), (), True, 0)
        fronts: dict[tuple[int, int], list] = {}
        rests = self._rest  # (the least time to finish from a place and load, computed once)
        heap: list = []
        counter = itertools.count()
        done: list[tuple[float, float, int, tuple]] = []  # (prize, -time, tie, stops as a linked list)
        best = 0.0
        created = above = 0

        def push(clock, prize, energy, headroom, memory, place, onboard, trail):
            nonlocal created
            if not onboard and place in station_set and battery - energy > headroom:
                headroom = battery - energy  # nothing on board at a station: it may charge up to a full battery
            key = (place, onboard)
            least = rests.get(key)
            if clock + (least if least is not None else self.rest(place, onboard)) > limit:
                return
            potential = prize + ahead(clock, energy, place, onboard)
            if potential <= cut + _EPS:
                return  # it cannot pass the floor nor the routes kept
            front = fronts.get(key, ())
            for o in front:  # popped before: never later (but in the loose search, by its clock)
                if (o[1] >= prize - _EPS and o[2] >= energy - _EPS and o[2] + o[3] >= energy + headroom - _EPS
                        and (o[0] <= clock + _EPS if loose else not o[4] & ~memory)):
                    return
            created += 1  # (at its pop, only the front's labels since this push are left to compare with)
            heapq.heappush(heap, (-potential if loose else clock, next(counter), potential, len(front),
                                  (clock, prize, energy, headroom, memory, place, onboard, trail)))

        push(0.0, 0.0, float(vehicle.initial_energy), 0.0, 0, self.start, 0, None)
        popped = 0
        while heap:
            popped += 1
            if created > max_labels or (stop is not None and popped & 255 == 0 and time.monotonic() > stop):
                return Pricing(max(ahead.bound, floor), self._routes(done, keep), False, created)
            _, _, potential, seen, label = heapq.heappop(heap)
            if potential <= cut + _EPS:
                continue  # the cut rose since it was pushed
            clock, prize, energy, headroom, memory, place, onboard, trail = label
            front = fronts.setdefault((place, onboard), [])
            if any(o[1] >= prize - _EPS and o[2] >= energy - _EPS and o[2] + o[3] >= energy + headroom - _EPS
                   and (o[0] <= clock + _EPS if loose else not o[4] & ~memory)
                   for o in (front if loose else itertools.islice(front, seen, None))):
                continue
            front.append(label)
            if not onboard:
                ended = self.fly(label, finish)
                if ended is not None and ended[0] <= limit:
                    best = max(best, prize)
                    heapq.heappush(done, (prize, -ended[0], next(counter), trail))
                    if loose:
                        above += prize > floor + _EPS
                        if above >= keep:
                            break
                    if len(done) > 4 * keep:  # room for one order of stops met more than once
                        heapq.heappop(done)
                        cut = max(cut, done[0][0])
                for s in stations:
                    if s != place:
                        flown = self.fly(label, s)
                        if flown is not None:
                            push(flown[0], prize, flown[1], flown[2], memory, s, 0, trail)
            for p in range(len(self.origin)) if onboard else ():  # deliveries
                if onboard >> p & 1:
                    flown = self.fly(label, self.destination[p])
                    if flown is not None:
                        push(flown[0] + self.service[1], prize, flown[1], flown[2], memory, self.destination[p],
                             onboard & ~(1 << p), (2 * p + 1, trail))
            if onboard.bit_count() < capacity:
                for p in worth:  # pickups of packages with a prize, not on board, not remembered
                    if (onboard | memory) >> p & 1:
                        continue
                    flown = self.fly(label, self.origin[p])
                    if flown is not None:
                        push(flown[0] + self.service[0], prize + prizes[p], flown[1], flown[2],
                             (memory & self.memory[p]) | 1 << p, self.origin[p], onboard | 1 << p, (2 * p, trail))
        return Pricing(max(best, floor), self._routes(done, keep), not loose, created)

    def _routes(self, done, keep: int) -> tuple[PricedRoute, ...]:
        """The completed routes, most prize first, each order of stops once (at its shortest)."""
        found, seen = [], set()
        for prize, negative_time, _, trail in sorted(done, reverse=True):
            stops = []
            while trail is not None:
                stop, trail = trail
                stops.append(stop)
            stops = tuple(reversed(stops))
            if stops in seen:
                continue
            seen.add(stops)
            found.append(PricedRoute(stops, -negative_time, prize, picks_each_once(stops)))
        return tuple(found[:keep])
