"""Each vehicle's plan per set of packages, for the fleet optimiser: exact and memoised, or a few at a time.

Takes a scenario, the path lengths (optionally the energy table) and the fleet optimiser's options
(:class:`~drake_mapp.activity.fleet.optimiser.FleetOptions`: objective, epsilon, label cap) and gives back, per vehicle
and set of packages (a bit mask over ``scenario.packages``): :meth:`VehicleOracle.value`, the exact
single-vehicle optimum (:func:`~drake_mapp.activity.exact.search.optimal_single_vehicle_plan`, memoised per
vehicle kind: vehicles equal but for their names share it; inf when there is no plan) with its schedule;
and :meth:`VehicleOracle.upper_plan`, a plan fast on big sets (the packages taken three at a time, nearest first, each
chunk an exact plan), for the optimiser's first assignment; :meth:`VehicleOracle.within`, the exact optimum only
if it is at most a cap (the search cut off there, and what it proved above the cap remembered).

Packages with the same origin and destination are interchangeable: a set's search runs once for all the
sets that differ only by which of such packages they hold, and its plan is handed on with the names swapped.
"""

from __future__ import annotations

import dataclasses
import math
import time

from drake_mapp.activity.exact.search import optimal_single_vehicle_plan
from drake_mapp.activity.schedule import ActivityPlan
from drake_mapp.activity.tables import Lengths, cheapest_energy, vehicle_flights, vehicle_kind
from drake_mapp.exceptions import DrakeMappError
from drake_mapp.scenario import Scenario, Vehicle
from drake_mapp.status import ActivityStatus


