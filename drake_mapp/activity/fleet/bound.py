"""A lower bound on a fleet's optimum that counts the work the vehicles share: MILPs over assignments.

Takes a scenario, the path lengths (optionally the energy table), the objective (``"makespan"`` or
``"energy"``), optionally ``exact(v, mask)`` (vehicle v's exact single-vehicle optimum for a set of packages,
the fleet optimiser's oracle) and a time limit; gives back a :class:`FleetBound`: a value never above the
capacity-free fleet optimum (the proven dual bound of MILPs solved by HiGHS through
:func:`scipy.optimize.milp`), the best assignment of packages to vehicles the rounds met, its exact value,
and whether the rounds closed (then bound = value: the assignment is optimal).

Two models, the larger bound kept:

- **Per vehicle, logic-based Benders** (needs ``exact``): binary x[v, p] assigns packages; each vehicle's
  value w[v] is at least its exact value for every set S it is given all of (a vehicle's optimum never falls
  when it gets one more package: drop that package's pickup and delivery and a plan stays a plan), written
  w[v] >= value(S) * (sum of x[v, p] over S - |S| + 1); sets with no plan are forbidden. The cuts start with
  every package alone, every pair and the empty set; each round solves the MILP, evaluates each vehicle's
  chosen set exactly (an upper bound), and adds its cut where the MILP undervalued it. When no cut is
  added, the MILP's assignment is optimal. Identical vehicles (all fields but the name) share cuts and are
  made interchangeable only once: package p goes to the k-th vehicle of its kind only if k <= p.
- **Pooled routing relaxation** (one unit per kind of vehicle, standing for its total work): integer counts
  of flights between the places that matter (start, finish, the packages' origins and destinations), each
  costing the least chained time (energy) between them (:func:`~drake_mapp.activity.tables.cheapest_energy`);
  flow conservation; each assigned package's places entered and left; cycles that do not reach the start cut
  away lazily; flights at least the packages' origin-destination legs over the vehicle's capacity; time at
  least services plus flights plus the recharge the energy beyond the initial energy needs. Makespan: the
  kind's total time over its count; package order, battery limits and where recharging happens are dropped,
  so every fleet plan is a feasible point. The same routing can be added per vehicle (``routing=True``).
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.optimize import Bounds, LinearConstraint, milp
from scipy.sparse import coo_array
from scipy.sparse.csgraph import connected_components

from drake_mapp.activity.tables import Lengths, cheapest_energy, vehicle_flights, vehicle_kind
from drake_mapp.exceptions import DrakeMappError
from drake_mapp.scenario import Scenario
from drake_mapp.status import BoundStatus

_TOL = 1e-6


@dataclass(frozen=True)
class FleetBound:
    """The relaxation's proven bound and the assignment its last solution chose."""

    status: BoundStatus
    """'proven' (the bound holds), 'unsolved' (no bound came within the time: ``value`` is 0)."""
    value: float
    """Never above the capacity-free fleet optimum of the objective."""
    assignment: tuple[int, ...] | None
    """The vehicle of each package in the relaxation's last solution (None: none found)."""
    rounds: int
    """MILPs solved (one per round of subtour cuts)."""
    closed: bool
    """The last MILP was solved to optimality with nothing left to cut (no further round would raise it)."""
    time_s: float
    upper: float = math.inf
    """The exact value of ``assignment`` (capacity-free; inf: not evaluated)."""

    def __post_init__(self):
        object.__setattr__(self, "status", BoundStatus(self.status))


