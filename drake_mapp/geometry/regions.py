"""Free space: a cover of the obstacle-free map by convex IRIS regions (Drake's ``Iris``).

Takes a :class:`~drake_mapp.scenario.Scenario` and gives back a frozen :class:`RegionCover`: obstacle-free
convex regions (``HPolyhedron``), the seed each was grown from, a free point inside every region of
interest, and the measured fraction of the free area the regions cover.

Seeding follows the paper, with its gaps closed:

1. one region per region of interest, grown from a *free* point inside it (the point of the region of
   interest farthest from its boundary and from every obstacle; region ``a`` of the paper overlaps an
   obstacle, so its centre is not good enough in general);
2. one region per extra seed of the scenario (``free_space.seeds``);
3. shortcuts (2D, ``shortcuts=True``): the shortest free paths between every two regions of interest (an
   exact visibility graph among the obstacles, corners rounded ``shortcut_clearance`` out, see
   :mod:`drake_mapp.geometry.visibility`) are checked at points ``shortcut_spacing`` apart; while two
   consecutive points share no region (and ``max_regions`` allows), a region is grown along the longest
   such run from a thin starting ellipse on it, so the linear paths can follow the true shortest paths;
4. then, until the measured coverage reaches ``coverage_target`` or ``max_regions`` regions exist, a region
   grown from the uncovered free sample farthest from the obstacles and the regions so far;
5. then, while two regions of interest lie in parts of the cover that do not overlap (and ``max_regions``
   allows), a region grown from the uncovered free sample nearest to both parts (a narrow passage).

Coverage is measured on a jittered grid (one uniform random point per cell, seeded by ``random_seed``)
over the map bounds: the fraction of the obstacle-free samples that lie in at least one region. Everything
is deterministic for a given ``random_seed``. The code never assumes two dimensions.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from pydrake.geometry.optimization import HPolyhedron, Hyperellipsoid, Iris, IrisOptions, VPolytope

from drake_mapp.exceptions import GeometryError
from drake_mapp.geometry.visibility import visibility_paths
from drake_mapp.scenario import RegionOfInterest, Scenario

_INSIDE_TOLERANCE = 1e-9
_FILE_FORMAT = "drake_mapp.region_cover.v1"
_ELLIPSE_ASPECT = 100.0
_REPAIR_DEPTH = 1e-3
_SHORTCUT_POINTS = 50_000  # at most about this many check points along the shortest paths (large maps)


@dataclass(frozen=True, kw_only=True)
class RegionCoverOptions:
    """How the free space is covered. Build from a scenario with :meth:`from_scenario`."""

    coverage_target: float = 0.95
    """Stop adding regions once this fraction of the free area (measured) is covered."""
    max_regions: int = 40
    """Never grow more regions than this, even if the target is not reached."""
    random_seed: int = 0
    """Seeds the coverage samples and Drake's IRIS; the cover is a function of it."""
    extra_seeds: tuple[tuple[float, ...], ...] = ()
    """Seeds grown after the regions of interest and before the automatic ones."""
    coverage_samples: int = 40_000
    """About this many samples over the bounds measure coverage and place automatic seeds."""
    roi_samples: int = 2_500
    """About this many grid points per region of interest to find its free point."""
    iteration_limit: int = 100
    """IrisOptions.iteration_limit."""
    termination_threshold: float = 0.02
    """IrisOptions.termination_threshold (absolute growth of the ellipsoid volume)."""
    relative_termination_threshold: float = 1e-3
    """IrisOptions.relative_termination_threshold."""
    seed_candidates: int = 1
    """Automatic seeding grows IRIS from this many candidates (the uncovered samples farthest from obstacles
    and regions, ``seed_separation`` apart) and keeps the region adding most coverage. 1 is fastest; without
    shortcuts, 5 needs 22 instead of 26 regions on the paper map for about twice the cover time."""
    seed_separation: float = 2.0
    """Minimum distance between the candidates of one automatic seeding step (map units)."""
    shortcuts: bool = True
    """Before the coverage phase, seed along the shortest free paths between the regions of interest
    (2D only; see :meth:`_CoverBuilder.seed_for_shortcuts`) so the linear paths can follow them."""
    shortcut_clearance: float = 0.2
    """The shortest paths round obstacle corners this far out (map units)."""
    shortcut_iteration_limit: int = 10
    """IrisOptions.iteration_limit for the regions grown along shortest paths (from a thin ellipse IRIS
    needs many iterations to converge; 10 keeps most of the growth at a fraction of the time)."""
    shortcut_spacing: float = 0.1
    """The shortest paths are checked at points this far apart (map units; farther on large maps, at most
    about 50 000 points)."""
    safety_margin: float = 1e-5
    """Every face of a region is pulled in by this distance (never past its seed): IRIS places its
    hyperplanes through obstacle points only to solver tolerance (about 1e-6), this leaves none inside."""

    @classmethod
    def from_scenario(cls, scenario: Scenario, **overrides) -> RegionCoverOptions:
        """The options of ``scenario.free_space``, with any field overridden by keyword."""
        free_space = scenario.free_space
        options = cls(
            coverage_target=free_space.coverage_target,
            max_regions=free_space.max_regions,
            random_seed=free_space.random_seed,
            extra_seeds=tuple(tuple(float(v) for v in seed) for seed in free_space.seeds),
        )
        return replace(options, **overrides)


