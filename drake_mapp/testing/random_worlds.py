"""Random worlds: seeded scenarios whose outcome is known by construction.

Takes a seed and :class:`WorldOptions` (map size, obstacle count, clutter, customers, vehicles, battery
tightness, and optionally a way to make the mission impossible) and gives back a :class:`World`: a validated
:class:`~drake_mapp.scenario.Scenario` plus what any correct planner must conclude about it.

Solvable worlds are solvable in the true geometry, provably: every obstacle is a convex polygon inscribed in a
disc, the discs keep ``clearance`` from each other, from the map border and from every region of interest, so
between any point of region i and any point of region j there is a free path no longer than
``length_bound[(i, j)]`` = the farthest distance between the two boxes plus half the circumference of every
(slightly grown) disc that could lie across the way. The battery is sized from these bounds so that a plan
"go to a station, recharge, then for each package: station -> origin -> destination -> station" fits with
room to spare (``battery_tightness`` is the share of a full battery the worst such leg may need).

Unsolvable worlds carry ``reason_code`` (one of :data:`UNSOLVABLE_REASONS`) and a human ``reason``, each
proved from straight-line lower bounds (no path between two boxes is shorter than their distance):

- ``leg_exceeds_battery``: a package's origin is farther from every other region than a full battery can fly,
  so the package can be neither reached nor carried away;
- ``sealed_customer``: a customer lies inside a closed ring of obstacles (no free path reaches it);
- ``stranded_at_start``: every vehicle starts with less energy than the flight to the nearest other region
  needs, and the depot is no recharge station.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from itertools import pairwise
from typing import Any

import numpy as np

from drake_mapp.convex import convex_hull, next_vertices
from drake_mapp.exceptions import GeometryError
from drake_mapp.scenario import Scenario, scenario_from_dict, scenario_to_dict

UNSOLVABLE_REASONS = ("leg_exceeds_battery", "sealed_customer", "stranded_at_start")


@dataclass(frozen=True, kw_only=True)
class WorldOptions:
    """What a random world looks like. Lengths in map units, times in seconds."""

    map_size: float = 20.0
    """Side of the square map, centred on the origin."""
    obstacle_count: int = 6
    """Obstacles to place (fewer if they do not fit; see ``World.notes``)."""
    clutter: float = 0.15
    """Share of the map area covered by the obstacles' enclosing discs, in [0, 0.5]."""
    customers: int = 3
    packages: int | None = None
    """Packages to deliver; None means one per customer."""
    vehicles: int = 1
    recharge_stations: int = 1
    battery_tightness: float = 0.5
    """In (0, 1]: the share of a full battery that the worst leg of the reference plan may need."""
    roi_size: float = 1.0
    """Side of the square regions of interest."""
    clearance: float = 1.0
    """Smallest gap between obstacles, regions of interest and the map border."""
    speed: float = 1.0
    energy_per_length: float = 1.0
    recharge_rate: float = 5.0
    unsolvable: str | None = None
    """None for a solvable world, or one of UNSOLVABLE_REASONS."""
    coverage_target: float = 0.9
    max_regions: int | None = 25
    """The cover's cap (None: none, the cover adapts to the map)."""

    def __post_init__(self):
        if self.unsolvable is not None and self.unsolvable not in UNSOLVABLE_REASONS:
            raise ValueError(f"unsolvable={self.unsolvable!r}: must be None or one of {UNSOLVABLE_REASONS}")
        if not 0 < self.battery_tightness <= 1:
            raise ValueError(f"battery_tightness={self.battery_tightness}: must be in (0, 1]")
        if not 0 <= self.clutter <= 0.5:
            raise ValueError(f"clutter={self.clutter}: must be in [0, 0.5]")
        if self.customers < 1 or self.vehicles < 1 or self.obstacle_count < 0 or self.recharge_stations < 0:
            raise ValueError("customers and vehicles must be >= 1; obstacle_count, recharge_stations >= 0")