class _Model:
    """Variables: x[u, p] binary, w[u] the unit's value, z[u, a, b] integer flights, r[u] recharge, then t."""

    def __init__(self, scenario: Scenario, lengths: Lengths, energies, objective: str, pooled: bool, routing: bool):
        self.scenario, self.makespan, self.pooled = scenario, objective == "makespan", pooled
        self.routing = routing or pooled
        packages = scenario.packages
        classes: dict[tuple, list[int]] = {}
        for v, vehicle in enumerate(scenario.vehicles):
            classes.setdefault(vehicle_kind(vehicle), []).append(v)
        if pooled:  # one unit per kind of vehicle, standing for all of them (their total work)
            self.units = [(scenario.vehicles[members[0]], len(members), members) for members in classes.values()]
        else:
            self.units = [(vehicle, 1, [v]) for v, vehicle in enumerate(scenario.vehicles)]
        self.V, self.P = len(self.units), len(packages)
        self.columns: list[tuple] = []
        self.x = {(u, p): self._new(("x", u, p)) for u in range(self.V) for p in range(self.P)}
        self.w = [self._new(("w", u)) for u in range(self.V)]
        self.t = self._new(("t",))
        self.z: dict[tuple[int, str, str], int] = {}
        self.cost_t: dict[int, float] = {}
        self.cost_e: dict[int, float] = {}
        self.nodes: list[list[str]] = []
        self.rows: list[tuple[dict[int, float], float, float]] = []
        for p in range(self.P):
            self.row({self.x[u, p]: 1.0 for u in range(self.V)}, 1.0, 1.0)
        for u in range(self.V):  # makespan: the largest vehicle time (pooled: the kind's average); energy: the sum
            self.row({self.w[u]: 1.0, self.t: -1.0}, ub=0.0)
        if not self.makespan:
            self.row({**{w: 1.0 for w in self.w}, self.t: -1.0}, ub=0.0)
        self.kind_of = [vehicle_kind(unit[0]) for unit in self.units]
        self.fixed_zero = set()
        if not pooled:  # identical vehicles: package p goes to the k-th of its kind only if k <= p
            for members in classes.values():
                for k, u in enumerate(members):
                    self.fixed_zero |= {self.x[u, p] for p in range(min(k, self.P))}
        if self.routing:
            for u in range(self.V):
                self._route(u, lengths, energies)

    def _new(self, key) -> int:
        self.columns.append(key)
        return len(self.columns) - 1

    def row(self, coefficients: dict[int, float], lb: float = -np.inf, ub: float = np.inf):
        self.rows.append((coefficients, lb, ub))

    def flights(self, u: int, *, into: str | None = None, out_of: str | None = None) -> dict[int, float]:
        return {
            i: 1.0
            for (k, a, b), i in self.z.items()
            if k == u and (into is None or b == into) and (out_of is None or a == out_of)
        }

    def _route(self, u: int, lengths, energies):
        """The unit's flights between its places, their time and energy, the recharge they need."""
        vehicle, count, _ = self.units[u]
        packages, actions = self.scenario.packages, self.scenario.actions
        names = list(self.scenario.roi_names)
        times, spent = vehicle_flights(vehicle, lengths, energies)
        chain_t, chain_e = cheapest_energy(times, names), cheapest_energy(spent, names)
        nodes = sorted({vehicle.start, vehicle.finish} | {q for p in packages for q in (p.origin, p.destination)})
        self.nodes.append(nodes)
        own = {}
        for a in nodes:
            for b in nodes:
                if a != b and math.isfinite(chain_t[a, b]) and math.isfinite(chain_e[a, b]):
                    own[a, b] = self.z[u, a, b] = self._new(("z", u, a, b))
                    self.cost_t[own[a, b]], self.cost_e[own[a, b]] = chain_t[a, b], chain_e[a, b]
        for node in nodes:  # flow from start to finish (count vehicles of the kind when pooled)
            balance = count * ((node == vehicle.start) - (node == vehicle.finish))
            flow = self.flights(u, out_of=node)
            for i in self.flights(u, into=node):
                flow[i] = flow.get(i, 0.0) - 1.0
            self.row(flow, balance, balance)
        for p, package in enumerate(packages):  # each assigned package's places entered and left
            needs = []
            if package.origin != vehicle.start:
                needs.append(self.flights(u, into=package.origin))
            if package.destination != package.origin:
                needs.append(self.flights(u, into=package.destination))
                needs.append(self.flights(u, out_of=package.origin))
            if vehicle.start not in (package.origin, package.destination) or package.origin != package.destination:
                needs.append(self.flights(u, out_of=vehicle.start))
            for need in needs:
                self.row({**need, self.x[u, p]: -1.0}, 0.0)
        for cost, chain in ((self.cost_t, chain_t), (self.cost_e, chain_e)):
            # carrying: at most `capacity` on board, each package flown at least from its origin to its destination
            carried = {self.x[u, k]: -chain[p.origin, p.destination] / vehicle.capacity for k, p in enumerate(packages)}
            if all(math.isfinite(c) for c in carried.values()):
                self.row({**{i: cost[i] for i in own.values()}, **carried}, 0.0)
        if self.makespan:
            # recharge: energy flown beyond the initial energy comes from stations, at the vehicle's rate
            r = self._new(("r", u))
            rate = vehicle.recharge_rate
            self.row(
                {**{i: self.cost_e[i] / rate for i in own.values()}, r: -1.0}, ub=count * vehicle.initial_energy / rate
            )
            services = {self.x[u, p]: actions.pickup + actions.deliver for p in range(self.P)}
            self.row(
                {**{i: self.cost_t[i] for i in own.values()}, **services, r: 1.0, self.w[u]: -float(count)}, ub=0.0
            )
        else:
            self.row({**{i: self.cost_e[i] for i in own.values()}, self.w[u]: -1.0}, ub=0.0)

    def forbid(self, u: int, mask: int) -> None:
        """No vehicle of this kind can take every package of ``mask`` (it has no plan for them)."""
        members = [p for p in range(self.P) if mask >> p & 1]
        if self.pooled and len(members) != 1:
            return  # two vehicles of the kind might share them
        for k in range(self.V):
            if self.kind_of[k] == self.kind_of[u]:
                self.row({self.x[k, p]: 1.0 for p in members}, ub=len(members) - 1)

    def cut(self, u: int, mask: int, value: float) -> None:
        """A vehicle given every package of ``mask`` is worth at least ``value`` (the set's exact optimum, which
        more packages never lower); on every vehicle of the same kind. Pooled: one package's value bounds t."""
        members = [p for p in range(self.P) if mask >> p & 1]
        if self.pooled:
            if len(members) == 1 and self.makespan:
                self.row({self.x[u, members[0]]: value, self.t: -1.0}, ub=0.0)
            elif len(members) == 1:
                self.row({self.w[u]: 1.0, self.x[u, members[0]]: -value}, lb=0.0)
            return
        for k in range(self.V):
            if self.kind_of[k] == self.kind_of[u]:
                self.row({self.w[k]: 1.0, **{self.x[k, p]: -value for p in members}}, lb=value * (1 - len(members)))

    def solve(self, time_limit: float):
        n = len(self.columns)
        rows, cols, data, lb, ub = [], [], [], [], []
        for k, (coefficients, low, high) in enumerate(self.rows):
            for i, c in coefficients.items():
                rows.append(k)
                cols.append(i)
                data.append(c)
            lb.append(low)
            ub.append(high)
        matrix = coo_array((data, (rows, cols)), shape=(len(self.rows), n)).tocsr()
        integrality = np.array([1 if key[0] in ("x", "z") else 0 for key in self.columns])
        upper = np.array(
            [
                1.0
                if key[0] == "x"
                else (2.0 * self.P + 2) * max(u[1] for u in self.units)
                if key[0] == "z"
                else np.inf
                for key in self.columns
            ]
        )
        for i in self.fixed_zero:
            upper[i] = 0.0
        c = np.zeros(n)
        c[self.t] = 1.0
        return milp(
            c,
            integrality=integrality,
            bounds=Bounds(np.zeros(n), upper),
            constraints=LinearConstraint(matrix, lb, ub),
            options={"time_limit": max(time_limit, 0.01), "mip_rel_gap": 1e-6},
        )

    def subtour_cuts(self, solution) -> int:
        """'Enter this set' cuts for every cycle of the solution that does not reach its vehicle's start."""
        added = 0
        for v, (vehicle, _, _) in enumerate(self.units if self.routing else ()):
            nodes = self.nodes[v]
            index = {a: k for k, a in enumerate(nodes)}
            used = [(index[a], index[b]) for (u, a, b), i in self.z.items() if u == v and solution[i] > 0.5]
            if not used:
                continue
            graph = coo_array(([1] * len(used), tuple(zip(*used, strict=True))), shape=(len(nodes), len(nodes)))
            _, label = connected_components(graph, directed=False)
            home = label[index[vehicle.start]]
            for component in set(label[a] for edge in used for a in edge) - {home}:
                inside = {nodes[k] for k in range(len(nodes)) if label[k] == component}
                entering = {i: 1.0 for (u, a, b), i in self.z.items() if u == v and a not in inside and b in inside}
                for p, package in enumerate(self.scenario.packages):
                    if {package.origin, package.destination} & inside:
                        self.row({**entering, self.x[v, p]: -1.0}, 0.0)
                        added += 1
        return added


