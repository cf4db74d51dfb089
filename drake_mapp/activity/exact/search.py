"""An exact reference planner: the true minimum makespan, to measure engines against.

Takes a scenario (:func:`optimal_plan`: any number of vehicles, by assigning packages to vehicles;
:func:`optimal_single_vehicle_plan`: one vehicle) and the path lengths (optionally the paper's separate energy table)
and gives back an :class:`~drake_mapp.activity.schedule.ActivityPlan` whose makespan is the optimum of
the same model the engines solve (:mod:`drake_mapp.activity.model.problem`: flights of length / speed,
pickups and deliveries at the package's places, at most ``capacity`` on board, recharge only with
nothing on board, at the recharge rate, up to the battery's capacity), without the engines' epsilon
separation between consecutive actions.

The search is label-setting (Dijkstra on time) over (place, state of every package), with Pareto labels
(time, energy, headroom). Recharge amounts are decided lazily: ``headroom`` is how much more the vehicle
could have charged at the last station where it could charge; a flight the battery cannot cover draws
the shortfall from it (costing shortfall / rate seconds). This is exact because the recharge rate is
constant: where the energy is charged changes no time, only whether the battery's capacity allows it.
Exponential in the number of packages (3 states each); meant for small missions.
"""

from __future__ import annotations

import dataclasses
import heapq
import itertools
import time
from collections.abc import Sequence
from dataclasses import dataclass

from drake_mapp.activity.airspace import Airspace, FlightExclusion
from drake_mapp.activity.capacity import serialise_places
from drake_mapp.activity.exact.guide import Estimate, useful_targets
from drake_mapp.activity.schedule import ActivityPlan, ScheduledAction, replay
from drake_mapp.activity.tables import Lengths, cheapest_energy, vehicle_flights
from drake_mapp.exceptions import DrakeMappError, OptionsError
from drake_mapp.scenario import Scenario
from drake_mapp.status import ActivityStatus

_EPS = 1e-9


OBJECTIVES = ("makespan", "energy")
"""What the exact searches minimise: the end of the last action, or the energy flown (all vehicles)."""


@dataclass(frozen=True)
class _Label:
    time: float
    spent: float  # energy flown so far
    energy: float
    headroom: float
    place: str
    packages: tuple[int, ...]  # 0 at origin, 1 on board, 2 delivered
    move: tuple[str, ...] | None
    parent: _Label | None


def _dominated(label: _Label, front: list[_Label], by_energy: bool = False) -> bool:
    return any(
        (o.spent <= label.spent + _EPS if by_energy else o.time <= label.time + _EPS)
        and o.energy >= label.energy - _EPS
        and o.energy + o.headroom >= label.energy + label.headroom - _EPS
        for o in front
    )


def optimal_single_vehicle_plan(
    scenario: Scenario,
    lengths: Lengths,
    *,
    energies: Lengths | None = None,
    epsilon: float = 0.0,
    max_labels: int = 2_000_000,
    time_limit_s: float | None = None,
    objective: str = "makespan",
    cutoff: float | None = None,
) -> ActivityPlan:
    """The minimum-makespan plan of a one-vehicle mission (status 'optimal'), or status 'infeasible'.

    With ``objective="energy"`` the plan flies the least energy instead (the fastest among those is
    not guaranteed); ``ActivityPlan.objective_value`` holds the optimum of the objective without epsilon.

    ``epsilon`` seconds separate consecutive actions in the returned schedule, as PDDL validators
    require (UP and Kairos use 0.001); the optimum itself is found without it, so with ``epsilon = 0``
    ``makespan`` is the true optimum and with ``epsilon > 0`` it is that plan's makespan as scheduled.

    ``cutoff``: only plans worth at most this much are searched for; when the optimum is above it the answer
    is status 'unsolved' with ``lower_bound = cutoff`` (proven: no plan is worth less), not 'infeasible'.

    When every direct flight is the cheapest way between its places in time and in energy (as with shortest
    path lengths), the vehicle flies only where it can do something (a pending pickup, a delivery on board,
    a station with nothing on board, the finish): stopping anywhere else is never better. Otherwise every
    flight is tried.

    Raises:
        DrakeMappError: the scenario has more than one vehicle, or the search exceeds ``max_labels``
            or ``time_limit_s``.
    """
    if len(scenario.vehicles) != 1:
        raise DrakeMappError("the exact reference search plans exactly one vehicle")
    if objective not in OBJECTIVES:
        raise OptionsError(f"objective must be one of {OBJECTIVES}, not {objective!r}")
    search = _Search(scenario, lengths, energies, by_energy=objective == "energy", max_labels=max_labels,
                     time_limit_s=time_limit_s, cutoff=cutoff)
    best = search.run()
    elapsed = time.monotonic() - search.started
    if best is None and cutoff is not None:
        return ActivityPlan(status="unsolved", schedule=(), makespan=float("inf"), engine="reference",
                            solve_time_s=elapsed, objective=objective, lower_bound=cutoff)
    if best is None:
        return _answer(scenario, None, float("inf"), lengths, energies, elapsed)
    schedule = _schedule(best, search.vehicle, scenario, search.flight_time, search.flight_energy, search.stations,
                         epsilon)
    plan = _answer(scenario, schedule, max((a.end for a in schedule), default=0.0), lengths, energies, elapsed)
    value = best.spent if search.by_energy else best.time
    return dataclasses.replace(plan, objective=objective, objective_value=value, lower_bound=value, gap=0.0)