class VehicleOracle:
    """Each vehicle's exact optimum per set of packages (a bit mask), memoised by vehicle kind."""

    def __init__(self, scenario: Scenario, lengths: Lengths, energies, options, deadline: float | None):
        self.scenario, self.lengths, self.energies, self.options, self.deadline = (
            scenario,
            lengths,
            energies,
            options,
            deadline,
        )
        self.kinds = [vehicle_kind(v) for v in scenario.vehicles]
        self.members: dict[tuple, list[int]] = {}  # the vehicles of each kind, in order
        for v, kind in enumerate(self.kinds):
            self.members.setdefault(kind, []).append(v)
        self.memo: dict[tuple, float] = {}
        self.plans: dict[tuple, ActivityPlan] = {}
        self.chained: dict[tuple, tuple[list, float]] = {}
        self.too_big: set[tuple] = set()  # exact searches that did not finish in first_try_s
        self.above: dict[tuple, float] = {}  # (kind, canonical mask) -> a value the optimum is proven above
        twins: dict[tuple[str, str], list[int]] = {}
        for i, package in enumerate(scenario.packages):
            twins.setdefault((package.origin, package.destination), []).append(i)
        self.twins = [members for members in twins.values() if len(members) > 1]
        budget = options.time_limit_s
        self.first_try_s = options.first_try_s if options.first_try_s is not None else (budget or 4.0) / 20
        self.calls = 0

    def part(self, v: int, mask: int) -> Scenario:
        packages = tuple(p for i, p in enumerate(self.scenario.packages) if mask >> i & 1)
        return dataclasses.replace(self.scenario, vehicles=(self.scenario.vehicles[v],), packages=packages)

    def assign(self, chosen) -> tuple[int, ...]:
        """One bit mask per vehicle from chosen (kind, mask) sets, as many of each kind as it has vehicles."""
        masks, free = [0] * len(self.kinds), {kind: list(vehicles) for kind, vehicles in self.members.items()}
        for kind, mask in chosen:
            masks[free[kind].pop()] = mask
        return tuple(masks)

    def canonical(self, mask: int) -> tuple[int, dict[int, int]]:
        """The set with each group of interchangeable packages replaced by its first members, and the renaming
        (canonical package -> this set's package) that turns the canonical set's plan into this set's."""
        renaming = {}
        for members in self.twins:
            held = [p for p in members if mask >> p & 1]
            for first, own in zip(members, held, strict=False):
                mask &= ~(1 << own)
                renaming[first] = own
            for first in members[: len(held)]:
                mask |= 1 << first
        return mask, renaming

    def value(self, v: int, mask: int, *, limit_s: float | None = None) -> float:
        """The exact optimum (raises DrakeMappError past the deadline, or past ``limit_s`` for this call)."""
        found = self._search(v, mask, limit_s, None)
        return math.inf if found is None else found

    def within(self, v: int, mask: int, cap: float, *, limit_s: float | None = None) -> float | None:
        """The exact optimum if it is at most ``cap``, else None (proven: no plan for these packages is worth
        ``cap`` or less). The search is cut off at the cap, so a set far above it costs little."""
        value = self._search(v, mask, limit_s, cap)  # known already (perhaps as a twin's), or cut off at the cap
        return value if value is not None and value <= cap else None

    def _search(self, v: int, mask: int, limit_s: float | None, cap: float | None) -> float | None:
        key = (self.kinds[v], mask)
        if key in self.memo:
            return self.memo[key]
        canonical, renaming = self.canonical(mask)
        twin = (self.kinds[v], canonical)
        if twin not in self.memo:
            if cap is not None and self.above.get(twin, -math.inf) >= cap:
                return None
            left = None if self.deadline is None else self.deadline - time.monotonic()
            if left is not None and left <= 0:
                raise DrakeMappError("the fleet optimiser reached its time limit")
            if limit_s is not None:
                left = limit_s if left is None else min(left, limit_s)
            self.calls += 1
            plan = optimal_single_vehicle_plan(
                self.part(v, canonical),
                self.lengths,
                energies=self.energies,
                objective=self.options.objective,
                time_limit_s=left,
                max_labels=self.options.max_labels,
                epsilon=self.options.epsilon,
                cutoff=cap,
            )
            if plan.status == ActivityStatus.UNSOLVED:  # cut off: worth more than the cap
                self.above[twin] = max(cap, self.above.get(twin, -math.inf))
                return None
            self.memo[twin] = plan.objective_value if plan.status == ActivityStatus.OPTIMAL else math.inf
            self.plans[twin] = plan
        if twin != key:  # the same plan, each interchangeable package under this set's own name
            names = {self.scenario.packages[a].name: self.scenario.packages[b].name for a, b in renaming.items()}
            plan = self.plans[twin]
            schedule = tuple(
                dataclasses.replace(a, parameters=(a.parameters[0], names.get(a.parameters[1], a.parameters[1]),
                                                   *a.parameters[2:]))
                if a.action in ("pickup", "deliver") else a
                for a in plan.schedule
            )
            self.memo[key], self.plans[key] = self.memo[twin], dataclasses.replace(plan, schedule=schedule)
        return self.memo[key]

    def schedule(self, v: int, mask: int):
        """The vehicle's plan for these packages, scheduled with epsilon, its own name on every action."""
        self.value(v, mask)
        plan = self.plans[self.kinds[v], mask]
        name = self.scenario.vehicles[v].name
        return [dataclasses.replace(a, parameters=(name, *a.parameters[1:])) for a in plan.schedule]

    def upper(self, v: int, mask: int) -> float:
        """A plan's value for the vehicle and packages: the exact one if it comes fast, else a few at a time."""
        return self.upper_plan(v, mask)[1]

    def upper_plan(self, v: int, mask: int) -> tuple[list, float]:
        """(schedule, value) of :meth:`upper`: the exact plan, or the packages taken a few at a time."""
        key = (self.kinds[v], mask)
        if key not in self.memo and key not in self.too_big and mask.bit_count() <= self.options.exact_size:
            try:  # the exact plan if it comes within a small share of the budget
                self.value(v, mask, limit_s=self.first_try_s)
            except DrakeMappError:
                self.too_big.add(key)
        if key in self.memo:
            value = self.memo[key]
            return (self.schedule(v, mask) if math.isfinite(value) else []), value
        if key not in self.chained:
            self.chained[key] = self._one_at_a_time(v, mask)
        schedule, value = self.chained[key]
        name = self.scenario.vehicles[v].name
        return [dataclasses.replace(a, parameters=(name, *a.parameters[1:])) for a in schedule], value

    def _one_at_a_time(self, v: int, mask: int, chunk: int = 3) -> tuple[list, float]:
        """Nearest packages first, ``chunk`` at a time, each chunk an exact plan from where the last left off.

        A chunk ends where its last package (in nearest-first order) is delivered, or, if that would leave
        too little energy to reach a station, at the station nearest there.
        """
        vehicle = self.scenario.vehicles[v]
        chain = cheapest_energy(vehicle_flights(vehicle, self.lengths, self.energies)[1], list(self.scenario.roi_names))
        stations = [r.name for r in self.scenario.regions_of_interest if r.kind == "recharge"]
        left = [p for i, p in enumerate(self.scenario.packages) if mask >> i & 1]
        here, energy, now, spent, schedule = vehicle.start, vehicle.initial_energy, 0.0, 0.0, []
        while True:
            if left:
                packages, at = [], here
                while left and len(packages) < chunk:
                    package = min(left, key=lambda p, at=at: chain[at, p.origin])
                    left.remove(package)
                    packages.append(package)
                    at = package.origin
                packages, target = tuple(packages), package.destination
            else:
                packages, target = (), vehicle.finish
            plan = self._leg(vehicle, here, target, energy, packages)
            if plan is not None and packages:
                after = min(vehicle.energy_capacity, plan.replay.energy[vehicle.name][-1][1])
                if stations and after < min(chain[target, s] for s in stations) - 1e-9:
                    plan = None  # stranded: end this leg at the station nearest the destination
            if plan is None and packages and stations:
                target = min(stations, key=lambda s: chain[package.destination, s])
                plan = self._leg(vehicle, here, target, energy, packages)
            if plan is None:
                return [], math.inf
            offset = now + (self.options.epsilon if schedule and plan.schedule else 0.0)
            schedule += [dataclasses.replace(a, start=a.start + offset) for a in plan.schedule]
            now = max([now, *(a.end for a in schedule)])
            spent += plan.objective_value if self.options.objective == "energy" else 0.0
            energy = min(vehicle.energy_capacity, plan.replay.energy[vehicle.name][-1][1])
            here = target
            if not packages:
                return schedule, (spent if self.options.objective == "energy" else now)

    def _leg(self, vehicle: Vehicle, here: str, target: str, energy: float, packages) -> ActivityPlan | None:
        leg = dataclasses.replace(vehicle, start=here, finish=target, initial_energy=energy)
        plan = optimal_single_vehicle_plan(
            dataclasses.replace(self.scenario, vehicles=(leg,), packages=packages),
            self.lengths,
            energies=self.energies,
            epsilon=self.options.epsilon,
            objective=self.options.objective,
            max_labels=self.options.max_labels,
        )
        return plan if plan.status == ActivityStatus.OPTIMAL else None
