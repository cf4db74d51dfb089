"""Plans recombined from the routes already met: a set-partitioning (or covering) MILP over the best route of each set.

Takes a :class:`RoutePool` (filled by the route search, :mod:`~drake_mapp.activity.fleet.neighbourhood`, with
every route it repairs: per vehicle kind and set of packages, the best route met and its value in the route
model, :mod:`~drake_mapp.activity.fleet.routes`, with its recharges) and gives back the best fleet plan that
takes one of those routes per vehicle and delivers every package exactly once (:func:`recombine`: a
:class:`Recombined`, or None when no such choice beats the given value).

A walk of the route search holds one route per vehicle at a time; the best route it met for a set of packages
may come from one iteration and the best for the other vehicles' sets from others, and no single walk holds them
together. A MILP (HiGHS through :func:`scipy.optimize.milp`) finds such combinations. Makespan: repeatedly the
least total among the choices whose every route is shorter than the best makespan so far (a pure partitioning
MILP, :func:`~drake_mapp.activity.fleet.columns.least_total`, whose relaxation is tight, unlike min-max), until
none is left or time runs out; energy: the least total directly. With ``cover`` the chosen routes may share
packages (each package at least once), and each shared one is then dropped from all but the route where keeping
it costs least (a route without a package is still a route; the route model re-times it): more choices, the
partitions among them. Every route is one the route model timed, so the plan is one the replay accepts once the
vehicles take turns (the caller values it with turns and keeps it only if it is better).

On 3 x 20 with recharges (seed 0), the route search recombining every 100 iterations had 158.76 after 300
iterations, where the same walk without it had 167.01 (and reached 158.76 after 900). On 2 x 20 it found
nothing in 1200 iterations (seeds 0-2): with two vehicles the walk holds each set with its complement already.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.optimize import Bounds, LinearConstraint, milp
from scipy.sparse import coo_array

from drake_mapp.activity.fleet.columns import least_total
from drake_mapp.activity.fleet.routes import RouteModel


@dataclass(frozen=True)
class Recombined:
    """The best choice of pooled routes found."""

    routes: tuple[tuple[int, ...], ...]
    """Per vehicle, its stops (``2 p`` pick up package p, ``2 p + 1`` deliver it)."""
    value: float
    """Their capacity-free objective (makespan: the slowest route; energy: the sum)."""
    columns: int
    """Routes the last MILP chose among."""


def mask_of(route: Sequence[int]) -> int:
    """The set of packages a route picks up, as a bit mask."""
    found = 0
    for stop in route:
        found |= 1 << (stop >> 1)
    return found


class RoutePool:
    """Per vehicle kind and set of packages, the best route met (its value in the route model)."""

    def __init__(self, model: RouteModel):
        self.model = model
        self.best: dict[tuple[int, int], tuple[float, tuple[int, ...]]] = {}
        self.members: dict[int, list[int]] = {}  # the vehicles of each kind
        for v, kind in enumerate(model.kinds):
            self.members.setdefault(kind, []).append(v)
        for vehicles in self.members.values():  # an idle vehicle flies from its start to its finish
            self.add(vehicles[0], ())

    def __len__(self) -> int:
        return len(self.best)

    def add(self, v: int, route: Sequence[int], value: float | None = None) -> None:
        """A route of vehicle ``v`` (valued by the route model unless ``value`` is its value there)."""
        route = tuple(route)
        key = (self.model.kinds[v], mask_of(route))
        known = self.best.get(key)
        if known is not None and known[1] == route:
            return
        value = self.model.value(v, route) if value is None else value
        if math.isfinite(value) and (known is None or value < known[0]):
            self.best[key] = (value, route)


def recombine(pool: RoutePool, *, objective: str = "makespan", below: float = math.inf,
              time_limit_s: float = 5.0, cover: bool = False) -> Recombined | None:
    """The best choice of one pooled route per vehicle delivering every package once, if one is worth less
    than ``below`` (see the module docstring). ``cover``: the routes chosen may share packages, each then
    dropped from all but the route where keeping it costs least."""
    stop = time.monotonic() + time_limit_s
    count = len(pool.model.packages)
    priced = {key: value for key, (value, _) in pool.best.items()}
    best = None
    while time.monotonic() < stop:
        cap = below if best is None else best.value
        slack = 1e-9 * max(1.0, abs(cap)) if math.isfinite(cap) else 0.0
        columns = list(priced) if objective != "makespan" else [k for k, x in priced.items() if x < cap - slack]
        if cover:
            chosen = _least_cover(columns, priced, pool.members, count, stop - time.monotonic())
        else:
            chosen, _ = least_total(columns, priced, pool.members, count, stop - time.monotonic())
        if chosen is None:
            break
        routes: list[tuple[int, ...]] = [()] * len(pool.model.kinds)
        free = {kind: list(vehicles) for kind, vehicles in pool.members.items()}
        for kind, mask in chosen:
            routes[free[kind].pop(0)] = pool.best[kind, mask][1]
        values = [pool.model.value(v, r) for v, r in enumerate(routes)]
        if cover:
            routes, values = _unshared(pool.model, routes, values, objective)
        value = max(values) if objective == "makespan" else sum(values)
        if not value < cap - slack:
            break
        best = Recombined(tuple(routes), value, len(columns))
        if objective != "makespan":
            break
    return best


def _least_cover(columns, priced, members, count, time_limit_s):
    """The (kind, mask) columns of least total value covering each package at least once, at most as many per
    kind as vehicles (the others idle); None when there is none or HiGHS found none in time."""
    columns = [key for key in columns if key[1]]
    if not columns or time_limit_s <= 0:
        return None
    rows, cols = [], []
    for i, (_, mask) in enumerate(columns):
        for p in range(count):
            if mask >> p & 1:
                rows.append(p)
                cols.append(i)
    kinds = list(members)
    for i, (kind, _) in enumerate(columns):
        rows.append(count + kinds.index(kind))
        cols.append(i)
    lb = np.concatenate([np.ones(count), np.zeros(len(kinds))])
    ub = np.concatenate([np.full(count, np.inf), [len(members[k]) for k in kinds]])
    n = len(columns)
    matrix = coo_array((np.ones(len(rows)), (rows, cols)), shape=(count + len(kinds), n)).tocsr()
    found = milp(np.array([priced[key] for key in columns]), integrality=np.ones(n), bounds=Bounds(0, 1),
                 constraints=LinearConstraint(matrix, lb, ub), options={"time_limit": max(time_limit_s, 0.01)})
    if found.x is None:
        return None
    return [key for i, key in enumerate(columns) if found.x[i] > 0.5]


def _unshared(model: RouteModel, routes: list, values: list, objective: str):
    """Each package that several routes deliver kept only in the one where that costs least (dropping a package
    from a route is still a route; the route model re-times it)."""
    routes, values = list(routes), list(values)
    for p in range(len(model.packages)):
        holders = [v for v, r in enumerate(routes) if 2 * p in r]
        if len(holders) < 2:
            continue
        dropped = {v: tuple(s for s in routes[v] if s >> 1 != p) for v in holders}
        trials = []
        for keep in holders:
            trial = list(values)
            for v in holders:
                if v != keep:
                    trial[v] = model.value(v, dropped[v])
            trials.append(((max(trial) if objective == "makespan" else 0.0, sum(trial)), keep, trial))
        _, keep, values = min(trials)
        for v in holders:
            if v != keep:
                routes[v] = dropped[v]
    return routes, values
