"""Large neighbourhood search over the vehicles' routes: the fleet optimiser's plan on big missions.

Takes a :class:`~drake_mapp.activity.fleet.routes.RouteModel` (each route's value with the recharges it needs),
the objective, optionally routes to start from (the plan in hand), a ``turns`` callback (the makespan once the
vehicles take turns at full places, wait out the flight exclusions and keep the pads clear) and a stop time
or an iteration cap; gives back a :class:`NeighbourhoodResult`: the best routes met, their capacity-free value
and their value with turns, with the improvements over time.

Each iteration removes a few packages (the destroy operators of :mod:`~drake_mapp.activity.fleet.destroy`: at
random, from the slowest route, related (Shaw) removals, a segment of one route, the costliest packages; each drawn
with fixed odds or, ``adaptive``, by weights that adapt to how its removals ended) and puts them back by cheapest
insertion or by regret insertion (the package whose best place beats its second best by most goes first). An
insertion is chosen among the positions a route's flight times make cheapest and then valued exactly by the route
model (battery, recharges, capacity; skipped where a lower bound says it cannot win), so every route is a plan the
replay accepts. A new best's routes of at most ``exact_size`` packages are re-ordered by the exact single-vehicle
search when one is given (``exact(v, mask)``: the optimum's stops).
Walks are accepted by simulated annealing on the makespan plus a small share of the mean route value, cooled over
fixed cycles of iterations, each cycle restarted from the best. With a pool
(:class:`~drake_mapp.activity.fleet.recombine.RoutePool`), every repaired route joins it, and every
``_RECOMBINE`` iterations the best choice of pooled routes (a set-covering MILP; a package two chosen routes
share is kept where it costs least) is kept if it beats the best routes met (the best route met for one
vehicle's packages and those met for the others' may come from different iterations); the walk goes on as
without a pool. Everything is seeded and counted in iterations (no time inside), so a longer run repeats a
shorter one's iterations and goes on: more time never gives a worse plan; :meth:`RouteSearch.resume`
continues a run's walk later (the fleet optimiser, after the column bound).
"""

from __future__ import annotations

import logging
import math
import random
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from drake_mapp.activity.fleet.destroy import Destroyers
from drake_mapp.activity.fleet.recombine import RoutePool, mask_of, recombine
from drake_mapp.activity.fleet.routes import RouteModel

_LOG = logging.getLogger(__name__)
_BALANCE = 0.05
"""Weight of the mean route value beside the makespan in the walk's score (ties on the makespan are common)."""
_CANDIDATES = 4
"""Positions per route valued exactly, among those its flight times make cheapest."""
_CYCLE = 400
"""Iterations per annealing cycle (each restarts from the best routes)."""
_HEAT = 0.03
"""The annealing temperature at the start of a cycle, as a share of the best score."""
_RECOMBINE = 100
"""Every this many iterations the pool's routes are recombined (with a pool)."""
_MILP_S = 2.0
"""Seconds each recombination's MILPs may take."""


@dataclass(frozen=True)
class NeighbourhoodResult:
    """The best routes the search met."""

    routes: tuple[tuple[int, ...], ...]
    """Per vehicle, its stops (``2 p`` pick up package p, ``2 p + 1`` deliver it)."""
    value: float
    """Capacity-free objective of the routes (makespan: the slowest route; energy: the sum)."""
    with_turns: float
    """The objective once vehicles take turns (the ``turns`` callback; the value itself without one)."""
    iterations: int
    improvements: tuple[tuple[int, float], ...]
    """(iteration, with_turns) at each new best."""


@dataclass
class _Walk:
    """Where a run of the search is (so :meth:`RouteSearch.resume` goes on from there)."""

    best_routes: list
    best_values: list
    best_turns: float
    best_score: float
    current: list
    current_values: list
    it: int = 0
    found: list = field(default_factory=list)
    pooled: tuple | None = None
    """The best recombined routes better than the walk's best when found: (routes, values, with turns)."""


def _matrix(table, index: dict[str, int]) -> np.ndarray:
    """A table over pairs of places as a matrix over ``index``'s places: 0 on the diagonal, inf where it has none."""
    matrix = np.full((len(index), len(index)), np.inf)
    np.fill_diagonal(matrix, 0.0)
    for (a, b), value in table.items():
        if a in index and b in index:
            matrix[index[a], index[b]] = value
    return matrix


