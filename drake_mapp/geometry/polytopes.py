"""Convex-set helpers shared by the geometric stages: scenario shapes as Drake ``HPolyhedron``, point tests,
distance bounds, grids, the free point of a region of interest, and the repair of IRIS regions.

Takes scenario parts and numpy arrays; gives Drake sets, masks and points. No state, no IRIS.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from pydrake.geometry.optimization import HPolyhedron, VPolytope

from drake_mapp.exceptions import GeometryError
from drake_mapp.scenario import RegionOfInterest, Scenario

_INSIDE_TOLERANCE = 1e-9
_REPAIR_DEPTH = 1e-3
_TILE_ABOVE = 200_000
"""signed_distance_bound tiles the points when points x polyhedra exceeds this."""
_TILE_POINTS = 64
"""About this many points per tile."""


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


def points_in_any(polyhedra: list[HPolyhedron], lows: np.ndarray, highs: np.ndarray, points: np.ndarray,
                  tolerance: float = _INSIDE_TOLERANCE) -> np.ndarray:
    """Boolean mask: which rows of ``points`` are in at least one of ``polyhedra`` (:func:`points_in` of each),
    each tested only on the points in its bounding box (``lows[i]``, ``highs[i]``, grown by 1e-6): the same mask
    as testing every point against every polyhedron, at the cost of the points near each."""
    points = np.asarray(points, dtype=float)
    inside = np.zeros(len(points), dtype=bool)
    sorted_points = SortedPoints(points)
    for polyhedron, low, high in zip(polyhedra, lows, highs, strict=True):
        near = sorted_points.in_box(low, high, 1e-6)
        inside[near] |= points_in(polyhedron, points[near], tolerance)
    return inside


class SortedPoints:
    """Points in order of their first coordinate, to find those near a box without testing them all: the points
    in a box's range of first coordinates are a slice of that order."""

    def __init__(self, points: np.ndarray):
        self.points = np.asarray(points, dtype=float)
        self.order = (np.argsort(self.points[:, 0], kind="stable") if len(self.points)
                      else np.zeros(0, dtype=int))
        self._first = self.points[self.order, 0] if len(self.points) else np.zeros(0)

    def near_box(self, low: np.ndarray, high: np.ndarray, margin: float) -> np.ndarray:
        """The indices of the points whose first coordinate is within ``margin`` of the box's range (every point
        within ``margin`` of the box among them)."""
        first = np.searchsorted(self._first, low[0] - margin, side="left")
        last = np.searchsorted(self._first, high[0] + margin, side="right")
        return self.order[first:last]

    def in_box(self, low: np.ndarray, high: np.ndarray, margin: float) -> np.ndarray:
        """The indices of the points in the box grown by ``margin``."""
        near = self.near_box(low, high, margin)
        return near[np.all((self.points[near] >= low - margin) & (self.points[near] <= high + margin), axis=1)]


class StackedFaces:
    """The faces of many polyhedra in one array, to find which of them a segment can meet without testing
    each: ``A`` (rows of every polyhedron in turn), ``b``, ``firsts`` (where each polyhedron's rows start)."""

    def __init__(self, polyhedra: Sequence[HPolyhedron], dimension: int):
        self.count = len(polyhedra)
        rows = [polyhedron.A() for polyhedron in polyhedra]
        self.A = np.vstack(rows) if rows else np.zeros((0, dimension))
        self.b = np.concatenate([polyhedron.b() for polyhedron in polyhedra]) if rows else np.zeros(0)
        self.firsts = np.cumsum([0] + [len(r) for r in rows[:-1]]).astype(int)

    def meeting_segment(self, start: np.ndarray, end: np.ndarray, slack: float = 1e-6) -> np.ndarray:
        """Indices of the polyhedra that, grown by ``slack`` (``A x <= b + slack``), meet the segment
        start -> end: on x(t) = start + t (end - start) each face holds on an interval of t, and a polyhedron
        meets the segment where the intersection of its faces' intervals meets [0, 1]. Every polyhedron holding
        a point of the segment to a tolerance below ``slack`` is among them."""
        if self.count == 0:
            return np.zeros(0, dtype=int)
        offset = self.A @ start - self.b - slack  # face value at t = 0, less the slack: the face holds where <= 0
        rate = self.A @ (end - start)
        with np.errstate(divide="ignore", invalid="ignore"):
            crossing = -offset / rate
        low = np.where(rate < 0, crossing, np.where((rate == 0) & (offset > 0), np.inf, -np.inf))
        high = np.where(rate > 0, crossing, np.inf)
        lowest = np.maximum(np.maximum.reduceat(low, self.firsts), 0.0)
        highest = np.minimum(np.minimum.reduceat(high, self.firsts), 1.0)
        return np.flatnonzero(lowest <= highest)


