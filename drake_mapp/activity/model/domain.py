"""The planning domain of a mission: its types, fluents and the four durative actions.

Takes :class:`~drake_mapp.activity.model.options.MissionModelOptions` (how to write the model) and the scenario's
action durations, and gives back the UP types and fluents (:class:`Vocabulary`) and the ``navigate``,
``pickup``, ``deliver`` and ``recharge`` actions (:func:`domain_actions`), as
:mod:`drake_mapp.activity.model.problem` documents them. :mod:`~drake_mapp.activity.model.problem` adds the objects, the
initial state and the goals of one mission (the problem) and builds the UP ``Problem``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from unified_planning.model import ClosedTimeInterval, DurativeAction, EndTiming, Fluent, StartTiming
from unified_planning.model.types import Type

from drake_mapp.activity.model.options import MissionModelOptions
from drake_mapp.activity.model.up_environment import planning_environment
from drake_mapp.scenario import Scenario


@dataclass
class Vocabulary:
    """The model's types and fluents (one place, so the actions and the initial state agree)."""

    options: MissionModelOptions
    vehicle: Type = field(default_factory=lambda: _types().UserType("vehicle"))
    package: Type = field(default_factory=lambda: _types().UserType("package"))
    location: Type = field(default_factory=lambda: _types().UserType("location"))
    fluents: dict[str, Fluent] = field(default_factory=dict)
    places_limited: bool = False

    def __post_init__(self):
        options, location, types = self.options, self.location, _types()
        self.station = types.UserType("recharge_station", location) if options.stations == "subtype" else location
        number = types.IntType() if options.integer_units else types.RealType()
        v, p, l = self.vehicle, self.package, location  # noqa: E741 - the PDDL parameter names
        table = {
            "vehicle_at": (types.BoolType(), {"v": v, "l": l}, False),
            "idle": (types.BoolType(), {"v": v}, False),
            "package_at": (types.BoolType(), {"p": p, "l": l}, False),
            "carrying": (types.BoolType(), {"v": v, "p": p}, False),
            "destination": (types.BoolType(), {"p": p, "l": l}, False),
            "route": (types.BoolType(), {"a": l, "b": l}, False),
            "load": (types.IntType(), {"v": v}, 0),
            "capacity": (types.IntType(), {"v": v}, 0),
            "energy": (number, {"v": v}, 0),
            "energy_capacity": (number, {"v": v}, 0),
            "recharge_rate": (number, {"v": v}, 0),
            "flight_energy": (number, {"v": v, "a": l, "b": l}, 0),
        }
        if options.stations == "fluent":
            table["is_station"] = (types.BoolType(), {"l": l}, False)
        if options.integer_units:
            table["full_recharge_time"] = (types.IntType(), {"v": v}, 0)
        if options.durations == "table":
            table["flight_time"] = (number, {"v": v, "a": l, "b": l}, 0)
        else:
            table["distance"] = (types.RealType(), {"a": l, "b": l}, 0)
            table["speed"] = (types.RealType(), {"v": v}, 1)
        if self.places_limited:  # vehicles using a place at once, and how many it takes
            table["in_use"] = (types.IntType(), {"l": l}, 0)
            table["place_capacity"] = (types.IntType(), {"l": l}, 0)
        self.defaults = {}
        for name, (kind, parameters, default) in table.items():
            self.fluents[name] = Fluent(name, kind, **parameters)
            self.defaults[name] = default

    def __getattr__(self, name: str):
        fluents = self.__dict__.get("fluents", {})
        if name in fluents:
            return fluents[name]
        raise AttributeError(name)


def _types():
    """The type manager of the planning environment (:mod:`~drake_mapp.activity.model.up_environment`)."""
    return planning_environment().type_manager


def _occupy(action: DurativeAction, words: Vocabulary, place) -> None:
    """The action holds one of the place's slots from its start to its end (capacity of places)."""
    if words.places_limited:
        em = planning_environment().expression_manager
        action.add_condition(StartTiming(), em.LT(words.in_use(place), words.place_capacity(place)))
        action.add_increase_effect(StartTiming(), words.in_use(place), 1)
        action.add_decrease_effect(EndTiming(), words.in_use(place), 1)


