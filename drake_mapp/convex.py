"""Small convex geometry on vertex arrays: half-spaces, a convex hull, containment, a free interior point.

Takes vertex arrays (an ordered convex polygon in 2D; any point set in higher dimensions) and gives their
half-space form ``(A, b)`` with unit-norm rows (:func:`halfspaces`), the counter-clockwise hull of 2D points
(:func:`convex_hull`), whether points lie inside (:func:`contains`, :func:`strictly_inside`) and a point of a
region outside every obstacle (:func:`free_point`). numpy only in 2D, Drake's ``VPolytope`` / ``HPolyhedron``
in higher dimensions. The one builder of each, for the scenario's validation, the random worlds and the
simulation's clearance.
"""

from __future__ import annotations

import numpy as np

GEOMETRY_TOLERANCE = 1e-9
"""Relative: how far inside a face a point must be to count as strictly inside."""

__all__ = ["GEOMETRY_TOLERANCE", "next_vertices", "signed_area", "halfspaces", "convex_hull", "contains",
           "strictly_inside", "free_point", "HullStack"]


def next_vertices(vertices: np.ndarray) -> np.ndarray:
    """Each vertex's successor around the closed polygon: ``np.roll(vertices, -1, axis=0)``, the same array,
    without its generality (a sixth of its time; the scenario's validation calls it for every shape)."""
    return np.concatenate((vertices[1:], vertices[:1]))


def signed_area(vertices: np.ndarray, following: np.ndarray | None = None) -> float:
    """The shoelace area of the closed 2D polygon ``vertices``: positive when they run counter-clockwise.

    ``following`` is ``next_vertices(vertices)`` when the caller already has it."""
    if following is None:
        following = next_vertices(vertices)
    return 0.5 * float(np.sum(vertices[:, 0] * following[:, 1] - following[:, 0] * vertices[:, 1]))


