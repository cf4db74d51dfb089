"""The mission as a unified-planning temporal, numeric planning problem.

Takes a :class:`~drake_mapp.scenario.Scenario` and the geometry stage's table of path lengths
(``lengths[(from, to)]``, map units, per ordered pair of region-of-interest names) and gives back a
:class:`MissionModel`: the UP ``Problem`` plus the maps between UP names and scenario names.

The model (the paper's domain, generalised to several vehicles and to a carrying capacity):

- types ``vehicle``, ``package``, ``location`` and ``recharge_station`` (a kind of location);
- ``navigate(v, from, to)``: duration = length / speed; at start the battery must cover
  ``energy_per_length x length`` (or the ``energies`` table), which is spent at start;
- ``pickup(v, p, l)`` / ``deliver(v, p, l)``: the scenario's fixed durations, the vehicle stays at ``l``;
  at most ``vehicle.capacity`` packages on board; delivery only at the package's destination;
- ``recharge(v, s)``: at a station, with nothing on board (as in the paper); energy rises at the
  recharge rate. With ``recharge="choose"`` the planner picks the duration in
  ``[0, (capacity - energy) / rate]`` (a continuous effect); with ``recharge="full"`` the duration is
  ``(capacity - energy) / rate`` and the battery is full at the end (for engines that cannot choose);
  ``recharge="fixed"`` always lasts ``capacity / rate`` (for engines without fluents in durations);
- a vehicle does one activity at a time (``idle``); vehicles act concurrently;
- goals: every package at its destination, every vehicle at its finish; metric: makespan.

Before any engine runs, :func:`diagnose_mission` looks for infeasibility that shows in the data (a
package leg no full battery covers, a start that reaches no station nor the places it needs, ...) and
raises :class:`~drake_mapp.exceptions.InfeasibleMission` naming the reason.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path

import unified_planning.model as upm
from unified_planning.io import PDDLWriter
from unified_planning.plans import ActionInstance, TimeTriggeredPlan
from unified_planning.shortcuts import (
    GE,
    LE,
    LT,
    BoolType,
    ClosedTimeInterval,
    Div,
    DurativeAction,
    EndTiming,
    Fluent,
    IntType,
    Minus,
    Object,
    Problem,
    RealType,
    StartTiming,
    UserType,
)

from drake_mapp.activity.schedule import ScheduledAction
from drake_mapp.exceptions import InfeasibleMission
from drake_mapp.scenario import Scenario, Vehicle

Lengths = Mapping[tuple[str, str], float]
RECHARGE_MODES = ("choose", "full", "fixed")
DURATION_FORMS = ("expression", "table")
_RESERVED = {
    "vehicle",
    "package",
    "location",
    "recharge_station",
    "object",
    "navigate",
    "pickup",
    "deliver",
    "recharge",
    "at",
    "vehicle_at",
    "idle",
    "package_at",
    "carrying",
    "load",
    "capacity",
    "energy",
    "route",
    "distance",
    "speed",
    "flight_time",
    "flight_energy",
    "recharge_rate",
    "full_recharge_time",
    "energy_capacity",
    "destination",
    "is_station",
    "number",
    "either",
    "total-time",
    "duration",
}


@dataclass(frozen=True, kw_only=True)
class MissionModelOptions:
    """How the mission is written as a planning problem."""

    recharge: str = "choose"
    """'choose': the planner picks each recharge's duration; 'full': every recharge fills the battery and
    lasts (capacity - energy) / rate; 'fixed': every recharge lasts capacity / rate (a constant, for
    engines without fluents in durations) and ends with a full battery."""
    durations: str = "expression"
    """'expression': navigate duration = distance / speed; 'table': a static fluent per (vehicle, from, to)."""
    metric: bool = True
    """Minimise makespan (some engines refuse any metric)."""
    integer_units: bool = False
    """Integers only (for engines without real fluents, Aries): energy in thousandths, rounded against
    the vehicle (costs up, battery down), times in hundredths of a second rounded up. Needs
    ``durations='table'`` and ``recharge='fixed'``. Plans stay valid for the real-valued mission."""
    stations: str = "subtype"
    """'subtype': recharge stations are a type below location; 'fluent': a static ``is_station(l)`` marks them."""

    def __post_init__(self):
        if self.recharge not in RECHARGE_MODES:
            raise ValueError(f"recharge must be one of {RECHARGE_MODES}, not {self.recharge!r}")
        if self.durations not in DURATION_FORMS:
            raise ValueError(f"durations must be one of {DURATION_FORMS}, not {self.durations!r}")
        if self.integer_units and (self.durations != "table" or self.recharge != "fixed"):
            raise ValueError("integer_units needs durations='table' and recharge='fixed'")
        if self.stations not in ("subtype", "fluent"):
            raise ValueError(f"stations must be 'subtype' or 'fluent', not {self.stations!r}")


@dataclass(frozen=True)
class MissionModel:
    """A UP problem for a scenario, with the maps between UP names and scenario names."""

    problem: Problem
    scenario: Scenario
    options: MissionModelOptions
    flight_time: Mapping[tuple[str, str, str], float]
    """Seconds per (vehicle, from, to) flight, for every pair with a length."""
    flight_energy: Mapping[tuple[str, str, str], float]
    """Energy per (vehicle, from, to) flight."""
    up_names: Mapping[str, str] = field(default_factory=dict)
    """Scenario name -> UP object name."""
    time_unit_s: float = 1.0
    """Seconds per unit of plan time (0.01 with integer units)."""
    scenario_names: Mapping[str, str] = field(default_factory=dict)
    """UP object name -> scenario name."""

    def schedule_from_plan(self, plan: TimeTriggeredPlan) -> tuple[ScheduledAction, ...]:
        """A UP time-triggered plan as scenario-named actions, sorted by start time."""
        actions = []
        for start, instance, duration in plan.timed_actions:
            names = tuple(self.scenario_names.get(str(p), str(p)) for p in instance.actual_parameters)
            actions.append(
                ScheduledAction(
                    start=float(start) * self.time_unit_s,
                    duration=float(duration or 0) * self.time_unit_s,
                    action=instance.action.name,
                    parameters=names,
                )
            )
        return tuple(sorted(actions, key=lambda a: (a.start, a.parameters)))

    def plan_from_schedule(self, schedule: Sequence[ScheduledAction]) -> TimeTriggeredPlan:
        """The UP plan of a schedule (exact decimals of the floats, for UP's validator)."""
        timed = []
        for item in schedule:
            action = self.problem.action(item.action)
            args = [self.problem.object(self.up_names[name]) for name in item.parameters]
            unit = _fraction(self.time_unit_s)
            timed.append((_fraction(item.start) / unit, ActionInstance(action, args), _fraction(item.duration) / unit))
        return TimeTriggeredPlan(timed, self.problem.environment)

    def write_pddl(self, directory: str | Path, plan: TimeTriggeredPlan | None = None) -> dict[str, Path]:
        """Write ``domain.pddl``, ``problem.pddl`` (and ``plan.pddl`` if a plan is given) with UP's PDDLWriter."""
        directory = Path(directory)
        directory.mkdir(parents=True, exist_ok=True)
        writer = PDDLWriter(self.problem)
        paths = {"domain": directory / "domain.pddl", "problem": directory / "problem.pddl"}
        writer.write_domain(str(paths["domain"]))
        writer.write_problem(str(paths["problem"]))
        if plan is not None:
            paths["plan"] = directory / "plan.pddl"
            paths["plan"].write_text(writer.get_plan(plan), encoding="utf-8")
        return paths


def _fraction(value: float) -> Fraction:
    """A short exact decimal (10 significant digits, what UP's PDDL printer writes exactly)."""
    return Fraction(f"{float(value):.10g}")


def _sanitise(names: Sequence[str]) -> dict[str, str]:
    """A valid, unique, lower-case PDDL name for each scenario name (usually the name itself)."""
    taken = set(_RESERVED)
    result = {}
    for name in names:
        base = re.sub(r"[^0-9a-z_-]", "_", name.lower())
        if not re.match(r"^[a-z]", base):
            base = "x_" + base
        candidate, count = base, 0
        while candidate in taken:
            candidate, count = f"{base}_{count}", count + 1
        taken.add(candidate)
        result[name] = candidate
    return result


def _vehicle_flights(
    vehicle: Vehicle, lengths: Lengths, energies: Lengths | None
) -> tuple[dict[tuple[str, str], float], dict[tuple[str, str], float]]:
    times, spent = {}, {}
    for (a, b), length in lengths.items():
        if a == b or length is None or not math.isfinite(length):
            continue
        times[a, b] = float(length) / vehicle.speed
        spent[a, b] = float(energies[a, b]) if energies is not None else vehicle.energy_per_length * float(length)
    return times, spent


def flight_tables(
    scenario: Scenario, lengths: Lengths, energies: Lengths | None = None
) -> tuple[dict[tuple[str, str, str], float], dict[tuple[str, str, str], float]]:
    """(time, energy) per (vehicle, from, to) for every pair with a finite length."""
    times, spent = {}, {}
    for vehicle in scenario.vehicles:
        t, e = _vehicle_flights(vehicle, lengths, energies)
        times.update({(vehicle.name, a, b): value for (a, b), value in t.items()})
        spent.update({(vehicle.name, a, b): value for (a, b), value in e.items()})
    return times, spent


def build_mission_model(
    scenario: Scenario,
    lengths: Lengths,
    *,
    energies: Lengths | None = None,
    options: MissionModelOptions | None = None,
    diagnose: bool = True,
) -> MissionModel:
    """Build the UP problem of a scenario's mission.

    Args:
        scenario: vehicles, packages and regions of interest.
        lengths: path length per ordered pair of region-of-interest names; a missing or infinite pair
            means no route.
        energies: optional energy per pair, replacing ``energy_per_length x length`` (the paper's table).
        options: how to write the model (see :class:`MissionModelOptions`).
        diagnose: run :func:`diagnose_mission` first.

    Raises:
        InfeasibleMission: the data already shows the mission cannot be done.
        KeyError: a length names an unknown region of interest.
    """
    options = options or MissionModelOptions()
    known = set(scenario.roi_names)
    for a, b in lengths:
        if a not in known or b not in known:
            raise KeyError(f"lengths name an unknown region of interest: {(a, b)}; known: {sorted(known)}")
    times, spent = flight_tables(scenario, lengths, energies)
    if diagnose:
        diagnose_mission(scenario, lengths, energies=energies)
    up_names = _sanitise(
        [v.name for v in scenario.vehicles] + [p.name for p in scenario.packages] + list(scenario.roi_names)
    )

    vehicle_t, package_t, location_t = UserType("vehicle"), UserType("package"), UserType("location")
    station_t = UserType("recharge_station", location_t) if options.stations == "subtype" else location_t
    is_station = Fluent("is_station", BoolType(), l=location_t)
    at = Fluent("vehicle_at", BoolType(), v=vehicle_t, l=location_t)
    idle = Fluent("idle", BoolType(), v=vehicle_t)
    package_at = Fluent("package_at", BoolType(), p=package_t, l=location_t)
    carrying = Fluent("carrying", BoolType(), v=vehicle_t, p=package_t)
    destination = Fluent("destination", BoolType(), p=package_t, l=location_t)
    route = Fluent("route", BoolType(), a=location_t, b=location_t)
    load = Fluent("load", IntType(), v=vehicle_t)
    capacity = Fluent("capacity", IntType(), v=vehicle_t)
    integer = options.integer_units
    number_t = IntType() if integer else RealType()
    energy_scale, time_scale = (1000, 100) if integer else (1, 1)

    def energy_value(value: float, *, against: str = "up"):
        """Energy in the model's units; integers round against the vehicle (costs up, battery down)."""
        if not integer:
            return _fraction(value)
        scaled = value * energy_scale
        return math.ceil(scaled - 1e-9) if against == "up" else math.floor(scaled + 1e-9)

    def time_value(value: float):
        return math.ceil(value * time_scale - 1e-9) if integer else _fraction(value)

    energy = Fluent("energy", number_t, v=vehicle_t)
    energy_capacity = Fluent("energy_capacity", number_t, v=vehicle_t)
    recharge_rate = Fluent("recharge_rate", number_t, v=vehicle_t)
    full_recharge_time = Fluent("full_recharge_time", IntType(), v=vehicle_t)
    flight_energy = Fluent("flight_energy", number_t, v=vehicle_t, a=location_t, b=location_t)
    if options.durations == "table":
        flight_time = Fluent("flight_time", number_t, v=vehicle_t, a=location_t, b=location_t)
    else:
        distance = Fluent("distance", RealType(), a=location_t, b=location_t)
        speed = Fluent("speed", RealType(), v=vehicle_t)

    problem = Problem(scenario.name)
    for fluent, default in (
        (at, False),
        (idle, False),
        (package_at, False),
        (carrying, False),
        (destination, False),
        (route, False),
        (load, 0),
        (capacity, 0),
        (energy, 0),
        (energy_capacity, 0),
        (recharge_rate, 0),
        (flight_energy, 0),
    ):
        problem.add_fluent(fluent, default_initial_value=default)
    if options.stations == "fluent":
        problem.add_fluent(is_station, default_initial_value=False)
    if integer:
        problem.add_fluent(full_recharge_time, default_initial_value=0)
    if options.durations == "table":
        problem.add_fluent(flight_time, default_initial_value=0)
    else:
        problem.add_fluent(distance, default_initial_value=0)
        problem.add_fluent(speed, default_initial_value=1)

    objects = {}
    for vehicle in scenario.vehicles:
        objects[vehicle.name] = Object(up_names[vehicle.name], vehicle_t)
    for package in scenario.packages:
        objects[package.name] = Object(up_names[package.name], package_t)
    for roi in scenario.regions_of_interest:
        objects[roi.name] = Object(up_names[roi.name], station_t if roi.kind == "recharge" else location_t)
    problem.add_objects(objects.values())
    if options.stations == "fluent":
        for roi in scenario.regions_of_interest:
            if roi.kind == "recharge":
                problem.set_initial_value(is_station(objects[roi.name]), True)

    # --- actions --------------------------------------------------------------------------------
    navigate = DurativeAction("navigate", v=vehicle_t, a=location_t, b=location_t)
    v, a, b = navigate.parameters
    if options.durations == "table":
        navigate.set_fixed_duration(flight_time(v, a, b))
    else:
        navigate.set_fixed_duration(Div(distance(a, b), speed(v)))
    start, end, whole = StartTiming(), EndTiming(), ClosedTimeInterval(StartTiming(), EndTiming())
    navigate.add_condition(start, idle(v))
    navigate.add_condition(start, at(v, a))
    navigate.add_condition(start, route(a, b))
    navigate.add_condition(start, GE(energy(v), flight_energy(v, a, b)))
    navigate.add_effect(start, idle(v), False)
    navigate.add_effect(start, at(v, a), False)
    navigate.add_decrease_effect(start, energy(v), flight_energy(v, a, b))
    navigate.add_effect(end, at(v, b), True)
    navigate.add_effect(end, idle(v), True)

    pickup = DurativeAction("pickup", v=vehicle_t, p=package_t, l=location_t)
    v, p, place = pickup.parameters
    pickup.set_fixed_duration(time_value(scenario.actions.pickup))
    pickup.add_condition(start, idle(v))
    pickup.add_condition(start, package_at(p, place))
    pickup.add_condition(start, LT(load(v), capacity(v)))
    pickup.add_condition(whole, at(v, place))
    pickup.add_effect(start, idle(v), False)
    pickup.add_effect(start, package_at(p, place), False)
    pickup.add_increase_effect(start, load(v), 1)
    pickup.add_effect(end, carrying(v, p), True)
    pickup.add_effect(end, idle(v), True)

    deliver = DurativeAction("deliver", v=vehicle_t, p=package_t, l=location_t)
    v, p, place = deliver.parameters
    deliver.set_fixed_duration(time_value(scenario.actions.deliver))
    deliver.add_condition(start, idle(v))
    deliver.add_condition(start, carrying(v, p))
    deliver.add_condition(start, destination(p, place))
    deliver.add_condition(whole, at(v, place))
    deliver.add_effect(start, idle(v), False)
    deliver.add_effect(start, carrying(v, p), False)
    deliver.add_effect(end, package_at(p, place), True)
    deliver.add_decrease_effect(end, load(v), 1)
    deliver.add_effect(end, idle(v), True)

    recharge = DurativeAction("recharge", v=vehicle_t, s=station_t)
    v, s = recharge.parameters
    headroom = None if integer else Div(Minus(energy_capacity(v), energy(v)), recharge_rate(v))
    recharge.add_condition(start, idle(v))
    recharge.add_condition(start, LE(load(v), 0))
    if options.stations == "fluent":
        recharge.add_condition(start, is_station(s))
    recharge.add_condition(whole, at(v, s))
    recharge.add_effect(start, idle(v), False)
    recharge.add_effect(end, idle(v), True)
    if options.recharge == "choose":
        recharge.set_closed_duration_interval(0, headroom)
        recharge.add_increase_continuous_effect(whole, energy(v), recharge_rate(v))
    else:
        if integer:
            recharge.set_fixed_duration(full_recharge_time(v))
        else:
            recharge.set_fixed_duration(
                headroom if options.recharge == "full" else Div(energy_capacity(v), recharge_rate(v))
            )
        recharge.add_effect(end, energy(v), energy_capacity(v))
    for action in (navigate, pickup, deliver, recharge):
        problem.add_action(action)

    # --- initial state and goals ----------------------------------------------------------------
    for vehicle in scenario.vehicles:
        o = objects[vehicle.name]
        problem.set_initial_value(at(o, objects[vehicle.start]), True)
        problem.set_initial_value(idle(o), True)
        problem.set_initial_value(capacity(o), int(vehicle.capacity))
        problem.set_initial_value(energy(o), energy_value(vehicle.initial_energy, against="down"))
        problem.set_initial_value(energy_capacity(o), energy_value(vehicle.energy_capacity, against="down"))
        problem.set_initial_value(recharge_rate(o), energy_value(vehicle.recharge_rate, against="down"))
        if integer:
            problem.set_initial_value(
                full_recharge_time(o), time_value(vehicle.energy_capacity / vehicle.recharge_rate)
            )
        if options.durations == "expression":
            problem.set_initial_value(speed(o), _fraction(vehicle.speed))
        problem.add_goal(at(o, objects[vehicle.finish]))
    for (name, x, y), value in spent.items():
        problem.set_initial_value(flight_energy(objects[name], objects[x], objects[y]), energy_value(value))
        if options.durations == "table":
            problem.set_initial_value(flight_time(objects[name], objects[x], objects[y]), time_value(times[name, x, y]))
    for (x, y), length in lengths.items():
        if x != y and length is not None and math.isfinite(length):
            problem.set_initial_value(route(objects[x], objects[y]), True)
            if options.durations == "expression":
                problem.set_initial_value(distance(objects[x], objects[y]), _fraction(length))
    for package in scenario.packages:
        o = objects[package.name]
        problem.set_initial_value(package_at(o, objects[package.origin]), True)
        problem.set_initial_value(destination(o, objects[package.destination]), True)
        problem.add_goal(package_at(o, objects[package.destination]))
    if options.metric:
        problem.add_quality_metric(upm.metrics.MinimizeMakespan())
    return MissionModel(
        problem=problem,
        scenario=scenario,
        options=options,
        flight_time=times,
        flight_energy=spent,
        up_names=up_names,
        scenario_names={up: name for name, up in up_names.items()},
        time_unit_s=1.0 / time_scale,
    )


# --- diagnosis ----------------------------------------------------------------------------------


def _cheapest(costs: Mapping[tuple[str, str], float], names: Sequence[str]) -> dict[tuple[str, str], float]:
    """Floyd-Warshall: the least energy from each place to each other (flights chained, no recharge)."""
    best = {(x, y): (0.0 if x == y else costs.get((x, y), math.inf)) for x in names for y in names}
    for k in names:
        for x in names:
            via = best[x, k]
            if via == math.inf:
                continue
            for y in names:
                if via + best[k, y] < best[x, y]:
                    best[x, y] = via + best[k, y]
    return best


def _vehicle_reach(scenario: Scenario, vehicle: Vehicle, cheapest: Mapping) -> tuple[dict[str, float], set[str]]:
    """The stations a vehicle can ever reach (with the budget it may leave each with) and every place it reaches."""
    stations = [r.name for r in scenario.regions_of_interest if r.kind == "recharge"]
    budget = {vehicle.start: vehicle.initial_energy}
    reached_stations: set[str] = set()
    frontier = [vehicle.start]
    while frontier:
        here = frontier.pop()
        for s in stations:
            if s not in reached_stations and cheapest[here, s] <= budget[here] + 1e-9:
                reached_stations.add(s)
                budget[s] = max(budget.get(s, 0.0), vehicle.energy_capacity)
                frontier.append(s)
    places = {y for x, e in budget.items() for y in scenario.roi_names if cheapest[x, y] <= e + 1e-9}
    return budget, places


def diagnose_mission(scenario: Scenario, lengths: Lengths, *, energies: Lengths | None = None) -> None:
    """Raise InfeasibleMission if the data alone shows the mission cannot be done.

    Checks necessary conditions only (a mission that passes may still be infeasible): each vehicle
    reaches its finish; each package has a vehicle that can fly from a place it may leave with some
    budget (its start, or a station it can reach, full) to the origin, carry the package to the destination
    without recharging, and still reach a station or its finish.
    """
    names = list(scenario.roi_names)
    stations = {r.name for r in scenario.regions_of_interest if r.kind == "recharge"}
    reasons = []
    reach = {}
    for vehicle in scenario.vehicles:
        cheapest = _cheapest(_vehicle_flights(vehicle, lengths, energies)[1], names)
        budget, places = _vehicle_reach(scenario, vehicle, cheapest)
        reached = sorted(s for s in budget if s in stations)
        if reached:
            note = f"it reaches recharge stations {', '.join(reached)}"
        elif stations:
            nearest = min(stations, key=lambda s: cheapest[vehicle.start, s])
            note = (
                f"it reaches no recharge station (the nearest, {nearest}, needs {cheapest[vehicle.start, nearest]:.6g})"
            )
        else:
            note = "there is no recharge station"
        note = f"from {vehicle.start} with {vehicle.initial_energy:g} energy {note}"
        reach[vehicle.name] = (cheapest, budget, places, note)
        if vehicle.finish not in places:
            reasons.append(
                f"{vehicle.name} cannot reach its finish {vehicle.finish}: {note}, and no place it "
                f"can leave with a charge is within a battery of {vehicle.finish}"
            )
    for package in scenario.packages:
        why = []
        for vehicle in scenario.vehicles:
            cheapest, budget, places, note = reach[vehicle.name]
            leg = cheapest[package.origin, package.destination]
            sinks = [s for s in budget if s in stations] + [vehicle.finish]
            onward = min(cheapest[package.destination, s] for s in sinks)
            possible = any(cheapest[src, package.origin] + leg + onward <= e + 1e-9 for src, e in budget.items())
            if possible:
                break
            if leg > vehicle.energy_capacity:
                why.append(
                    f"{vehicle.name}: the leg {package.origin}->{package.destination} needs {leg:.6g} energy, "
                    f"more than a full battery ({vehicle.energy_capacity:g})"
                )
            elif package.origin not in places or package.destination not in places:
                missing = [x for x in (package.origin, package.destination) if x not in places]
                why.append(f"{vehicle.name}: cannot reach {', '.join(missing)} ({note})")
            else:
                why.append(
                    f"{vehicle.name}: no reachable start or recharge station lets it fly to "
                    f"{package.origin}, carry the package to {package.destination} and then reach a "
                    f"recharge station or its finish on one battery"
                )
        else:
            reasons.append(
                f"package {package.name} ({package.origin}->{package.destination}) cannot be "
                f"delivered: " + "; ".join(why)
            )
    if reasons:
        raise InfeasibleMission("; ".join(reasons))