@dataclass(frozen=True)
class RegionCover:
    """Obstacle-free convex regions covering (most of) the free space of a scenario."""

    regions: tuple[HPolyhedron, ...]
    seeds: np.ndarray
    """Shape (len(regions), d): the point each region was grown from (each region contains its seed)."""
    roi_points: dict[str, np.ndarray]
    """A free point inside each region of interest (the seed of its region)."""
    coverage: float
    """Measured fraction of the free area inside at least one region."""
    free_area: float
    """Measured obstacle-free area (volume in 3D) inside the bounds."""
    build_time_s: float
    status: str = "covered"
    """'covered' (coverage_target reached), 'max_regions' (stopped at the maximum count) or
    'disconnected' (some regions of interest could not be joined)."""
    seed_kinds: tuple[str, ...] = ()
    """Per region: 'roi:<name>', 'extra', 'shortcut' (along a shortest path), 'auto' (for coverage) or
    'connect' (to join parts)."""

    @property
    def dimension(self) -> int:
        return int(self.seeds.shape[1])

    def __len__(self) -> int:
        return len(self.regions)


def obstacle_polyhedra(scenario: Scenario) -> list[HPolyhedron]:
    """The scenario's obstacles as ``HPolyhedron`` (the convex hulls of their vertices)."""
    return [HPolyhedron(VPolytope(obstacle.vertices.T)) for obstacle in scenario.obstacles]


def roi_polyhedron(roi: RegionOfInterest) -> HPolyhedron:
    """A region of interest as an ``HPolyhedron`` (the convex hull of its vertices)."""
    return HPolyhedron(VPolytope(roi.vertices.T))


def bounds_polyhedron(scenario: Scenario) -> HPolyhedron:
    """The map bounds as a box ``HPolyhedron`` (the IRIS domain)."""
    return HPolyhedron.MakeBox(scenario.bounds_min, scenario.bounds_max)


def points_in(polyhedron: HPolyhedron, points: np.ndarray,
              tolerance: float = _INSIDE_TOLERANCE) -> np.ndarray:
    """Boolean mask: which rows of ``points`` (shape (N, d)) satisfy ``A x <= b + tolerance``."""
    return np.all(points @ polyhedron.A().T <= polyhedron.b() + tolerance, axis=1)


def _signed_distance_bound(polyhedra: list[HPolyhedron], points: np.ndarray) -> np.ndarray:
    """For each point, a lower bound on the distance to the nearest polyhedron (0 or less inside one).

    The distance to a polyhedron is bounded below by the largest distance to one of its half-spaces
    (exact when the nearest point lies on a facet's interior).
    """
    nearest = np.full(len(points), np.inf)
    for polyhedron in polyhedra:
        A, b = polyhedron.A(), polyhedron.b()
        norms = np.linalg.norm(A, axis=1)
        distance = np.max((points @ A.T - b) / norms, axis=1)
        nearest = np.minimum(nearest, distance)
    return nearest


def _grid(lower: np.ndarray, upper: np.ndarray, count: int) -> tuple[np.ndarray, np.ndarray]:
    """Cell centres of a grid of about ``count`` cells over the box, and the cell size per axis."""
    extent = upper - lower
    step = float(np.prod(extent) / count) ** (1.0 / len(extent))
    cells = np.maximum(1, np.round(extent / step).astype(int))
    size = extent / cells
    axes = [lower[i] + size[i] * (np.arange(cells[i]) + 0.5) for i in range(len(extent))]
    return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(extent)), size


