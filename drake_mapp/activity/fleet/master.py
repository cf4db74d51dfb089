"""The column generation bound on a fleet's makespan: routes within a makespan T, set covering, exact pricing.

Takes a scenario, the path lengths (optionally the energy table), a proven lower bound and the value of a plan in
hand, optionally real routes to start from (the route search's), and a deadline; gives back a
:class:`ColumnBound`: a makespan T below which no fleet plan exists (proven), the makespans it tried and what
each gave, and every column it generated (for a restricted master of plans).

For a makespan T let the columns be the routes (:mod:`~drake_mapp.activity.fleet.pricing`: ng-routes in a
relaxed model, so every real route of duration <= T is among them) of each vehicle kind k, of which the fleet
has n_k. A plan of makespan <= T picks at most n_k routes of kind k covering every package, so the LP

    theta(T) = min theta  s.t.  sum_r a_pr x_r >= 1 (each package p),  sum_{r of kind k} x_r <= n_k theta,  x >= 0

is at most 1. For any prizes pi >= 0, with c_k the most prize a route of kind k within T collects (the pricing's
bound), sum_p pi_p <= sum_r x_r a_r.pi <= sum_k n_k c_k theta, so theta(T) >= sum_p pi_p / sum_k n_k c_k
(Farley's bound). The restricted master (HiGHS through :func:`scipy.optimize.linprog`) gives the prizes, the
pricing searches give c_k and new columns; once Farley's bound passes 1, T is proven infeasible: every plan is
longer than T. Once the restricted master itself reaches theta <= 1, the LP cannot prove T (it is 'open').

Farley's bound holds for any prizes, so the columns the master holds only decide how fast a T is proven, never
whether the proof holds. The labelling stage prices cheapest first: :class:`~drake_mapp.activity.fleet.column_moves.
ColumnMoves` grows real routes from the master's columns in use and the grid DP's routes; for each kind it finds
nothing above its floor for (the kind's price times sum_p pi_p / sum_k n_k price_k, the master's value when it
covers every package, less a margin), a labelling blind to the ng memories, most promising label first, looks for
routes above it (a heuristic: it proves nothing); where that finds none, the exact labelling runs from that floor.
It either finds routes above the floor (new columns) or proves c_k at most the floor; once every kind is so proven,
Farley's bound passes 1, long before the master converges (on 2 x 20 seed 0 at T = 171.65: the master at 1.15,
converged 1.098). The prizes priced are smoothed (Wentges): half the master's duals, half the prizes of the best
Farley's bound so far at that T, which damps the duals' swings (a mis-price prices the duals alone). From the
grid's columns at T, 2 x 20 seed 0 proves T = 178 in 12 rounds, 78,206 labels and 29.8 s, against 12 rounds,
161,746 labels and 89.1 s before (load 7-8); seed 1 proves T = 235 in 5 rounds and 57 s, where it was undecided
after 240 s. A bisection between the proven bound and the plan in hand finds the largest T the LP proves. Only a T whose
every pricing search ended is claimed; the dropped relaxations (station capacity, pad clearance, flight
exclusions) only lower the bound. The makespan objective only.
"""

from __future__ import annotations

import functools
import itertools
import logging
import math
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linprog
from scipy.sparse import coo_array

from drake_mapp.activity.fleet.column_moves import ColumnMoves, elementary
from drake_mapp.activity.fleet.pricing import Pricer, picks_each_once
from drake_mapp.activity.fleet.routes import RouteModel
from drake_mapp.activity.tables import Lengths, vehicle_kind
from drake_mapp.scenario import Scenario
from drake_mapp.status import BoundStatus

_LOG = logging.getLogger(__name__)
_UNCOVERED = 100.0
"""The master's cost of leaving a package uncovered (its columns may not yet cover it): caps the prizes."""
_GRID_TOLERANCE = 0.01
"""The grid DP's bisection stops within this share of its least open makespan (the labelling's goes on)."""
_LABEL_SLICE = 0.5
"""The share of the time left each makespan of the labelling bisection may take (without ``label_s``). Its columns
are mostly about as long as the makespan, so a lower one loses them: a third (as before) left 2 x 20 seed 0's
first labelling makespan undecided in 4 s where it is proven in 6-10 s."""
_PROOF = 1e-6
"""Farley's bound must pass 1 by this much for a makespan to count as proven infeasible."""


