"""Scenario validation: a raw mapping (as read from YAML) in, a :class:`~drake_mapp.scenario.schema.Scenario` out.

Takes the plain data of one scenario and the problems already found while parsing it, and gives a frozen
``Scenario`` or raises one :class:`~drake_mapp.exceptions.ScenarioError` listing every fault (file, field,
value, what would be valid). :class:`ScenarioValidator` checks the map, the regions of interest, the packages,
the actions and the free-space options; the fleet's checks (vehicle fields, models, limits, bodies) are its
base :class:`~drake_mapp.scenario.vehicle_checks.VehicleChecks`, and the field-level checks are
:class:`~drake_mapp.scenario.field_checks.Checker`'s.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from drake_mapp.convex import HullStack
from drake_mapp.exceptions import ScenarioError
from drake_mapp.scenario.field_checks import (
    MAX_ITEMS,
    ROI_KINDS,
    Invalid,
    child_field,
    contains,
    free_point,
    halfspaces,
)
from drake_mapp.scenario.footprints import footprint_obstacles, obstacle_footprint, written_as_polygon
from drake_mapp.scenario.map_block import LoadedMap, load_map, place_square, places_clear
from drake_mapp.scenario.schema import (
    DEFAULT_ALTITUDE,
    ActionDurations,
    Footprint,
    FreeSpaceOptions,
    Obstacle,
    Package,
    RegionOfInterest,
    Scenario,
)
from drake_mapp.scenario.vehicle_checks import VehicleChecks

__all__ = ["ScenarioValidator"]

TOP_LEVEL_KEYS = ("name", "description", "dimension", "bounds", "obstacles", "regions_of_interest", "vehicles",
                  "packages", "actions", "free_space", "altitude", "separation", "clearance", "map")


@dataclass(frozen=True)
class _Space:
    """What bounds the free space, as far as it could be read (None where a field was wrong)."""

    dimension: int | None
    altitude: float | None
    clearance: float | None
    loaded: LoadedMap | None
    bounds: tuple[np.ndarray, np.ndarray] | None
    obstacles: list[Obstacle]
    footprints: list[Footprint]


class ScenarioValidator(VehicleChecks):
    """Builds a Scenario while collecting every problem instead of stopping at the first."""

    frame = None
    """The map's local frame while a scenario with a ``map`` block is being read."""
    map_given = False

    def scenario(self, data: Any, default_name: str) -> Scenario:
        self.top_level(data)
        name = self.optional(lambda: self.scenario_name(data["name"])) if "name" in data else None
        description = (
            self.optional(lambda: self.text(data["description"], "description")) if "description" in data else ""
        )
        space = self.space(data)
        dimension, bounds, obstacles = space.dimension, space.bounds, space.obstacles
        altitude = DEFAULT_ALTITUDE if space.altitude is None else space.altitude
        clearance = space.clearance or 0.0
        # the places are checked against the convex obstacles here, against the footprints (2D) by
        # places_clear below; a 3D map's prisms are convex obstacles
        convex = [o for o in obstacles if o.footprint is None or dimension == 3]
        rois, roi_names = [], set()
        if "regions_of_interest" in data:
            rois, roi_names = self.regions_of_interest(data["regions_of_interest"], dimension, bounds, convex,
                                                       altitude)
        pddl_names = {n.lower(): f"region of interest {n!r}" for n in roi_names}
        vehicles = self.vehicles(data["vehicles"], roi_names, pddl_names) if "vehicles" in data else []
        self.models_fit_dimension(vehicles, dimension)
        packages = self.packages(data.get("packages"), roi_names, pddl_names)
        actions = self.actions(data.get("actions"))
        free_space = self.free_space(data.get("free_space"), dimension, bounds, obstacles)
        separation = self.separation(data.get("separation"))
        self.body_fits(rois, vehicles, clearance)
        if dimension == 2:
            places_clear(self, rois, space.footprints, max((v.radius for v in vehicles), default=0.0) + clearance,
                         self.frame)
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
            altitude=altitude,
            separation=separation,
            clearance=float(clearance),
            footprints=tuple(space.footprints),
            frame=self.frame,
            map=space.loaded.source if space.loaded is not None else None,
        )

    def top_level(self, data: Any) -> None:
        """A mapping of known keys with the required ones; raises at once if it is no mapping at all."""
        if not isinstance(data, Mapping):
            self.fail("<top level>", data, "must be a mapping with keys dimension, bounds, obstacles, "
                      "regions_of_interest, vehicles, packages")
            raise ScenarioError(self.problems)
        self.unknown_keys(data, TOP_LEVEL_KEYS, "")
        for key in ("bounds", "regions_of_interest", "vehicles"):
            if key not in data and not (key == "bounds" and "map" in data):
                self.fail(key, None, "is required" + (" (or a 'map' block, whose clip gives them)"
                                                      if key == "bounds" else ""))

    def space(self, data: Mapping) -> _Space:
        """The dimension, the altitude and clearance, the map block, the bounds and every obstacle."""
        dimension = self.optional(lambda: self.integer(data.get("dimension", 2), "dimension", minimum=2, maximum=3))
        altitude = self.optional(lambda: self.number(data.get("altitude", DEFAULT_ALTITUDE), "altitude", positive=True))
        clearance = self.optional(lambda: self.number(data.get("clearance", 0.0), "clearance", nonnegative=True))
        loaded: LoadedMap | None = None
        if "map" in data:
            loaded = load_map(self, data["map"], self.base_dir, dimension,
                              DEFAULT_ALTITUDE if altitude is None else altitude, clearance or 0.0)
        self.frame = loaded.frame if loaded is not None else None
        self.map_given = "map" in data
        bounds = None
        if dimension is not None and "bounds" in data:
            bounds = self.optional(lambda: self.bounds(data["bounds"], dimension))
        elif loaded is not None:
            bounds = (loaded.bounds_min, loaded.bounds_max)
        obstacles, footprints = self.obstacles(data.get("obstacles"), dimension, bounds)
        if loaded is not None:
            obstacles += list(loaded.obstacles)
            footprints += list(loaded.footprints)
        return _Space(dimension, altitude, clearance, loaded, bounds, obstacles, footprints)

    @property
    def base_dir(self) -> Path:
        """Where relative file names (a map's GeoJSON) start: the scenario file's folder, else the working one."""
        path = Path(self.source)
        return path.parent if path.is_file() else Path.cwd()

    def bounds(self, value: Any, dimension: int) -> tuple[np.ndarray, np.ndarray]:
        corners = self.box(value, "bounds", dimension)
        return corners.min(axis=0), corners.max(axis=0)

    def obstacles(self, value: Any, dimension: int | None, bounds) -> tuple[list[Obstacle], list[Footprint]]:
        """The convex obstacles (a non-convex 2D one, or one with holes, as its convex pieces) and the
        non-convex ones as given."""
        if value is None:
            return [], []
        items = self.optional(lambda: self.sequence(value, "obstacles"))
        obstacles, footprints, seen = [], [], set()
        for i, item in enumerate(items or []):
            where = f"obstacles[{i}]"
            try:
                data = self.mapping(item, where)
                self.unknown_keys(data, ("name", "vertices", "box", "holes"), where)
                name = self.name(data["name"], f"{where}.name") if "name" in data else f"obstacle{i + 1}"
                if name in seen:
                    self.fail(f"{where}.name", name, "duplicate obstacle name; names must be unique")
                seen.add(name)
                if dimension is None:
                    continue
                polygon = written_as_polygon(data, dimension)
                if "holes" in data and not polygon:
                    raise self.fail(f"{where}.holes", data["holes"], "holes are for 2D obstacles given by 'vertices'")
                vertices = self.shape(data, where, dimension, convex=not polygon)
                footprint = obstacle_footprint(self, name, vertices, data.get("holes"), where) if polygon else None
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
            if footprint is None:
                obstacles.append(Obstacle(name, vertices))
                continue
            footprints.append(footprint)
            obstacles.extend(footprint_obstacles(footprint))
        return obstacles, footprints

    def regions_of_interest(self, value, dimension, bounds, obstacles,
                            altitude: float = DEFAULT_ALTITUDE) -> tuple[list[RegionOfInterest], set[str]]:
        """The valid regions and the set of every well-formed declared name (for reference checks); checked
        here against the convex ``obstacles`` (footprints: :func:`places_clear`)."""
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
        stacked = HullStack(obstacle_halfspaces)  # once for every region: its candidates, its free points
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
                self.unknown_keys(entry, ("kind", "vertices", "box", "capacity", "lonlat", "size"), where)
                capacity = self.roi_capacity(entry.get("capacity"), f"{where}.capacity")
                kind = entry.get("kind", "customer")
                kind_ok = isinstance(kind, str) and kind in ROI_KINDS
                if not kind_ok:
                    self.fail(f"{where}.kind", kind, f"must be one of {', '.join(ROI_KINDS)}")
                if dimension is None:
                    continue
                if "lonlat" in entry:
                    if "vertices" in entry or "box" in entry:
                        raise self.fail(where, dict(entry), "give one of 'lonlat' (with 'size'), 'box' or 'vertices'")
                    vertices = place_square(self, entry, where, self.frame, dimension, altitude, bounds,
                                            map_given=self.map_given)
                else:
                    if "size" in entry:
                        raise self.fail(f"{where}.size", entry["size"], "'size' goes with 'lonlat'")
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
            inside = [obstacles[i].name for i in stacked.candidates(vertices[0])
                      if contains(obstacle_halfspaces[i], vertices)]
            if inside:
                self.fail(
                    where,
                    vertices.tolist(),
                    f"lies wholly inside obstacle {inside[0]}; it must have free space",
                )
                continue
            if free_point(vertices, stacked) is None:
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
            blocked = [o.name for o in obstacles if contains(halfspaces(o.vertices), point)]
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

