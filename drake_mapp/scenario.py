"""Scenario: the map and the mission, loaded from YAML into a typed, validated schema.

Takes a YAML file (or a plain dict) and gives back a frozen :class:`Scenario`; :func:`scenario_to_dict` and
:func:`dump_scenario` go the other way (the dict round-trips through :func:`scenario_from_dict`). Every fault
found is collected and raised at once as a :class:`~drake_mapp.exceptions.ScenarioError` whose lines name the
file, the field, the value and what would be valid. YAML is read with a safe loader only (no Python objects;
a key repeated in one mapping is reported, not silently dropped).

The format (every length in map units, every time in seconds; see ``scenarios/paper_delivery.yaml``)::

    name: paper_delivery            # optional; defaults to the file's stem
    description: free text          # optional
    dimension: 2                    # 2 today; the schema and geometry are dimension-generic
    bounds: {min: [-20, -20], max: [20, 20]}
    obstacles:                      # convex obstacles, as vertex lists (2D: in order) or boxes
      - {name: o1, vertices: [[x, y], ...]}
      - {name: o2, box: {min: [x, y], max: [x, y]}}
    regions_of_interest:            # named convex regions the vehicles visit; each needs free space
      a: {kind: customer, box: {min: [x, y], max: [x, y]}}    # kind: depot | customer | recharge
      s: {kind: recharge, box: ..., capacity: 2}   # optional: vehicles picking up, delivering or
                                    # recharging there at once (default: 1 at a recharge station, else any)
    vehicles:
      - {name: quad0, start: opcenter, finish: opcenter, speed: 0.25, energy_capacity: 100,
         initial_energy: 20, energy_per_length: 0.6, recharge_rate: 5,
         min_turning_radius: null, capacity: 1, radius: 0,   # radius: the body (0: a point)
         model: quadrotor,             # optional: point (default) | quadrotor | dubins
         quadrotor: {mass_kg: 0.775},  # optional, quadrotor only: QuadrotorParams (defaults: Drake's QuadrotorPlant)
         limits: {max_tilt_deg: 30}}   # optional: VehicleLimits (max_speed, max_acceleration, max_tilt_deg,
                                       #   max_thrust_to_weight, max_rotor_thrust, max_body_rate_deg, max_turn_rate_deg)
    packages:
      - {name: packet-ae, from: a, to: e}
    actions: {pickup_duration: 2.0, deliver_duration: 2.0}
    free_space: {seeds: [[14, -6]], coverage_target: 0.95, max_regions: 40, random_seed: 0}
                                    # max_regions: a cap; null or absent: none (the cover adapts)
    altitude: 1.0                   # optional, metres: the height at which a 2D mission is flown (default 1)
    separation: 1.5                 # optional: least distance between two vehicles flying at the same time;
                                    # omitted or null: their radii plus 2 % of the map's diagonal
                                    # (drake_mapp.flight.separation.required_separation); 0: no separation
    clearance: 0                    # optional: an extra margin every vehicle keeps from the obstacles

Every region of interest must hold the body of every vehicle (its inscribed radius at least the largest
vehicle radius plus ``clearance``).

Names of regions of interest, vehicles and packages become PDDL objects: they must start with a letter, hold
only letters, digits, ``-`` and ``_``, and differ from each other ignoring case.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from drake_mapp.exceptions import ScenarioError, ScenarioProblem
from drake_mapp.scenario_checks import (
    MAX_ABS_COORDINATE,
    MAX_ITEMS,
    MAX_QUANTITY,
    ROI_KINDS,
    Checker,
    Invalid,
    child_field,
    free_point,
    halfspaces,
)
from drake_mapp.vehicles import VEHICLE_MODELS, QuadrotorParams, VehicleLimits

__all__ = [
    "ROI_KINDS",
    "MAX_ABS_COORDINATE",
    "MAX_QUANTITY",
    "MAX_ITEMS",
    "Obstacle",
    "RegionOfInterest",
    "Vehicle",
    "Package",
    "ActionDurations",
    "FreeSpaceOptions",
    "Scenario",
    "load_scenario",
    "scenario_from_dict",
    "scenario_to_dict",
    "dump_scenario",
]

MAX_FILE_BYTES = 20_000_000
"""Scenario files larger than this are refused unread."""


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
    capacity: int | None = None
    """How many vehicles may use the place at once (picking up, delivering or recharging there).
    None: any number, except at a recharge station, where None means one vehicle charging at a time
    (see :attr:`vehicles_at_once`)."""

    @property
    def vehicles_at_once(self) -> int | None:
        """The capacity in force: ``capacity``, else 1 at a recharge station, else None (no limit)."""
        if self.capacity is not None:
            return self.capacity
        return 1 if self.kind == "recharge" else None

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
    model: str = "point"
    """The vehicle model (:data:`~drake_mapp.vehicles.VEHICLE_MODELS`): point, quadrotor or dubins."""
    quadrotor: QuadrotorParams = field(default_factory=QuadrotorParams)
    """A quadrotor's physical parameters (used when ``model == 'quadrotor'``)."""
    limits: VehicleLimits = field(default_factory=VehicleLimits)
    """What the vehicle can do (speed, acceleration, tilt, thrust, body rate, turn rate); none by default."""
    radius: float = 0.0
    """The vehicle's body: every flown path keeps at least this distance (plus ``Scenario.clearance``) from
    every obstacle. 0: a point (the paper's vehicle)."""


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
    max_regions: int | None = None
    """A cap on the cover's regions; None (or absent, or null in a file): no cap, the cover adapts to the map."""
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
    description: str = ""
    altitude: float = 1.0
    """Metres: the height at which a 2D mission is flown (the z of its flights, setpoints and simulation)."""
    separation: float | None = None
    """Least distance, map units, between two vehicles in the air at the same moment (vehicles on the ground
    in a region of interest are not flying). None: the two vehicles' radii plus 2 % of the map's diagonal."""
    clearance: float = 0.0
    """An extra safety margin every vehicle keeps from the obstacles, on top of its radius."""

    @property
    def body_radius(self) -> float:
        """The distance every flown path keeps from the obstacles: the largest vehicle radius + clearance."""
        return max((v.radius for v in self.vehicles), default=0.0) + self.clearance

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