def fleet_lower_bound(
    scenario: Scenario,
    lengths: Lengths,
    *,
    energies: Lengths | None = None,
    objective: str = "makespan",
    exact: Callable[[int, int], float] | None = None,
    time_limit_s: float = 10.0,
    max_rounds: int = 60,
    pooled: bool | None = None,
    routing: bool = False,
) -> FleetBound:
    """The relaxation's proven bound (see the module docstring).

    ``exact(v, mask)``: vehicle v's exact optimum with the packages of the bit mask (optional; may raise
    :class:`~drake_mapp.exceptions.DrakeMappError` when out of time, which ends the rounds). With it, every
    package alone and every pair are cuts from the start, and each round's assignment gives its vehicles'
    sets as cuts (logic-based Benders) and an upper bound. ``pooled``: one unit per kind of vehicle with
    its routing (its total work over its count), per vehicle (False), or both, pooled first (None), the
    larger bound kept. ``routing``: the per-vehicle model carries the routing too (slower on big fleets).
    """
    started = time.monotonic()
    if not scenario.packages:
        return FleetBound(BoundStatus.PROVEN, 0.0, (), 0, True, 0.0)
    best = None
    for pool in (True, False) if pooled is None else (pooled,):
        left = time_limit_s - (time.monotonic() - started)
        if left <= 0:
            break
        if not pool and exact is None and not routing:
            continue  # nothing to bound it with
        model = _Model(scenario, lengths, energies, objective, pool, routing)
        found = _solve(model, exact, started + left, max_rounds)
        if best is None or found.value > best.value:
            keep = found.assignment if found.assignment is not None else best and best.assignment
            upper = found.upper if found.assignment is not None else best and best.upper
            best = dataclasses.replace(found, assignment=keep, upper=upper if upper is not None else math.inf)
        elif found.assignment is not None and (best.assignment is None or found.upper < best.upper):
            best = dataclasses.replace(best, assignment=found.assignment, upper=found.upper)
    if best is None:
        return FleetBound(BoundStatus.UNSOLVED, 0.0, None, 0, False, time.monotonic() - started)
    return dataclasses.replace(best, time_s=time.monotonic() - started)