def free_point_in_roi(roi: RegionOfInterest, obstacles: list[HPolyhedron], *,
                      samples: int = 2_500) -> np.ndarray:
    """The point of ``roi`` farthest from its boundary and from every obstacle (on a grid).

    Among near-ties the point nearest the centre of ``roi`` wins, so an unobstructed box gives its centre.

    Raises:
        GeometryError: no grid point of ``roi`` is free of obstacles.
    """
    polyhedron = roi_polyhedron(roi)
    candidates, _ = _grid(roi.vertices.min(axis=0), roi.vertices.max(axis=0), samples)
    candidates = np.vstack([roi.center, candidates])
    candidates = candidates[points_in(polyhedron, candidates)]
    A, b = polyhedron.A(), polyhedron.b()
    depth = np.min((b - candidates @ A.T) / np.linalg.norm(A, axis=1), axis=1)
    clearance = (_signed_distance_bound(obstacles, candidates) if obstacles
                 else np.full(len(candidates), np.inf))
    score = np.minimum(depth, clearance)
    if len(candidates) == 0 or score.max() <= 1e-6:
        raise GeometryError(
            f"region of interest {roi.name!r} has no point free of obstacles: every point of it "
            f"(searched on a grid of {samples} points) lies inside or on an obstacle; "
            "move it or shrink the obstacles"
        )
    near_best = score >= 0.999 * score.max()
    distance_to_centre = np.linalg.norm(candidates - roi.center, axis=1)
    return candidates[np.flatnonzero(near_best)[np.argmin(distance_to_centre[near_best])]].copy()


def _iris_options(options: RegionCoverOptions) -> IrisOptions:
    iris_options = IrisOptions()
    iris_options.require_sample_point_is_contained = True
    iris_options.iteration_limit = options.iteration_limit
    iris_options.termination_threshold = options.termination_threshold
    iris_options.relative_termination_threshold = options.relative_termination_threshold
    iris_options.random_seed = options.random_seed
    return iris_options


def _pulled_in(region: HPolyhedron, seed: np.ndarray, margin: float,
               obstacle_vertices: list[np.ndarray] = ()) -> HPolyhedron:
    """Every face pulled in by ``margin`` (never past ``seed``), and the face that best separates an
    obstacle (rows of vertices) from the region moved past it when it cuts in by less than
    ``_REPAIR_DEPTH`` (IRIS places a hyperplane through an obstacle point only to solver tolerance, which
    a thin starting ellipse magnifies)."""
    A, b = region.A(), region.b()
    norms = np.linalg.norm(A, axis=1)
    b = b - margin * norms
    for vertices in obstacle_vertices:
        slack = (vertices @ A.T).min(axis=0) - b  # per face: >= 0 when the obstacle is beyond it
        best = int(np.argmax(slack / norms))
        if -_REPAIR_DEPTH * norms[best] < slack[best] < 0:
            b[best] += slack[best] - margin * norms[best]
    return HPolyhedron(A, np.maximum(b, A @ seed))


def _separated(points: np.ndarray, ranked: np.ndarray, options: RegionCoverOptions) -> list[int]:
    """The first ``seed_candidates`` of ``ranked`` (indices into points), ``seed_separation`` apart."""
    chosen: list[int] = []
    for index in ranked:
        if all(np.linalg.norm(points[index] - points[other]) >= options.seed_separation for other in chosen):
            chosen.append(int(index))
            if len(chosen) >= options.seed_candidates:
                break
    return chosen


def _check_options(options: RegionCoverOptions, dimension: int) -> None:
    if not 0 < options.coverage_target <= 1:
        raise GeometryError(f"coverage_target = {options.coverage_target}: must be a fraction in (0, 1]")
    if options.seed_candidates < 1:
        raise GeometryError(f"seed_candidates = {options.seed_candidates}: must be at least 1")
    if options.max_regions < 1:
        raise GeometryError(f"max_regions = {options.max_regions}: must be at least 1")
    for seed in options.extra_seeds:
        if len(seed) != dimension:
            raise GeometryError(f"extra seed {list(seed)} must have {dimension} coordinates")


