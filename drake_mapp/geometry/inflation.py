"""A vehicle with a body: the obstacles inflated by its radius, so that planning a point in the inflated map
keeps the body clear of the real one.

Takes a :class:`~drake_mapp.scenario.Scenario` and a radius (default ``scenario.body_radius``: the largest
vehicle radius plus ``scenario.clearance``) and gives back the scenario the geometric stages plan in:

* every obstacle replaced by a conservative Minkowski sum with the ball of that radius: each face of its
  hull pushed out by the radius, plus a bevel face at each vertex (normal along the mean of the faces meeting
  there, pushed out by the radius) and the bounding box grown by the radius, which cut off the long mitres of
  sharp corners. Each added half-space contains the ball around the obstacle, so the inflated obstacle
  contains every point within the radius of the original: a point outside it is at least the radius away;
* the map bounds shrunk by the radius (the body stays on the map).

Regions of interest are kept: the validator already refuses one too small to hold the body, and the free
point of each is then found among the inflated obstacles. The independent checks
(:mod:`drake_mapp.trajectory.metrics`) measure the flown paths against the ORIGINAL polygons and require a
clearance of at least the radius.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from pydrake.geometry.optimization import HPolyhedron, VPolytope

from drake_mapp.exceptions import GeometryError
from drake_mapp.scenario import Obstacle, Scenario

__all__ = ["inflate_obstacle", "inflate_scenario"]

_ACTIVE = 1e-9


def inflate_obstacle(vertices: np.ndarray, radius: float) -> np.ndarray:
    """The vertices of a convex polytope containing every point within ``radius`` of the hull of ``vertices``
    (2D: in counter-clockwise order)."""
    vertices = np.asarray(vertices, dtype=float)
    if radius <= 0:
        return vertices.copy()
    hull = HPolyhedron(VPolytope(vertices.T))
    A, b = hull.A(), hull.b()
    norms = np.linalg.norm(A, axis=1)
    A, b = A / norms[:, None], b / norms
    corners = VPolytope(hull).vertices().T
    rows, offsets = [A], [b + radius]
    for corner in corners:  # bevel at each vertex
        active = np.abs(A @ corner - b) <= _ACTIVE * max(1.0, float(np.abs(corner).max()))
        normal = A[active].mean(axis=0) if active.any() else np.zeros(len(corner))
        if np.linalg.norm(normal) > 1e-12:
            normal = normal / np.linalg.norm(normal)
            rows.append(normal[None])
            offsets.append(np.array([normal @ corner + radius]))
    dimension = vertices.shape[1]
    eye = np.eye(dimension)
    rows += [eye, -eye]
    offsets += [corners.max(axis=0) + radius, -corners.min(axis=0) + radius]
    grown = VPolytope(HPolyhedron(np.vstack(rows), np.concatenate(offsets))).vertices().T
    if dimension == 2:
        centre = grown.mean(axis=0)
        grown = grown[np.argsort(np.arctan2(grown[:, 1] - centre[1], grown[:, 0] - centre[0]))]
    return grown


def inflate_scenario(scenario: Scenario, radius: float | None = None) -> Scenario:
    """The scenario the geometric stages plan a point in, for a body of ``radius`` (see the module docstring).

    Radius 0 returns ``scenario`` itself.

    Raises:
        GeometryError: the radius is negative or the shrunk map has no room left.
    """
    radius = scenario.body_radius if radius is None else float(radius)
    if radius < 0:
        raise GeometryError(f"radius = {radius}: a body radius must be >= 0")
    if radius == 0:
        return scenario
    low, high = scenario.bounds_min + radius, scenario.bounds_max - radius
    if np.any(low >= high):
        raise GeometryError(f"a body of radius {radius:g} does not fit in the map bounds "
                            f"{scenario.bounds_min.tolist()} .. {scenario.bounds_max.tolist()}")
    obstacles = tuple(Obstacle(o.name, inflate_obstacle(o.vertices, radius)) for o in scenario.obstacles)
    return replace(scenario, obstacles=obstacles, bounds_min=low, bounds_max=high,
                   description=(scenario.description + f" [obstacles inflated by {radius:g}]").strip())