# ---- loading -----------------------------------------------------------------------------------------


class _StrictSafeLoader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):  # libyaml's parser when available
    """``yaml.SafeLoader`` that records keys repeated within one mapping (plain YAML keeps the last)."""

    def __init__(self, stream):
        super().__init__(stream)
        self.duplicates: list[tuple[object, int]] = []

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            seen = set()
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue
                key = self.construct_object(key_node, deep=deep)
                try:
                    if key in seen:
                        self.duplicates.append((key, key_node.start_mark.line + 1))
                    seen.add(key)
                except TypeError:  # unhashable key: the base class reports it
                    pass
        return super().construct_mapping(node, deep=deep)


def _parse_yaml(text: str, source: str) -> tuple[Any, list[ScenarioProblem]]:
    loader = _StrictSafeLoader(text)
    try:
        data = loader.get_single_data()
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark is not None else "<yaml>"
        problem = getattr(error, "problem", None) or str(error).splitlines()[0]
        raise ScenarioError(ScenarioProblem(source, where, problem, "the file must be valid YAML")) from None
    except RecursionError:
        raise ScenarioError(
            ScenarioProblem(source, "<yaml>", "nesting too deep", "the file must be valid YAML of sensible depth")
        ) from None
    except Exception as error:  # e.g. ValueError from a malformed timestamp such as 2020-13-45
        raise ScenarioError(
            ScenarioProblem(source, "<yaml>", f"{type(error).__name__}: {error}", "the file must be valid YAML")
        ) from None
    finally:
        loader.dispose()
    problems = [
        ScenarioProblem(
            source,
            f"line {line}",
            key,
            "this key appears twice in the same mapping; each key may appear once",
        )
        for key, line in loader.duplicates
    ]
    return data, problems