def signed_distance_bound(polyhedra: list[HPolyhedron], points: np.ndarray) -> np.ndarray:
    """For each point, a lower bound on the distance to the nearest polyhedron (0 or less inside one).

    The distance to a polyhedron is bounded below by the largest distance to one of its half-spaces
    (exact when the nearest point lies on a facet's interior).

    Many points and polyhedra (large maps): the points are split into spatial tiles and, per tile, the
    polyhedra are visited nearest first by a bound that holds over the tile's whole box (per face, its
    value at the box corner nearest the face's side; the bound per polyhedron is the largest over its
    faces); the visit stops once that bound reaches the largest value found so far in the tile. The
    skipped polyhedra cannot lower any point's value, so the answer is the same as visiting them all.
    """
    points = np.asarray(points, dtype=float)
    nearest = np.full(len(points), np.inf)
    if not polyhedra or len(points) == 0:
        return nearest
    faces = []
    for polyhedron in polyhedra:
        A, b = polyhedron.A(), polyhedron.b()
        norms = np.linalg.norm(A, axis=1)
        faces.append((A / norms[:, None], b / norms))
    if len(polyhedra) * len(points) <= _TILE_ABOVE or len(polyhedra) < 8:
        for A, b in faces:
            nearest = np.minimum(nearest, np.max(points @ A.T - b, axis=1))
        return nearest
    all_A = np.vstack([A for A, _ in faces])
    all_b = np.concatenate([b for _, b in faces])
    starts = np.concatenate([[0], np.cumsum([len(b) for _, b in faces])[:-1]])
    low, high = points.min(axis=0), points.max(axis=0)
    per_axis = max(1, int(round((len(points) / _TILE_POINTS) ** (1.0 / points.shape[1]))))
    size = np.maximum((high - low) / per_axis, 1e-12)
    cell = np.minimum(((points - low) / size).astype(int), per_axis - 1)
    key = np.ravel_multi_index(cell.T, (per_axis,) * points.shape[1])
    order = np.argsort(key, kind="stable")
    bounds = np.flatnonzero(np.diff(key[order])) + 1
    for rows in np.split(order, bounds):
        tile = points[rows]
        t_low, t_high = tile.min(axis=0), tile.max(axis=0)
        # per face, min over the tile's box of a.x - b: the corner picked coordinate-wise by the sign of a
        corner_min = np.where(all_A > 0, t_low, t_high)
        per_face = np.sum(all_A * corner_min, axis=1) - all_b
        floor = np.maximum.reduceat(per_face, starts)  # <= the value at any point of the tile
        best = np.full(len(rows), np.inf)
        for index in np.argsort(floor, kind="stable"):
            if floor[index] >= best.max():
                break
            A, b = faces[index]
            best = np.minimum(best, np.max(tile @ A.T - b, axis=1))
        nearest[rows] = best
    return nearest


def grid(lower: np.ndarray, upper: np.ndarray, count: int) -> tuple[np.ndarray, np.ndarray]:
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
    candidates, _ = grid(roi.vertices.min(axis=0), roi.vertices.max(axis=0), samples)
    candidates = np.vstack([roi.center, candidates])
    candidates = candidates[points_in(polyhedron, candidates)]
    A, b = polyhedron.A(), polyhedron.b()
    depth = np.min((b - candidates @ A.T) / np.linalg.norm(A, axis=1), axis=1)
    clearance = (signed_distance_bound(obstacles, candidates) if obstacles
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


def pulled_in(region: HPolyhedron, seed: np.ndarray, margin: float,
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
