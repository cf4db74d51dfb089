"""The state of one region cover under construction, which the seeding phases are functions over.

Takes a :class:`~drake_mapp.scenario.Scenario` and
:class:`~drake_mapp.geometry.cover.options.RegionCoverOptions`; gives :class:`CoverState`: the coverage samples
(which are free, covered, rejected as seeds, and how far each is from the obstacles and regions so far), the
regions with their seeds, kinds and overlaps, the cap, and :class:`IrisCall`, Drake's ``Iris`` among the
obstacles that matter for a seed. The phases (:mod:`~drake_mapp.geometry.cover.shortcuts`,
:mod:`~drake_mapp.geometry.cover.coverage`) read it and add regions with :meth:`CoverState.add`.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
from pydrake.geometry.optimization import HPolyhedron, Iris, IrisOptions, VPolytope

from drake_mapp.exceptions import GeometryError
from drake_mapp.geometry.cover.options import RegionCoverOptions, iris_options_of
from drake_mapp.geometry.polytopes import (
    SortedPoints,
    bounds_polyhedron,
    grid,
    obstacle_polyhedra,
    points_in,
    points_in_any,
    pulled_in,
    signed_distance_bound,
)
from drake_mapp.scenario import Scenario

__all__ = ["CoverState", "IrisCall", "bounding_box"]

_LOG = logging.getLogger(__name__)
"""Progress of a long cover (a line every 25 regions); the CLI shows it on stderr."""


@dataclass(frozen=True, eq=False)
class IrisCall:
    """Drake's ``Iris`` at a seed, among the obstacles that can matter there (all on small maps)."""

    scenario: Scenario
    options: RegionCoverOptions
    obstacles: list[HPolyhedron]
    vertex_obstacles: list[VPolytope]
    """The obstacles as VPolytope: IRIS retries with them when Clarabel fails on one of its sub-problems."""
    obstacle_vertices: list[np.ndarray]
    obstacle_low: np.ndarray
    obstacle_high: np.ndarray
    """Shape (obstacles, d): each obstacle's bounding box."""
    domain: HPolyhedron
    iris_options: IrisOptions
    stacked: np.ndarray
    """Every obstacle vertex in one array (obstacle by obstacle), for the culling along a segment."""
    firsts: np.ndarray
    """Where each obstacle's vertices start in ``stacked``."""

    @classmethod
    def of(cls, scenario: Scenario, options: RegionCoverOptions) -> IrisCall:
        lows = [o.vertices.min(axis=0) for o in scenario.obstacles]
        highs = [o.vertices.max(axis=0) for o in scenario.obstacles]
        vertices = [np.asarray(obstacle.vertices, dtype=float) for obstacle in scenario.obstacles]
        return cls(scenario=scenario, options=options, obstacles=obstacle_polyhedra(scenario),
                   vertex_obstacles=[VPolytope(obstacle.vertices.T) for obstacle in scenario.obstacles],
                   obstacle_vertices=vertices,
                   obstacle_low=np.array(lows).reshape(-1, scenario.dimension),
                   obstacle_high=np.array(highs).reshape(-1, scenario.dimension),
                   domain=bounds_polyhedron(scenario), iris_options=iris_options_of(options),
                   stacked=np.vstack(vertices) if vertices else np.zeros((0, scenario.dimension)),
                   firsts=np.cumsum([0] + [len(v) for v in vertices[:-1]]).astype(int))

    def fresh_iris_options(self) -> IrisOptions:
        """The cover's ``IrisOptions``, a new object the caller may change."""
        return iris_options_of(self.options)

    def local(self, seed: np.ndarray, reach: float = 0.0,
              direction: np.ndarray | None = None) -> tuple[list[int] | None, HPolyhedron]:
        """The obstacles IRIS must see for a region grown at ``seed`` (None: all) and its domain.

        With a ``direction`` (2D: a region grown along the segment ``seed +- reach * direction``), the domain
        is a rectangle along the segment rather than a square about its midpoint, so a street-long region in a
        city sees the buildings along the street, not every building within its length in all directions."""
        count = len(self.obstacles)
        if count <= self.options.cull_above:
            return None, self.domain
        if direction is not None and self.scenario.dimension == 2 and reach > 0:
            return self.local_along(seed, reach, direction)
        gap = np.linalg.norm(np.maximum(np.maximum(self.obstacle_low - seed, seed - self.obstacle_high), 0.0), axis=1)
        k = min(self.options.cull_neighbours, count) - 1
        half = max(self.options.cull_reach * float(np.partition(gap, k)[k]), 1.5 * reach, 1e-3)
        low = np.maximum(seed - half, self.scenario.bounds_min)
        high = np.minimum(seed + half, self.scenario.bounds_max)
        near = np.flatnonzero(np.all((self.obstacle_low <= high) & (self.obstacle_high >= low), axis=1))
        return near.tolist(), HPolyhedron.MakeBox(low, high)

    def local_along(self, seed: np.ndarray, reach: float, direction: np.ndarray) -> tuple[list[int], HPolyhedron]:
        """:meth:`local` along a segment: the rectangle reaches ``cull_reach`` times the distance from the
        segment to its ``cull_neighbours``-th nearest obstacle to either side, and that much beyond its ends.
        The obstacles kept are all those whose extents along and across the segment meet the rectangle's (a
        superset of those meeting it), so the region, which lies in the rectangle, stays free."""
        along = np.asarray(direction, dtype=float) / float(np.linalg.norm(direction))
        across = np.array([-along[1], along[0]])
        offset = self.stacked - seed
        a, p = offset @ along, offset @ across
        a_low, a_high = np.minimum.reduceat(a, self.firsts), np.maximum.reduceat(a, self.firsts)
        p_low, p_high = np.minimum.reduceat(p, self.firsts), np.maximum.reduceat(p, self.firsts)
        gap = np.hypot(np.maximum(np.maximum(a_low - reach, -reach - a_high), 0.0),
                       np.maximum(np.maximum(p_low, -p_high), 0.0))
        k = min(self.options.cull_neighbours, len(gap)) - 1
        width = max(self.options.cull_reach * float(np.partition(gap, k)[k]), 1e-3)
        length = reach + width
        near = np.flatnonzero((a_high >= -length) & (a_low <= length) & (p_high >= -width) & (p_low <= width))
        rows = np.vstack([along, -along, across, -across, self.domain.A()])
        offsets = np.concatenate([[along @ seed + length, -along @ seed + length, across @ seed + width,
                                   -across @ seed + width], self.domain.b()])
        return near.tolist(), HPolyhedron(rows, offsets)

    def iris(self, seed: np.ndarray, iris_options: IrisOptions, reach: float = 0.0,
             direction: np.ndarray | None = None) -> HPolyhedron:
        """IRIS at ``seed`` among the obstacles that matter (HPolyhedron first, VPolytope when Clarabel
        fails on one of its sub-problems, seen on random maps), its faces pulled in by the safety margin (and
        past the obstacles it saw, :func:`~drake_mapp.geometry.polytopes.pulled_in`); RuntimeError if both fail."""
        near, domain = self.local(seed, reach, direction)
        error = None
        for obstacles in (self.obstacles, self.vertex_obstacles):
            chosen = obstacles if near is None else [obstacles[i] for i in near]
            try:
                region = Iris(chosen, seed, domain, iris_options).ReduceInequalities()
                break
            except RuntimeError as failure:
                error = failure
        else:
            raise RuntimeError(str(error))
        seen = self.obstacle_vertices if near is None else [self.obstacle_vertices[i] for i in near]
        return pulled_in(region, seed, self.options.safety_margin, seen)

    def grow(self, seed: np.ndarray, what: str) -> HPolyhedron:
        """The region grown at ``seed`` (:meth:`iris`); GeometryError naming ``what`` the seed is if IRIS fails."""
        try:
            return self.iris(seed, self.iris_options)
        except RuntimeError as error:
            raise GeometryError(f"IRIS failed to grow a region from {what} at {seed.tolist()}: {error}") from None