@dataclass(frozen=True)
class World:
    """A scenario and what a correct planner must conclude about it."""

    name: str
    scenario: Scenario
    solvable: bool
    """Whether the mission can be carried out in the true geometry (a proof by construction)."""
    reason_code: str | None = None
    """For an unsolvable world, one of UNSOLVABLE_REASONS."""
    reason: str | None = None
    hard: bool = False
    """Degenerate geometry: a planner may fail to find the free space here (it must say so cleanly)."""
    length_bound: Mapping[tuple[str, str], float] = field(default_factory=dict)
    """Upper bound on the shortest free path between any points of two regions (inf if none exists)."""
    makespan_bound: float | None = None
    """Upper bound on the optimal makespan in the true geometry (a reference plan's length), if solvable."""
    notes: str = ""


def random_scenario(seed: int, *, options: WorldOptions | None = None) -> Scenario:
    """The scenario of :func:`random_world` (its description says whether and why it is unsolvable)."""
    return random_world(seed, options=options).scenario


def random_world(seed: int, *, options: WorldOptions | None = None) -> World:
    """A random world, the same for the same seed and options (bit for bit in :func:`scenario_to_dict`).

    Raises:
        GeometryError: the regions of interest do not fit on the map (enlarge it or ask for fewer).
    """
    options = options or WorldOptions()
    rng = np.random.default_rng(seed)
    size, gap = options.roi_size, options.clearance
    sealed = options.unsolvable == "sealed_customer"
    ring_gap, ring_wall = 0.3 * size, 0.5 * size
    kinds = ["depot"] + ["customer"] * options.customers + ["recharge"] * options.recharge_stations
    names = ["depot"] + [f"c{i + 1}" for i in range(options.customers)]
    names += [f"station{i + 1}" for i in range(options.recharge_stations)]
    boxes, keep_out = _place_regions(rng, seed, options, names, ring_gap + ring_wall if sealed else 0.0)
    discs, obstacles = _place_obstacles(rng, options, keep_out)
    rois = {
        n: {"kind": k, "box": {"min": b[0].tolist(), "max": b[1].tolist()}}
        for n, k, b in zip(names, kinds, boxes, strict=True)
    }
    if sealed:
        obstacles += ring_of_boxes("ring", *boxes[1], ring_gap, ring_wall)
    box_of = dict(zip(names, boxes, strict=True))
    packages = _packages(rng, options, names)
    bounds = _length_bounds(box_of, discs, 0.3 * gap)
    stations = [n for n, k in zip(names, kinds, strict=True) if k == "recharge"]
    capacity, initial, makespan = _battery(options, packages, stations, bounds)
    if sealed:  # the disc bounds do not see the ring: no path reaches c1 at all
        bounds.update({(a, b): math.inf for a in names for b in names if a != b and "c1" in (a, b)})
    reason, capacity, initial = _unsolvable(options, box_of, packages, capacity, initial)
    reason_code = options.unsolvable
    name = f"random_{seed}" + (f"_{reason_code}" if reason_code else "")
    half = options.map_size / 2
    data = {
        "name": name,
        "description": reason or f"random world, seed {seed}: solvable by construction",
        "bounds": {"min": [-half, -half], "max": [half, half]},
        "obstacles": obstacles,
        "regions_of_interest": rois,
        "vehicles": _vehicles(options, capacity, initial),
        "packages": [{"name": p, "from": o, "to": d} for p, o, d in packages],
        "free_space": {"coverage_target": options.coverage_target, "max_regions": options.max_regions,
                       "random_seed": int(seed) % 2**32},
    }
    scenario = scenario_from_dict(data, source=f"<random world {seed}>")
    placed = len(discs)
    notes = "" if placed == options.obstacle_count else f"placed {placed} of {options.obstacle_count} obstacles"
    return World(name, scenario, solvable=reason_code is None, reason_code=reason_code, reason=reason,
                 length_bound=bounds, makespan_bound=makespan if reason_code is None else None, notes=notes)