def load_scenario(path: str | Path) -> Scenario:
    """Load and validate a scenario YAML file.

    Raises:
        ScenarioError: the file is missing, is not YAML, or any field is invalid (all faults listed).
    """
    path = Path(path)
    source = str(path)
    if not path.is_file():
        what = "is a directory" if path.is_dir() else "no such file"
        raise ScenarioError(ScenarioProblem(source, "<file>", source, f"{what}; give the path of a scenario YAML file"))
    try:
        size = path.stat().st_size
        if size > MAX_FILE_BYTES:
            raise ScenarioError(
                ScenarioProblem(
                    source,
                    "<file>",
                    f"{size} bytes",
                    f"is too large; a scenario file must be under {MAX_FILE_BYTES} bytes",
                )
            )
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise ScenarioError(
            ScenarioProblem(source, "<file>", source, f"cannot be read as UTF-8 text: {error}")
        ) from None
    data, problems = _parse_yaml(text, source)
    return _Validator(source, problems).scenario(data, path.stem)


def scenario_from_dict(data: Any, *, source: str = "<dict>", default_name: str = "scenario") -> Scenario:
    """Validate a plain mapping (as read from YAML) and build a :class:`Scenario`.

    Raises:
        ScenarioError: listing every invalid field.
    """
    return _Validator(source, []).scenario(data, default_name)


def scenario_to_dict(scenario: Scenario) -> dict[str, Any]:
    """The scenario as plain data (lists, floats, strings) in the file format; round-trips exactly."""
    data: dict[str, Any] = {"name": scenario.name}
    if scenario.description:
        data["description"] = scenario.description
    data["dimension"] = int(scenario.dimension)
    data["bounds"] = {"min": _floats(scenario.bounds_min), "max": _floats(scenario.bounds_max)}
    data["obstacles"] = [{"name": o.name, "vertices": _floats(o.vertices)} for o in scenario.obstacles]
    data["regions_of_interest"] = {
        r.name: {"kind": r.kind, "vertices": _floats(r.vertices)}
        | ({} if r.capacity is None else {"capacity": int(r.capacity)})
        for r in scenario.regions_of_interest
    }
    data["vehicles"] = [
        {
            "name": v.name,
            "start": v.start,
            "finish": v.finish,
            "speed": float(v.speed),
            "energy_capacity": float(v.energy_capacity),
            "initial_energy": float(v.initial_energy),
            "energy_per_length": float(v.energy_per_length),
            "recharge_rate": float(v.recharge_rate),
            "min_turning_radius": None if v.min_turning_radius is None else float(v.min_turning_radius),
            "capacity": int(v.capacity),
            **_vehicle_model_to_dict(v),
            "radius": float(v.radius),
        }
        for v in scenario.vehicles
    ]
    data["packages"] = [{"name": p.name, "from": p.origin, "to": p.destination} for p in scenario.packages]
    data["actions"] = {
        "pickup_duration": float(scenario.actions.pickup),
        "deliver_duration": float(scenario.actions.deliver),
    }
    fs = scenario.free_space
    data["free_space"] = {
        "seeds": [_floats(s) for s in fs.seeds],
        "coverage_target": float(fs.coverage_target),
        "max_regions": None if fs.max_regions is None else int(fs.max_regions),
        "random_seed": int(fs.random_seed),
    }
    if scenario.altitude != 1.0:
        data["altitude"] = float(scenario.altitude)
    if scenario.separation is not None:
        data["separation"] = float(scenario.separation)
    data["clearance"] = float(scenario.clearance)
    return data


def _vehicle_model_to_dict(vehicle: Vehicle) -> dict[str, Any]:
    """The model fields of a vehicle that differ from the defaults (a point vehicle's file stays as it was)."""
    data: dict[str, Any] = {}
    if vehicle.model != "point":
        data["model"] = vehicle.model
    if vehicle.quadrotor != QuadrotorParams():
        params = vehicle.quadrotor
        data["quadrotor"] = {"mass_kg": params.mass_kg, "arm_length_m": params.arm_length_m,
                             "inertia_kg_m2": [float(v) for v in params.inertia_kg_m2],
                             "force_constant": params.force_constant, "moment_constant": params.moment_constant}
    if vehicle.limits.given():
        data["limits"] = {name: float(value) for name, value in vehicle.limits.given().items()}
    return data