@dataclass(eq=False)
class CoverState:
    """Samples, regions and cap of one cover under construction (build with :meth:`start`)."""

    scenario: Scenario
    options: RegionCoverOptions
    guides: Mapping[tuple[str, str], np.ndarray] | None
    """Per pair of regions of interest, a free polyline between their free points (None: the shortcut phase
    computes its own visibility graph)."""
    call: IrisCall
    known_points: Mapping[str, np.ndarray]
    """Free points of regions of interest found already (the exact free space finds them the same way)."""
    free: np.ndarray
    """The obstacle-free coverage samples: one uniform point per grid cell (stratified) over the bounds."""
    free_area: float
    covered: np.ndarray
    """Per free sample: inside a region."""
    clearance: np.ndarray
    """Per free sample: a lower bound on the distance to the nearest obstacle or region so far."""
    rejected: np.ndarray
    """Per free sample: IRIS failed there (not tried as a seed again)."""
    min_gain: float
    """The coverage phase stops once a region adds less than this fraction of the free area."""
    began: float = field(default_factory=time.perf_counter)
    cap_reached: bool = False
    regions: list[HPolyhedron] = field(default_factory=list)
    seeds: list[np.ndarray] = field(default_factory=list)
    kinds: list[str] = field(default_factory=list)
    neighbours: list[set[int]] = field(default_factory=list)
    """Per region, the regions it overlaps."""
    box_low: np.ndarray | None = None
    box_high: np.ndarray | None = None
    """Shape (regions, d): each region's axis-aligned bounding box (from its vertices)."""
    roi_points: dict[str, np.ndarray] = field(default_factory=dict)
    roi_anchor: dict[str, int] = field(default_factory=dict)
    """Per region of interest, the index of its region."""
    samples: SortedPoints = field(init=False, repr=False)
    """The free samples sorted, to find those near a region's box."""

    def __post_init__(self):
        self.samples = SortedPoints(self.free)

    @classmethod
    def start(cls, scenario: Scenario, options: RegionCoverOptions,
              guides: Mapping[tuple[str, str], np.ndarray] | None = None,
              points: Mapping[str, np.ndarray] | None = None) -> CoverState:
        """A cover without regions: the coverage samples drawn, the obstacles ready for IRIS (``points``: free
        points of regions of interest already found by :func:`~drake_mapp.geometry.polytopes.free_point_in_roi`
        with ``options.roi_samples``)."""
        call = IrisCall.of(scenario, options)
        rng = np.random.default_rng(options.random_seed)
        centres, cell = grid(scenario.bounds_min, scenario.bounds_max, options.coverage_samples)
        samples = centres + (rng.random(centres.shape) - 0.5) * cell
        in_obstacle = points_in_any(call.obstacles, call.obstacle_low, call.obstacle_high, samples, tolerance=0.0)
        free = samples[~in_obstacle]
        min_gain = (options.min_coverage_gain if options.min_coverage_gain is not None
                    else 0.0 if options.max_regions is not None else 0.005)
        return cls(scenario=scenario, options=options, guides=guides, call=call, known_points=dict(points or {}),
                   free=free,
                   free_area=float(np.prod(scenario.bounds_max - scenario.bounds_min)) * len(free) / len(samples),
                   covered=np.zeros(len(free), dtype=bool),
                   clearance=(signed_distance_bound(call.obstacles, free) if call.obstacles
                              else np.full(len(free), np.inf)),
                   rejected=np.zeros(len(free), dtype=bool), min_gain=min_gain)

    @property
    def obstacles(self) -> list[HPolyhedron]:
        return self.call.obstacles

    @property
    def coverage(self) -> float:
        """The fraction of the free samples inside a region."""
        return float(self.covered.mean()) if len(self.free) else 1.0

    def room(self) -> bool:
        """Whether the cap allows another region (and if not, remember that it bit)."""
        cap = self.options.max_regions
        if cap is not None and len(self.regions) >= cap:
            self.cap_reached = True
            return False
        return True

    def add(self, region: HPolyhedron, seed: np.ndarray, kind: str,
            box: tuple[np.ndarray, np.ndarray] | None = None) -> None:
        """Add ``region`` (grown at ``seed``, a seed of ``kind``): its overlaps, the samples it covers, and the
        samples' clearance from it. ``box``: its :func:`bounding_box`, if found already (by a helper)."""
        index = len(self.regions)
        low, high = bounding_box(region) if box is None else box
        if self.box_low is None:
            self.box_low, self.box_high = np.zeros((0, len(low))), np.zeros((0, len(low)))
        # bounding boxes apart: no overlap (cheaper than Drake's LP); only the other regions are solved
        maybe = np.flatnonzero(np.all((self.box_low <= high + 1e-9) & (self.box_high >= low - 1e-9), axis=1))
        touching = {int(i) for i in maybe if region.IntersectsWith(self.regions[i])}
        self.box_low, self.box_high = np.vstack([self.box_low, low]), np.vstack([self.box_high, high])
        for i in touching:
            self.neighbours[i].add(index)
        self.neighbours.append(touching)
        self.regions.append(region)
        self.seeds.append(np.asarray(seed, dtype=float))
        self.kinds.append(kind)
        if len(self.regions) % 25 == 0:
            _LOG.info("IRIS cover: %d regions (%s)", len(self.regions), kind)
        # only the samples in the region's bounding box (a little grown: points_in has a tolerance) can be in it
        in_box = self.samples.in_box(low, high, 1e-6)
        self.covered[in_box] |= points_in(region, self.free[in_box])
        if len(self.obstacles) <= self.options.cull_above:
            self.clearance = np.minimum(self.clearance, signed_distance_bound([region], self.free))
        elif len(self.free):  # large maps: only the samples the region can come closer to (the box distance is a
            # bound too), none farther from the box than the largest clearance
            slab = self.samples.near_box(low, high, float(self.clearance.max()))
            box = np.linalg.norm(np.maximum(np.maximum(low - self.free[slab], self.free[slab] - high), 0.0), axis=1)
            closer = box < self.clearance[slab]
            near = slab[closer]
            bound = np.maximum(signed_distance_bound([region], self.free[near]), box[closer])
            self.clearance[near] = np.minimum(self.clearance[near], bound)


def bounding_box(region: HPolyhedron) -> tuple[np.ndarray, np.ndarray]:
    """The axis-aligned bounding box of a bounded region (from its vertices)."""
    vertices = VPolytope(region).vertices()
    return vertices.min(axis=1), vertices.max(axis=1)