def _place_regions(rng, seed: int, options: WorldOptions, names: list[str], sealed_pad: float):
    """Square regions of interest at least ``clearance`` apart (c1's ring included when sealed): their boxes,
    and the footprints obstacle discs must keep away from."""
    half, size, gap = options.map_size / 2, options.roi_size, options.clearance
    boxes: list[tuple[np.ndarray, np.ndarray]] = []
    keep_out: list[tuple[np.ndarray, np.ndarray]] = []
    for index, name in enumerate(names):
        pad = sealed_pad if name == "c1" else 0.0
        for _ in range(2000):
            lo = rng.uniform(-half + gap / 2 + pad, half - gap / 2 - pad - size, size=2)
            box, footprint = (lo, lo + size), (lo - pad, lo + size + pad)
            if all(_box_distance(footprint, other) >= gap for other in keep_out):
                break
        else:
            raise GeometryError(
                f"random world {seed}: could not place region of interest {name!r} "
                f"({index + 1} of {len(names)}) on a {options.map_size:g} map; use fewer or a bigger map"
            )
        boxes.append(box)
        keep_out.append(footprint)
    return boxes, keep_out


def _unsolvable(options: WorldOptions, box_of, packages, capacity: float, initial: float):
    """Why the world is unsolvable (None if it is solvable), and the battery that makes it so."""
    epl, names = options.energy_per_length, list(box_of)
    if options.unsolvable == "leg_exceeds_battery":
        origin = packages[0][1]
        nearest = min(_box_distance(box_of[origin], box_of[n]) for n in names if n != origin)
        capacity = initial = 0.8 * epl * nearest
        return (
            f"package {packages[0][0]} must leave {origin}, but every flight to or from {origin} is at least "
            f"{nearest:.4g} long and needs {epl * nearest:.4g} energy, "
            f"more than a full battery ({capacity:.4g})"
        ), capacity, initial
    if options.unsolvable == "stranded_at_start":
        nearest = min(_box_distance(box_of["depot"], box_of[n]) for n in names if n != "depot")
        initial = 0.8 * epl * nearest
        return (
            f"every vehicle starts at depot with {initial:.4g} energy, but the nearest other region of "
            f"interest is at least {nearest:.4g} away ({epl * nearest:.4g} energy) "
            "and depot is no recharge station"
        ), capacity, initial
    if options.unsolvable == "sealed_customer":
        return ("customer c1 is sealed inside a closed ring of obstacles (ring1-ring4): no free path reaches it",
                capacity, initial)
    return None, capacity, initial


def _vehicles(options: WorldOptions, capacity: float, initial: float) -> list[dict]:
    """The fleet, as a scenario file lists it: identical vehicles starting and finishing at the depot."""
    return [
        {"name": f"v{i + 1}", "start": "depot", "finish": "depot", "speed": options.speed,
         "energy_capacity": capacity, "initial_energy": initial, "energy_per_length": options.energy_per_length,
         "recharge_rate": options.recharge_rate}
        for i in range(options.vehicles)
    ]


def _place_obstacles(
    rng, options: WorldOptions, keep_out
) -> tuple[list[tuple[np.ndarray, float]], list[dict]]:
    """Random convex polygons inscribed in discs that keep ``clearance`` from each other and ``keep_out``."""
    half, gap = options.map_size / 2, options.clearance
    count = options.obstacle_count
    mean_radius = math.sqrt(options.clutter * options.map_size**2 / (count * math.pi)) if count else 0.0
    discs, obstacles = [], []
    centres, radii = np.zeros((count, 2)), np.zeros(count)  # of the discs placed so far (vectorised checks)
    box_low = np.array([box[0] for box in keep_out]).reshape(-1, 2)
    box_high = np.array([box[1] for box in keep_out]).reshape(-1, 2)
    for index in range(count):
        radius = mean_radius * rng.uniform(0.7, 1.3)
        if half - gap - radius <= -half + gap + radius:
            continue
        centre = _first_free_centre(rng, (-half + gap + radius, half - gap - radius), radius, gap,
                                    (box_low, box_high), (centres[: len(discs)], radii[: len(discs)]))
        if centre is None:
            continue
        while True:  # sorted angles with no gap >= pi: a convex polygon around the centre
            angles = np.sort(rng.uniform(0, 2 * math.pi, size=int(rng.integers(3, 8))))
            if np.max(np.diff(np.append(angles, angles[0] + 2 * math.pi))) < 0.8 * math.pi:
                break
        vertices = centre + radius * np.column_stack([np.cos(angles), np.sin(angles)])
        centres[len(discs)], radii[len(discs)] = centre, radius
        discs.append((centre, radius))
        obstacles.append({"name": f"o{index + 1}", "vertices": vertices.tolist()})
    return discs, obstacles


