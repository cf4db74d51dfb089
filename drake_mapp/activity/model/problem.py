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
- capacity of places: where a place takes fewer vehicles at once than the fleet has (a recharge station
  takes one by default, :attr:`~drake_mapp.scenario.RegionOfInterest.vehicles_at_once`), pickup, deliver
  and recharge there hold one of its ``place_capacity`` slots (``in_use``) from start to end; the fluents
  are left out when no limit can bind (one vehicle), so such problems read as before;
- goals: every package at its destination, every vehicle at its finish; metric: makespan.

Before any engine runs, :func:`~drake_mapp.activity.diagnosis.diagnose_mission` looks for infeasibility
that shows in the data and raises :class:`~drake_mapp.exceptions.InfeasibleMission` naming the reason. The
flight tables come from :mod:`drake_mapp.activity.tables`; the options are
:class:`~drake_mapp.activity.model.options.MissionModelOptions` (re-exported here).
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path

import unified_planning.model as upm
from unified_planning.model import Object
from unified_planning.plans import ActionInstance, TimeTriggeredPlan

from drake_mapp.activity.diagnosis import diagnose_mission
from drake_mapp.activity.model.domain import Vocabulary, domain_actions
from drake_mapp.activity.model.frozen import FrozenProblem
from drake_mapp.activity.model.options import MissionModelOptions
from drake_mapp.activity.model.up_environment import planning_environment
from drake_mapp.activity.schedule import ScheduledAction
from drake_mapp.activity.tables import Lengths, flight_tables, place_capacities
from drake_mapp.scenario import Scenario

__all__ = ["MissionModel", "MissionModelOptions", "build_mission_model", "diagnose_mission", "flight_tables"]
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


@dataclass(frozen=True)
class MissionModel:
    """A UP problem for a scenario, with the maps between UP names and scenario names."""

    problem: FrozenProblem
    """UP's problem, frozen: it refuses changes and computes its kind once (see :mod:`.frozen`)."""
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
        from unified_planning.io import PDDLWriter  # here: UP's io package brings its readers' grammars (pyparsing)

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
    tables = _Tables(lengths=lengths, times=times, spent=spent, limits=place_capacities(scenario))
    words = Vocabulary(options, places_limited=bool(tables.limits))
    units = _Units.of(options)
    problem = FrozenProblem(scenario.name, environment=planning_environment())
    for name, fluent in words.fluents.items():
        problem.add_fluent(fluent, default_initial_value=words.defaults[name])
    objects = {}
    for vehicle in scenario.vehicles:
        objects[vehicle.name] = Object(up_names[vehicle.name], words.vehicle)
    for package in scenario.packages:
        objects[package.name] = Object(up_names[package.name], words.package)
    for roi in scenario.regions_of_interest:
        objects[roi.name] = Object(up_names[roi.name], words.station if roi.kind == "recharge" else words.location)
    problem.add_objects(objects.values())
    for action in domain_actions(scenario, words, units.time):
        problem.add_action(action)
    _initial_state(problem, scenario, words, objects, tables, units)
    if options.metric:
        problem.add_quality_metric(upm.metrics.MinimizeMakespan())
    return MissionModel(
        problem=problem.freeze(),
        scenario=scenario,
        options=options,
        flight_time=times,
        flight_energy=spent,
        up_names=up_names,
        scenario_names={up: name for name, up in up_names.items()},
        time_unit_s=1.0 / units.time_scale,
    )


@dataclass(frozen=True)
class _Units:
    """The model's units: exact fractions of the real values, or (``integer_units``) integers: thousandths of
    energy and hundredths of a second, rounded against the vehicle (costs up, battery down; times up)."""

    integer: bool = False
    energy_scale: int = 1
    time_scale: int = 1

    @classmethod
    def of(cls, options: MissionModelOptions) -> _Units:
        return cls(integer=True, energy_scale=1000, time_scale=100) if options.integer_units else cls()

    def energy(self, value: float, *, against: str = "up"):
        """Energy in the model's units; integers round against the vehicle (costs up, battery down)."""
        if not self.integer:
            return _fraction(value)
        scaled = value * self.energy_scale
        return math.ceil(scaled - 1e-9) if against == "up" else math.floor(scaled + 1e-9)

    def time(self, value: float):
        """Seconds in the model's units (integers rounded up)."""
        return math.ceil(value * self.time_scale - 1e-9) if self.integer else _fraction(value)


@dataclass(frozen=True)
class _Tables:
    """The mission's static tables: lengths per pair of places, flight time and energy per (vehicle, from, to),
    and the capacity of every place whose limit can bind."""

    lengths: Lengths
    times: Mapping[tuple[str, str, str], float]
    spent: Mapping[tuple[str, str, str], float]
    limits: Mapping[str, int]


def _initial_state(problem, scenario: Scenario, words: Vocabulary, objects, tables: _Tables, units: _Units) -> None:
    """Where everything starts, the static tables (routes, flights, capacities) and the goals."""
    w, options = words, words.options
    energy_value, time_value = units.energy, units.time
    lengths, times, spent, limits = tables.lengths, tables.times, tables.spent, tables.limits
    for roi in scenario.regions_of_interest:
        if options.stations == "fluent" and roi.kind == "recharge":
            problem.set_initial_value(w.is_station(objects[roi.name]), True)
        if w.places_limited:  # a place without a binding limit takes the whole fleet
            problem.set_initial_value(
                w.place_capacity(objects[roi.name]), int(limits.get(roi.name, len(scenario.vehicles)))
            )
    for vehicle in scenario.vehicles:
        o = objects[vehicle.name]
        problem.set_initial_value(w.vehicle_at(o, objects[vehicle.start]), True)
        problem.set_initial_value(w.idle(o), True)
        problem.set_initial_value(w.capacity(o), int(vehicle.capacity))
        problem.set_initial_value(w.energy(o), energy_value(vehicle.initial_energy, against="down"))
        problem.set_initial_value(w.energy_capacity(o), energy_value(vehicle.energy_capacity, against="down"))
        problem.set_initial_value(w.recharge_rate(o), energy_value(vehicle.recharge_rate, against="down"))
        if options.integer_units:
            problem.set_initial_value(
                w.full_recharge_time(o), time_value(vehicle.energy_capacity / vehicle.recharge_rate)
            )
        if options.durations == "expression":
            problem.set_initial_value(w.speed(o), _fraction(vehicle.speed))
        problem.add_goal(w.vehicle_at(o, objects[vehicle.finish]))
    for (name, x, y), value in spent.items():
        problem.set_initial_value(w.flight_energy(objects[name], objects[x], objects[y]), energy_value(value))
        if options.durations == "table":
            problem.set_initial_value(
                w.flight_time(objects[name], objects[x], objects[y]), time_value(times[name, x, y])
            )
    for (x, y), length in lengths.items():
        if x != y and length is not None and math.isfinite(length):
            problem.set_initial_value(w.route(objects[x], objects[y]), True)
            if options.durations == "expression":
                problem.set_initial_value(w.distance(objects[x], objects[y]), _fraction(length))
    for package in scenario.packages:
        o = objects[package.name]
        problem.set_initial_value(w.package_at(o, objects[package.origin]), True)
        problem.set_initial_value(w.destination(o, objects[package.destination]), True)
        problem.add_goal(w.package_at(o, objects[package.destination]))