@dataclass(frozen=True)
class Column:
    """A route of one vehicle kind (its index in :attr:`MasterBound.kinds`): stops, relaxed duration, pickups;
    ``relaxed``: met by the grid DP (its duration is the grid's, not a route's of the search's model)."""

    kind: int
    stops: tuple[int, ...]
    duration: float
    elementary: bool
    relaxed: bool = False

    def counts(self) -> dict[int, int]:
        return dict(self.picked)

    @functools.cached_property
    def picked(self) -> tuple[tuple[int, int], ...]:
        """(package, how many times it is picked up), in the order of first pickup (computed once)."""
        found: dict[int, int] = {}
        for stop in self.stops:
            if not stop & 1:
                found[stop >> 1] = found.get(stop >> 1, 0) + 1
        return tuple(found.items())


@dataclass(frozen=True)
class ColumnBound:
    """What the column generation proved."""

    status: BoundStatus
    """'proven' (no plan's capacity-free makespan is at most ``value``), or 'unsolved' (nothing proven: 0)."""
    value: float
    tried: tuple[tuple[float, str], ...]
    """The makespans tried, in order, each 'infeasible' (proven), 'open' (the LP is feasible there) or
    'undecided' (time or labels ran out)."""
    columns: tuple[Column, ...]
    iterations: int
    time_s: float

    def __post_init__(self):
        object.__setattr__(self, "status", BoundStatus(self.status))