def _first_free_centre(rng, span, radius: float, gap: float, boxes, discs, tries: int = 300):
    """The first of up to ``tries`` uniform centres whose disc keeps ``gap`` from every box and placed disc,
    or None; ``rng`` is left as if they were drawn one by one up to it (they are drawn at once, then that
    many drawn again from the saved state: the same numbers, the same worlds)."""
    state, (low, high), (centres, radii) = rng.bit_generator.state, boxes, discs
    candidates = rng.uniform(*span, size=(tries, 2))
    outside = np.maximum(np.maximum(low[None] - candidates[:, None], candidates[:, None] - high[None]), 0.0)
    free = np.all(np.linalg.norm(outside, axis=2) - radius >= gap, axis=1)
    free &= np.all(np.linalg.norm(centres[None] - candidates[:, None], axis=2) - radii[None] - radius >= gap, axis=1)
    first = int(np.argmax(free)) if free.any() else None
    rng.bit_generator.state = state
    rng.uniform(*span, size=(tries if first is None else first + 1, 2))
    return None if first is None else candidates[first]


def _packages(rng, options: WorldOptions, names: list[str]) -> list[tuple[str, str, str]]:
    customers = [n for n in names if n.startswith("c")]
    count = options.customers if options.packages is None else options.packages
    packages = []
    for i in range(count):
        origin = "depot" if i == 0 else str(rng.choice(["depot", *customers]))
        if options.unsolvable == "sealed_customer" and i == 0:
            destination = "c1"
        elif options.unsolvable == "leg_exceeds_battery" and i == 0:
            origin, destination = "c1", ("c2" if len(customers) > 1 else "depot")
        else:
            destination = str(rng.choice([c for c in customers if c != origin]))
        packages.append((f"p{i + 1}", origin, destination))
    return packages


def _battery(options, packages, stations, bounds) -> tuple[float, float, float]:
    """Capacity, initial energy and a makespan bound from the reference plan over the length bounds."""
    epl, speed, t = options.energy_per_length, options.speed, options.battery_tightness
    handling = 2.0 + 2.0  # pickup + deliver (the scenario defaults)
    if not stations:
        stops = ["depot"] + [s for _, o, d in packages for s in (o, d)] + ["depot"]
        tour = sum(bounds.get((a, b), 0.0) for a, b in pairwise(stops))
        capacity = max(epl * tour / t, 1e-3)
        return capacity, capacity, tour / speed + handling * len(packages)

    def nearest(roi):
        return min(stations, key=lambda s: (bounds.get((roi, s), 0.0), s))

    legs, here = [], nearest("depot")
    flown = bounds.get(("depot", here), 0.0)
    for _, origin, destination in packages:
        station = nearest(destination)
        leg = [
            bounds.get((here, origin), 0.0),
            bounds[(origin, destination)],
            bounds.get((destination, station), 0.0),
        ]
        legs.append(sum(leg))
        here = station
    legs.append(bounds.get((here, "depot"), 0.0))
    # Size for any order of packages: from whichever station, through the package, to the nearest station.
    worst = [
        max(bounds[(s, o)] for s in stations) + bounds[(o, d)] + min(bounds[(d, s)] for s in stations)
        for _, o, d in packages
    ]
    worst.append(max(bounds[(s, "depot")] for s in stations))
    need = epl * max(legs + worst + [flown])
    capacity = max(need / t, 1e-3)
    initial = min(capacity, epl * flown / t)
    recharges = (len(packages) + 1) * capacity / options.recharge_rate
    return capacity, initial, (flown + sum(legs)) / speed + handling * len(packages) + recharges


