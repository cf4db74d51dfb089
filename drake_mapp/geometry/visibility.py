"""Shortest obstacle-avoiding paths in the plane by an exact visibility graph (no regions, no solver).

Takes convex obstacle polygons (vertex arrays), the map bounds and some points, and gives back a frozen
:class:`VisibilityPaths`: the shortest free polyline between every two of the points, through obstacle
corners. The corners may be pushed out by ``clearance`` (each polygon is offset by its mitred outward
normals), so that a path rounds a corner at about that distance instead of touching it; segments are
tested against the original polygons (grown by 1e-7, so that touching obstacles leave no gap), so
passages narrower than twice the clearance stay open.

The region cover (:mod:`drake_mapp.geometry.regions`) seeds IRIS along these paths so that the linear
paths through its regions come close to the true shortest ones. Two dimensions only.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

_GROW = 1e-7
"""Obstacles are grown by this much when segments are tested (touching obstacles leave no gap)."""
_MIN_PUSH = 1e-6
"""Corners are pushed out at least this far (past the grown obstacles)."""


@dataclass(frozen=True)
class VisibilityPaths:
    """All-pairs shortest free paths between ``points`` (rows of shape (m, 2))."""

    points: np.ndarray
    nodes: np.ndarray
    """(N, 2): the points first, then the usable (pushed-out) obstacle corners."""
    distance: np.ndarray
    """(N, N): shortest free path length between nodes (inf if none)."""
    successor: np.ndarray
    """(N, N) int: the node after i on a shortest path from i to j (-1 if none)."""

    def length(self, i: int, j: int) -> float:
        """Shortest free path length from point ``i`` to point ``j``."""
        return float(self.distance[i, j])

    def route(self, i: int, j: int) -> tuple[int, ...]:
        """The node indices of a shortest free path from point ``i`` to point ``j``; empty if none."""
        if not np.isfinite(self.distance[i, j]):
            return ()
        route = [i]
        while route[-1] != j:
            route.append(int(self.successor[route[-1], j]))
        return tuple(route)

    def path(self, i: int, j: int) -> np.ndarray:
        """The shortest free polyline from point ``i`` to point ``j``, shape (k, 2); empty if none."""
        return self.nodes[list(self.route(i, j))].reshape(-1, 2).copy()


def convex_polygon(vertices: np.ndarray) -> np.ndarray:
    """The counter-clockwise convex hull of ``vertices`` (Andrew's monotone chain), shape (k, 2)."""
    points = sorted(map(tuple, np.asarray(vertices, dtype=float).tolist()))

    def chain(sequence):
        hull: list = []
        for p in sequence:
            while len(hull) >= 2 and ((hull[-1][0] - hull[-2][0]) * (p[1] - hull[-2][1])
                                      - (hull[-1][1] - hull[-2][1]) * (p[0] - hull[-2][0])) <= 0:
                hull.pop()
            hull.append(p)
        return hull

    lower, upper = chain(points), chain(reversed(points))
    return np.array(lower[:-1] + upper[:-1], dtype=float)


def _halfspaces(polygon: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit outward normals and offsets of a counter-clockwise polygon: inside is normals @ x <= offsets."""
    edges = np.roll(polygon, -1, axis=0) - polygon
    normals = np.column_stack([edges[:, 1], -edges[:, 0]])
    normals /= np.linalg.norm(normals, axis=1)[:, None]
    return normals, np.sum(normals * polygon, axis=1)


def _pushed_out(polygon: np.ndarray, clearance: float) -> np.ndarray:
    """The corners of ``polygon`` offset by ``clearance`` along both adjacent edges' normals (mitre)."""
    normals, _ = _halfspaces(polygon)
    before = np.roll(normals, 1, axis=0)  # normal of the edge ending at each vertex
    bisector = (normals + before) / np.maximum(1.0 + np.sum(normals * before, axis=1), 0.1)[:, None]
    return polygon + clearance * bisector


def _blocked(starts: np.ndarray, ends: np.ndarray, normals: np.ndarray, offsets: np.ndarray) -> np.ndarray:
    """Which segments starts[k] -> ends[k] pass through the open set {normals @ x < offsets + _GROW}
    (Cyrus-Beck clipping, vectorised over segments)."""
    direction = ends - starts
    num = (offsets + _GROW)[None, :] - starts @ normals.T  # (S, e)
    den = direction @ normals.T
    with np.errstate(divide="ignore", invalid="ignore"):
        t = num / den
    parallel = np.abs(den) < 1e-15
    enter = np.max(np.where(den < -1e-15, t, 0.0), axis=1, initial=0.0)
    leave = np.min(np.where(den > 1e-15, t, 1.0), axis=1, initial=1.0)
    outside = np.any(parallel & (num < 0), axis=1)
    return (leave - enter > 1e-12) & ~outside


def visibility_paths(obstacles: Sequence[np.ndarray], points: np.ndarray, bounds_min: np.ndarray,
                     bounds_max: np.ndarray, *, clearance: float = 0.0) -> VisibilityPaths:
    """Shortest free paths between every two of ``points`` among convex ``obstacles`` within the bounds.

    Nodes are the points and the obstacle corners (pushed out by ``clearance``) that lie within the bounds
    and outside every obstacle; an edge joins two nodes whose segment misses every obstacle's interior.
    All-pairs shortest paths by Floyd-Warshall.
    """
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    polygons = [convex_polygon(vertices) for vertices in obstacles]
    polygons = [p for p in polygons if len(p) >= 3]
    halfspaces = [_halfspaces(p) for p in polygons]
    push = max(clearance, _MIN_PUSH)
    corners = (np.vstack([_pushed_out(p, push) for p in polygons]) if polygons else np.zeros((0, 2)))
    usable = np.all((corners >= bounds_min) & (corners <= bounds_max), axis=1)
    for normals, offsets in halfspaces:
        usable &= ~np.all(corners @ normals.T < offsets + _GROW, axis=1)
    nodes = np.vstack([points, corners[usable]])
    count = len(nodes)
    i, j = np.triu_indices(count, k=1)
    free = np.ones(len(i), dtype=bool)
    for normals, offsets in halfspaces:
        free &= ~_blocked(nodes[i], nodes[j], normals, offsets)
    distance = np.full((count, count), np.inf)
    np.fill_diagonal(distance, 0.0)
    steps = np.linalg.norm(nodes[j[free]] - nodes[i[free]], axis=1)
    distance[i[free], j[free]] = distance[j[free], i[free]] = steps
    successor = np.where(np.isfinite(distance), np.arange(count)[None, :], -1)
    for k in range(count):
        through = distance[:, k, None] + distance[None, k, :]
        better = through < distance - 1e-12
        distance = np.where(better, through, distance)
        successor = np.where(better, successor[:, k, None], successor)
    return VisibilityPaths(points=points, nodes=nodes, distance=distance, successor=successor)