class _CoverBuilder:
    """The state of one cover under construction: samples, regions, and which regions overlap."""

    def __init__(self, scenario: Scenario, options: RegionCoverOptions):
        self.scenario, self.options = scenario, options
        self.obstacles = obstacle_polyhedra(scenario)
        # IRIS gets the obstacles as HPolyhedron (fastest) and retries with VPolytope when Clarabel fails
        # on one of its sub-problems (seen on random maps).
        self.vertex_obstacles = [VPolytope(obstacle.vertices.T) for obstacle in scenario.obstacles]
        self.obstacle_vertices = [np.asarray(obstacle.vertices, dtype=float) for obstacle in scenario.obstacles]
        self.domain = bounds_polyhedron(scenario)
        self.iris_options = _iris_options(options)
        # Coverage samples: one uniform point per grid cell (stratified), the obstacle-free ones kept.
        rng = np.random.default_rng(options.random_seed)
        centres, cell = _grid(scenario.bounds_min, scenario.bounds_max, options.coverage_samples)
        samples = centres + (rng.random(centres.shape) - 0.5) * cell
        in_obstacle = np.zeros(len(samples), dtype=bool)
        for obstacle in self.obstacles:
            in_obstacle |= points_in(obstacle, samples, tolerance=0.0)
        self.free = samples[~in_obstacle]
        self.free_area = float(np.prod(scenario.bounds_max - scenario.bounds_min)) * len(self.free) / len(samples)
        self.covered = np.zeros(len(self.free), dtype=bool)
        # per free sample: a lower bound on the distance to the nearest obstacle or region so far
        self.clearance = (_signed_distance_bound(self.obstacles, self.free) if self.obstacles
                          else np.full(len(self.free), np.inf))
        self.rejected = np.zeros(len(self.free), dtype=bool)
        self.regions: list[HPolyhedron] = []
        self.seeds: list[np.ndarray] = []
        self.kinds: list[str] = []
        self.neighbours: list[set[int]] = []
        self.roi_points: dict[str, np.ndarray] = {}
        self.roi_anchor: dict[str, int] = {}

    @property
    def coverage(self) -> float:
        return float(self.covered.mean()) if len(self.free) else 1.0

    def grow(self, seed: np.ndarray, what: str) -> HPolyhedron:
        error = None
        for obstacles in (self.obstacles, self.vertex_obstacles):
            try:
                region = Iris(obstacles, seed, self.domain, self.iris_options).ReduceInequalities()
                return _pulled_in(region, seed, self.options.safety_margin, self.obstacle_vertices)
            except RuntimeError as failure:
                error = failure
        raise GeometryError(f"IRIS failed to grow a region from {what} at {seed.tolist()}: {error}")

    def add(self, region: HPolyhedron, seed: np.ndarray, kind: str) -> None:
        index = len(self.regions)
        touching = {i for i, other in enumerate(self.regions) if region.IntersectsWith(other)}
        for i in touching:
            self.neighbours[i].add(index)
        self.neighbours.append(touching)
        self.regions.append(region)
        self.seeds.append(np.asarray(seed, dtype=float))
        self.kinds.append(kind)
        self.covered |= points_in(region, self.free)
        self.clearance = np.minimum(self.clearance, _signed_distance_bound([region], self.free))

    def seed_rois(self) -> None:
        for roi in self.scenario.regions_of_interest:
            point = free_point_in_roi(roi, self.obstacles, samples=self.options.roi_samples)
            self.roi_points[roi.name] = point
            self.roi_anchor[roi.name] = len(self.regions)
            self.add(self.grow(point, f"region of interest {roi.name!r}"), point, f"roi:{roi.name}")

    def seed_extra(self) -> None:
        scenario = self.scenario
        for seed in self.options.extra_seeds:
            seed = np.asarray(seed, dtype=float)
            if np.any(seed < scenario.bounds_min) or np.any(seed > scenario.bounds_max):
                raise GeometryError(f"extra seed {seed.tolist()} lies outside the map bounds")
            hit = [scenario.obstacles[i].name for i, o in enumerate(self.obstacles) if o.PointInSet(seed, 0.0)]
            if hit:
                raise GeometryError(f"extra seed {seed.tolist()} lies inside obstacle {hit[0]!r}; "
                                    "seeds must be free")
            self.add(self.grow(seed, "an extra seed"), seed, "extra")

    def best_of(self, ranked: np.ndarray, kind: str) -> bool:
        """Grow from the best of the ranked open samples; False if every candidate failed."""
        best_gain, best_region, best_index = -1, None, -1
        for index in _separated(self.free, ranked, self.options):
            try:
                region = self.grow(self.free[index], f"an automatic seed ({kind})")
            except GeometryError:
                self.rejected[index] = True  # e.g. a sample on an obstacle's boundary; try the next one
                continue
            gain = (int(np.count_nonzero(points_in(region, self.free) & ~self.covered))
                    if self.options.seed_candidates > 1 else 0)
            if gain > best_gain:
                best_gain, best_region, best_index = gain, region, index
        if best_region is None:
            return False
        self.add(best_region, self.free[best_index], kind)
        return True

    def seed_for_coverage(self) -> None:
        """Seed at the open sample farthest from obstacles and regions until the target coverage."""
        while len(self.regions) < self.options.max_regions and self.coverage < self.options.coverage_target:
            open_ = np.flatnonzero(~self.covered & ~self.rejected)
            if len(open_) == 0:
                return
            self.best_of(open_[np.argsort(-self.clearance[open_], kind="stable")], "auto")

    def shortcut_samples(self) -> tuple[np.ndarray, np.ndarray]:
        """Points along the pieces of the shortest free paths between every two regions of interest, and
        per point whether the next point belongs to the same piece."""
        scenario, options = self.scenario, self.options
        names = list(self.roi_points)
        visibility = visibility_paths([o.vertices for o in scenario.obstacles],
                                      np.array([self.roi_points[n] for n in names]),
                                      scenario.bounds_min, scenario.bounds_max,
                                      clearance=options.shortcut_clearance)
        pieces: set[tuple[int, int]] = set()
        for i, j in itertools.combinations(range(len(names)), 2):
            route = visibility.route(i, j)
            pieces.update((min(u, v), max(u, v)) for u, v in itertools.pairwise(route))
        total = sum(float(np.linalg.norm(visibility.nodes[v] - visibility.nodes[u])) for u, v in pieces)
        spacing = max(options.shortcut_spacing, total / _SHORTCUT_POINTS)
        points, joined = [], []
        for u, v in sorted(pieces):
            start, end = visibility.nodes[u], visibility.nodes[v]
            steps = max(1, int(np.ceil(np.linalg.norm(end - start) / spacing)))
            t = np.linspace(0.0, 1.0, steps + 1)[:, None]
            points.append((1 - t) * start + t * end)
            joined.append(np.arange(steps + 1) < steps)
        if not points:
            return np.zeros((0, scenario.dimension)), np.zeros(0, dtype=bool)
        return np.vstack(points), np.concatenate(joined)

    def grow_along(self, start: np.ndarray, end: np.ndarray, room: float) -> HPolyhedron:
        """An IRIS region grown from the midpoint of the free segment start -> end, starting from a thin
        ellipse along it (``room``: its half width); if the region does not hold the whole segment, the
        region of IRIS's first iteration (which holds the ellipse)."""
        centre, axis = 0.5 * (start + end), end - start
        half = max(0.5 * float(np.linalg.norm(axis)), room)
        room = max(room, half / _ELLIPSE_ASPECT)  # thinner ellipses make IRIS's hyperplanes inexact
        basis = np.linalg.svd(axis.reshape(1, -1) if half > room else np.eye(len(axis)))[2]
        scale = np.full(len(axis), 1.0 / room)
        scale[0] = 1.0 / half
        ellipse = Hyperellipsoid(basis * scale[:, None], centre)
        region = None
        for limit in (self.options.shortcut_iteration_limit, 1):
            iris_options = _iris_options(self.options)
            iris_options.starting_ellipse = ellipse
            iris_options.iteration_limit = limit
            error = None
            for obstacles in (self.obstacles, self.vertex_obstacles):
                try:
                    region = Iris(obstacles, centre, self.domain, iris_options).ReduceInequalities()
                    break
                except RuntimeError as failure:
                    error = failure
            else:
                raise GeometryError(f"IRIS failed to grow a region along {start.tolist()} -> {end.tolist()}: "
                                    f"{error}")
            region = _pulled_in(region, centre, self.options.safety_margin, self.obstacle_vertices)
            if points_in(region, np.vstack([start, end])).all():
                break
        return region

    def seed_for_shortcuts(self) -> None:
        """Seed IRIS along the shortest free paths between the regions of interest until each path runs
        through a chain of regions (every two consecutive check points share a region), or ``max_regions``.

        Each new region is grown along the longest run of consecutive breaks in the chain (from a thin
        ellipse on it, see :meth:`grow_along`), so it usually closes the whole run.
        """
        if not self.options.shortcuts or self.scenario.dimension != 2 or len(self.roi_points) < 2:
            return
        points, joined = self.shortcut_samples()
        if len(points) == 0:
            return
        inside = np.column_stack([points_in(region, points) for region in self.regions])
        clearance = _signed_distance_bound(self.obstacles, points) if self.obstacles else np.ones(len(points))
        tried: set[tuple[int, int]] = set()
        while len(self.regions) < self.options.max_regions:
            shared = np.zeros(len(points), dtype=bool)
            shared[:-1] = np.any(inside[:-1] & inside[1:], axis=1)
            broken = np.concatenate([[False], joined & ~shared, [False]]).astype(np.int8)
            steps = np.diff(broken)
            runs = [(int(a), int(b)) for a, b in zip(np.flatnonzero(steps == 1), np.flatnonzero(steps == -1),
                                                     strict=True) if (a, b) not in tried]
            if not runs:
                return
            first, last = max(runs, key=lambda run: (run[1] - run[0], -run[0]))  # pairs first..last-1
            tried.add((first, last))
            room = float(np.clip(0.5 * clearance[first:last + 1].min(), 1e-4, 0.05))
            try:
                region = self.grow_along(points[first], points[last], room)
            except GeometryError:
                continue
            self.add(region, 0.5 * (points[first] + points[last]), "shortcut")
            inside = np.column_stack([inside, points_in(region, points)])

    def components(self) -> np.ndarray:
        labels = np.full(len(self.regions), -1)
        for start in range(len(self.regions)):
            if labels[start] >= 0:
                continue
            labels[start], stack = start, [start]
            while stack:
                for j in self.neighbours[stack.pop()]:
                    if labels[j] < 0:
                        labels[j] = start
                        stack.append(j)
        return labels

    def connected(self) -> bool:
        labels = self.components()
        return len({labels[anchor] for anchor in self.roi_anchor.values()}) <= 1

    def seed_for_connection(self) -> None:
        """While two regions of interest are apart, seed at the open sample nearest to both their parts."""
        while len(self.regions) < self.options.max_regions and not self.connected():
            labels = self.components()
            anchors = list(self.roi_anchor.values())
            home = labels[anchors[0]]
            away = next(labels[a] for a in anchors if labels[a] != home)
            open_ = np.flatnonzero(~self.covered & ~self.rejected)
            if len(open_) == 0:
                return
            points = self.free[open_]
            gap = sum(np.maximum(0.0, _signed_distance_bound(
                [r for r, label in zip(self.regions, labels, strict=True) if label == part], points))
                for part in (home, away))
            clearance = _signed_distance_bound(self.obstacles, points) if self.obstacles else -gap
            # the narrowest gap first; among near-ties the sample with most room around it
            near = gap <= gap.min() + 1e-3 * max(1.0, float(gap.min()))
            ranked = open_[near][np.argsort(-clearance[near], kind="stable")]
            if not self.best_of(ranked, "connect"):
                continue

    def result(self, began: float) -> RegionCover:
        coverage = self.coverage
        status = ("disconnected" if not self.connected()
                  else "covered" if coverage >= self.options.coverage_target else "max_regions")
        return RegionCover(
            regions=tuple(self.regions),
            seeds=np.array(self.seeds).reshape(len(self.seeds), self.scenario.dimension),
            roi_points=self.roi_points,
            coverage=coverage,
            free_area=self.free_area,
            build_time_s=time.perf_counter() - began,
            status=status,
            seed_kinds=tuple(self.kinds),
        )


