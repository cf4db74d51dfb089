"""Small worlds the tests and benchmarks build again and again: a two-room map, an L-shaped building on the
globe, a corridor around a block (as a mission and as hand-made free boxes), random tiny missions with their
Euclidean lengths, and the paper's own linear path lengths.

Takes a few numbers; gives a validated :class:`~drake_mapp.scenario.Scenario` (and, where a test needs them,
the lengths or the free boxes that go with it)."""

from __future__ import annotations

import dataclasses
import random

import numpy as np

from drake_mapp.activity.portfolio.options import PortfolioOptions
from drake_mapp.scenario import Scenario, scenario_from_dict
from drake_mapp.trajectory.common import hpolyhedron_box

__all__ = [
    "CORRIDOR_GOALS",
    "CORRIDOR_REGIONS",
    "CORRIDOR_START",
    "FAST_PLANNER",
    "L_BUILDING",
    "PAPER_LENGTHS",
    "box",
    "corridor_scenario",
    "corridor_world",
    "l_block",
    "one_flight_world",
    "tiny_mission",
    "two_rooms",
    "with_vehicle",
]

#: The planner the tests use: the exact search first (deterministic and fast), a 5 s budget for the rest.
FAST_PLANNER = PortfolioOptions(time_budget_s=5.0)


def box(x: float, y: float, half: float = 0.5) -> dict:
    """A square box of half-width ``half`` centred on (x, y), as a scenario dict's ``box`` field."""
    return {"min": [x - half, y - half], "max": [x + half, y + half]}


def with_vehicle(scenario: Scenario, **changes) -> Scenario:
    """The scenario with its first vehicle's fields replaced (``speed=2.0``, ``initial_energy=10``, ...)."""
    vehicle = dataclasses.replace(scenario.vehicles[0], **changes)
    return dataclasses.replace(scenario, vehicles=(vehicle, *scenario.vehicles[1:]))


def two_rooms(door: bool = True, *, corner: bool = False) -> Scenario:
    """A 10 x 5 map split by a wall at x = 5 with (or without) a door at y in [2, 3]; optionally a third
    region of interest in the left room's upper corner."""
    wall = ([{"name": "wall_low", "box": {"min": [4.5, 0], "max": [5.5, 2]}},
             {"name": "wall_high", "box": {"min": [4.5, 3], "max": [5.5, 5]}}] if door
            else [{"name": "wall", "box": {"min": [4.5, 0], "max": [5.5, 5]}}])
    rois = {"depot": {"kind": "depot", "box": {"min": [1, 1], "max": [2, 2]}},
            "shop": {"kind": "customer", "box": {"min": [8, 3], "max": [9, 4]}}}
    if corner:
        rois["corner"] = {"kind": "customer", "box": {"min": [1, 3.5], "max": [2, 4.5]}}
    return scenario_from_dict({
        "name": "two_rooms",
        "dimension": 2,
        "bounds": {"min": [0, 0], "max": [10, 5]},
        "obstacles": wall,
        "regions_of_interest": rois,
        "vehicles": [{"name": "quad0", "start": "depot", "finish": "depot", "speed": 1.0,
                      "energy_capacity": 100, "initial_energy": 50, "energy_per_length": 1.0,
                      "recharge_rate": 5}],
        "packages": [{"name": "p1", "from": "depot", "to": "shop"}],
    })


L_BUILDING = ((10.0, 5.0), (25.0, 5.0), (25.0, 12.0), (17.0, 12.0), (17.0, 25.0), (10.0, 25.0))
"""The footprint of :func:`l_block`'s L-shaped building, metres, counter-clockwise."""