class _Search:
    """One label-setting search: the vehicle's flights, its stations and useful targets, the estimate (all fixed),
    and the frontier (the heap of labels to expand, the Pareto front at each place and state of the packages)."""

    def __init__(self, scenario: Scenario, lengths: Lengths, energies: Lengths | None, *, by_energy: bool,
                 max_labels: int, time_limit_s: float | None, cutoff: float | None):
        self.started = time.monotonic()
        self.scenario, self.by_energy = scenario, by_energy
        self.max_labels, self.time_limit_s, self.cutoff = max_labels, time_limit_s, cutoff
        self.vehicle = vehicle = scenario.vehicles[0]
        self.flight_time, self.flight_energy = vehicle_flights(vehicle, lengths, energies)
        self.stations = {r.name for r in scenario.regions_of_interest if r.kind == "recharge"}
        self.neighbours: dict[str, list[str]] = {}
        for a, b in self.flight_time:
            self.neighbours.setdefault(a, []).append(b)
        names = list(scenario.roi_names)
        chain_t, chain_e = cheapest_energy(self.flight_time, names), cheapest_energy(self.flight_energy, names)
        self.useful = useful_targets(scenario, vehicle, self.flight_time, self.flight_energy, self.stations,
                                     chain_t, chain_e)
        self.estimate = Estimate(scenario, vehicle, chain_e if by_energy else chain_t, by_energy)
        self.fronts: dict[tuple[str, tuple[int, ...]], list[_Label]] = {}
        self.counter = itertools.count()
        self.created = 0
        start = _Label(0.0, 0.0, vehicle.initial_energy, 0.0, vehicle.start, (0,) * len(scenario.packages), None,
                       None)
        start = self.settle(start)
        self.heap = [((self.estimate(start), 0.0), next(self.counter), start)]

    def run(self) -> _Label | None:
        """Expand labels cheapest first until one has every package delivered at the finish (the optimum), or
        none is left (None: no plan, or none within the cutoff)."""
        goal = (2,) * len(self.scenario.packages)
        finish = self.vehicle.finish
        while self.heap:
            _, _, label = heapq.heappop(self.heap)
            front = self.fronts.setdefault((label.place, label.packages), [])
            if _dominated(label, front, self.by_energy):
                continue
            front.append(label)
            if label.packages == goal and label.place == finish:
                return label
            for successor in self.flights(label) + self.actions(label):
                self.push(self.settle(successor))
        return None

    def settle(self, label: _Label) -> _Label:
        """At a station with nothing on board the vehicle may charge here: headroom to a full battery."""
        if label.place in self.stations and 1 not in label.packages:
            headroom = self.vehicle.energy_capacity - label.energy
            if headroom > label.headroom:
                return dataclasses.replace(label, headroom=headroom)
        return label

    def flights(self, label: _Label) -> list[_Label]:
        """The flights from a label's place that the battery can cover, drawing a shortfall from the headroom."""
        vehicle, flight_energy, flight_time = self.vehicle, self.flight_energy, self.flight_time
        targets = self.useful(label) if self.useful is not None else self.neighbours.get(label.place, ())
        successors = []
        for target in targets:
            need = flight_energy[label.place, target]
            shortfall = max(0.0, need - label.energy)
            if shortfall > label.headroom + _EPS:
                continue
            draw_time = shortfall / vehicle.recharge_rate if shortfall > 0 else 0.0
            successors.append(_Label(label.time + draw_time + flight_time[label.place, target], label.spent + need,
                                     label.energy + shortfall - need, label.headroom - shortfall, target,
                                     label.packages, ("navigate", label.place, target), label))
        return successors

    def actions(self, label: _Label) -> list[_Label]:
        """The pickups (room on board) and deliveries (on board) possible at a label's place."""
        scenario = self.scenario
        on_board = label.packages.count(1)
        successors = []
        for i, package in enumerate(scenario.packages):
            state = label.packages[i]
            if state == 0 and package.origin == label.place and on_board < self.vehicle.capacity:
                action, duration = "pickup", scenario.actions.pickup
            elif state == 1 and package.destination == label.place:
                action, duration = "deliver", scenario.actions.deliver
            else:
                continue
            states = label.packages[:i] + (state + 1,) + label.packages[i + 1 :]
            successors.append(_Label(label.time + duration, label.spent, label.energy, label.headroom, label.place,
                                     states, (action, package.name, label.place), label))
        return successors

    def push(self, successor: _Label) -> None:
        """Queue a label no label at its place and state dominates, unless it is worth more than the cutoff
        whatever follows (the estimate never overestimates); raises DrakeMappError past the label or time cap."""
        if _dominated(successor, self.fronts.get((successor.place, successor.packages), []), self.by_energy):
            return
        self.created += 1
        if (self.time_limit_s is not None and self.created % 1024 == 0
                and time.monotonic() - self.started > self.time_limit_s):
            raise DrakeMappError(f"the exact search exceeded its {self.time_limit_s:g} s time limit")
        if self.created > self.max_labels:
            raise DrakeMappError(f"the exact search exceeded {self.max_labels} labels; the mission is too big")
        ahead = self.estimate(successor)
        if self.by_energy:
            cost = (successor.spent + ahead, successor.time)
        else:
            cost = (successor.time + ahead, successor.spent)
        cutoff = self.cutoff
        if cutoff is not None and cost[0] > cutoff + _EPS * max(1.0, abs(cutoff)):
            return
        heapq.heappush(self.heap, (cost, next(self.counter), successor))