def build_region_cover(scenario: Scenario, *, options: RegionCoverOptions | None = None) -> RegionCover:
    """Cover the free space of ``scenario`` with IRIS regions (see the module docstring).

    ``max_regions`` bounds the automatic seeds only: every region of interest and extra seed gets its
    region. The status says how it ended: 'covered', 'max_regions' (stopped short of the target) or
    'disconnected' (some regions of interest could not be joined; the region graph will refuse it).

    Raises:
        GeometryError: a region of interest has no free point, an extra seed lies in an obstacle or
            outside the bounds, or IRIS fails on a region of interest or extra seed.
    """
    began = time.perf_counter()
    options = options or RegionCoverOptions.from_scenario(scenario)
    _check_options(options, scenario.dimension)
    builder = _CoverBuilder(scenario, options)
    builder.seed_rois()
    builder.seed_extra()
    builder.seed_for_shortcuts()
    builder.seed_for_coverage()
    builder.seed_for_connection()
    return builder.result(began)


def region_cover_key(scenario: Scenario, options: RegionCoverOptions | None = None) -> str:
    """A hash of everything a cover depends on: the map, the regions of interest, the options, Drake."""
    import pydrake

    options = options or RegionCoverOptions.from_scenario(scenario)
    content = {
        "format": _FILE_FORMAT,
        "drake": getattr(pydrake, "__version__", "unknown"),
        "bounds": [scenario.bounds_min.tolist(), scenario.bounds_max.tolist()],
        "obstacles": [obstacle.vertices.tolist() for obstacle in scenario.obstacles],
        "rois": [[roi.name, roi.vertices.tolist()] for roi in scenario.regions_of_interest],
        "options": repr(options),
    }
    return hashlib.sha256(json.dumps(content, sort_keys=True).encode()).hexdigest()


