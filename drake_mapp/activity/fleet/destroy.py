"""The route search's destroy operators, drawn with fixed odds or by adaptive weights (ALNS: Ropke and Pisinger,
Transportation Science 40(4), 2006).

Takes the search's random generator, the packages' places as indices into the flight-time matrix, the routes in
hand and their values; :meth:`Destroyers.remove` gives the packages one iteration takes out (and which operator
chose them), :meth:`Destroyers.credit` tells the weights how that iteration ended.

The operators (each removes ``k`` packages, ``k`` drawn from 2 to half of them, at least 4):

- ``random``: any ``k``;
- ``slowest``: from the slowest route (and at random elsewhere if it holds fewer);
- ``related`` (Shaw removal): a package and those whose places are nearest its own;
- ``spread`` (Shaw removal, randomised): a package, then again and again a package near one already chosen (the
  ``r``-th nearest with ``r = y ** 6`` of the candidates, ``y`` uniform in [0, 1)), so a removal can span
  two or three routes' packages that lie near each other;
- ``segment``: consecutive stops of one route;
- ``worst``: the packages whose removal saves most, the slowest routes' first (a package's saving is the flight
  time its route loses without it, less how far its route is below the slowest), randomised as ``spread``.

With ``adaptive`` (the fleet option ``adaptive_destroy``), an operator is drawn by weights (Ropke and Pisinger's
scheme): each scores 33 for a new best, 9 for a better current plan and 13 for a worse one accepted, over segments
of ``SEGMENT`` iterations; after each segment an operator's weight moves a ``REACTION`` share of the way to its
mean score in the segment. Without (the default), the four of ``FIXED`` are drawn with its fixed odds: the
route search's walk before the weights, draw for draw. Measured against that walk in the same hours
(``bench_fleet.py``, seeds 0-2, load 7-9): better plans on 10 of 21 instances and worse on 11 (with recharges:
2 x 20 at 60 s two of three better, 3 x 20 at 60 s none, 5 x 40 at 120 s all three, by 3-4 %; recharge-free at
10 s on 2 x 20 to 5 x 40: 5 of 12); so they stay off by default. Everything is drawn from the
search's generator, so the walk stays seeded and counted in iterations.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

OPERATORS = ("random", "slowest", "related", "spread", "segment", "worst")
FIXED = (("random", 0.3), ("slowest", 0.55), ("related", 0.8), ("segment", 1.0))
"""Without adaptive weights: each operator while a uniform draw is below its mark (the route search's odds before
the weights, kept so that its walk is the same)."""
SEGMENT = 100
"""Iterations between weight updates."""
REACTION = 0.2
"""Share of the way an operator's weight moves to its segment's mean score."""
SCORES = {"best": 33.0, "better": 9.0, "accepted": 13.0, "rejected": 0.0}
_LARGEST = 2
"""At most a ``1 / _LARGEST`` share of the packages is removed in one iteration."""
_SKEW = 6
"""Randomised choices pick the ``y ** _SKEW``-th of the candidates in order (Ropke and Pisinger's ``p``)."""


class Destroyers:
    """The destroy operators and their adaptive weights (see the module docstring)."""

    def __init__(self, rng, times: np.ndarray, origins: Sequence[int], targets: Sequence[int],
                 vehicles: int, adaptive: bool = False):
        self.rng, self.vehicles, self.adaptive = rng, vehicles, adaptive
        self.count = len(origins)
        o, d = np.asarray(origins, dtype=int), np.asarray(targets, dtype=int)
        # how near two packages are: the flights between their origins and between their destinations
        self.distance = times[o][:, o] + times[d][:, d]
        self.related = [sorted((q for q in range(self.count) if q != p), key=lambda q, p=p: self.distance[p, q])
                        for p in range(self.count)]
        self.weights = [1.0] * len(OPERATORS)
        self._scores = [0.0] * len(OPERATORS)
        self._uses = [0] * len(OPERATORS)
        self._iterations = 0

    def remove(self, routes: Sequence[Sequence[int]], values: Sequence[float],
               saving) -> tuple[list[int], int]:
        """(packages to remove, the operator's index); ``saving(v, p)``: the flight time route v loses without p."""
        rng, count = self.rng, self.count
        k = rng.randint(min(2, count), max(2, min(count, max(4, count // _LARGEST))))
        op = self._choose()
        name = OPERATORS[op]
        if name == "random":
            chosen = rng.sample(range(count), k)
        elif name == "slowest":
            worst = max(range(self.vehicles), key=lambda v: values[v])
            own = sorted({s >> 1 for s in routes[worst]})
            chosen = rng.sample(own, min(k, len(own)))
            chosen += rng.sample([p for p in range(count) if p not in chosen], k - len(chosen))
        elif name == "related":
            seed = rng.randrange(count)
            chosen = [seed, *self.related[seed][: k - 1]]
        elif name == "spread":
            chosen = self._spread(k)
        elif name == "segment":
            chosen = self._segment(routes, k)
        else:
            chosen = self._worst(routes, values, saving, k)
        return chosen, op

    def credit(self, op: int, outcome: str) -> None:
        """How the iteration of operator ``op`` ended: 'best', 'better', 'accepted' or 'rejected'."""
        self._scores[op] += SCORES[outcome]
        self._uses[op] += 1
        self._iterations += 1
        if self._iterations % SEGMENT == 0:
            for i, uses in enumerate(self._uses):
                if uses:
                    self.weights[i] = (1 - REACTION) * self.weights[i] + REACTION * max(self._scores[i] / uses, 0.1)
            self._scores = [0.0] * len(OPERATORS)
            self._uses = [0] * len(OPERATORS)

    def _choose(self) -> int:
        if not self.adaptive:  # the fixed odds of FIXED
            how = self.rng.random()
            return next((OPERATORS.index(name) for name, below in FIXED if how < below), OPERATORS.index("segment"))
        pick = self.rng.random() * sum(self.weights)
        for i, weight in enumerate(self.weights):
            pick -= weight
            if pick < 0:
                return i
        return len(self.weights) - 1

    def _skewed(self, ordered: list) -> object:
        return ordered[int(self.rng.random() ** _SKEW * len(ordered))]

    def _spread(self, k: int) -> list[int]:
        chosen = [self.rng.randrange(self.count)]
        while len(chosen) < k:
            near = self.rng.choice(chosen)
            taken = set(chosen)
            ordered = [q for q in self.related[near] if q not in taken]
            chosen.append(self._skewed(ordered))
        return chosen

    def _segment(self, routes, k: int) -> list[int]:
        route = routes[self.rng.choice([u for u in range(self.vehicles) if routes[u]] or list(range(self.vehicles)))]
        if not route:
            return self.rng.sample(range(self.count), k)
        start = self.rng.randrange(len(route))
        return sorted({s >> 1 for s in route[start : start + 2 * k]})

    def _worst(self, routes, values, saving, k: int) -> list[int]:
        slowest = max(values)
        worth = {}
        for v, route in enumerate(routes):
            for p in {s >> 1 for s in route}:
                worth[p] = saving(v, p) - (slowest - values[v])
        ordered = sorted(worth, key=lambda p: -worth[p])
        chosen = []
        while len(chosen) < min(k, len(ordered)):
            p = self._skewed(ordered)
            ordered.remove(p)
            chosen.append(p)
        return chosen
