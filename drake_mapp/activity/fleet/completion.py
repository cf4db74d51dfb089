"""The pricing's completion bound: the most prize a vehicle can still collect, by a DP over a grid of time steps.

Takes a :class:`~drake_mapp.activity.fleet.pricing.Pricer` (its flights' times and energies, its vehicle, its
services) with a prize per package and a time limit; :class:`Completion` bounds what any label of the pricing's
labelling can still collect, and is on its own the grid DP's pricing (fast, weaker: the master's first stage),
with the relaxed routes it met (:class:`PricedRoute`). Relaxed further than the labelling (see the class), so
never below the labelling's bound, and so never below the best real route's prize.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from drake_mapp.activity.fleet.pricing import Pricer


@dataclass(frozen=True)
class PricedRoute:
    """A route met by the pricing search: its stops, its time in the relaxed model (never above the real
    route's), its prize and whether it picks every package up at most once."""

    stops: tuple[int, ...]
    duration: float
    prize: float
    elementary: bool


def picks_each_once(stops: Sequence[int]) -> bool:
    """Whether a route picks no package up twice (elementary; ``2 p`` picks package p up)."""
    picked = [s >> 1 for s in stops if not s & 1]
    return len(picked) == len(set(picked))


class Completion:
    """An upper bound on the prize a label can still collect: a DP over a grid of time steps.

    Relaxed further than the search: packages may be picked up again, the battery is left out but every unit of
    energy costs 1 / rate seconds (the charge in hand given back: the time a route still takes is at least its
    flights' seconds plus their energy beyond what is on board, over the rate), stations are skipped (a detour
    only costs), each move's seconds rounded down to the grid. States: empty at a place, or carrying one package
    at a place; a move picks a package up, delivers the one on board, or picks one up and delivers one of the
    two (so a full vehicle is never a state). ``table[state, k]``: the most prize from there within k steps,
    back at the finish. A vehicle carrying more than two has no completion bound (nothing is cut).

    Only the states some move reaches (and the start) are stepped through the grid: no move leaves them for any
    other. The rest (the stations; a package carried where it was neither picked up nor any delivered: a third of
    the pair moves on 2 x 20) are finished from their moves in one pass each when first asked (``pending``), the
    same values: the DP took 24-26 ms on 2 x 20 and 78-82 ms on 5 x 40, against 34-48 and 144-301 (load 4-5).
    """

    def __init__(self, pricer: Pricer, prizes, worth, limit: float):
        self.pricer, self.limit, self.free = pricer, limit, pricer.free
        self.carried: dict[int, tuple] = {}  # by load: what it needs looked up (``_plan``)
        vehicle = pricer.vehicle
        self.rate = math.inf if pricer.free else vehicle.recharge_rate
        self.table, self.bound = None, math.inf
        pick, drop = pricer.service
        self.drop = drop
        step = min(pricer.step, pick, drop)
        if vehicle.capacity > 2 or step < 1e-3:
            return
        self.step = step
        n, w = len(pricer.time), len(worth)
        cost = np.array(pricer.time) + (0.0 if pricer.free else np.array(pricer.energy) / self.rate)
        self.cost, self.local, self.n, self.w = cost, {p: i for i, p in enumerate(worth)}, n, w
        self.worth = list(worth)
        o = np.array([pricer.origin[p] for p in worth], dtype=int)
        d = np.array([pricer.destination[p] for p in worth], dtype=int)
        gain = np.array([prizes[p] for p in worth], dtype=float)
        places, jobs = np.arange(n), np.arange(w)
        x, j = np.meshgrid(places, jobs, indexing="ij")  # (place, package) pairs
        one = n + x * w + j  # carrying j at x
        code = np.array(worth, dtype=int) * 2  # a package's pickup stop; + 1: its delivery
        none = np.full_like(x, -1)
        moves = [  # (from, to, seconds, prize, first stop, second stop or -1) arrays
            (x, n + o[j] * w + j, cost[x, o[j]] + pick, gain[j], code[j], none),  # empty at x: pick j up
            (one, d[j], cost[x, d[j]] + drop, np.zeros_like(gain[j]), code[j] + 1, none),  # deliver j
        ]
        if vehicle.capacity == 2 and w > 1:
            y, a, b = np.meshgrid(places, jobs, jobs, indexing="ij")  # carrying a at y, pick b up
            other = a != b
            y, a, b = y[other], a[other], b[other]
            to_b = cost[y, o[b]] + pick
            moves.append((n + y * w + a, n + d[a] * w + b, to_b + cost[o[b], d[a]] + drop, gain[b], code[b],
                          code[a] + 1))  # deliver a
            moves.append((n + y * w + a, n + d[b] * w + a, to_b + cost[o[b], d[b]] + drop, gain[b], code[b],
                          code[b] + 1))  # deliver b
        src, dst, seconds, prize, first, second = (np.concatenate([np.ravel(m[i]) for m in moves]) for i in range(6))
        order = np.argsort(src, kind="stable")
        src, dst, prize = src[order], dst[order], prize[order]
        self.moves = (dst, prize, first[order], second[order])
        back = np.floor(seconds[order] / step).astype(int)
        states = n + n * w
        cuts = np.searchsorted(src, np.arange(states))
        span = limit + (0.0 if pricer.free else vehicle.initial_energy / self.rate)
        steps = self.steps = int(span / step) + 1
        # Step by step, only the states some move reaches and the start ('inner': no move leaves them for any
        # other state), first in the rows' order (``at``: a state's column); the others (the stations, a package
        # carried where it was neither picked up nor any delivered) are finished when first asked (``_finish``).
        inner = np.zeros(states, dtype=bool)
        inner[dst] = True
        inner[pricer.start] = True
        kept = inner[src]
        sources, groups = np.unique(src[kept], return_index=True)
        column = np.empty(states, dtype=int)
        column[sources] = np.arange(sources.size)
        column[~np.isin(np.arange(states), sources)] = np.arange(sources.size, states)
        # by step then column, after ``pad`` rows of -inf (a move that takes more steps than are left: -inf), so
        # each step's values are one gather at fixed offsets from its row
        pad = int(back.max()) if back.size else 0
        rows = np.full((pad + steps, states), -np.inf)
        home = np.floor(cost[:, pricer.finish] / step).astype(int)
        for place in range(n):
            rows[pad + home[place]:, column[place]] = 0.0
        flat = rows.ravel()
        at, gains = ((pad - back) * states + column[dst])[kept], prize[kept]  # step k's: flat[k * states + at]
        gathered, m = np.empty(at.size), sources.size  # each step's buffer, reused
        for k in range(steps if m else 0):
            np.take(flat[k * states:], at, out=gathered)
            gathered += gains
            row = rows[pad + k, :m]
            np.maximum(row, np.maximum.reduceat(gathered, groups), out=row)
        table = rows[pad:, column].T  # table[state, k]
        self.pending = set(np.flatnonzero(~inner).tolist())  # the others, not yet finished
        self.table, self.cuts, self.back, self.home = table, cuts, back, home
        self._rows: list | None = None  # the table as lists, for the labelling's many single look-ups
        self.ends = np.append(cuts[1:], len(dst))
        self.given = 0.0 if pricer.free else vehicle.initial_energy / self.rate
        self.bound = max(0.0, float(table[pricer.start, steps - 1]))

    def routes(self, count: int = 1) -> list[PricedRoute]:
        """Relaxed routes of the most prize, by following the table back from the start, each from one of the
        ``count`` best first moves (a duration: the grid's seconds, less the charge in hand's; within the
        horizon in the relaxed model only)."""
        if self.table is None or not self.bound > 0:
            return []
        start, k = self.pricer.start, self.steps - 1
        fits = self._fits(start, k)
        found = []
        for move in np.argsort(-fits)[:count]:
            if fits[move] > 1e-12:
                route = self._follow(start, k, int(move))
                if route is not None:
                    found.append(route)
        return found

    def _fits(self, state: int, k: int):
        dst, prize = self.moves[:2]
        span = slice(self.cuts[state], self.ends[state])
        before = k - self.back[span]
        return np.where(before >= 0, prize[span] + self.table[dst[span], np.maximum(before, 0)], -np.inf)

    def _follow(self, state: int, k: int, move: int) -> PricedRoute | None:
        dst, prize, first, second = self.moves
        stops, prized, used = [], 0.0, 0
        while True:
            index = self.cuts[state] + move
            stops += [int(first[index])] + ([int(second[index])] if second[index] >= 0 else [])
            prized += float(prize[index])
            used += int(self.back[index])
            state, k = int(dst[index]), k - int(self.back[index])
            here = self.table[state, k]
            if state < self.n and here <= 1e-12 and k >= self.home[state]:
                used += int(self.home[state])
                break
            fits = self._fits(state, k)
            move = int(np.argmax(fits))
            if not fits[move] >= here - 1e-9:
                return None  # (rounding) nothing to follow
        return PricedRoute(tuple(stops), used * self.step - self.given, prized, picks_each_once(stops))

    def __call__(self, clock: float, energy: float, place: int, onboard: int) -> float:
        """The most prize still to collect from a label (an upper bound; -inf: it cannot end in time)."""
        if self.table is None:
            return math.inf
        rows = self._rows if self._rows is not None else self._lists()
        budget = self.limit - clock + energy / self.rate  # (an infinite rate: energy buys no time)
        if not onboard:
            return -math.inf if budget < 0 else rows[place][min(int(budget / self.step), self.steps - 1)]
        plan = self.carried.get(onboard)
        if plan is None:
            plan = self._plan(onboard)
        if len(plan) == 1:  # one on board: its state at this place
            return self._at(self.n + place * self.w + plan[0], budget)
        best, cost, drop = -math.inf, self._costs[place], self.drop  # full: deliver one of the two first
        for d, state in plan:
            best = max(best, self._at(state, budget - cost[d] - drop))
        return best

    def _plan(self, onboard: int) -> tuple:
        """What a load needs looked up: (the package's index,) for one package; for two, each one's destination
        and the state after delivering it there (carrying the other)."""
        carried = [self.local[p] for p in self.local if onboard >> p & 1]
        if len(carried) == 1:
            plan = (carried[0],)
        else:
            plan = tuple((d, self.n + d * self.w + b) for a, b in (carried, carried[::-1])
                         for d in (self.pricer.destination[self.worth[a]],))
        self.carried[onboard] = plan
        return plan

    def _lists(self) -> list:
        """The table as lists, for the labelling's many single look-ups, every empty state finished."""
        for state in sorted(s for s in self.pending if s < self.n):
            self._finish(state)
        self._rows, self._costs = self.table.tolist(), self.cost.tolist()
        return self._rows

    def _at(self, state: int, budget: float) -> float:
        """A state's value within ``budget`` seconds (the lists made)."""
        if state in self.pending:
            self._finish(state)
        return -math.inf if budget < 0 else self._rows[state][min(int(budget / self.step), self.steps - 1)]

    def _finish(self, state: int) -> None:
        """The row of a state no move reaches, every step at once from its moves (they lead to inner states)."""
        self.pending.discard(state)
        span = slice(self.cuts[state], self.ends[state])
        dst, prize = self.moves[0][span], self.moves[1][span]
        before = np.arange(self.steps)[None, :] - self.back[span][:, None]
        values = np.where(before >= 0, prize[:, None] + self.table[dst[:, None], np.maximum(before, 0)], -np.inf)
        row = np.maximum(self.table[state], values.max(axis=0, initial=-np.inf))
        self.table[state] = row
        if self._rows is not None:
            self._rows[state] = row.tolist()
