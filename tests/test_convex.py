"""The one convex-geometry builder of each kind, checked against scipy's Qhull (code written apart)."""

import numpy as np
import pytest
from scipy.spatial import ConvexHull

from drake_mapp.convex import (
    HullStack,
    contains,
    convex_hull,
    halfspaces,
    next_vertices,
    signed_area,
    strictly_inside,
)


@pytest.mark.parametrize("seed", range(20))
def test_the_hull_is_qhulls_counter_clockwise_from_the_lowest_leftmost_vertex(seed):
    rng = np.random.default_rng(seed)
    points = rng.normal(size=(int(rng.integers(3, 40)), 2))
    hull = convex_hull(points)
    expected = points[ConvexHull(points).vertices]  # Qhull: counter-clockwise in 2D, any start
    start = min(range(len(expected)), key=lambda i: tuple(expected[i]))
    np.testing.assert_allclose(hull, np.roll(expected, -start, axis=0))
    edges = np.roll(hull, -1, axis=0) - hull
    turns = edges[:, 0] * np.roll(edges[:, 1], -1) - edges[:, 1] * np.roll(edges[:, 0], -1)
    assert np.all(turns > 0)  # strictly convex, counter-clockwise: no collinear vertex kept


def test_collinear_points_are_dropped_from_the_hull():
    square = np.array([[0, 0], [1, 0], [2, 0], [2, 2], [1, 2], [0, 2], [0, 1], [1, 1]], dtype=float)
    np.testing.assert_allclose(convex_hull(square), [[0, 0], [2, 0], [2, 2], [0, 2]])


@pytest.mark.parametrize("dimension", [2, 3])
def test_halfspaces_are_qhulls_facets(dimension):
    rng = np.random.default_rng(dimension)
    for _ in range(10):
        points = rng.normal(size=(15, dimension))
        vertices = convex_hull(points) if dimension == 2 else points
        normals, offsets = halfspaces(vertices[::-1] if dimension == 2 else vertices)  # either orientation in 2D
        np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0)
        queries = rng.normal(size=(300, dimension)) * 1.5
        equations = ConvexHull(points).equations  # unit n . x + d <= 0 inside
        expected = np.max(queries @ equations[:, :-1].T + equations[:, -1], axis=1)
        np.testing.assert_allclose(np.max(queries @ normals.T - offsets, axis=1), expected, atol=1e-9)
        inside = expected < -1e-6
        assert np.array_equal(strictly_inside(queries[inside | (expected > 1e-6)], normals, offsets),
                              inside[inside | (expected > 1e-6)])
        assert contains((normals, offsets), points) and not contains((normals, offsets), queries[expected > 1e-6])


@pytest.mark.parametrize("dimension", [2, 3])
def test_a_hull_stack_offers_every_set_a_point_lies_in_and_none_it_is_far_from(dimension):
    rng = np.random.default_rng(dimension)
    hulls = [halfspaces(rng.normal(size=(8, dimension)) + rng.uniform(-3, 3, size=dimension)) for _ in range(12)]
    hulls.insert(5, (np.zeros((0, dimension)), np.zeros(0)))  # no face: the whole space holds every point
    stack = HullStack(hulls)
    on_faces = [a[0] * b[0] for a, b in hulls if len(b)]  # on the plane of a face (rows are unit normals)
    points = np.vstack([rng.uniform(-4, 4, size=(300, dimension)), *on_faces])
    for point in points:
        offered = set(stack.candidates(point))
        assert {i for i, hull in enumerate(hulls) if contains(hull, point)} <= offered
        for i in offered:  # each one offered holds the point, or nearly (the stack's relative 1e-6)
            a, b = hulls[i]
            assert np.all(a @ point <= b + 1e-6 * max(1.0, np.abs(b).max(initial=0.0), np.abs(point).sum()) + 1e-12)
    assert HullStack([]).candidates(np.zeros(dimension)) == []


@pytest.mark.parametrize("seed", range(5))
def test_the_signed_area_is_shapelys_area_positive_counter_clockwise(seed):
    from shapely.geometry import Polygon

    hull = convex_hull(np.random.default_rng(seed).normal(size=(12, 2)))  # counter-clockwise
    assert signed_area(hull) == pytest.approx(Polygon(hull).area, rel=1e-12)
    assert signed_area(hull[::-1]) == pytest.approx(-Polygon(hull).area, rel=1e-12)
    assert signed_area(hull, next_vertices(hull)) == signed_area(hull)


def test_next_vertices_is_a_roll_by_one():
    vertices = np.arange(10.0).reshape(5, 2)
    assert np.array_equal(next_vertices(vertices), np.roll(vertices, -1, axis=0))
    assert np.array_equal(next_vertices(vertices[:, 0]), np.roll(vertices[:, 0], -1))


@pytest.mark.parametrize("dimension", [2, 3])
def test_a_point_is_outside_a_hull_stack_when_it_is_strictly_inside_none_of_its_sets(dimension):
    rng = np.random.default_rng(10 + dimension)
    clouds = [rng.normal(size=(8, dimension)) + rng.uniform(-3, 3, size=dimension) for _ in range(12)]
    hulls = [halfspaces(convex_hull(c) if dimension == 2 else c) for c in clouds]  # 2D: vertices in order
    points = np.vstack([rng.uniform(-4, 4, size=(500, dimension)), *[a[0] * b[0] for a, b in hulls]])
    expected = ~np.any([strictly_inside(points, a, b) for a, b in hulls], axis=0)  # set by set
    assert np.array_equal(HullStack(hulls).outside(points), expected)
    assert expected.any() and not expected.all()
    assert HullStack([]).outside(points).all()
    no_face = (np.zeros((0, dimension)), np.zeros(0))  # all space: every point strictly inside it
    assert not HullStack([*hulls, no_face]).outside(points).any()