def halfspaces(vertices: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(A, b)`` with unit-norm rows such that the convex hull of ``vertices`` is ``{x : A x <= b}``.

    In 2D the vertices must be an ordered convex polygon (as validated); otherwise Drake computes the hull.
    """
    vertices = np.asarray(vertices, dtype=float)
    if vertices.shape[1] == 2:
        following = next_vertices(vertices)
        edges = following - vertices
        normals = np.column_stack([edges[:, 1], -edges[:, 0]]) * (1.0 if signed_area(vertices, following) > 0 else -1.0)
    else:
        from pydrake.geometry.optimization import HPolyhedron, VPolytope

        hull = HPolyhedron(VPolytope(vertices.T))
        normals, offsets = hull.A(), hull.b()
        norms = np.linalg.norm(normals, axis=1)
        return normals / norms[:, None], offsets / norms
    norms = np.linalg.norm(normals, axis=1)
    keep = norms > 0
    normals = normals[keep] / norms[keep, None]
    return normals, np.sum(normals * vertices[keep], axis=1)


def strictly_inside(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Per point, whether it lies in the interior of ``{x : A x <= b}`` (by more than a relative 1e-9)."""
    tolerance = GEOMETRY_TOLERANCE * max(1.0, float(np.abs(b).max(initial=0.0)))
    return np.all(np.atleast_2d(points) @ a.T < b - tolerance, axis=1)


def free_point(
    vertices: np.ndarray,
    obstacle_halfspaces: list[tuple[np.ndarray, np.ndarray]] | HullStack,
    *,
    samples_per_axis: int | None = None,
) -> np.ndarray | None:
    """A point of the region's interior outside every obstacle's interior, or None if none was found.

    Tries the centroid, then a regular grid over the region's bounding box (cell centres inside the region).
    ``obstacle_halfspaces``: the obstacles' half-spaces, or their :class:`HullStack` (built once for many regions).
    """
    vertices = np.asarray(vertices, dtype=float)
    dimension = vertices.shape[1]
    centroid = vertices.mean(axis=0, keepdims=True)
    stack = obstacle_halfspaces if isinstance(obstacle_halfspaces, HullStack) else HullStack(obstacle_halfspaces)
    if not stack.count:
        return centroid[0]

    def free(points: np.ndarray) -> np.ndarray:
        return points[stack.outside(points)]

    found = free(centroid)
    if len(found):
        return found[0]
    a, b = halfspaces(vertices)
    count = samples_per_axis or (32 if dimension == 2 else 10)
    lo, hi = vertices.min(axis=0), vertices.max(axis=0)
    axes = [lo[i] + (np.arange(count) + 0.5) * (hi[i] - lo[i]) / count for i in range(dimension)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, dimension)
    found = free(grid[strictly_inside(grid, a, b)])
    return found[0] if len(found) else None


def contains(hull: tuple[np.ndarray, np.ndarray], points: np.ndarray) -> bool:
    """Whether every point lies in the closed convex set ``{x : A x <= b}`` (within a relative 1e-9)."""
    a, b = hull
    tolerance = 1e-9 * max(1.0, float(np.abs(b).max(initial=0.0)))
    return bool(np.all(np.atleast_2d(points) @ a.T <= b + tolerance))


class HullStack:
    """Many convex sets ``{x : A_i x <= b_i}`` stacked, to ask at once which of them may hold a point."""

    def __init__(self, hulls: list[tuple[np.ndarray, np.ndarray]]):
        self.count = len(hulls)
        self._faced = np.array([i for i, (_, b) in enumerate(hulls) if len(b)], dtype=int)  # no face: all space
        if len(self._faced):
            self._a = np.vstack([hulls[i][0] for i in self._faced])
            self._b = np.concatenate([hulls[i][1] for i in self._faced])
            self._starts = np.cumsum([0] + [len(hulls[i][1]) for i in self._faced[:-1]])
            self._scale = max(1.0, float(np.abs(self._b).max(initial=0.0)))
            self._b_inner = np.concatenate([  # each set's faces moved in by its own relative tolerance
                b - GEOMETRY_TOLERANCE * max(1.0, float(np.abs(b).max(initial=0.0)))
                for b in (hulls[i][1] for i in self._faced)])

    def candidates(self, point: np.ndarray) -> list[int]:
        """The indices of the sets that hold ``point`` or nearly (within a relative 1e-6, far above rounding):
        a superset of the sets :func:`contains` accepts it in, for it to test exactly."""
        near = np.ones(self.count, dtype=bool)
        if len(self._faced):
            point = np.asarray(point, dtype=float)
            margin = 1e-6 * max(self._scale, float(np.abs(point).sum()))
            near[self._faced] = np.logical_and.reduceat(self._a @ point <= self._b + margin, self._starts)
        return np.flatnonzero(near).tolist()

    def outside(self, points: np.ndarray) -> np.ndarray:
        """For each of ``points`` (shape (n, d)), whether it lies outside the interior of every set (strictly inside
        one: inside all its faces moved in by a relative :data:`GEOMETRY_TOLERANCE`; a set of no face is all space)."""
        points = np.atleast_2d(np.asarray(points, dtype=float))
        if len(self._faced) < self.count:
            return np.zeros(len(points), dtype=bool)
        if not self.count:
            return np.ones(len(points), dtype=bool)
        inside_rows = points @ self._a.T < self._b_inner  # (points, every face)
        return ~np.logical_and.reduceat(inside_rows, self._starts, axis=1).any(axis=1)


def convex_hull(points: np.ndarray) -> np.ndarray:
    """The counter-clockwise convex hull of 2D ``points`` (Andrew's monotone chain; collinear points dropped),
    from the lowest-leftmost vertex, shape (k, 2)."""
    pts = sorted(map(tuple, np.asarray(points, float).tolist()))

    def half(sequence):
        chain: list = []
        for p in sequence:
            while (
                len(chain) >= 2
                and (
                    (chain[-1][0] - chain[-2][0]) * (p[1] - chain[-2][1])
                    - (chain[-1][1] - chain[-2][1]) * (p[0] - chain[-2][0])
                )
                <= 0
            ):
                chain.pop()
            chain.append(p)
        return chain

    lower, upper = half(pts), half(reversed(pts))
    return np.array(lower[:-1] + upper[:-1])