def domain_actions(scenario: Scenario, words: Vocabulary, time_value) -> list[DurativeAction]:
    """navigate, pickup, deliver and recharge, as the module docstring describes them."""
    options, integer = words.options, words.options.integer_units
    w = words
    em = planning_environment().expression_manager  # UP's expressions (GE, Div, ...), as UP's own code names it
    start, end, whole = StartTiming(), EndTiming(), ClosedTimeInterval(StartTiming(), EndTiming())

    navigate = DurativeAction("navigate", v=w.vehicle, a=w.location, b=w.location)
    v, a, b = navigate.parameters
    if options.durations == "table":
        navigate.set_fixed_duration(w.flight_time(v, a, b))
    else:
        navigate.set_fixed_duration(em.Div(w.distance(a, b), w.speed(v)))
    navigate.add_condition(start, w.idle(v))
    navigate.add_condition(start, w.vehicle_at(v, a))
    navigate.add_condition(start, w.route(a, b))
    navigate.add_condition(start, em.GE(w.energy(v), w.flight_energy(v, a, b)))
    navigate.add_effect(start, w.idle(v), False)
    navigate.add_effect(start, w.vehicle_at(v, a), False)
    navigate.add_decrease_effect(start, w.energy(v), w.flight_energy(v, a, b))
    navigate.add_effect(end, w.vehicle_at(v, b), True)
    navigate.add_effect(end, w.idle(v), True)

    pickup = DurativeAction("pickup", v=w.vehicle, p=w.package, l=w.location)
    v, p, place = pickup.parameters
    pickup.set_fixed_duration(time_value(scenario.actions.pickup))
    pickup.add_condition(start, w.idle(v))
    pickup.add_condition(start, w.package_at(p, place))
    pickup.add_condition(start, em.LT(w.load(v), w.capacity(v)))
    pickup.add_condition(whole, w.vehicle_at(v, place))
    pickup.add_effect(start, w.idle(v), False)
    pickup.add_effect(start, w.package_at(p, place), False)
    pickup.add_increase_effect(start, w.load(v), 1)
    pickup.add_effect(end, w.carrying(v, p), True)
    pickup.add_effect(end, w.idle(v), True)
    _occupy(pickup, w, place)

    deliver = DurativeAction("deliver", v=w.vehicle, p=w.package, l=w.location)
    v, p, place = deliver.parameters
    deliver.set_fixed_duration(time_value(scenario.actions.deliver))
    deliver.add_condition(start, w.idle(v))
    deliver.add_condition(start, w.carrying(v, p))
    deliver.add_condition(start, w.destination(p, place))
    deliver.add_condition(whole, w.vehicle_at(v, place))
    deliver.add_effect(start, w.idle(v), False)
    deliver.add_effect(start, w.carrying(v, p), False)
    deliver.add_effect(end, w.package_at(p, place), True)
    deliver.add_decrease_effect(end, w.load(v), 1)
    deliver.add_effect(end, w.idle(v), True)
    _occupy(deliver, w, place)

    recharge = DurativeAction("recharge", v=w.vehicle, s=w.station)
    v, s = recharge.parameters
    headroom = None if integer else em.Div(em.Minus(w.energy_capacity(v), w.energy(v)), w.recharge_rate(v))
    recharge.add_condition(start, w.idle(v))
    recharge.add_condition(start, em.LE(w.load(v), 0))
    if options.stations == "fluent":
        recharge.add_condition(start, w.is_station(s))
    recharge.add_condition(whole, w.vehicle_at(v, s))
    recharge.add_effect(start, w.idle(v), False)
    recharge.add_effect(end, w.idle(v), True)
    if options.recharge == "choose":
        recharge.set_closed_duration_interval(0, headroom)
        recharge.add_increase_continuous_effect(whole, w.energy(v), w.recharge_rate(v))
    else:
        if integer:
            recharge.set_fixed_duration(w.full_recharge_time(v))
        else:
            recharge.set_fixed_duration(
                headroom if options.recharge == "full" else em.Div(w.energy_capacity(v), w.recharge_rate(v))
            )
        recharge.add_effect(end, w.energy(v), w.energy_capacity(v))
    _occupy(recharge, w, s)
    return [navigate, pickup, deliver, recharge]