def l_block(origin: tuple[float, float] = (13.4075, 52.5195)) -> Scenario:
    """A 40 m x 30 m block on the globe (a map frame at ``origin``, lon/lat): an L-shaped building given as its
    footprint and cut by hand into two boxes, a convex shed, two vehicles with a 0.5 m body carrying a package
    each from the depot (north-west) into the L's notch and to the south-east corner, a recharge station.
    The flights bend around the L, so their Bezier chains are curved."""
    from dataclasses import replace

    import numpy as np

    from drake_mapp.scenario.geo import LocalFrame
    from drake_mapp.scenario.schema import Footprint

    vehicle = {"start": "depot", "finish": "depot", "speed": 2.0, "energy_capacity": 80, "initial_energy": 80,
               "energy_per_length": 1.0, "recharge_rate": 20, "radius": 0.5}
    scenario = scenario_from_dict({
        "name": "l_block",
        "dimension": 2,
        "bounds": {"min": [0, 0], "max": [40, 30]},
        "obstacles": [{"name": "l_south", "box": {"min": [10, 5], "max": [25, 12]}},
                      {"name": "l_west", "box": {"min": [10, 12], "max": [17, 25]}},
                      {"name": "shed", "box": {"min": [30, 15], "max": [35, 25]}}],
        "regions_of_interest": {"depot": {"kind": "depot", "box": {"min": [2, 26], "max": [4, 28]}},
                                "notch": {"kind": "customer", "box": {"min": [20, 16], "max": [22, 18]}},
                                "corner": {"kind": "customer", "box": {"min": [36, 2], "max": [38, 4]}},
                                "station": {"kind": "recharge", "box": {"min": [26, 26], "max": [28, 28]}}},
        "vehicles": [{"name": "north", **vehicle}, {"name": "south", **vehicle}],
        "packages": [{"name": "p1", "from": "depot", "to": "notch"}, {"name": "p2", "from": "depot", "to": "corner"}],
        "altitude": 12.0,
        "free_space": {"coverage_target": 0.95, "random_seed": 0},
    })
    pieces = tuple(replace(o, footprint="L") if o.name.startswith("l_") else o for o in scenario.obstacles)
    footprint = Footprint("L", np.array(L_BUILDING), source="drake_mapp.testing.builders.L_BUILDING")
    return replace(scenario, obstacles=pieces, footprints=(footprint,), frame=LocalFrame(origin))


def corridor_world(initial_energy: float) -> Scenario:
    """Around a block in a 10 x 10 map: the depot -> customer flight turns a corner, so its smooth path is
    longer than the linear one; a station sits on the way. One quadrotor-free vehicle, one parcel."""
    return scenario_from_dict({
        "name": "tight_battery", "bounds": {"min": [0, 0], "max": [10, 10]},
        "obstacles": [{"name": "block", "box": {"min": [2, 2], "max": [8, 8]}}],
        "regions_of_interest": {
            "depot": {"kind": "depot", "box": {"min": [0.5, 0.5], "max": [1.5, 1.5]}},
            "station": {"kind": "recharge", "box": {"min": [0.5, 3.0], "max": [1.5, 4.0]}},
            "customer": {"kind": "customer", "box": {"min": [8.5, 8.5], "max": [9.5, 9.5]}}},
        "vehicles": [{"name": "quad0", "start": "depot", "finish": "customer", "speed": 1.0,
                      "energy_capacity": 100, "initial_energy": initial_energy, "energy_per_length": 1.0,
                      "recharge_rate": 1.0}],
        "packages": [{"name": "parcel", "from": "depot", "to": "customer"}]})


def one_flight_world() -> Scenario:
    """The corridor world without its station: the mission is one flight, depot -> customer around the block.
    (With a station, the planner may rightly prefer two straight flights through it to one slowed turn.)"""
    scenario = corridor_world(100)
    return dataclasses.replace(
        scenario, regions_of_interest=tuple(r for r in scenario.regions_of_interest if r.kind != "recharge"))


def corridor_scenario(kind: str) -> Scenario:
    """An L (two rooms) or U (three rooms) corridor around a solid block, or O (a ring round a central
    block, both ways open), in a 10 x 10 map; start box at (1, 1), goal box at (9, 9) (L) or (1, 9)."""
    block = {"L": {"min": [0, 2], "max": [8, 10]}, "U": {"min": [0, 2], "max": [8, 8]},
             "O": {"min": [2, 2], "max": [8, 8]}}[kind]
    goal = {"L": {"min": [8.5, 8.5], "max": [9.5, 9.5]}}.get(kind, {"min": [0.5, 8.5], "max": [1.5, 9.5]})
    return scenario_from_dict({
        "name": f"corridor_{kind}", "bounds": {"min": [0, 0], "max": [10, 10]},
        "obstacles": [{"name": "block", "box": block}],
        "regions_of_interest": {"start": {"kind": "depot", "box": {"min": [0.5, 0.5], "max": [1.5, 1.5]}},
                                "goal": {"kind": "customer", "box": goal}},
        "vehicles": [{"name": "v", "start": "start", "finish": "start", "speed": 1.0, "energy_capacity": 100,
                      "initial_energy": 100, "energy_per_length": 1.0, "recharge_rate": 1.0}],
    })


_BOTTOM, _RIGHT, _TOP = (hpolyhedron_box([0.1, 0.1], [9.9, 1.9]), hpolyhedron_box([8.1, 0.1], [9.9, 9.9]),
                         hpolyhedron_box([0.1, 8.1], [9.9, 9.9]))