class MasterBound:
    """The columns and pricing searches of one scenario, kept across the makespans tried."""

    def __init__(self, scenario: Scenario, lengths: Lengths, energies: Lengths | None = None, *,
                 routes: Iterable[tuple[int, ...]] = (), neighbours: int = 8, max_labels: int = 200_000,
                 keep: int = 20, moves: bool = True, smoothing: float = 0.5, loose: bool = True):
        groups: dict[tuple, list[int]] = {}
        for v, vehicle in enumerate(scenario.vehicles):
            groups.setdefault(vehicle_kind(vehicle), []).append(v)
        self.kinds = list(groups.values())  # the vehicles of each kind
        self.kind_of = {v: k for k, members in enumerate(self.kinds) for v in members}
        self.pricers = [Pricer(scenario, lengths, energies, scenario.vehicles[members[0]], neighbours=neighbours)
                        for members in self.kinds]
        self.count = len(scenario.packages)
        self.max_labels, self.keep = max_labels, keep  # labels a pricing search may make; routes it gives back
        self.smoothing = smoothing  # the weight of the best prizes so far in the prizes priced (0: the duals)
        self.loose = loose  # a labelling blind to the memories before the exact one (finds columns, proves nothing)
        self.pool: dict[tuple[int, tuple[int, ...], bool], Column] = {}  # by kind, stops and whether relaxed
        self.model = RouteModel(scenario, lengths, energies, epsilon=0.0)  # real durations of the grid's routes
        self.timed: dict[tuple[int, tuple[int, ...]], float] = {}  # the grid's routes made real, by kind and stops
        self.moves = ColumnMoves(self.model) if moves else None  # cheap columns before the labelling
        self.solution: list[tuple[Column, float]] = []  # the last master's columns in use, their weights, prizes
        self.last_prizes = np.zeros(self.count)
        for v, route in enumerate(routes):  # real routes to start from, one per vehicle (each run of their trips)
            self.add_trips(v, route)
        self.iterations = 0

    def add(self, v: int, stops: Iterable[int], duration: float) -> None:
        """A route of vehicle ``v`` taking ``duration`` (a real route's value is never below its relaxed one; an
        infinite one, a route that cannot be flown, is left out)."""
        stops = tuple(stops)
        key = (self.kind_of[v], stops, False)
        if math.isfinite(duration) and (key not in self.pool or self.pool[key].duration > duration):
            self.pool[key] = Column(key[0], stops, duration, picks_each_once(stops))

    def add_trips(self, v: int, route: tuple[int, ...]) -> None:
        """Every run of whole trips (from empty to empty) of a real route of vehicle ``v``, timed by the route
        model: short columns, so the master covers every package from the first makespan tried."""
        ends, load = [0], 0
        for index, stop in enumerate(route):
            load += -1 if stop & 1 else 1
            if load == 0:
                ends.append(index + 1)
        for i, j in itertools.combinations(ends, 2):
            value = self.model.value(v, route[i:j])
            if math.isfinite(value):
                self.add(v, route[i:j], value)

    def _offer(self, k: int, routes, price: float, *, relaxed: bool) -> int:
        """The priced routes of kind ``k`` worth more than ``price`` into the pool (the grid's also as real routes
        without their second pickups, timed by the route model): how many were new."""
        new = 0
        for route in routes:
            known = self.pool.get((k, route.stops, relaxed))
            if route.prize > price + 1e-9 and (known is None or known.duration > route.duration + 1e-9):
                self.pool[k, route.stops, relaxed] = Column(k, route.stops, route.duration, route.elementary, relaxed)
                new += 1
                if relaxed:  # without its second pickups: a real route for the labelling stage (timed once)
                    stops = elementary(route.stops)
                    if (k, stops) not in self.timed:
                        self.timed[k, stops] = self.model.value(self.kinds[k][0], stops)
                        self.add(self.kinds[k][0], stops, self.timed[k, stops])
        return new

    def _price(self, grids, prizes, prices, horizon: float,
               stop: float | None) -> tuple[int, list[float], int, bool]:
        """The labelling stage's pricing of every kind: cheap columns by moves first, then, for each kind they
        found no new column above its floor for, the exact labelling from that floor. How many columns were new,
        each kind's bound (the lesser of the grid's and the labelling's), how many labels it made and whether
        every labelling ended (not stopped by time or labels).

        The floor of kind k is its price times the prizes' sum over the kinds' prices' (the master's value when
        every package is covered), less a margin: once no route of any kind collects more, Farley's bound passes
        1 and the makespan is proven, long before the master converges."""
        share = float(prizes.sum()) / max(sum(len(m) * float(mu) for m, mu in zip(self.kinds, prices, strict=True)),
                                          1e-12)
        target = max(1.0, share / (1 + 4 * _PROOF))  # every c_k at most its floor: Farley's bound 1 + 4 _PROOF
        added, labels, found, ended = 0, 0, [grid.bound for grid in grids], True
        for k, grid in enumerate(grids):
            price, floor = float(prices[k]), float(prices[k]) * target
            if grid.bound <= floor + 1e-9:
                continue
            new, best = self._moves(k, grid.routes, prizes, price, horizon)
            added += new
            if best > floor + 1e-9:
                continue  # a route above the floor: kind k proves nothing this round
            if self.loose:  # a labelling blind to the ng memories first (a heuristic: far fewer labels)
                quick = self.pricers[k].price(prizes, horizon, max_labels=self.max_labels // 20, keep=self.keep,
                                              stop=stop, floor=floor, loose=True)
                labels += quick.labels
                new = self._offer(k, [route for route in quick.routes if route.prize > floor + 1e-9], price,
                                  relaxed=False)
                if new:  # new routes above the floor: kind k proves nothing this round
                    added += new
                    continue
            priced = self.pricers[k].price(prizes, horizon, max_labels=self.max_labels, keep=self.keep, stop=stop,
                                           floor=floor)
            found[k], labels, ended = min(grid.bound, priced.bound), labels + priced.labels, ended and priced.exact
            added += self._offer(k, priced.routes, price, relaxed=False)
        return added, found, labels, ended

    def _moves(self, k: int, grid, prizes, price: float, horizon: float) -> tuple[int, float]:
        """Real routes of kind ``k`` worth more than ``price``, grown by :class:`ColumnMoves` from the master's
        columns of that kind in use and the grid DP's routes, added to the pool: how many were new, and the
        most prize among the new ones (0 without any)."""
        if self.moves is None:
            return 0, 0.0
        v = self.kinds[k][0]
        used = sorted((pair for pair in self.solution if pair[0].kind == k and not pair[0].relaxed),
                      key=lambda pair: -pair[1])
        starts = [column.stops for column, _ in used[:4]] + [route.stops for route in grid[:4]]
        new, best = 0, 0.0
        for stops, duration, prize in self.moves.improve(v, starts, prizes, price, horizon, limit=self.keep):
            if (k, stops, False) not in self.pool:
                new, best = new + 1, max(best, prize)
            self.add(v, stops, duration)
        return new, best

    def _master(self, columns: list[Column]):
        """The restricted master's value, the packages' prizes and the kinds' prices."""
        P, K, R = self.count, len(self.kinds), len(columns)
        rows, cols, data = [], [], []
        for r, column in enumerate(columns):
            for p, times in column.picked:
                rows.append(p)
                cols.append(1 + r)
                data.append(-float(times))
            rows.append(P + column.kind)
            cols.append(1 + r)
            data.append(1.0)
        for p in range(P):  # uncovered packages, at a price
            rows.append(p)
            cols.append(1 + R + p)
            data.append(-1.0)
        for k, members in enumerate(self.kinds):
            rows.append(P + k)
            cols.append(0)
            data.append(-float(len(members)))
        matrix = coo_array((data, (rows, cols)), shape=(P + K, 1 + R + P)).tocsr()
        cost = np.concatenate([[1.0], np.zeros(R), np.full(P, _UNCOVERED)])
        bound = np.concatenate([-np.ones(P), np.zeros(K)])
        found = linprog(cost, A_ub=matrix, b_ub=bound, bounds=(0, None), method="highs")
        if found.status != 0:
            raise RuntimeError(f"the restricted master LP failed: {found.message}")
        duals = -found.ineqlin.marginals
        weights = found.x[1:1 + R]
        self.solution = [(column, weight) for column, weight in zip(columns, weights, strict=True) if weight > 1e-9]
        self.last_prizes = np.maximum(duals[:P], 0.0)
        return found.fun, self.last_prizes, duals[P:], found.x[1 + R:].sum()

    def decide(self, horizon: float, stop: float | None, *, labels: bool = True) -> str:
        """'infeasible' (proven: no plan within ``horizon``), 'open' (the LP is feasible) or 'undecided'.

        First priced by the grid DP alone (fast, a weaker relaxation), then (``labels``), if its LP is feasible,
        by the labelling search with the DP's columns left out (each c_k: the lesser of the two bounds)."""
        verdict = self._generate(horizon, stop, relaxed=True)
        if verdict != "open" or not labels:
            return verdict
        self._repair(horizon)
        return self._generate(horizon, stop, relaxed=False)

    def _repair(self, horizon: float) -> None:
        """The routes of the grid's master solution (relaxed, some picking a package up twice), made real by
        :class:`ColumnMoves` (second pickups dropped, trimmed to the horizon, filled again by the grid's prizes):
        the labelling stage starts from the master the grid converged to, not from scratch (its 8 heaviest
        routes of each kind)."""
        if self.moves is None or not self.solution:
            return
        ranked = sorted(self.solution, key=lambda pair: -pair[1])
        for k, members in enumerate(self.kinds):
            starts = [column.stops for column, _ in ranked if column.kind == k][:8]
            for stops, duration, _ in self.moves.improve(members[0], starts, self.last_prizes, 0.0, horizon,
                                                         limit=len(starts)):
                self.add(members[0], stops, duration)

    def _generate(self, horizon: float, stop: float | None, *, relaxed: bool) -> str:
        """Column generation at ``horizon`` until Farley's bound passes 1, the master reaches 1 or ``stop``.

        The prizes priced are smoothed (Wentges): ``smoothing`` times the prizes (and prices) that gave the best
        Farley's bound so far at this horizon plus the rest times the master's duals, which damps the duals'
        swings between rounds. Farley's bound holds for any prizes, so a proof by smoothed prizes is a proof;
        where they find no new column (a mis-price), the master's own duals are priced in the same round, so
        the search only ends where the master's duals find nothing."""
        center: tuple[float, np.ndarray, np.ndarray] | None = None  # the best Farley's bound, its prizes, prices
        while stop is None or time.monotonic() < stop:
            self.iterations += 1
            columns = [c for c in self.pool.values() if c.duration <= horizon and (relaxed or not c.relaxed)]
            value, duals, kinds, uncovered = self._master(columns)
            if value <= 1 + 1e-9 and uncovered < 1e-9:
                return "open"
            weight = self.smoothing if center is not None else 0.0
            while True:
                prizes, prices = duals, kinds
                if weight > 0:
                    prizes = weight * center[1] + (1 - weight) * duals
                    prices = weight * center[2] + (1 - weight) * kinds
                added, farley, labels, ended = self._round(prizes, prices, horizon, stop, relaxed=relaxed)
                _LOG.debug("column generation at %.2f (%s): master %.4f, Farley %.4f (smoothed %.2f), %d labels, "
                           "%d new columns", horizon, "grid" if relaxed else "labels", value, farley, weight,
                           labels, added)
                if farley > 1 + _PROOF:
                    return "infeasible"
                if center is None or farley > center[0]:
                    center = farley, prizes, prices
                if added or weight == 0:
                    break
                weight = 0.0  # a mis-price: the master's own duals, this round
            if not added:  # converged without passing 1 (or a search stopped with nothing new)
                return "open" if ended else "undecided"
        return "undecided"

    def _round(self, prizes, prices, horizon: float, stop: float | None, *,
               relaxed: bool) -> tuple[int, float, int, bool]:
        """One pricing round at these prizes and prices: how many columns were new, Farley's bound, the labels
        made and whether every search ended."""
        grids = [pricer.relaxed(prizes, horizon, keep=10) for pricer in self.pricers]
        if relaxed:
            added = sum(self._offer(k, grid.routes, prices[k], relaxed=True) for k, grid in enumerate(grids))
            found, labels = [grid.bound for grid in grids], 0
            ended = all(math.isfinite(c) for c in found)
        else:
            added, found, labels, ended = self._price(grids, prizes, prices, horizon, stop)
        capacity = sum(len(members) * c for members, c in zip(self.kinds, found, strict=True))
        total = float(prizes.sum())
        return added, (math.inf if capacity <= 0 < total else total / capacity), labels, ended

    def run(self, lower: float, upper: float, stop: float | None, *, tolerance: float = 0.002, step: float = 0.06,
            on_bound: Callable[[float], None] | None = None, label_s: float | None = None) -> ColumnBound:
        """The largest makespan the LP proves infeasible between ``lower`` (proven) and ``upper`` (a plan's
        makespan), until they are within ``tolerance`` of each other or at ``stop`` (monotonic seconds).

        Two bisections: priced by the grid DP alone (fast), then from the bound it proved with the labelling search
        too. Each makespan tried is halfway between the proven bound and the least open one, but at most ``step``
        above the bound (a low one is proven fast, so the bound rises steadily when time is short; the step grows by
        half after each proof and halves after each open makespan); each proof goes to ``on_bound``. The labelling's
        first makespan is at most halfway to the grid's least open one (its first proof is the slow one: on 5 x 40
        seed 0, 164.06 took 13-22 s where 166.1 was left undecided). ``label_s``: seconds each makespan of the
        labelling bisection may take; the first one left undecided ends the run, so it returns once the bound stops
        rising (the time left is the caller's). Without it each may take half the time left (``_LABEL_SLICE``), and
        one left undecided (not proven either way) is a ceiling for a while: the bisection goes on below it, and above
        it again once the bound comes within ``tolerance`` of it. Each makespan of the grid's bisection may take half
        the time left too, and one it stopped is such a ceiling (a bold step, 20 % above the bound on 5 x 40 seed 2,
        took 19 s of 36 to prove: where the time ran out first, the whole share ended with the bound before it, 135.5
        against 162.9)."""
        started = time.monotonic()
        proven, tried, ceiling = 0.0, [], upper
        for labels in (False, True):
            first = upper if labels else ceiling  # the labelling's first try: at most halfway to the grid's open one
            upper, jump = ceiling, (step if not labels else step / 4)
            soft = upper  # the least makespan left undecided since (below the least open one)
            close = tolerance if labels else max(tolerance, _GRID_TOLERANCE)
            while upper - lower > close * upper and (stop is None or time.monotonic() < stop):
                if soft - lower <= close * soft:  # up to where it was undecided: try above it again
                    soft = upper
                top = min(upper, soft, first if first > lower else upper)
                first = upper
                horizon = min(0.5 * (lower + top), lower * (1 + jump)) if lower > 0 else 0.5 * top
                until = stop
                if stop is not None:
                    now = time.monotonic()
                    capped = labels and label_s is not None
                    until = min(stop, now + (label_s if capped else (stop - now) * _LABEL_SLICE))
                verdict = self.decide(horizon, until, labels=labels)
                tried.append((horizon, verdict))
                if verdict == "infeasible":
                    lower = proven = horizon
                    jump = min(1.5 * jump, 0.25)
                    _LOG.info("fleet: bound %.2f from column generation (%d columns) after %.1f s", horizon,
                              len(self.pool), time.monotonic() - started)
                    if on_bound is not None:
                        on_bound(horizon)
                elif verdict == "open":
                    upper, jump = horizon, 0.5 * jump
                elif stop is not None and (labels and label_s is None or not labels and time.monotonic() >= until):
                    soft, jump = horizon, 0.5 * jump  # (the grid's: only one stopped by its time)
                else:
                    break
        status = BoundStatus.PROVEN if proven > 0 else BoundStatus.UNSOLVED
        return ColumnBound(status, proven, tuple(tried), tuple(self.pool.values()), self.iterations,
                           time.monotonic() - started)
