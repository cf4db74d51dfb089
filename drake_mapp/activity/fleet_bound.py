"""A lower bound on a fleet's optimum that counts the work the vehicles share: a routing relaxation as a MILP.

Takes a scenario, the path lengths (optionally the energy table), the objective (``"makespan"`` or
``"energy"``), optionally each vehicle's exact value for every package alone, and a time limit; gives back a
:class:`FleetBound`: a value never above the capacity-free fleet optimum (the MILP's proven dual bound,
HiGHS through :func:`scipy.optimize.milp`), with the relaxation's own assignment of packages to vehicles
(a start for the optimiser's upper bound) and a status.

The relaxation, per vehicle: integer counts of flights between the places that matter (its start and
finish, its packages' origins and destinations), each flight costing the least chained time (energy) between
the two places (:func:`~drake_mapp.activity.tables.cheapest_energy`); flow conservation from start to
finish; each assigned package's places entered and left; cycles that do not reach the start cut away
lazily (solve, find them, add "enter this set" cuts, solve again). Package order, the vehicle's capacity,
battery limits and where recharging happens are dropped. The vehicle's time is at least its services
(pickups and deliveries), its flights and the recharge that the energy flown beyond its initial energy
needs at its rate (recharging being the only source of energy); and at least its exact value for each
package alone. Makespan: the largest vehicle time; energy: the sum of energies flown. Every fleet plan
gives a feasible point of the relaxation (each vehicle's visits to those places, in order, with the
flights between them merged), so its optimum, and the MILP's dual bound, never exceed the fleet optimum.
Identical vehicles (all fields but the name) are made interchangeable only once: package p goes to the
k-th vehicle of its kind only if k <= p.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.optimize import Bounds, LinearConstraint, milp
from scipy.sparse import coo_array
from scipy.sparse.csgraph import connected_components

from drake_mapp.activity.tables import Lengths, cheapest_energy, vehicle_flights
from drake_mapp.scenario import Scenario

_TOL = 1e-6


@dataclass(frozen=True)
class FleetBound:
    """The relaxation's proven bound and the assignment its last solution chose."""

    status: str
    """'proven' (the bound holds), 'unsolved' (no bound came within the time: ``value`` is 0)."""
    value: float
    """Never above the capacity-free fleet optimum of the objective."""
    assignment: tuple[int, ...] | None
    """The vehicle of each package in the relaxation's last solution (None: none found)."""
    rounds: int
    """MILPs solved (one per round of subtour cuts)."""
    closed: bool
    """The last MILP was solved to optimality with no subtour left (no further round would raise it)."""
    time_s: float


def _kind(vehicle) -> tuple:
    return tuple(getattr(vehicle, f) for f in vehicle.__dataclass_fields__ if f != "name")