#: The free boxes of :func:`corridor_scenario`'s L and U corridors, by hand (0.1 m inside the walls), in order
#: from the start, and the start and goal points the corridor tests fly between.
CORRIDOR_REGIONS = {"L": [_BOTTOM, _RIGHT], "U": [_BOTTOM, _RIGHT, _TOP]}
CORRIDOR_START = np.array([1.0, 1.0])
CORRIDOR_GOALS = {"L": np.array([9.0, 9.0]), "U": np.array([1.0, 9.0])}


def tiny_mission(seed: int, *, vehicles: int = 1, packages: int = 2, stations: int = 1,
                 station_capacity: int | None = None) -> tuple[Scenario, dict[tuple[str, str], float]]:
    """A random mission on a 30 x 30 square without obstacles (depots d0, d1, customers c0-c2, stations s*),
    random batteries that sometimes need a recharge, and its Euclidean lengths between every two places."""
    rng = random.Random(seed)
    names = ["d0", "d1", "c0", "c1", "c2"] + [f"s{i}" for i in range(stations)]
    points = {n: (rng.uniform(-15, 15), rng.uniform(-15, 15)) for n in names}

    def kind(n):
        return {"d": "depot", "c": "customer", "s": "recharge"}[n[0]]

    rois = {n: {"kind": kind(n), "box": box(*points[n])} for n in names}
    if station_capacity is not None:
        for n in names:
            if kind(n) == "recharge":
                rois[n]["capacity"] = station_capacity
    capacity = rng.uniform(45, 90)
    fleet = [
        {
            "name": f"v{i}",
            "start": f"d{i % 2}",
            "finish": rng.choice(["d0", "d1"]),
            "speed": rng.choice([1.0, 1.5]),
            "energy_capacity": capacity,
            "initial_energy": rng.uniform(0.2, 1.0) * capacity,
            "energy_per_length": rng.choice([0.8, 1.0]),
            "recharge_rate": rng.choice([1.0, 3.0]),
            "capacity": rng.choice([1, 2]),
        }
        for i in range(vehicles)
    ]
    places = names[: 5 + stations]
    parcels = [dict(zip(("from", "to"), rng.sample(places, 2), strict=True), name=f"p{i}") for i in range(packages)]
    scenario = scenario_from_dict(
        {
            "bounds": {"min": [-20, -20], "max": [20, 20]},
            "regions_of_interest": rois,
            "vehicles": fleet,
            "packages": parcels,
            "actions": {"pickup_duration": rng.choice([1.0, 2.0]), "deliver_duration": 2.0},
        }
    )
    lengths = {(a, b): float(np.hypot(*np.subtract(points[a], points[b]))) for a in names for b in names if a != b}
    return scenario, lengths


# The paper's linear path lengths (its pddl_cost_table: length = mintime_s x 0.25), symmetric.
_PAPER_LENGTHS_HALF = {
    ("a", "b"): 34.5465,
    ("a", "c"): 25.3665,
    ("a", "d"): 46.34575,
    ("a", "e"): 50.63925,
    ("a", "opcenter"): 32.1885,
    ("a", "recharge1"): 22.902,
    ("a", "recharge2"): 31.9095,
    ("b", "c"): 34.659,
    ("b", "d"): 22.39625,
    ("b", "e"): 23.683,
    ("b", "opcenter"): 14.0835,
    ("b", "recharge1"): 17.7725,
    ("b", "recharge2"): 31.9175,
    ("c", "d"): 13.9955,
    ("c", "e"): 25.17825,
    ("c", "opcenter"): 48.30825,
    ("c", "recharge1"): 23.63525,
    ("c", "recharge2"): 7.071,
    ("d", "e"): 9.662,
    ("d", "opcenter"): 36.87525,
    ("d", "recharge1"): 15.602,
    ("d", "recharge2"): 10.332,
    ("e", "opcenter"): 38.071,
    ("e", "recharge1"): 17.45125,
    ("e", "recharge2"): 26.76625,
    ("opcenter", "recharge1"): 28.60775,
    ("opcenter", "recharge2"): 45.56675,
    ("recharge1", "recharge2"): 44.12375,
}
#: Both directions of the paper's table, by (origin, destination) name.
PAPER_LENGTHS = {**_PAPER_LENGTHS_HALF, **{(b, a): v for (a, b), v in _PAPER_LENGTHS_HALF.items()}}


U_ROOMS = ([hpolyhedron_box([0, 0], [1, 3]), hpolyhedron_box([0, 2], [4, 3]), hpolyhedron_box([3, 0], [4, 3])],
           np.array([0.5, 0.5]), np.array([3.5, 0.5]))
"""Three rooms in a U (left column, top bar, right column; the columns do not meet), a start low in the left
and a goal low in the right: (regions, start, goal) for the mixed-integer baseline's tests."""