def cached_region_cover(scenario: Scenario, directory: str | Path, *,
                        options: RegionCoverOptions | None = None) -> RegionCover:
    """The cover of ``scenario`` from ``directory`` if one was saved there for the same key, else built
    (and saved there)."""
    options = options or RegionCoverOptions.from_scenario(scenario)
    key = region_cover_key(scenario, options)
    path = Path(directory) / f"{scenario.name}-{key[:16]}.npz"
    if path.is_file():
        return load_region_cover(path, expected_key=key)
    cover = build_region_cover(scenario, options=options)
    path.parent.mkdir(parents=True, exist_ok=True)
    save_region_cover(cover, path, key=key)
    return cover


def save_region_cover(cover: RegionCover, path: str | Path, *, key: str = "") -> Path:
    """Write ``cover`` as plain arrays (A, b per region) to a ``.npz`` file; no pickles. Returns the path.

    ``key`` (e.g. :func:`region_cover_key`) is stored so that a later load can check what it was built for.
    """
    path = Path(path)
    arrays: dict[str, np.ndarray] = {
        "format": np.array(_FILE_FORMAT),
        "key": np.array(key),
        "count": np.array(len(cover.regions)),
        "seeds": cover.seeds,
        "roi_names": np.array(list(cover.roi_points), dtype=str),
        "roi_points": np.array(list(cover.roi_points.values())).reshape(-1, cover.dimension),
        "coverage": np.array(cover.coverage),
        "free_area": np.array(cover.free_area),
        "build_time_s": np.array(cover.build_time_s),
        "status": np.array(cover.status),
        "seed_kinds": np.array(cover.seed_kinds, dtype=str),
    }
    for i, region in enumerate(cover.regions):
        arrays[f"A_{i}"] = region.A()
        arrays[f"b_{i}"] = region.b()
    with path.open("wb") as stream:
        np.savez_compressed(stream, **arrays)
    return path


