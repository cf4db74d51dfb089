"""Routes: a vehicle's order of pickups and deliveries, timed with the recharges it needs, for the route search.

Takes a scenario, the path lengths (optionally the energy table) and, per vehicle, a route: a sequence of
stops, each ``2 p`` (pick up package ``p``) or ``2 p + 1`` (deliver it), and gives back
(:class:`RouteModel`): the route's value (seconds until its last action ends, or the energy it flies) in the
planning model the replay checks (:mod:`drake_mapp.activity.model.problem`): flights of length / speed, the
scenario's pickup and delivery durations, at most ``capacity`` on board, a flight's whole energy at its start,
recharge only at a station with nothing on board, at the recharge rate, up to the battery's capacity; ``inf``
when no recharge plan flies it. :meth:`RouteModel.schedule` gives its timed actions.

Between two stops (and from the start, and to the finish) the vehicle flies straight, or, with nothing on
board, through one station where it may charge. Recharge amounts are decided lazily, as in the exact search
(:mod:`drake_mapp.activity.exact.search`): ``headroom`` is how much more the vehicle could have charged at its
last station, and a flight the battery cannot cover draws its shortfall from it (shortfall / rate seconds).
Labels (time, energy, headroom) are kept Pareto-optimal per stop, so for its order of stops (and at most one
station between two of them) the timing is optimal. A route flies only to places where it acts (a pickup, a
delivery, a recharge, its finish): no flight leads to a place where nothing happens.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from drake_mapp.activity.exact.search import lazy_charges
from drake_mapp.activity.schedule import ScheduledAction
from drake_mapp.activity.tables import Lengths, vehicle_flights, vehicle_kind
from drake_mapp.scenario import Scenario

_EPS = 1e-9
_NONE: dict = {}
"""No flights from a place (the legs of a place without any)."""


class RouteModel:
    """Values and schedules of routes (tuples of stops ``2 p`` / ``2 p + 1``), memoised per vehicle kind."""

    def __init__(self, scenario: Scenario, lengths: Lengths, energies: Lengths | None = None, *,
                 objective: str = "makespan", epsilon: float = 0.001):
        self.scenario, self.by_energy, self.epsilon = scenario, objective == "energy", epsilon
        self.stations = [r.name for r in scenario.regions_of_interest if r.kind == "recharge"]
        self.packages = scenario.packages
        self.places = [(p.origin, p.destination) for p in scenario.packages]
        self.service = (scenario.actions.pickup, scenario.actions.deliver)
        kinds: dict[tuple, int] = {}  # each vehicle's kind as a number: vehicles equal but for names share values
        self.kinds = [kinds.setdefault(vehicle_kind(v), len(kinds)) for v in scenario.vehicles]
        self.tables: dict[int, tuple[dict, dict]] = {}
        for vehicle, kind in zip(scenario.vehicles, self.kinds, strict=True):
            if kind not in self.tables:
                self.tables[kind] = vehicle_flights(vehicle, lengths, energies)
        self.flights = [self.tables[kind] for kind in self.kinds]
        legs: dict[int, dict[str, dict[str, tuple[float, float]]]] = {}  # per kind: a -> b -> (seconds, energy)
        for kind, (times, spent) in self.tables.items():
            legs[kind] = {}
            for (a, b), seconds in times.items():
                legs[kind].setdefault(a, {})[b] = (seconds, spent[a, b])
        self.legs = [legs[kind] for kind in self.kinds]
        self.station_set = set(self.stations)
        self.memo: dict[tuple, float] = {}
        self.prefixes: dict[tuple, list] = {}
        self.straights: dict[tuple, tuple[float, float]] = {}
        self.evaluations = 0

    def place(self, stop: int) -> str:
        return self.places[stop >> 1][stop & 1]

    def flight_time(self, v: int, a: str, b: str) -> float:
        """Seconds from a to b flown straight (0 when a is b; inf without a flight)."""
        return 0.0 if a == b else self.flights[v][0].get((a, b), math.inf)

    def value(self, v: int, stops: Sequence[int], *, base: Sequence[int] | None = None, same: int = 0,
              charges: bool = False) -> float:
        """The route's least makespan (or energy) with the recharges it needs; inf when it cannot be flown.

        ``base``: a route whose first ``same`` stops this one shares (its timing up to there is reused);
        ``charges``: the caller knows the route, flown straight, needs more than the initial energy (so the
        labels are set going at once, not after the flights straight are summed)."""
        key = (self.kinds[v], tuple(stops))
        if key not in self.memo:
            found = None if charges else self._direct(v, key[1])
            if found is None:
                state = self._state(v, tuple(base), same) if base is not None and same else self._start(v)
                for stop in key[1][same if base is not None else 0:]:
                    state = self._step(v, state, stop)
                    if state is None:
                        break
                found = None if state is None else self._finish(v, state)
                found = math.inf if found is None else (found[1] if self.by_energy else found[0])
            self.memo[key] = found
        return self.memo[key]

    def schedule(self, v: int, stops: Sequence[int]) -> list[ScheduledAction]:
        """The route's timed actions (``epsilon`` between consecutive ones), with its vehicle's name."""
        state = self._start(v)
        for stop in stops:
            state = state and self._step(v, state, stop)
        found = state and self._finish(v, state)
        if not found:
            raise ValueError(f"route {tuple(stops)} of {self.scenario.vehicles[v].name} cannot be flown")
        return self._timed(v, found[4])

    def totals(self, v: int, stops: Sequence[int]) -> tuple[float, float]:
        """(seconds, energy) of the route flown straight, recharges aside ((inf, inf) when the stops break the
        capacity or the order of a pickup and its delivery, or a flight is missing)."""
        key = (self.kinds[v], tuple(stops))
        if key not in self.straights:
            self.straights[key] = self._totals(v, key[1])
        return self.straights[key]

    def _direct(self, v: int, stops: tuple[int, ...]) -> float | None:
        """The value when the route needs no recharge at all (flown straight on the initial energy), else None
        (inf when the stops break the capacity or the order of a pickup and its delivery)."""
        found = self._totals(v, stops)
        if found is None or math.isinf(found[0]):
            return math.inf
        if found[1] <= self.scenario.vehicles[v].initial_energy + _EPS:
            return found[1] if self.by_energy else found[0]
        return None

    def _totals(self, v: int, stops: tuple[int, ...]) -> tuple[float, float] | None:
        """(seconds, energy) of the route flown straight, ((inf, inf) if the stops break the capacity or the order
        of a pickup and its delivery, or a flight is missing)."""
        self.evaluations += 1
        vehicle = self.scenario.vehicles[v]
        times, spent = self.flights[v]
        here, clock, energy, onboard = vehicle.start, 0.0, 0.0, set()
        for stop in (*stops, None):
            there = vehicle.finish if stop is None else self.place(stop)
            if there != here:
                if (here, there) not in times:
                    return math.inf, math.inf
                clock += times[here, there]
                energy += spent[here, there]
                here = there
            if stop is None:
                break
            p = stop >> 1
            if stop & 1:
                if p not in onboard:
                    return math.inf, math.inf
                onboard.discard(p)
            elif p in onboard or len(onboard) >= vehicle.capacity:
                return math.inf, math.inf
            else:
                onboard.add(p)
            clock += self.service[stop & 1]
        if onboard or len(stops) != 2 * len({s >> 1 for s in stops}):
            return math.inf, math.inf
        return clock, energy

    def _state(self, v: int, route: tuple[int, ...], count: int):
        """The labels after the first ``count`` stops of ``route`` (kept for the route's later insertions)."""
        key = (self.kinds[v], route)
        states = self.prefixes.get(key)
        if states is None:
            if len(self.prefixes) > 4096:
                self.prefixes.clear()
            states = self.prefixes[key] = [self._start(v)]
        while len(states) <= count:
            states.append(states[-1] and self._step(v, states[-1], route[len(states) - 1]))
        return states[count]

    # a state: (labels, packages on board); a label: (time, spent, energy, headroom, moves as a linked list, place)

    def _settle(self, v: int, label, load: int):
        """At a station with nothing on board the vehicle may charge there: headroom to a full battery."""
        capacity = self.scenario.vehicles[v].energy_capacity
        if load == 0 and label[5] in self.station_set and capacity - label[2] > label[3]:
            return (label[0], label[1], label[2], capacity - label[2], label[4], label[5])
        return label

    def _start(self, v: int):
        vehicle = self.scenario.vehicles[v]
        return [self._settle(v, (0.0, 0.0, float(vehicle.initial_energy), 0.0, None, vehicle.start), 0)], frozenset()

    def _arrive(self, v: int, front, load: int, target: str):
        """The labels at ``target``: flown straight, or through a station (charging there) when nothing is on
        board (the settling of :meth:`_settle` written out: the route search's inner loop)."""
        legs = self.legs[v]
        vehicle = self.scenario.vehicles[v]
        rate, capacity = vehicle.recharge_rate, vehicle.energy_capacity
        stations = () if load else self.stations
        arrived = []
        for label in front:
            a = label[5]
            if a == target:
                arrived.append(label)
            else:
                leg = legs.get(a, _NONE).get(target)
                if leg is not None:
                    found = _fly(label, a, target, leg, rate)
                    if found is not None:
                        arrived.append(found)
            for s in stations:
                if s == a or s == target:
                    continue
                leg = legs.get(a, _NONE).get(s)
                if leg is None:
                    continue
                through = _fly(label, a, s, leg, rate)
                if through is None:
                    continue
                if capacity - through[2] > through[3]:
                    through = (through[0], through[1], through[2], capacity - through[2], through[4], s)
                leg = legs.get(s, _NONE).get(target)
                if leg is not None:
                    found = _fly(through, s, target, leg, rate)
                    if found is not None:
                        arrived.append(found)
        if not load and target in self.station_set:
            arrived = [x if not capacity - x[2] > x[3] else (x[0], x[1], x[2], capacity - x[2], x[4], x[5])
                       for x in arrived]
        return _pareto(arrived, self.by_energy)

    def _step(self, v: int, state, stop: int):
        """The state after flying to the stop and doing it (None: no label survives, or the stop is not allowed)."""
        front, onboard = state
        p, delivering = stop >> 1, stop & 1
        if delivering and p not in onboard:
            return None
        if not delivering and (p in onboard or len(onboard) >= self.scenario.vehicles[v].capacity):
            return None
        target = self.places[p][delivering]
        front = self._arrive(v, front, len(onboard), target)
        if not front:
            return None
        onboard = onboard - {p} if delivering else onboard | {p}
        action, duration = ("deliver" if delivering else "pickup"), self.service[delivering]
        move = (action, self.packages[p].name, target)
        done = [(x[0] + duration, x[1], x[2], x[3], (x[4], move), target) for x in front]
        if onboard or target not in self.station_set:
            return done, onboard
        return [self._settle(v, x, 0) for x in done], onboard

    def _finish(self, v: int, state):
        """The best label at the vehicle's finish, or None."""
        front, onboard = state
        if onboard:
            return None
        front = self._arrive(v, front, 0, self.scenario.vehicles[v].finish)
        if not front:
            return None
        key = 1 if self.by_energy else 0
        return min(front, key=lambda x: (x[key], x[1 - key]))

    def _timed(self, v: int, moves) -> list[ScheduledAction]:
        """The moves as timed actions, with the recharges the lazy draws imply (at the last chargeable stop)."""
        vehicle = self.scenario.vehicles[v]
        times, spent = self.flights[v]
        order = []
        while moves is not None:
            moves, move = moves
            order.append(move)
        order.reverse()
        stations = set(self.stations)
        charge = lazy_charges(order, vehicle.start, vehicle.initial_energy, spent, stations)
        name, out, now = vehicle.name, [], 0.0

        def add(action, parameters, duration):
            nonlocal now
            if out:
                now += self.epsilon
            out.append(ScheduledAction(start=now, duration=duration, action=action, parameters=(name, *parameters)))
            now += duration

        if charge.get(-1, 0.0) > 0:
            add("recharge", (vehicle.start,), charge[-1] / vehicle.recharge_rate)
        for index, move in enumerate(order):
            if move[0] == "navigate":
                add("navigate", move[1:], times[move[1], move[2]])
                here = move[2]
            else:
                add(move[0], move[1:], self.service[move[0] == "deliver"])
                here = move[2]
            if charge.get(index, 0.0) > 0:
                add("recharge", (here,), charge[index] / vehicle.recharge_rate)
        return out


def _fly(label, a: str, b: str, leg: tuple[float, float], rate: float):
    """The label (at ``a``) after the flight ``leg`` (seconds, energy) to ``b``, drawing what the battery lacks from
    its headroom (at the recharge rate); None when the headroom cannot cover it."""
    need = leg[1]
    shortfall = max(0.0, need - label[2])
    if shortfall > label[3] + _EPS:
        return None
    wait = shortfall / rate if shortfall > 0 else 0.0
    return (label[0] + wait + leg[0], label[1] + need, label[2] + shortfall - need, label[3] - shortfall,
            (label[4], ("navigate", a, b)), b)


def _pareto(labels, by_energy: bool):
    """Labels no other beats in time (energy spent, with ``by_energy``), energy and energy + headroom."""
    if len(labels) < 2:
        return labels
    key = 1 if by_energy else 0
    labels.sort(key=lambda x: (x[key], -x[2], -(x[2] + x[3])))
    kept = []
    for x in labels:
        energy, reach = x[2] - _EPS, x[2] + x[3] - _EPS
        for o in kept:
            if o[2] >= energy and o[2] + o[3] >= reach:
                break
        else:
            kept.append(x)
    return kept


def route_of(schedule: Sequence[ScheduledAction], scenario: Scenario) -> tuple[int, ...]:
    """The stops of one vehicle's schedule, in order (its pickups and deliveries; flights and recharges dropped)."""
    index = {p.name: i for i, p in enumerate(scenario.packages)}
    ordered = sorted((a for a in schedule if a.action in ("pickup", "deliver")), key=lambda a: a.start)
    return tuple(2 * index[a.parameters[1]] + (a.action == "deliver") for a in ordered)