def _answer(scenario, schedule, makespan, lengths, energies, elapsed) -> ActivityPlan:
    """The search's result: 'optimal' with its replay, or 'infeasible' when there is no schedule."""
    if schedule is None:
        return ActivityPlan(
            status="infeasible", schedule=(), makespan=float("inf"), engine="reference", solve_time_s=elapsed
        )
    return ActivityPlan(
        status="optimal",
        schedule=schedule,
        makespan=makespan,
        engine="reference",
        replay=replay(scenario, schedule, lengths, energies=energies),
        solve_time_s=elapsed,
    )


def _schedule(
    best: _Label, vehicle, scenario, flight_time, flight_energy, stations, epsilon: float
) -> tuple[ScheduledAction, ...]:
    """Rebuild the schedule with the recharges the lazy draws imply (at the last chargeable station)."""
    moves = []
    label = best
    while label.parent is not None:
        moves.append(label.move)
        label = label.parent
    moves.reverse()
    charge = lazy_charges(moves, vehicle.start, vehicle.initial_energy, flight_energy, stations)
    schedule, now = [], 0.0

    def add(action, parameters, duration):
        nonlocal now
        if schedule:
            now += epsilon
        schedule.append(ScheduledAction(start=now, duration=duration, action=action, parameters=parameters))
        now += duration

    if charge.get(-1, 0.0) > 0:
        add("recharge", (vehicle.name, vehicle.start), charge[-1] / vehicle.recharge_rate)
    for index, move in enumerate(moves):
        if move[0] == "navigate":
            add("navigate", (vehicle.name, move[1], move[2]), flight_time[move[1], move[2]])
        else:
            duration = scenario.actions.pickup if move[0] == "pickup" else scenario.actions.deliver
            add(move[0], (vehicle.name, move[1], move[2]), duration)
        if charge.get(index, 0.0) > 0:
            add("recharge", (vehicle.name, schedule[-1].parameters[-1]), charge[index] / vehicle.recharge_rate)
    return tuple(schedule)