class _Model:
    """Variables: x[v, p] binary, z[v, a, b] integer flights, r[v] recharge seconds, then the objective t."""

    def __init__(self, scenario: Scenario, lengths: Lengths, energies, objective: str, alone, pooled: bool):
        self.scenario, self.makespan = scenario, objective == "makespan"
        packages = scenario.packages
        classes: dict[tuple, list[int]] = {}
        for v, vehicle in enumerate(scenario.vehicles):
            classes.setdefault(_kind(vehicle), []).append(v)
        if pooled:  # one unit per kind of vehicle, standing for all of them (their total work)
            self.units = [(scenario.vehicles[members[0]], len(members), members) for members in classes.values()]
        else:
            self.units = [(vehicle, 1, [v]) for v, vehicle in enumerate(scenario.vehicles)]
        vehicles = [unit[0] for unit in self.units]
        self.V, self.P = len(vehicles), len(packages)
        names = list(scenario.roi_names)
        self.columns, cost_t, cost_e = [], [], []
        self.x = {(v, p): self._new(("x", v, p)) for v in range(self.V) for p in range(self.P)}
        self.z: dict[tuple[int, str, str], int] = {}
        self.nodes: list[list[str]] = []
        for v, vehicle in enumerate(vehicles):
            times, spent = vehicle_flights(vehicle, lengths, energies)
            chain_t, chain_e = cheapest_energy(times, names), cheapest_energy(spent, names)
            nodes = sorted({vehicle.start, vehicle.finish} | {q for p in packages for q in (p.origin, p.destination)})
            self.nodes.append(nodes)
            for a in nodes:
                for b in nodes:
                    if a != b and math.isfinite(chain_t[a, b]) and math.isfinite(chain_e[a, b]):
                        self.z[v, a, b] = self._new(("z", v, a, b))
                        cost_t.append((self.z[v, a, b], chain_t[a, b]))
                        cost_e.append((self.z[v, a, b], chain_e[a, b]))
        self.r = [self._new(("r", v)) for v in range(self.V)]
        self.t = self._new(("t",))
        self.cost_t, self.cost_e = dict(cost_t), dict(cost_e)
        self.rows: list[tuple[dict[int, float], float, float]] = []
        self._constraints(alone)

    def _new(self, key) -> int:
        self.columns.append(key)
        return len(self.columns) - 1

    def row(self, coefficients: dict[int, float], lb: float = -np.inf, ub: float = np.inf):
        self.rows.append((coefficients, lb, ub))

    def flights(self, v: int, *, into: str | None = None, out_of: str | None = None) -> dict[int, float]:
        return {
            i: 1.0
            for (u, a, b), i in self.z.items()
            if u == v and (into is None or b == into) and (out_of is None or a == out_of)
        }

    def _constraints(self, alone):
        scenario, actions = self.scenario, self.scenario.actions
        for p in range(self.P):
            self.row({self.x[v, p]: 1.0 for v in range(self.V)}, 1.0, 1.0)
        classes: dict[tuple, list[int]] = {}
        for u, (vehicle, _, _) in enumerate(self.units):
            classes.setdefault(_kind(vehicle), []).append(u)
        self.fixed_zero = {
            self.x[v, p] for members in classes.values() for k, v in enumerate(members) for p in range(min(k, self.P))
        }
        for v, (vehicle, count, _) in enumerate(self.units):
            for node in self.nodes[v]:
                balance = count * ((node == vehicle.start) - (node == vehicle.finish))
                flow = self.flights(v, out_of=node)
                for i in self.flights(v, into=node):
                    flow[i] = flow.get(i, 0.0) - 1.0
                self.row(flow, balance, balance)
            for p, package in enumerate(scenario.packages):
                x = self.x[v, p]
                needs = []
                if package.origin != vehicle.start:
                    needs.append(self.flights(v, into=package.origin))
                if package.destination != package.origin:
                    needs.append(self.flights(v, into=package.destination))
                    needs.append(self.flights(v, out_of=package.origin))
                if package.origin != vehicle.start or package.destination != vehicle.start:
                    needs.append(self.flights(v, out_of=vehicle.start))
                for need in needs:
                    self.row({**need, x: -1.0}, 0.0)
            # recharge: energy flown beyond the initial energy comes from stations, at the vehicle's rate
            energy = {i: c for (u, *_), i in self.z.items() if u == v for c in (self.cost_e[i],)}
            self.row(
                {**{i: c / vehicle.recharge_rate for i, c in energy.items()}, self.r[v]: -1.0},
                ub=count * vehicle.initial_energy / vehicle.recharge_rate,
            )
            services = {self.x[v, p]: actions.pickup + actions.deliver for p in range(self.P)}
            if self.makespan:
                time_v = {**{i: self.cost_t[i] for i in energy}, **services, self.r[v]: 1.0}
                self.row({**time_v, self.t: -float(count)}, ub=0.0)
            for p in range(self.P):
                single = alone(self.units[v][2][0], p) if alone is not None else None
                if single is not None and math.isfinite(single) and self.makespan:
                    self.row({self.x[v, p]: single, self.t: -1.0}, ub=0.0)
        if not self.makespan:  # energy: t is the energy flown by the whole fleet
            self.row({**self.cost_e, self.t: -1.0}, ub=0.0)
            for v in range(self.V):
                for p in range(self.P):
                    single = alone(self.units[v][2][0], p) if alone is not None else None
                    if single is not None and math.isfinite(single):
                        energy = {i: self.cost_e[i] for (u, *_), i in self.z.items() if u == v}
                        self.row({**energy, self.x[v, p]: -single}, 0.0)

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
        for v, (vehicle, _, _) in enumerate(self.units):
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
    alone: Callable[[int, int], float] | None = None,
    time_limit_s: float = 10.0,
    max_rounds: int = 20,
    pooled: bool | None = None,
) -> FleetBound:
    """The routing relaxation's proven bound (see the module docstring); ``alone(v, p)``: vehicle v's exact
    value with package p alone (optional, tightens the bound). ``pooled``: one unit per kind of vehicle (its
    total work over its count: smaller, so it solves on big fleets), per vehicle (False), or both, the
    pooled one first (None), the larger bound kept."""
    started = time.monotonic()
    if not scenario.packages:
        return FleetBound("proven", 0.0, (), 0, True, 0.0)
    best = None
    for pool in (True, False) if pooled is None else (pooled,):
        left = time_limit_s - (time.monotonic() - started)
        if left <= 0:
            break
        found = _solve(_Model(scenario, lengths, energies, objective, alone, pool), left, max_rounds, pool)
        if best is None or found.value > best.value:
            best = (
                found
                if best is None or found.assignment is not None
                else dataclasses.replace(found, assignment=best.assignment)
            )
        elif best.assignment is None and found.assignment is not None:
            best = dataclasses.replace(best, assignment=found.assignment)
        if best.closed and not pool:
            break
    if best is None:
        return FleetBound("unsolved", 0.0, None, 0, False, time.monotonic() - started)
    return dataclasses.replace(best, time_s=time.monotonic() - started)


def _solve(model: _Model, time_limit_s: float, max_rounds: int, pooled: bool) -> FleetBound:
    started = time.monotonic()
    best, assignment, rounds, closed = 0.0, None, 0, False
    while rounds < max_rounds:
        left = time_limit_s - (time.monotonic() - started)
        if left <= 0:
            break
        result = model.solve(left)
        rounds += 1
        bound = getattr(result, "mip_dual_bound", None)
        if bound is not None and math.isfinite(bound):
            best = max(best, float(bound))
        if result.x is None:
            break
        if not pooled:
            assignment = tuple(max(range(model.V), key=lambda v, p=p: result.x[model.x[v, p]]) for p in range(model.P))
        if model.subtour_cuts(result.x) == 0:
            closed = result.status == 0
            break
    status = "proven" if rounds and best > 0 else "unsolved"
    return FleetBound(
        status, best * (1 - _TOL) if best > 0 else 0.0, assignment, rounds, closed, time.monotonic() - started
    )