class RouteSearch:
    """The routes of every vehicle, destroyed and repaired (see the module docstring)."""

    def __init__(self, model: RouteModel, objective: str = "makespan", *, seed: int = 0,
                 turns: Callable[[Sequence[Sequence[int]]], float] | None = None,
                 exact: Callable[[int, int], Sequence[int] | None] | None = None, exact_size: int = 5,
                 pool: RoutePool | None = None, adaptive: bool = False):
        self.model, self.makespan, self.pool = model, objective == "makespan", pool
        self.rng = random.Random(seed)
        self.turns, self.exact, self.exact_size = turns, exact, exact_size
        self.vehicles = range(len(model.scenario.vehicles))
        self.count = len(model.packages)
        names = sorted({q for p in model.places for q in p} | {v.start for v in model.scenario.vehicles}
                       | {v.finish for v in model.scenario.vehicles} | set(model.stations))
        self.index = {n: i for i, n in enumerate(names)}
        self.times, self.energies, self.frames = {}, {}, {}
        for v in self.vehicles:  # each kind's flight times as a matrix over the places (0 on the diagonal)
            kind = model.kinds[v]
            if kind not in self.times:
                self.times[kind] = _matrix(model.tables[kind][0], self.index)
                self.energies[kind] = _matrix(model.tables[kind][1], self.index)
        self.both = {kind: np.stack((self.times[kind], self.energies[kind])) for kind in self.times}
        origin = [self.index[o] for o, _ in model.places]
        target = [self.index[d] for _, d in model.places]
        self.destroyers = Destroyers(self.rng, next(iter(self.times.values())), origin, target,
                                     len(self.vehicles), adaptive=adaptive)

    # --- values --------------------------------------------------------------------------------------------

    def score(self, values: Sequence[float]) -> float:
        if not self.makespan:
            return sum(values)
        return max(values) + _BALANCE * sum(values) / len(values)

    def objective(self, values: Sequence[float]) -> float:
        return max(values) if self.makespan else sum(values)

    # --- insertion -----------------------------------------------------------------------------------------

    def _frame(self, v: int, route: tuple[int, ...]):
        """What every insertion into this route shares: its places in order, where the capacity forbids the
        pickup-delivery pair (i, j), and the positions (for the diagonal i == j); cached per vehicle kind and
        route."""
        key = (self.model.kinds[v], route)
        if key not in self.frames:
            if len(self.frames) > 20000:
                self.frames.clear()
            vehicle = self.model.scenario.vehicles[v]
            places = np.array([self.index[vehicle.start], *(self.index[self.model.place(s)] for s in route),
                               self.index[vehicle.finish]])
            load = np.concatenate(([0], np.cumsum([-1 if s & 1 else 1 for s in route], dtype=int)))
            full = load >= vehicle.capacity
            n = len(route) + 1
            stops = np.full(n, n)  # the first full position from each i on: j runs from i up to it
            for k in range(n - 1, -1, -1):
                stops[k] = k if full[k] else (stops[k + 1] if k + 1 < n else n)
            rows, cols = np.indices((n, n))
            self.frames[key] = (places[:-1], places[1:], ~((cols >= rows) & (cols < stops[rows])), np.arange(n))
        return self.frames[key]

    def _deltas(self, v: int, route: Sequence[int], p: int) -> tuple[np.ndarray, np.ndarray]:
        """Flight time and energy added by inserting p's pickup after stop i and its delivery after stop j
        (j >= i, counted in the route without p), as (i, j) matrices; inf where the capacity forbids it."""
        here, after, blocked, diagonal = self._frame(v, tuple(route))
        o, d = (self.index[q] for q in self.model.places[p])
        matrix = self.both[self.model.kinds[v]]  # times and energies at once: [0] and [1]
        base = matrix[:, here, after]
        to_o = matrix[:, here, o]
        from_d = matrix[:, d, after]
        into_o = to_o + matrix[:, o, after] - base
        into_d = matrix[:, here, d] + from_d - base
        found = into_o[:, :, None] + into_d[:, None, :]  # pickup after stop i, delivery after stop j > i
        found[:, diagonal, diagonal] = to_o + matrix[:, o, d][:, None] + from_d - base  # both after stop i
        found[:, blocked] = np.inf
        return found[0], found[1]

    def best_insertion(self, v: int, route: Sequence[int], p: int) -> tuple[float, tuple[int, ...] | None]:
        """(value, route) of the best insertion of package p into the route, among the positions in the order
        of the flight time (energy) they add: one that needs no recharge is valued exactly by its flights and
        services (and no later one, more flight, can beat it); the others by the route model, until
        ``_CANDIDATES`` were valued once one fits. A position whose lower bound (the route flown straight, plus,
        for the makespan, the least charging its energy beyond the initial battery needs: flights through
        stations are no shorter, nor spend less, than straight ones) is no better than the best so far counts
        as valued without the route model: it cannot win."""
        model = self.model
        vehicle = model.scenario.vehicles[v]
        added_t, added_e = self._deltas(v, route, p)
        seconds, energy = model.totals(v, route)
        spent = energy + added_e
        if self.makespan:
            lower = seconds + sum(model.service) + added_t + np.maximum(spent - vehicle.initial_energy, 0.0) / (
                vehicle.recharge_rate)
        else:
            lower = spent
        primary = added_t if self.makespan else added_e
        order = np.argsort(primary, axis=None)
        best, chosen, valued = math.inf, None, 0
        n = primary.shape[1]
        for flat in order:
            i, j = divmod(int(flat), n)
            if not math.isfinite(primary[i, j]) or (valued >= _CANDIDATES and chosen is not None):
                break  # the cheaper positions gave a plan; the others (longer flights) seldom beat it
            if spent[i, j] <= vehicle.initial_energy + 1e-9:  # no recharge: the bound is its value
                if lower[i, j] < best:
                    best, chosen = float(lower[i, j]), (*route[:i], 2 * p, *route[i:j], 2 * p + 1, *route[j:])
                break
            valued += 1
            if lower[i, j] >= best:
                continue
            trial = (*route[:i], 2 * p, *route[i:j], 2 * p + 1, *route[j:])
            value = model.value(v, trial, base=route, same=i, charges=True)
            if value < best:
                best, chosen = value, trial
        return best, chosen

    def repair(self, routes: list, values: list, missing: list[int], regret: bool) -> bool:
        """Insert every missing package (regret or cheapest, in the given order); False if one fits nowhere."""
        cache: dict[tuple[int, int], tuple[float, tuple | None]] = {}
        missing = list(missing)
        while missing:
            choices = []
            for p in missing if regret else missing[:1]:
                options = []
                for v in self.vehicles:
                    if (p, v) not in cache:
                        cache[p, v] = self.best_insertion(v, routes[v], p)
                    value, route = cache[p, v]
                    if route is not None:
                        trial = list(values)
                        trial[v] = value
                        options.append((self.score(trial), v, route, value))
                if not options:
                    return False
                options.sort(key=lambda o: o[0])
                second = options[1][0] if len(options) > 1 else math.inf
                choices.append((second - options[0][0], -options[0][0], p, options[0]))
            _, _, p, (_, v, route, value) = max(choices, key=lambda c: (c[0], c[1])) if regret else choices[0]
            routes[v], values[v] = route, value
            missing.remove(p)
            cache = {key: found for key, found in cache.items() if key[1] != v}
        return True

    # --- removal -------------------------------------------------------------------------------------------

    def saving(self, v: int, route: tuple[int, ...], p: int) -> float:
        """The flight and service time route v loses without package p (flown straight, recharges aside)."""
        return self.model.totals(v, route)[0] - self.model.totals(v, tuple(s for s in route if s >> 1 != p))[0]

    # --- the search ----------------------------------------------------------------------------------------

    def first_routes(self) -> tuple[list, list] | None:
        """Every package inserted by regret, into empty routes."""
        routes = [() for _ in self.vehicles]
        values = [self.model.value(v, ()) for v in self.vehicles]
        matrix = self.times[self.model.kinds[0]]
        order = sorted(range(self.count), key=lambda p: -matrix[tuple(self.index[q] for q in self.model.places[p])])
        if not self.repair(routes, values, order, regret=True) or not all(math.isfinite(x) for x in values):
            return None  # a package no vehicle takes, or a vehicle that cannot even fly to its finish
        return routes, values

    def run(self, *, start: Sequence[Sequence[int]] | None = None, stop: float | None = None,
            iterations: int | None = None) -> NeighbourhoodResult | None:
        """The best routes found by ``stop`` (monotonic seconds) or after ``iterations``; None when even the
        first insertion finds no plan (a package no vehicle can deliver alone). :meth:`resume` goes on."""
        seeds = []
        first = self.first_routes()
        if first is not None:
            seeds.append(first)
        if start is not None:
            routes = [tuple(r) for r in start]
            values = [self.model.value(v, r) for v, r in zip(self.vehicles, routes, strict=True)]
            if all(math.isfinite(x) for x in values):
                seeds.append((routes, values))
        if not seeds:
            return None
        best_routes, best_values = min(seeds, key=lambda s: self.objective(s[1]))
        self._walk = _Walk(list(best_routes), list(best_values), self._turns(best_routes, best_values),
                           self.score(best_values), list(best_routes), list(best_values))
        self._walk.found.append((0, self._walk.best_turns))
        return self.resume(stop=stop, iterations=iterations)

    def resume(self, *, stop: float | None = None, iterations: int | None = None) -> NeighbourhoodResult:
        """The walk of :meth:`run` continued for ``iterations`` more or until ``stop``: the same iterations as
        one longer run, its best routes kept (never worse than before)."""
        w = self._walk
        target = None if iterations is None else w.it + iterations
        while (target is None or w.it < target) and (stop is None or time.monotonic() < stop):
            w.it += 1
            it = w.it
            if it % _RECOMBINE == 0:
                self.recombine()
            if it % _CYCLE == 1 and it > 1:  # a new cycle: from the best
                w.current, w.current_values = list(w.best_routes), list(w.best_values)
            temperature = _HEAT * w.best_score * (1 - (it % _CYCLE) / _CYCLE) ** 2
            removed, op = self.destroyers.remove(w.current, w.current_values,
                                                 lambda v, p: self.saving(v, w.current[v], p))
            routes = [tuple(s for s in r if s >> 1 not in removed) for r in w.current]
            values = [self.model.value(v, r) for v, r in zip(self.vehicles, routes, strict=True)]
            self.rng.shuffle(removed)
            if not self.repair(routes, values, removed, regret=self.rng.random() < 0.5):
                self.destroyers.credit(op, "rejected")
                continue
            if self.pool is not None:
                for v in self.vehicles:
                    self.pool.add(v, routes[v], values[v])
            score, now = self.score(values), self.score(w.current_values)
            outcome = "better" if score < now - 1e-9 else "rejected"
            if outcome == "better" or self.rng.random() < math.exp(-(score - now) / max(temperature, 1e-12)):
                w.current, w.current_values = routes, values
                outcome = "accepted" if outcome == "rejected" and score > now + 1e-9 else outcome
            if score < w.best_score - 1e-9:
                outcome = "best"
                routes, values = self._polish(routes, values)
                score = self.score(values)
                worth = self._turns(routes, values) if self.objective(values) < w.best_turns - 1e-9 else math.inf
                if worth < w.best_turns - 1e-9 or (worth <= w.best_turns + 1e-9 and score < w.best_score):
                    w.best_routes, w.best_values, w.best_score = list(routes), list(values), score
                    if worth < w.best_turns - 1e-9:
                        w.best_turns = worth
                        if w.pooled is None or worth < w.pooled[2] - 1e-9:  # a new best of the search's as well
                            w.found.append((it, worth))
                            _LOG.info("fleet route search: plan %.2f after %d iterations", worth, it)
                    w.current, w.current_values = list(routes), list(values)
            self.destroyers.credit(op, outcome)
        return self.result()

    def result(self) -> NeighbourhoodResult:
        """The best routes met so far: the walk's, or the recombined ones if better."""
        w = self._walk
        routes, values, turns = w.best_routes, w.best_values, w.best_turns
        if w.pooled is not None and w.pooled[2] < turns - 1e-9:
            routes, values, turns = w.pooled
        return NeighbourhoodResult(tuple(tuple(r) for r in routes), self.objective(values), turns, w.it,
                                   tuple(w.found))

    def recombine(self) -> bool:
        """The best plan of routes from the pool (:func:`~drake_mapp.activity.fleet.recombine.recombine`), kept
        beside the walk if it beats the best met (with turns): the walk itself goes on as without a pool (so it
        is the same walk, and the pool only adds plans); whether it did."""
        w = self._walk
        if self.pool is None or len(self.vehicles) < 2:
            return False
        best = self.result()
        found = recombine(self.pool, objective="makespan" if self.makespan else "energy", below=best.value,
                          time_limit_s=_MILP_S, cover=True)
        if found is None:
            return False
        routes, values = self._polish(list(found.routes), [self.model.value(v, r) for v, r in enumerate(found.routes)])
        worth = self._turns(routes, values)
        if not worth < best.with_turns - 1e-9:
            return False
        w.pooled = (list(routes), list(values), worth)
        w.found.append((w.it, worth))
        _LOG.info("fleet route search: plan %.2f recombined from %d routes after %d iterations", worth, len(self.pool),
                  w.it)
        return True

    def _turns(self, routes, values) -> float:
        return self.objective(values) if self.turns is None else self.turns(routes)

    def _polish(self, routes, values):
        """Each route re-ordered by the exact search when small enough, and each package moved within its own
        route to its best place, while that helps."""
        routes, values = list(routes), list(values)
        for v in self.vehicles:
            if self.exact is not None and 0 < len(routes[v]) <= 2 * self.exact_size:
                stops = self.exact(v, mask_of(routes[v]))
                if stops is not None:
                    value = self.model.value(v, stops)
                    if value < values[v] - 1e-9:
                        routes[v], values[v] = tuple(stops), value
            better = True
            while better:
                better = False
                for p in sorted({s >> 1 for s in routes[v]}):
                    rest = tuple(s for s in routes[v] if s >> 1 != p)
                    value, route = self.best_insertion(v, rest, p)
                    if route is not None and value < values[v] - 1e-9:
                        routes[v], values[v], better = route, value, True
        return routes, values
