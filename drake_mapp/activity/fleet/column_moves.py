"""Cheap pricing for the column generation bound: real routes of more prize than their kind's price, by moves.

Takes the route model (:class:`~drake_mapp.activity.fleet.routes.RouteModel`, which times a route exactly as the
plans are timed) and, for one vehicle, a prize per package, the price a column must beat, a horizon and some
routes to start from (the master's columns in use, the grid DP's routes); gives back real routes within the
horizon that collect more prize than the price, most prize first.

Each start loses its second pickups (and deliveries) of a package (the grid DP's routes may pick one up twice)
and the packages of no prize, then gains packages greedily, the most prize first, each at its best insertion
(:meth:`~drake_mapp.activity.fleet.neighbourhood.RouteSearch.best_insertion`; of the three most prized
packages not on it, the first that fits) while the route stays within the horizon; then, once, each of its two
least prized packages is swapped out for what fits in its place.

This is a heuristic: it proves nothing, it only finds columns. The master (:mod:`~drake_mapp.activity.fleet.master`)
calls it before the exact labelling (:meth:`~drake_mapp.activity.fleet.pricing.Pricer.price`), whose bound alone
counts, and skips the labelling of a kind while it finds new columns above the labelling's floor.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

from drake_mapp.activity.fleet.neighbourhood import RouteSearch
from drake_mapp.activity.fleet.routes import RouteModel

_EPS = 1e-9


def elementary(stops: Iterable[int], prizes: Sequence[float] | None = None) -> tuple[int, ...]:
    """The stops without a package's second pickup (and its delivery) and without packages of no prize (when
    ``prizes`` are given)."""
    seen, kept, open_ = set(), [], set()
    for stop in stops:
        p = stop >> 1
        if not stop & 1:
            if p in seen or (prizes is not None and prizes[p] <= _EPS):
                continue
            seen.add(p)
            open_.add(p)
            kept.append(stop)
        elif p in open_:
            open_.discard(p)
            kept.append(stop)
    return tuple(kept)


class ColumnMoves:
    """Greedy insertion and swaps over routes of one scenario (see the module)."""

    def __init__(self, model: RouteModel, *, candidates: int = 3, swaps: int = 2):
        self.model, self.search = model, RouteSearch(model, "makespan")
        self.services = sum(model.service)  # a pickup and a delivery: the least any insertion adds
        self.candidates, self.swaps = candidates, swaps  # packages tried per insertion; least prized swapped

    def improve(self, v: int, starts: Iterable[Sequence[int]], prizes: Sequence[float], price: float,
                horizon: float, *, limit: int = 10) -> list[tuple[tuple[int, ...], float, float]]:
        """(stops, duration, prize) of routes of vehicle ``v`` within ``horizon`` worth more than ``price``, most
        prize first, at most ``limit``; each grown from one of ``starts``."""
        found: dict[tuple[int, ...], tuple[float, float]] = {}
        tried = set()
        for start in starts:
            route = elementary(start, prizes)
            if route in tried:
                continue
            tried.add(route)
            value = self.model.value(v, route)
            while math.isfinite(value) and value > horizon + _EPS and route:  # too long: drop its least prized
                least = min({s >> 1 for s in route}, key=lambda p: prizes[p])
                route = tuple(s for s in route if s >> 1 != least)
                value = self.model.value(v, route)
            if not math.isfinite(value):
                continue
            route, value = self._fill(v, route, value, prizes, horizon)
            route, value = self._swap(v, route, value, prizes, horizon)
            prize = _prize(route, prizes)
            if prize > price + _EPS:
                found[route] = (value, prize)
        ranked = sorted(found.items(), key=lambda item: (-item[1][1], item[1][0]))
        return [(route, value, prize) for route, (value, prize) in ranked[:limit]]

    def _fill(self, v, route, value, prizes, horizon):
        """Insert packages, the most prize first, while the route stays within the horizon."""
        while value + self.services <= horizon + _EPS:  # else no package's pickup and delivery fit any more
            inside = {s >> 1 for s in route}
            order = sorted((p for p in range(len(prizes)) if prizes[p] > _EPS and p not in inside),
                           key=lambda p: -prizes[p])
            best = None
            for p in order[:self.candidates]:
                trial_value, trial = self.search.best_insertion(v, route, p)
                if trial is not None and trial_value <= horizon + _EPS:
                    best = (trial, trial_value)
                    break  # the most prized package that fits
            if best is None:
                break
            route, value = best
        return route, value

    def _swap(self, v, route, value, prizes, horizon):
        """Each of the least prized packages out, the route filled again; kept when it collects more."""
        inside = sorted({s >> 1 for s in route}, key=lambda p: prizes[p])
        for p in inside[:self.swaps]:
            if p not in {s >> 1 for s in route}:
                continue
            shorter = tuple(s for s in route if s >> 1 != p)
            trial, trial_value = self._fill(v, shorter, self.model.value(v, shorter), prizes, horizon)
            if _prize(trial, prizes) > _prize(route, prizes) + _EPS:
                route, value = trial, trial_value
        return route, value


def _prize(route: Sequence[int], prizes: Sequence[float]) -> float:
    return sum(prizes[s >> 1] for s in route if not s & 1)