def optimal_plan(
    scenario: Scenario,
    lengths: Lengths,
    *,
    energies: Lengths | None = None,
    epsilon: float = 0.0,
    time_limit_s: float | None = None,
    max_assignments: int = 100_000,
    airspace: Airspace | Sequence[FlightExclusion] | None = None,
) -> ActivityPlan:
    """The minimum-makespan plan for any number of vehicles (status 'optimal'), or status 'infeasible'.

    In this model vehicles share nothing but places (no hand-overs: a package is delivered only at its
    destination by the vehicle that picked it up), so without capacity limits the fleet's optimum is the
    best assignment of packages to vehicles, each vehicle flying its own single-vehicle optimum, the
    makespan being the slowest vehicle's. Every assignment is tried (each vehicle's optimum per subset
    of packages is computed once), with pruning by the best makespan so far. Where more vehicles want a
    place than it takes (a recharge station takes one by default), they take turns
    (:func:`~drake_mapp.activity.capacity.serialise_places`); if that delays the end, the plan is
    'solved', not 'optimal' (the fleet optimiser, :mod:`drake_mapp.activity.fleet.optimiser`, searches further).
    ``lower_bound`` is the capacity-free optimum without the epsilon separations. With one vehicle it is
    always exact. ``airspace`` (:class:`~drake_mapp.activity.airspace.Airspace` or its exclusions): flights
    two vehicles may not fly at some relative times; the vehicles wait for them as at a full place.

    Raises:
        DrakeMappError: more than ``max_assignments`` assignments, or ``time_limit_s`` exceeded.
    """
    started = time.monotonic()
    if len(scenario.vehicles) == 1:
        return optimal_single_vehicle_plan(
            scenario, lengths, energies=energies, epsilon=epsilon, time_limit_s=time_limit_s
        )
    vehicles, packages = scenario.vehicles, scenario.packages
    if len(vehicles) ** len(packages) > max_assignments:
        raise DrakeMappError(f"{len(vehicles)}^{len(packages)} assignments exceed {max_assignments}")
    memo: dict[tuple[int, tuple[int, ...]], ActivityPlan] = {}

    def solo(v: int, subset: tuple[int, ...]) -> ActivityPlan:
        if (v, subset) not in memo:
            left = None if time_limit_s is None else max(0.0, time_limit_s - (time.monotonic() - started))
            if left is not None and left <= 0:
                raise DrakeMappError(f"the exact search exceeded its {time_limit_s:g} s time limit")
            part = dataclasses.replace(scenario, vehicles=(vehicles[v],), packages=tuple(packages[i] for i in subset))
            memo[v, subset] = optimal_single_vehicle_plan(
                part, lengths, energies=energies, epsilon=epsilon, time_limit_s=left
            )
        return memo[v, subset]

    best_makespan, best_parts = float("inf"), None
    for assignment in itertools.product(range(len(vehicles)), repeat=len(packages)):
        parts, makespan = [], 0.0
        for v in range(len(vehicles)):
            plan = solo(v, tuple(i for i, owner in enumerate(assignment) if owner == v))
            # compared without the epsilon separations: the model's own optimum, a valid bound below
            optimal = plan.status is ActivityStatus.OPTIMAL
            makespan = max(makespan, plan.objective_value if optimal else float("inf"))
            if not optimal or makespan >= best_makespan:
                break
            parts.append(plan)
        else:
            best_makespan, best_parts = makespan, parts
    elapsed = time.monotonic() - started
    if best_parts is None:
        return _answer(scenario, None, float("inf"), lengths, energies, elapsed)
    taken = serialise_places(scenario, [a for part in best_parts for a in part.schedule], epsilon=epsilon,
                             airspace=airspace)
    plan = _answer(scenario, taken.schedule, taken.makespan, lengths, energies, elapsed)
    if taken.makespan > taken.makespan_before + _EPS:  # vehicles took turns at a full place: optimum unproven
        plan = dataclasses.replace(plan, status="solved")
    gap = max(0.0, (plan.makespan - best_makespan) / plan.makespan) if plan.makespan > 0 else 0.0
    # the capacity-free optimum bounds every plan (taking turns only adds time)
    return dataclasses.replace(plan, objective_value=plan.makespan, lower_bound=best_makespan, gap=gap)


def lazy_charges(moves, start: str, initial_energy: float, flight_energy, stations) -> dict[int, float]:
    """The energy charged at each chargeable stop of ``moves`` when every charge is put off until needed.

    ``moves``: ("navigate", from, to) or ("pickup" | "deliver", ...) tuples in order; a stop is chargeable at a
    station with nothing on board; index -1 is the start. Returns {index of the move after which the vehicle
    charges (or -1): energy charged}, each charge exactly what the flights up to the next chargeable stop lack.
    """
    charge: dict[int, float] = {}
    energy, last_stop, on_board, place = float(initial_energy), None, 0, start
    if place in stations:
        last_stop = -1
    for index, move in enumerate(moves):
        if move[0] == "navigate":
            need = flight_energy[move[1], move[2]]
            if energy < need:
                charge[last_stop] = charge.get(last_stop, 0.0) + need - energy
                energy = need
            energy -= need
            place = move[2]
        else:
            on_board += 1 if move[0] == "pickup" else -1
        if place in stations and on_board == 0:
            last_stop = index
    return charge
