"""Scenario: the map and the mission, loaded from YAML into a typed, validated schema.

Takes a YAML file (or a plain dict) and gives back a frozen :class:`Scenario`. Every fault found is
collected and raised at once as a :class:`~drake_mapp.exceptions.ScenarioError` whose lines name the
file, the field, the value and what would be valid. YAML is read with ``yaml.safe_load`` only.

The format (every length in map units, every time in seconds; see ``scenarios/paper_delivery.yaml``)::

    name: paper_delivery            # optional; defaults to the file's stem
    dimension: 2                    # 2 today; the schema and geometry are dimension-generic
    bounds: {min: [-20, -20], max: [20, 20]}
    obstacles:                      # convex obstacles, as vertex lists or boxes
      - {name: o1, vertices: [[x, y], ...]}
      - {name: o2, box: {min: [x, y], max: [x, y]}}
    regions_of_interest:            # named convex regions the vehicles visit
      a: {kind: customer, box: {min: [x, y], max: [x, y]}}    # kind: depot | customer | recharge
    vehicles:
      - {name: quad0, start: opcenter, finish: opcenter, speed: 0.25, energy_capacity: 100,
         initial_energy: 20, energy_per_length: 0.6, recharge_rate: 5,
         min_turning_radius: null, capacity: 1}
    packages:
      - {name: packet-ae, from: a, to: e}
    actions: {pickup_duration: 2.0, deliver_duration: 2.0}
    free_space: {seeds: [[14, -6]], coverage_target: 0.95, max_regions: 40, random_seed: 0}
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from drake_mapp.exceptions import ScenarioError, ScenarioProblem

ROI_KINDS = ("depot", "customer", "recharge")
MAX_ABS_COORDINATE = 1e6
"""Coordinates beyond this are refused as absurd (the optimisers lose precision long before)."""
MAX_QUANTITY = 1e9
"""Positive quantities (speed, capacity, rates) beyond this are refused as absurd."""
_GEOMETRY_TOLERANCE = 1e-9


@dataclass(frozen=True)
class Obstacle:
    """A convex obstacle: the convex hull of ``vertices`` (shape ``(count, dimension)``).

    In 2D the vertices are in order around the polygon (either orientation).
    """

    name: str
    vertices: np.ndarray


@dataclass(frozen=True)
class RegionOfInterest:
    """A named convex region that vehicles visit: a depot, a customer or a recharge station."""

    name: str
    kind: str
    vertices: np.ndarray

    @property
    def center(self) -> np.ndarray:
        """The mean of the vertices (not necessarily free of obstacles)."""
        return self.vertices.mean(axis=0)


@dataclass(frozen=True)
class Vehicle:
    """A vehicle and its battery model: energy used = ``energy_per_length`` x path length."""

    name: str
    start: str
    finish: str
    speed: float
    """Cruise speed, map units per second: a flight of length L takes L / speed seconds."""
    energy_capacity: float
    initial_energy: float
    energy_per_length: float
    recharge_rate: float
    """Energy gained per second while recharging."""
    min_turning_radius: float | None = None
    """Dubins-style limit: paths should keep curvature <= 1 / radius. None means no limit."""
    capacity: int = 1
    """How many packages it may carry at once."""


@dataclass(frozen=True)
class Package:
    """A package to carry from region ``origin`` to region ``destination``."""

    name: str
    origin: str
    destination: str


@dataclass(frozen=True)
class ActionDurations:
    """Fixed durations of the activities that are not flights, seconds."""

    pickup: float = 2.0
    deliver: float = 2.0


@dataclass(frozen=True)
class FreeSpaceOptions:
    """How the free space is covered with IRIS regions."""

    seeds: tuple[tuple[float, ...], ...] = ()
    """Extra seeds, grown after one seed per region of interest and before automatic seeds."""
    coverage_target: float = 0.95
    """Stop adding regions once this fraction of the free area is covered."""
    max_regions: int = 40
    random_seed: int = 0


@dataclass(frozen=True)
class Scenario:
    """A map and a mission. Build it with :func:`load_scenario` or :func:`scenario_from_dict`."""

    name: str
    dimension: int
    bounds_min: np.ndarray
    bounds_max: np.ndarray
    obstacles: tuple[Obstacle, ...]
    regions_of_interest: tuple[RegionOfInterest, ...]
    vehicles: tuple[Vehicle, ...]
    packages: tuple[Package, ...]
    actions: ActionDurations = field(default_factory=ActionDurations)
    free_space: FreeSpaceOptions = field(default_factory=FreeSpaceOptions)
    source: str = "<dict>"

    def region_of_interest(self, name: str) -> RegionOfInterest:
        for roi in self.regions_of_interest:
            if roi.name == name:
                return roi
        raise KeyError(f"no region of interest named {name!r}; known: {self.roi_names}")

    @property
    def roi_names(self) -> tuple[str, ...]:
        return tuple(roi.name for roi in self.regions_of_interest)

    def vehicle(self, name: str) -> Vehicle:
        for vehicle in self.vehicles:
            if vehicle.name == name:
                return vehicle
        raise KeyError(f"no vehicle named {name!r}")


def load_scenario(path: str | Path) -> Scenario:
    """Load and validate a scenario YAML file.

    Raises:
        ScenarioError: the file is missing, is not YAML, or any field is invalid (all faults listed).
    """
    path = Path(path)
    source = str(path)
    if not path.is_file():
        raise ScenarioError(
            ScenarioProblem(source, "<file>", source, "no such file; give the path of a scenario YAML file")
        )
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise ScenarioError(ScenarioProblem(source, "<file>", source, f"cannot be read as text: {error}")) from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark is not None else "<yaml>"
        problem = getattr(error, "problem", None) or str(error).splitlines()[0]
        raise ScenarioError(ScenarioProblem(source, where, problem, "the file must be valid YAML")) from None
    return scenario_from_dict(data, source=source, default_name=path.stem)


def scenario_from_dict(data: Any, *, source: str = "<dict>", default_name: str = "scenario") -> Scenario:
    """Validate a plain mapping (as read from YAML) and build a :class:`Scenario`."""
    return _Validator(source).scenario(data, default_name)


class _Invalid(Exception):
    """Internal: a field was wrong and recorded; skip what depends on it."""


class _Validator:
    """Collects every problem of one scenario instead of stopping at the first."""

    def __init__(self, source: str):
        self.source = source
        self.problems: list[ScenarioProblem] = []

    def fail(self, field_name: str, value: object, expected: str) -> _Invalid:
        self.problems.append(ScenarioProblem(self.source, field_name, value, expected))
        return _Invalid()

    # ---- scalars -------------------------------------------------------------------------------
    def number(self, value: Any, name: str, *, positive=False, nonnegative=False, limit=MAX_QUANTITY) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.fail(name, value, "must be a number")
        value = float(value)
        if not math.isfinite(value):
            raise self.fail(name, value, "must be a finite number (not NaN or infinite)")
        if positive and value <= 0:
            raise self.fail(name, value, "must be greater than 0")
        if nonnegative and value < 0:
            raise self.fail(name, value, "must be 0 or more")
        if abs(value) > limit:
            raise self.fail(name, value, f"is absurdly large; must be at most {limit:g} in magnitude")
        return value

    def integer(self, value: Any, name: str, *, minimum: int, maximum: int) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.fail(name, value, "must be a whole number")
        if not minimum <= value <= maximum:
            raise self.fail(name, value, f"must be between {minimum} and {maximum}")
        return value

    def name(self, value: Any, name: str) -> str:
        if not isinstance(value, str) or not value.strip():
            raise self.fail(name, value, "must be a non-empty string")
        if any(c.isspace() for c in value) or "(" in value or ")" in value:
            raise self.fail(name, value, "must not contain spaces or parentheses (it becomes a PDDL object name)")
        return value

    def mapping(self, value: Any, name: str) -> Mapping:
        if not isinstance(value, Mapping):
            raise self.fail(name, value, "must be a mapping of keys to values")
        return value

    def sequence(self, value: Any, name: str) -> list:
        if not isinstance(value, (list, tuple)):
            raise self.fail(name, value, "must be a list")
        return list(value)

    def unknown_keys(self, data: Mapping, allowed: tuple[str, ...], name: str) -> None:
        for key in data:
            if key not in allowed:
                self.fail(f"{name}.{key}" if name else str(key), data[key], f"unknown key; valid keys: {', '.join(allowed)}")

    def point(self, value: Any, name: str, dimension: int) -> np.ndarray:
        items = self.sequence(value, name)
        if len(items) != dimension:
            raise self.fail(name, value, f"must be a point of {dimension} numbers")
        return np.array([self.number(v, f"{name}[{i}]", limit=MAX_ABS_COORDINATE) for i, v in enumerate(items)])

    # ---- shapes --------------------------------------------------------------------------------
    def box(self, value: Any, name: str, dimension: int) -> np.ndarray:
        data = self.mapping(value, name)
        self.unknown_keys(data, ("min", "max"), name)
        if "min" not in data or "max" not in data:
            raise self.fail(name, value, "a box needs both 'min' and 'max' points")
        lo = self.point(data["min"], f"{name}.min", dimension)
        hi = self.point(data["max"], f"{name}.max", dimension)
        if np.any(hi - lo <= _GEOMETRY_TOLERANCE):
            raise self.fail(name, value, "box 'max' must exceed 'min' in every coordinate")
        corners = np.array(np.meshgrid(*[[lo[i], hi[i]] for i in range(dimension)], indexing="ij"))
        corners = corners.reshape(dimension, -1).T
        if dimension == 2:  # keep 2D boxes in counter-clockwise order
            corners = corners[[0, 2, 3, 1]]
        return corners

    def shape(self, data: Mapping, name: str, dimension: int) -> np.ndarray:
        """A convex shape given as ``vertices`` or as ``box``."""
        if ("vertices" in data) == ("box" in data):
            raise self.fail(name, dict(data), "give exactly one of 'vertices' (a list of points) or 'box' (min, max)")
        if "box" in data:
            return self.box(data["box"], f"{name}.box", dimension)
        items = self.sequence(data["vertices"], f"{name}.vertices")
        vertices = []
        for i, v in enumerate(items):
            try:
                vertices.append(self.point(v, f"{name}.vertices[{i}]", dimension))
            except _Invalid:
                pass
        if len(vertices) != len(items):
            raise _Invalid()
        vertices = np.array(vertices, dtype=float)
        self.check_convex(vertices, f"{name}.vertices", dimension)
        return vertices

    def check_convex(self, vertices: np.ndarray, name: str, dimension: int) -> None:
        if len(vertices) < dimension + 1:
            raise self.fail(name, vertices.tolist(), f"needs at least {dimension + 1} vertices in {dimension}D")
        centered = vertices - vertices.mean(axis=0)
        scale = max(1.0, float(np.abs(centered).max()))
        if np.linalg.matrix_rank(centered / scale, tol=1e-9) < dimension:
            raise self.fail(name, vertices.tolist(), f"is degenerate: its vertices must span {dimension}D (non-zero area)")
        if dimension != 2:
            return  # in 3D and above the obstacle is the convex hull of its vertices
        edges = np.roll(vertices, -1, axis=0) - vertices
        nexts = np.roll(edges, -1, axis=0)
        cross = edges[:, 0] * nexts[:, 1] - edges[:, 1] * nexts[:, 0]
        lengths = np.linalg.norm(edges, axis=1)
        if np.any(lengths <= _GEOMETRY_TOLERANCE * scale):
            raise self.fail(name, vertices.tolist(), "has repeated consecutive vertices")
        tol = 1e-12 * scale**2
        signed_area = 0.5 * float(np.sum(vertices[:, 0] * np.roll(vertices[:, 1], -1)
                                         - np.roll(vertices[:, 0], -1) * vertices[:, 1]))
        sign = 1.0 if signed_area > 0 else -1.0
        if np.any(sign * cross < -tol):
            raise self.fail(name, vertices.tolist(), "is not convex: list the vertices of a convex polygon in order")
        # A convex polygon's edges turn through exactly one full circle (no self-overlap).
        angles = np.arctan2(cross, np.sum(edges * nexts, axis=1))
        if abs(abs(float(np.sum(angles))) - 2 * math.pi) > 1e-6:
            raise self.fail(name, vertices.tolist(), "is not convex (it winds more than once): list its vertices in order")

    # ---- the scenario --------------------------------------------------------------------------
    def scenario(self, data: Any, default_name: str) -> Scenario:
        if not isinstance(data, Mapping):
            raise ScenarioError(ScenarioProblem(self.source, "<top level>", data,
                                                "must be a mapping with keys dimension, bounds, obstacles, "
                                                "regions_of_interest, vehicles, packages"))
        allowed = ("name", "dimension", "bounds", "obstacles", "regions_of_interest", "vehicles",
                   "packages", "actions", "free_space", "description")
        self.unknown_keys(data, allowed, "")
        for key in ("bounds", "regions_of_interest", "vehicles"):
            if key not in data:
                self.fail(key, None, "is required")
        name = default_name
        if "name" in data:
            try:
                name = self.name(data["name"], "name")
            except _Invalid:
                pass
        try:
            dimension = self.integer(data.get("dimension", 2), "dimension", minimum=2, maximum=3)
        except _Invalid:
            raise ScenarioError(self.problems) from None
        bounds = self.optional(lambda: self.bounds(data["bounds"], dimension)) if "bounds" in data else None
        obstacles = self.obstacles(data.get("obstacles", []), dimension)
        rois = self.regions_of_interest(data.get("regions_of_interest", {}), dimension, bounds, obstacles)
        roi_names = {roi.name for roi in rois}
        roi_kinds = {roi.name: roi.kind for roi in rois}
        all_roi_names_known = "regions_of_interest" in data and len(rois) == len(
            data["regions_of_interest"] if isinstance(data["regions_of_interest"], Mapping) else [])
        vehicles = self.vehicles(data.get("vehicles", []), roi_names if all_roi_names_known else None)
        packages = self.packages(data.get("packages", []), roi_names if all_roi_names_known else None)
        actions = self.optional(lambda: self.actions(data.get("actions", {}))) or ActionDurations()
        free_space = self.optional(lambda: self.free_space(data.get("free_space", {}), dimension, bounds))
        if vehicles and packages and not any(kind == "recharge" for kind in roi_kinds.values()):
            pass  # recharging is optional; feasibility is the planner's to diagnose
        if self.problems:
            raise ScenarioError(self.problems)
        assert bounds is not None and free_space is not None
        return Scenario(name=name, dimension=dimension, bounds_min=bounds[0], bounds_max=bounds[1],
                        obstacles=tuple(obstacles), regions_of_interest=tuple(rois), vehicles=tuple(vehicles),
                        packages=tuple(packages), actions=actions, free_space=free_space, source=self.source)

    def optional(self, build):
        try:
            return build()
        except _Invalid:
            return None

    def bounds(self, value: Any, dimension: int) -> tuple[np.ndarray, np.ndarray]:
        corners = self.box(value, "bounds", dimension)
        return corners.min(axis=0), corners.max(axis=0)

    def obstacles(self, value: Any, dimension: int) -> list[Obstacle]:
        try:
            items = self.sequence(value, "obstacles")
        except _Invalid:
            return []
        obstacles, seen = [], set()
        for i, item in enumerate(items):
            where = f"obstacles[{i}]"
            try:
                data = self.mapping(item, where)
                self.unknown_keys(data, ("name", "vertices", "box"), where)
                name = self.name(data["name"], f"{where}.name") if "name" in data else f"obstacle{i + 1}"
                if name in seen:
                    raise self.fail(f"{where}.name", name, "duplicate obstacle name; names must be unique")
                seen.add(name)
                obstacles.append(Obstacle(name, self.shape(data, where, dimension)))
            except _Invalid:
                continue
        return obstacles

    def regions_of_interest(self, value, dimension, bounds, obstacles) -> list[RegionOfInterest]:
        try:
            data = self.mapping(value, "regions_of_interest")
        except _Invalid:
            return []
        if not data:
            self.fail("regions_of_interest", dict(data), "needs at least one region of interest")
        rois = []
        for key, item in data.items():
            where = f"regions_of_interest.{key}"
            try:
                name = self.name(key, where)
                entry = self.mapping(item, where)
                self.unknown_keys(entry, ("kind", "vertices", "box"), where)
                kind = entry.get("kind", "customer")
                if kind not in ROI_KINDS:
                    raise self.fail(f"{where}.kind", kind, f"must be one of {', '.join(ROI_KINDS)}")
                vertices = self.shape(entry, where, dimension)
            except _Invalid:
                continue
            if bounds is not None and (np.any(vertices < bounds[0] - 1e-9) or np.any(vertices > bounds[1] + 1e-9)):
                self.fail(where, vertices.tolist(), f"lies outside the map bounds {bounds[0].tolist()}..{bounds[1].tolist()}")
                continue
            inside = [o.name for o in obstacles if _hull_contains(o.vertices, vertices)]
            if inside:
                self.fail(where, vertices.tolist(), f"lies wholly inside obstacle {inside[0]}; it must have free space")
                continue
            rois.append(RegionOfInterest(name, kind, vertices))
        return rois

    def vehicles(self, value, roi_names: set[str] | None) -> list[Vehicle]:
        try:
            items = self.sequence(value, "vehicles")
        except _Invalid:
            return []
        if not items:
            self.fail("vehicles", items, "needs at least one vehicle")
        keys = ("name", "start", "finish", "speed", "energy_capacity", "initial_energy", "energy_per_length",
                "recharge_rate", "min_turning_radius", "capacity")
        vehicles, seen = [], set()
        for i, item in enumerate(items):
            where = f"vehicles[{i}]"
            try:
                data = self.mapping(item, where)
            except _Invalid:
                continue
            self.unknown_keys(data, keys, where)
            missing = [k for k in keys[:8] if k not in data]
            if missing:
                self.fail(where, dict(data), f"missing required key(s): {', '.join(missing)}")
                continue
            fields = {}
            checks = {
                "name": lambda v, f: self.name(v, f),
                "start": lambda v, f: self.region_name(v, f, roi_names),
                "finish": lambda v, f: self.region_name(v, f, roi_names),
                "speed": lambda v, f: self.number(v, f, positive=True),
                "energy_capacity": lambda v, f: self.number(v, f, positive=True),
                "initial_energy": lambda v, f: self.number(v, f, nonnegative=True),
                "energy_per_length": lambda v, f: self.number(v, f, nonnegative=True),
                "recharge_rate": lambda v, f: self.number(v, f, nonnegative=True),
                "min_turning_radius": lambda v, f: None if v is None else self.number(v, f, positive=True),
                "capacity": lambda v, f: self.integer(v, f, minimum=1, maximum=1000),
            }
            for key, check in checks.items():
                if key in data:
                    try:
                        fields[key] = check(data[key], f"{where}.{key}")
                    except _Invalid:
                        pass
            if len(fields) != len([k for k in checks if k in data]):
                continue
            if fields["initial_energy"] > fields["energy_capacity"]:
                self.fail(f"{where}.initial_energy", fields["initial_energy"],
                          f"must not exceed energy_capacity ({fields['energy_capacity']:g})")
                continue
            if fields["name"] in seen:
                self.fail(f"{where}.name", fields["name"], "duplicate vehicle name; names must be unique")
                continue
            seen.add(fields["name"])
            vehicles.append(Vehicle(**fields))
        return vehicles

    def region_name(self, value, field_name, roi_names: set[str] | None) -> str:
        name = self.name(value, field_name)
        if roi_names is not None and name not in roi_names:
            raise self.fail(field_name, value, f"names no region of interest; known: {', '.join(sorted(roi_names))}")
        return name

    def packages(self, value, roi_names: set[str] | None) -> list[Package]:
        try:
            items = self.sequence(value, "packages")
        except _Invalid:
            return []
        packages, seen = [], set()
        for i, item in enumerate(items):
            where = f"packages[{i}]"
            try:
                data = self.mapping(item, where)
                self.unknown_keys(data, ("name", "from", "to"), where)
                missing = [k for k in ("name", "from", "to") if k not in data]
                if missing:
                    raise self.fail(where, dict(data), f"missing required key(s): {', '.join(missing)}")
                name = self.name(data["name"], f"{where}.name")
                origin = self.region_name(data["from"], f"{where}.from", roi_names)
                destination = self.region_name(data["to"], f"{where}.to", roi_names)
                if origin == destination:
                    raise self.fail(f"{where}.to", destination, "must differ from 'from'")
                if name in seen:
                    raise self.fail(f"{where}.name", name, "duplicate package name; names must be unique")
            except _Invalid:
                continue
            seen.add(name)
            packages.append(Package(name, origin, destination))
        return packages

    def actions(self, value) -> ActionDurations:
        data = self.mapping(value, "actions")
        self.unknown_keys(data, ("pickup_duration", "deliver_duration"), "actions")
        return ActionDurations(
            pickup=self.number(data.get("pickup_duration", 2.0), "actions.pickup_duration", nonnegative=True),
            deliver=self.number(data.get("deliver_duration", 2.0), "actions.deliver_duration", nonnegative=True),
        )

    def free_space(self, value, dimension, bounds) -> FreeSpaceOptions:
        data = self.mapping(value, "free_space")
        self.unknown_keys(data, ("seeds", "coverage_target", "max_regions", "random_seed"), "free_space")
        seeds = []
        for i, seed in enumerate(self.sequence(data.get("seeds", []), "free_space.seeds")):
            point = self.point(seed, f"free_space.seeds[{i}]", dimension)
            if bounds is not None and (np.any(point < bounds[0]) or np.any(point > bounds[1])):
                raise self.fail(f"free_space.seeds[{i}]", seed, "must lie inside the map bounds")
            seeds.append(tuple(float(v) for v in point))
        target = self.number(data.get("coverage_target", 0.95), "free_space.coverage_target", positive=True)
        if target > 1:
            raise self.fail("free_space.coverage_target", target, "is a fraction: must be in (0, 1]")
        return FreeSpaceOptions(
            seeds=tuple(seeds),
            coverage_target=target,
            max_regions=self.integer(data.get("max_regions", 40), "free_space.max_regions", minimum=1, maximum=1000),
            random_seed=self.integer(data.get("random_seed", 0), "free_space.random_seed", minimum=0, maximum=2**32 - 1),
        )


def _hull_contains(hull_vertices: np.ndarray, points: np.ndarray) -> bool:
    """Whether every point lies in the convex hull of ``hull_vertices`` (2D: ordered polygon)."""
    if hull_vertices.shape[1] == 2:
        edges = np.roll(hull_vertices, -1, axis=0) - hull_vertices
        signed_area = float(np.sum(hull_vertices[:, 0] * np.roll(hull_vertices[:, 1], -1)
                                   - np.roll(hull_vertices[:, 0], -1) * hull_vertices[:, 1]))
        sign = 1.0 if signed_area > 0 else -1.0
        rel = points[:, None, :] - hull_vertices[None, :, :]
        cross = edges[None, :, 0] * rel[:, :, 1] - edges[None, :, 1] * rel[:, :, 0]
        return bool(np.all(sign * cross >= -1e-12))
    from pydrake.geometry.optimization import HPolyhedron, VPolytope

    hull = HPolyhedron(VPolytope(hull_vertices.T))
    return all(hull.PointInSet(p, 1e-12) for p in points)