def dump_scenario(scenario: Scenario, path: str | Path) -> Path:
    """Write the scenario as a YAML file that :func:`load_scenario` reads back to an equal scenario."""
    path = Path(path)
    text = yaml.safe_dump(scenario_to_dict(scenario), sort_keys=False, default_flow_style=None, width=110)
    path.write_text(f"# drake_mapp scenario {scenario.name!r} (written by dump_scenario)\n" + text, encoding="utf-8")
    return path


def _floats(array: Any) -> Any:
    return np.asarray(array, dtype=float).tolist()


# ---- validation --------------------------------------------------------------------------------------


class _Validator(Checker):
    """Builds a Scenario while collecting every problem instead of stopping at the first."""

    def scenario(self, data: Any, default_name: str) -> Scenario:
        if not isinstance(data, Mapping):
            self.fail(
                "<top level>",
                data,
                "must be a mapping with keys dimension, bounds, obstacles, regions_of_interest, vehicles, packages",
            )
            raise ScenarioError(self.problems)
        allowed = (
            "name",
            "description",
            "dimension",
            "bounds",
            "obstacles",
            "regions_of_interest",
            "vehicles",
            "packages",
            "actions",
            "free_space",
            "altitude",
            "separation",
            "clearance",
        )
        self.unknown_keys(data, allowed, "")
        for key in ("bounds", "regions_of_interest", "vehicles"):
            if key not in data:
                self.fail(key, None, "is required")
        name = self.optional(lambda: self.scenario_name(data["name"])) if "name" in data else None
        description = (
            self.optional(lambda: self.text(data["description"], "description")) if "description" in data else ""
        )
        dimension = self.optional(lambda: self.integer(data.get("dimension", 2), "dimension", minimum=2, maximum=3))
        bounds = None
        if dimension is not None and "bounds" in data:
            bounds = self.optional(lambda: self.bounds(data["bounds"], dimension))
        obstacles = self.obstacles(data.get("obstacles"), dimension, bounds)
        rois, roi_names = [], set()
        if "regions_of_interest" in data:
            rois, roi_names = self.regions_of_interest(data["regions_of_interest"], dimension, bounds, obstacles)
        pddl_names = {n.lower(): f"region of interest {n!r}" for n in roi_names}
        vehicles = self.vehicles(data["vehicles"], roi_names, pddl_names) if "vehicles" in data else []
        self.models_fit_dimension(vehicles, dimension)
        packages = self.packages(data.get("packages"), roi_names, pddl_names)
        actions = self.actions(data.get("actions"))
        free_space = self.free_space(data.get("free_space"), dimension, bounds, obstacles)
        altitude = self.optional(lambda: self.number(data.get("altitude", 1.0), "altitude", positive=True))
        separation = self.separation(data.get("separation"))
        clearance = self.optional(lambda: self.number(data.get("clearance", 0.0), "clearance", nonnegative=True))
        self.body_fits(rois, vehicles, clearance or 0.0)
        if self.problems:
            raise ScenarioError(self.problems)
        assert dimension is not None and bounds is not None
        return Scenario(
            name=name or default_name,
            dimension=dimension,
            bounds_min=bounds[0],
            bounds_max=bounds[1],
            obstacles=tuple(obstacles),
            regions_of_interest=tuple(rois),
            vehicles=tuple(vehicles),
            packages=tuple(packages),
            actions=actions,
            free_space=free_space,
            source=self.source,
            description=description or "",
            altitude=1.0 if altitude is None else altitude,
            separation=separation,
            clearance=float(clearance or 0.0),
        )

    def bounds(self, value: Any, dimension: int) -> tuple[np.ndarray, np.ndarray]:
        corners = self.box(value, "bounds", dimension)
        return corners.min(axis=0), corners.max(axis=0)

    def obstacles(self, value: Any, dimension: int | None, bounds) -> list[Obstacle]:
        if value is None:
            return []
        items = self.optional(lambda: self.sequence(value, "obstacles"))
        obstacles, seen = [], set()
        for i, item in enumerate(items or []):
            where = f"obstacles[{i}]"
            try:
                data = self.mapping(item, where)
                self.unknown_keys(data, ("name", "vertices", "box"), where)
                name = self.name(data["name"], f"{where}.name") if "name" in data else f"obstacle{i + 1}"
                if name in seen:
                    self.fail(f"{where}.name", name, "duplicate obstacle name; names must be unique")
                seen.add(name)
                if dimension is None:
                    continue
                vertices = self.shape(data, where, dimension)
            except Invalid:
                continue
            if bounds is not None and (
                np.any(vertices.max(axis=0) <= bounds[0]) or np.any(vertices.min(axis=0) >= bounds[1])
            ):
                self.fail(
                    where,
                    vertices.tolist(),
                    f"lies wholly outside the map bounds "
                    f"{bounds[0].tolist()}..{bounds[1].tolist()}; an obstacle must overlap the map",
                )
                continue
            obstacles.append(Obstacle(name, vertices))
        return obstacles

    def regions_of_interest(self, value, dimension, bounds, obstacles) -> tuple[list[RegionOfInterest], set[str]]:
        """The valid regions and the set of every well-formed declared name (for reference checks)."""
        try:
            data = self.mapping({} if value is None else value, "regions_of_interest")
        except Invalid:
            return [], set()
        if not data:
            self.fail("regions_of_interest", dict(data), "needs at least one region of interest")
        if len(data) > MAX_ITEMS:
            self.fail("regions_of_interest", f"{len(data)} entries", f"too many; at most {MAX_ITEMS}")
            return [], set()
        rois, names, lowered = [], set(), {}
        obstacle_halfspaces = [halfspaces(o.vertices) for o in obstacles]
        for key, item in data.items():
            where = child_field("regions_of_interest", key)
            try:
                name = self.name(key, where)
            except Invalid:
                continue
            if name.lower() in lowered:
                self.fail(
                    where,
                    name,
                    f"clashes with region of interest {lowered[name.lower()]!r}: names must "
                    "differ ignoring case (PDDL ignores case)",
                )
                continue
            lowered[name.lower()] = name
            names.add(name)
            try:
                entry = self.mapping(item, where)
                self.unknown_keys(entry, ("kind", "vertices", "box", "capacity"), where)
                capacity = self.roi_capacity(entry.get("capacity"), f"{where}.capacity")
                kind = entry.get("kind", "customer")
                kind_ok = isinstance(kind, str) and kind in ROI_KINDS
                if not kind_ok:
                    self.fail(f"{where}.kind", kind, f"must be one of {', '.join(ROI_KINDS)}")
                if dimension is None:
                    continue
                vertices = self.shape(entry, where, dimension)
            except Invalid:
                continue
            if bounds is not None and (np.any(vertices < bounds[0] - 1e-9) or np.any(vertices > bounds[1] + 1e-9)):
                self.fail(
                    where,
                    vertices.tolist(),
                    f"lies outside the map bounds {bounds[0].tolist()}..{bounds[1].tolist()}",
                )
                continue
            inside = [o.name for o, h in zip(obstacles, obstacle_halfspaces, strict=True) if _contains(h, vertices)]
            if inside:
                self.fail(
                    where,
                    vertices.tolist(),
                    f"lies wholly inside obstacle {inside[0]}; it must have free space",
                )
                continue
            if free_point(vertices, obstacle_halfspaces) is None:
                self.fail(
                    where,
                    vertices.tolist(),
                    "is covered by obstacles (no free point among its centroid and a grid of samples); "
                    "it must have free space",
                )
                continue
            if kind_ok:
                rois.append(RegionOfInterest(name, kind, vertices, capacity))
        return rois, names

    def roi_capacity(self, value: Any, field_name: str) -> int | None:
        """A region's optional capacity: null (the default for its kind) or a whole number of vehicles >= 1."""
        if value is None:
            return None
        return self.integer(value, field_name, minimum=1, maximum=MAX_ITEMS)

    def object_name(self, value, field_name: str, pddl_names: dict[str, str], what: str) -> str:
        name = self.name(value, field_name)
        other = pddl_names.get(name.lower())
        if other is not None:
            raise self.fail(
                field_name,
                name,
                f"clashes with {other}: names of regions of interest, vehicles and "
                "packages must all differ, ignoring case (they become PDDL objects)",
            )
        pddl_names[name.lower()] = f"{what} {name!r}"
        return name

    def region_name(self, value, field_name, roi_names: set[str]) -> str:
        """A reference to a region of interest; not checked against an empty set (already reported)."""
        if not isinstance(value, str):
            raise self.fail(field_name, value, "must be the name of a region of interest (a string)")
        if roi_names and value not in roi_names:
            known = ", ".join(sorted(roi_names)) or "none"
            raise self.fail(field_name, value, f"names no region of interest; known: {known}")
        return value

    def vehicles(self, value, roi_names: set[str], pddl_names: dict[str, str]) -> list[Vehicle]:
        try:
            items = self.sequence([] if value is None else value, "vehicles")
        except Invalid:
            return []
        if not items:
            self.fail("vehicles", items, "needs at least one vehicle")
        keys = (
            "name",
            "start",
            "finish",
            "speed",
            "energy_capacity",
            "initial_energy",
            "energy_per_length",
            "recharge_rate",
            "min_turning_radius",
            "capacity",
            "model",
            "quadrotor",
            "limits",
            "radius",
        )
        checks = {
            "name": lambda v, f: self.object_name(v, f, pddl_names, "vehicle"),
            "start": lambda v, f: self.region_name(v, f, roi_names),
            "finish": lambda v, f: self.region_name(v, f, roi_names),
            "speed": lambda v, f: self.number(v, f, positive=True),
            "energy_capacity": lambda v, f: self.number(v, f, positive=True),
            "initial_energy": lambda v, f: self.number(v, f, nonnegative=True),
            "energy_per_length": lambda v, f: self.number(v, f, nonnegative=True),
            "recharge_rate": lambda v, f: self.number(v, f, nonnegative=True),
            "min_turning_radius": lambda v, f: None if v is None else self.number(v, f, positive=True),
            "capacity": lambda v, f: self.integer(v, f, minimum=1, maximum=1000),
            "model": lambda v, f: self.vehicle_model(v, f),
            "quadrotor": lambda v, f: self.quadrotor_params(v, f),
            "limits": lambda v, f: self.vehicle_limits(v, f),
            "radius": lambda v, f: self.number(v, f, nonnegative=True),
        }
        vehicles = []
        for i, item in enumerate(items):
            where = f"vehicles[{i}]"
            try:
                data = self.mapping(item, where)
            except Invalid:
                continue
            self.unknown_keys(data, keys, where)
            missing = [k for k in keys[:8] if k not in data]
            if missing:
                shown = data.get("name", dict(data))
                self.fail(where, shown, f"missing required key(s): {', '.join(missing)}")
            fields = {}
            for key, check in checks.items():
                if key in data:
                    try:
                        fields[key] = check(data[key], f"{where}.{key}")
                    except Invalid:
                        pass
            if fields.keys() != {k for k in keys if k in data} or missing:
                continue
            if fields["initial_energy"] > fields["energy_capacity"]:
                self.fail(
                    f"{where}.initial_energy",
                    fields["initial_energy"],
                    f"must not exceed energy_capacity ({fields['energy_capacity']:g})",
                )
                continue
            if not self.limits_fit_model(fields, where):
                continue
            vehicles.append(Vehicle(**fields))
        return vehicles

    # ---- vehicle models (issue 11) ----

    def vehicle_model(self, value: Any, name: str) -> str:
        if value not in VEHICLE_MODELS:
            raise self.fail(name, value, f"must be one of {', '.join(VEHICLE_MODELS)}")
        return value

    def quadrotor_params(self, value: Any, name: str) -> QuadrotorParams:
        data = self.mapping(value, name)
        keys = ("mass_kg", "arm_length_m", "inertia_kg_m2", "force_constant", "moment_constant")
        self.unknown_keys(data, keys, name)
        params = {}
        for key in keys[:2] + keys[3:]:
            if key in data:
                params[key] = self.number(data[key], f"{name}.{key}", positive=True)
        if "inertia_kg_m2" in data:
            inertia = data["inertia_kg_m2"]
            if not isinstance(inertia, list) or len(inertia) != 3:
                raise self.fail(f"{name}.inertia_kg_m2", inertia, "must be the 3 principal moments [Ixx, Iyy, Izz]")
            params["inertia_kg_m2"] = tuple(self.number(v, f"{name}.inertia_kg_m2[{i}]", positive=True)
                                            for i, v in enumerate(inertia))
        return QuadrotorParams(**params)

    def vehicle_limits(self, value: Any, name: str) -> VehicleLimits:
        data = self.mapping(value, name)
        self.unknown_keys(data, VehicleLimits.names(), name)
        given = {}
        for key in VehicleLimits.names():
            if data.get(key) is not None:
                given[key] = self.number(data[key], f"{name}.{key}", positive=True)
        if given.get("max_tilt_deg", 0) >= 90:
            raise self.fail(f"{name}.max_tilt_deg", given["max_tilt_deg"], "must be below 90 degrees")
        return VehicleLimits(**given)

    def models_fit_dimension(self, vehicles: list[Vehicle], dimension: int | None) -> None:
        """A Dubins vehicle is planar: it needs a 2D scenario."""
        for i, vehicle in enumerate(vehicles):
            if vehicle.model == "dubins" and dimension == 3:
                self.fail(f"vehicles[{i}].model", vehicle.model, "is planar: a 3D scenario needs point or quadrotor")

    def limits_fit_model(self, fields: dict, where: str) -> bool:
        """Each limit set must mean something for the model; quadrotor parameters only on a quadrotor."""
        model = fields.get("model", "point")
        fits = True
        if "quadrotor" in fields and model != "quadrotor":
            self.fail(f"{where}.quadrotor", "(given)", f"is for model: quadrotor, but the model is {model}")
            fits = False
        limits = fields.get("limits", VehicleLimits())
        for key in limits.given():
            if key not in VehicleLimits.applicable(model):
                self.fail(f"{where}.limits.{key}", limits.given()[key],
                          f"does not apply to a {model} vehicle; its limits are: "
                          + ", ".join(VehicleLimits.applicable(model)))
                fits = False
        return fits
    def body_fits(self, rois: list[RegionOfInterest], vehicles: list[Vehicle], clearance: float) -> None:
        """Every region of interest must hold the largest body (vehicle radius + clearance)."""
        body = max((v.radius for v in vehicles), default=0.0) + clearance
        if body <= 0:
            return
        for roi in rois:
            normals, offsets = halfspaces(roi.vertices)
            inscribed = _inscribed_radius(normals, offsets)
            if inscribed < body:
                self.fail(f"regions_of_interest.{roi.name}", roi.vertices.tolist(),
                          f"is too small to hold the vehicle body: its inscribed radius {inscribed:.4g} is below the "
                          f"largest vehicle radius plus clearance ({body:.4g}); enlarge it or shrink the radius")

    def packages(self, value, roi_names: set[str], pddl_names: dict[str, str]) -> list[Package]:
        if value is None:
            return []
        try:
            items = self.sequence(value, "packages")
        except Invalid:
            return []
        packages = []
        for i, item in enumerate(items):
            where = f"packages[{i}]"
            try:
                data = self.mapping(item, where)
            except Invalid:
                continue
            self.unknown_keys(data, ("name", "from", "to"), where)
            missing = [k for k in ("name", "from", "to") if k not in data]
            if missing:
                shown = data.get("name", dict(data))
                self.fail(where, shown, f"missing required key(s): {', '.join(missing)}")
            name = self.get(data, "name", lambda v, w=where: self.object_name(v, f"{w}.name", pddl_names, "package"))
            origin = self.get(data, "from", lambda v, w=where: self.region_name(v, f"{w}.from", roi_names))
            destination = self.get(data, "to", lambda v, w=where: self.region_name(v, f"{w}.to", roi_names))
            if origin is not None and origin == destination:
                self.fail(f"{where}.to", destination, "must differ from 'from'")
                continue
            if name is not None and origin is not None and destination is not None:
                packages.append(Package(name, origin, destination))
        return packages

    def actions(self, value) -> ActionDurations:
        if value is None:
            return ActionDurations()
        try:
            data = self.mapping(value, "actions")
        except Invalid:
            return ActionDurations()
        self.unknown_keys(data, ("pickup_duration", "deliver_duration"), "actions")
        durations = {}
        for key in ("pickup_duration", "deliver_duration"):
            if key in data:
                durations[key.removesuffix("_duration")] = self.optional(
                    lambda key=key: self.number(data[key], f"actions.{key}", nonnegative=True)
                )
        return ActionDurations(**{k: v for k, v in durations.items() if v is not None})

    def separation(self, value) -> float | None:
        if value is None:
            return None
        return self.optional(lambda: self.number(value, "separation", nonnegative=True))

    def free_space(self, value, dimension, bounds, obstacles) -> FreeSpaceOptions:
        if value is None:
            return FreeSpaceOptions()
        try:
            data = self.mapping(value, "free_space")
        except Invalid:
            return FreeSpaceOptions()
        self.unknown_keys(data, ("seeds", "coverage_target", "max_regions", "random_seed"), "free_space")
        seeds = []
        raw_seeds = data.get("seeds") or []
        for i, seed in enumerate(self.optional(lambda: self.sequence(raw_seeds, "free_space.seeds")) or []):
            if dimension is None:
                break
            point = self.optional(lambda seed=seed, i=i: self.point(seed, f"free_space.seeds[{i}]", dimension))
            if point is None:
                continue
            if bounds is not None and (np.any(point < bounds[0]) or np.any(point > bounds[1])):
                self.fail(f"free_space.seeds[{i}]", point.tolist(), "must lie inside the map bounds")
                continue
            blocked = [o.name for o in obstacles if _contains(halfspaces(o.vertices), point)]
            if blocked:
                self.fail(
                    f"free_space.seeds[{i}]",
                    point.tolist(),
                    f"lies inside obstacle {blocked[0]}; a seed must be a free point",
                )
                continue
            seeds.append(tuple(float(v) for v in point))
        options = {}
        target = self.optional(
            lambda: self.number(data.get("coverage_target", 0.95), "free_space.coverage_target", positive=True)
        )
        if target is not None and target > 1:
            self.fail("free_space.coverage_target", target, "is a fraction: must be in (0, 1]")
        elif target is not None:
            options["coverage_target"] = target
        if data.get("max_regions") is not None:
            options["max_regions"] = self.optional(
                lambda: self.integer(data["max_regions"], "free_space.max_regions", minimum=1, maximum=1000)
            )
        options["random_seed"] = self.optional(
            lambda: self.integer(data.get("random_seed", 0), "free_space.random_seed", minimum=0, maximum=2**32 - 1)
        )
        return FreeSpaceOptions(seeds=tuple(seeds), **{k: v for k, v in options.items() if v is not None})


def _inscribed_radius(normals: np.ndarray, offsets: np.ndarray) -> float:
    """The radius of the largest ball inside {x : normals x <= offsets} (the Chebyshev LP, scipy's HiGHS)."""
    from scipy.optimize import linprog

    norms = np.linalg.norm(normals, axis=1)
    dimension = normals.shape[1]
    cost = np.zeros(dimension + 1)
    cost[-1] = -1.0
    result = linprog(cost, A_ub=np.column_stack([normals, norms]), b_ub=offsets,
                     bounds=[(None, None)] * dimension + [(0, None)], method="highs")
    return float(result.x[-1]) if result.status == 0 else 0.0


def _contains(hull: tuple[np.ndarray, np.ndarray], points: np.ndarray) -> bool:
    """Whether every point lies in the closed convex set ``{x : A x <= b}`` (within a relative 1e-9)."""
    a, b = hull
    tolerance = 1e-9 * max(1.0, float(np.abs(b).max(initial=0.0)))
    return bool(np.all(np.atleast_2d(points) @ a.T <= b + tolerance))