def _solve(model: _Model, exact: Callable[[int, int], float] | None, stop: float, max_rounds: int) -> FleetBound:
    """Rounds of the relaxation on ``model`` (cuts from ``exact`` first, if given) until no cut is added."""
    started = time.monotonic()
    best, assignment, upper, rounds, closed = 0.0, None, math.inf, 0, False
    combine = max if model.makespan else sum
    try:
        if exact is not None:
            _first_cuts(model, exact)
        while rounds < max_rounds:
            left = stop - time.monotonic()
            if left <= 0:
                break
            result = model.solve(left)
            rounds += 1
            bound = getattr(result, "mip_dual_bound", None)
            if bound is not None and math.isfinite(bound):
                best = max(best, float(bound))
            if result.x is None:
                break
            more = model.subtour_cuts(result.x)
            if not model.pooled:
                owner = [max(range(model.V), key=lambda u, p=p: result.x[model.x[u, p]]) for p in range(model.P)]
                masks = [sum(1 << p for p in range(model.P) if owner[p] == u) for u in range(model.V)]
                if exact is not None:
                    values = [exact(model.units[u][2][0], m) for u, m in enumerate(masks)]
                    if combine(values) < upper:
                        upper, assignment = combine(values), tuple(owner)
                    more += _benders_cuts(model, masks, values, result.x)
                elif assignment is None or more == 0:
                    assignment = tuple(owner)
            if more == 0:
                closed = result.status == 0
                break
    except DrakeMappError:
        pass  # out of time in an exact search: the bound so far holds
    status = BoundStatus.PROVEN if rounds and best > 0 else BoundStatus.UNSOLVED
    value = best * (1 - _TOL) if best > 0 else 0.0
    return FleetBound(status, value, assignment, rounds, closed, time.monotonic() - started, upper)


def _first_cuts(model: _Model, exact: Callable[[int, int], float]) -> None:
    """Every package alone (and, per vehicle, nothing and every pair) as cuts from the exact search."""
    kinds = {}
    for u, kind in enumerate(model.kind_of):
        kinds.setdefault(kind, u)
    for u in kinds.values():
        v = model.units[u][2][0]  # a vehicle of this kind
        alone = [exact(v, 1 << p) for p in range(model.P)]
        for p in range(model.P):
            if math.isfinite(alone[p]):
                model.cut(u, 1 << p, alone[p])
            else:  # no vehicle of this kind can deliver it
                model.forbid(u, 1 << p)
        if model.pooled:
            continue
        empty = exact(v, 0)  # flying from start to finish with nothing
        if math.isfinite(empty):
            model.cut(u, 0, empty)
        for p, q in itertools.combinations(range(model.P), 2):
            if math.isinf(alone[p]) or math.isinf(alone[q]):
                continue
            both = exact(v, (1 << p) | (1 << q))
            if math.isinf(both):
                model.forbid(u, (1 << p) | (1 << q))
            elif both > max(alone[p], alone[q]) + 1e-9:
                model.cut(u, (1 << p) | (1 << q), both)


def _benders_cuts(model: _Model, masks: list[int], values: list[float], x) -> int:
    """Each unit's set of the round's assignment at its exact value (logic-based Benders); how many were cut."""
    added = 0
    for u, (m, value) in enumerate(zip(masks, values, strict=True)):
        if math.isinf(value):  # no plan for this set, nor for any set holding it
            model.forbid(u, m)
            added += 1
        elif value > x[model.w[u]] + 1e-6 * max(1.0, value):
            model.cut(u, m, value)
            added += 1
    return added