def _length_bounds(box_of, discs, grow: float) -> dict[tuple[str, str], float]:
    """Upper bound on the shortest free path between any points of two boxes (see the module docstring)."""
    bounds, names = {}, list(box_of)
    centres, reach = np.array([c for c, _ in discs]).reshape(-1, 2), np.array([r + grow for _, r in discs])
    for i, a in enumerate(names):
        for b in names[i + 1 :]:  # the bound is symmetric: the same hull, discs and farthest corners
            box_a, box_b = box_of[a], box_of[b]
            hull = convex_hull(np.vstack([_corners(box_a), _corners(box_b)]))
            near = _points_polygon_distance(centres, hull) <= reach
            detour = sum(math.pi * float(r) for r in reach[near])
            farthest = float(
                np.linalg.norm(np.maximum(np.abs(box_b[1] - box_a[0]), np.abs(box_a[1] - box_b[0])))
            )
            bounds[(a, b)] = bounds[(b, a)] = farthest + detour
    return {(a, b): bounds[(a, b)] for a in names for b in names if a != b}


def world_to_dict(world: World) -> dict[str, Any]:
    """The world as plain data (the scenario's dict plus the verdict), e.g. to compare two generations."""
    return {
        "name": world.name,
        "scenario": scenario_to_dict(world.scenario),
        "solvable": world.solvable,
        "reason_code": world.reason_code,
        "reason": world.reason,
        "hard": world.hard,
        "length_bound": {f"{a}->{b}": v for (a, b), v in world.length_bound.items()},
        "makespan_bound": world.makespan_bound,
        "notes": world.notes,
    }


def box_obstacle(name, lo, hi) -> dict:
    """An obstacle given as the axis-aligned box [lo, hi]."""
    return {"name": name, "box": {"min": list(lo), "max": list(hi)}}


def ring_of_boxes(prefix: str, lo, hi, gap: float, wall: float, *, opening: float = 0.0) -> list[dict]:
    """Four boxes closing a ring around the box [lo, hi]; ``opening`` > 0 leaves a slit in the right wall."""
    (x0, y0), (x1, y1) = np.asarray(lo, float) - gap, np.asarray(hi, float) + gap
    walls = [
        box_obstacle(f"{prefix}1", (x0 - wall, y0 - wall), (x1 + wall, y0)),
        box_obstacle(f"{prefix}2", (x0 - wall, y1), (x1 + wall, y1 + wall)),
        box_obstacle(f"{prefix}3", (x0 - wall, y0 - wall), (x0, y1 + wall)),
    ]
    if opening <= 0:
        return walls + [box_obstacle(f"{prefix}4", (x1, y0 - wall), (x1 + wall, y1 + wall))]
    middle = (y0 + y1) / 2
    return walls + [
        box_obstacle(f"{prefix}4", (x1, y0 - wall), (x1 + wall, middle - opening / 2)),
        box_obstacle(f"{prefix}5", (x1, middle + opening / 2), (x1 + wall, y1 + wall)),
    ]


# ---- small 2D geometry ---------------------------------------------------------------------------------


def _corners(box) -> np.ndarray:
    (x0, y0), (x1, y1) = box
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=float)


def _box_distance(a, b) -> float:
    """Euclidean distance between two axis-aligned boxes (0 if they touch or overlap)."""
    return float(np.linalg.norm(np.maximum(0.0, np.maximum(b[0] - a[1], a[0] - b[1]))))


def _point_box_distance(point, box) -> float:
    return float(np.linalg.norm(np.maximum(0.0, np.maximum(box[0] - point, point - box[1]))))


def _points_polygon_distance(points: np.ndarray, polygon: np.ndarray) -> np.ndarray:
    """Distance from each of ``points`` (m, 2) to a counter-clockwise convex polygon (0 inside)."""
    edges = next_vertices(polygon) - polygon
    rel = points[:, None, :] - polygon[None, :, :]  # (m, k, 2)
    inside = np.all(edges[:, 0] * rel[..., 1] - edges[:, 1] * rel[..., 0] >= 0, axis=1)
    t = np.clip(np.sum(rel * edges, axis=2) / np.sum(edges * edges, axis=1), 0.0, 1.0)
    distance = np.min(np.linalg.norm(rel - t[..., None] * edges, axis=2), axis=1, initial=np.inf)
    return np.where(inside, 0.0, distance)


__all__ = ["UNSOLVABLE_REASONS", "WorldOptions", "World", "random_scenario", "random_world", "world_to_dict",
           "box_obstacle", "ring_of_boxes"]