def load_region_cover(path: str | Path, *, expected_key: str | None = None) -> RegionCover:
    """Read a cover written by :func:`save_region_cover`.

    Raises:
        GeometryError: the file is missing, is not a region cover file, or was saved with another key
            than ``expected_key`` (when given).
    """
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as data:
            if "format" not in data or str(data["format"]) != _FILE_FORMAT:
                raise GeometryError(f"{path}: not a drake_mapp region cover file (format {_FILE_FORMAT})")
            if expected_key is not None and str(data["key"]) != expected_key:
                raise GeometryError(f"{path}: saved for another scenario or options (key {str(data['key'])[:16]}, "
                                    f"expected {expected_key[:16]})")
            count = int(data["count"])
            regions = tuple(HPolyhedron(data[f"A_{i}"], data[f"b_{i}"]) for i in range(count))
            names = [str(name) for name in data["roi_names"]]
            return RegionCover(
                regions=regions,
                seeds=np.array(data["seeds"]),
                roi_points={name: np.array(point)
                            for name, point in zip(names, data["roi_points"], strict=True)},
                coverage=float(data["coverage"]),
                free_area=float(data["free_area"]),
                build_time_s=float(data["build_time_s"]),
                status=str(data["status"]),
                seed_kinds=tuple(str(kind) for kind in data["seed_kinds"]),
            )
    except (OSError, ValueError, KeyError) as error:
        raise GeometryError(f"{path}: cannot read a region cover: {error}") from None
