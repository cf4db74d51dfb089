"""What is flown is near-shortest (issue 19): on a random world of at least 100 obstacles, every smooth path the
mission flies is within 3 % of the exact shortest free path between its end points, and their median within
0.5 %, checked against a visibility graph written here (shapely predicates + scipy's Dijkstra), not the project's
oracle; and the plan reports each flight's ratio."""

from __future__ import annotations

import itertools
import json
import statistics
from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest
import shapely
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from drake_mapp.geometry.stage import build_geometry
from drake_mapp.mission import MissionOptions, plan_mission
from drake_mapp.mission.paths import check_path, flown_length_limit, solve_smooth_path, with_shortest_lengths
from drake_mapp.mission.results import FlownPath
from drake_mapp.report.files import plan_to_json
from drake_mapp.scenario import load_scenario
from drake_mapp.scenario.examples import example_path
from drake_mapp.testing.worlds import WorldOptions, random_world
from drake_mapp.trajectory.bezier import BezierOptions, solve_bezier_path
from drake_mapp.trajectory.metrics import path_length


def shortest_lengths(scenario, points: np.ndarray) -> np.ndarray:
    """Exact shortest obstacle-avoiding lengths between ``points`` (2D, convex obstacles): Dijkstra over the
    visibility graph of the points and the obstacle corners inside the bounds. An edge that ends at a corner
    must be tangent there (both neighbouring corners of its polygon on one side: a shortest path only bends
    around a corner it wraps), and is free unless it runs through an obstacle's interior (shapely: it crosses
    the polygon or lies within it; touching a corner or an edge is free)."""
    polygons = [shapely.Polygon(o.vertices) for o in scenario.obstacles]
    corners = np.vstack([o.vertices for o in scenario.obstacles])
    before = np.vstack([np.roll(o.vertices, 1, axis=0) for o in scenario.obstacles])
    after = np.vstack([np.roll(o.vertices, -1, axis=0) for o in scenario.obstacles])
    low, high = scenario.bounds_min, scenario.bounds_max
    keep = np.all((corners >= low) & (corners <= high), axis=1)
    keep &= ~shapely.contains_properly(shapely.union_all(polygons), shapely.points(corners))  # not buried
    nodes = np.vstack([points, corners[keep]])
    before = np.vstack([points, before[keep]])  # a point's "neighbours" are itself: always tangent
    after = np.vstack([points, after[keep]])
    i, j = np.triu_indices(len(nodes), k=1)

    def side(a, b, c):
        return np.sign((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))

    tangent = np.ones(len(i), dtype=bool)
    for end, other in ((i, j), (j, i)):
        s1, s2 = side(nodes[other], nodes[end], before[end]), side(nodes[other], nodes[end], after[end])
        tangent &= s1 * s2 >= 0
    i, j = i[tangent], j[tangent]
    lines = shapely.linestrings(np.stack([nodes[i], nodes[j]], axis=1))
    tree = shapely.STRtree(polygons)
    # blocked: it meets an interior, i.e. crosses a polygon or lies within one; by DE-9IM that is meeting it
    # without only touching it (the same lines, found in 60 % of the time of the crosses and within queries)
    line, polygon = tree.query(lines, predicate="intersects")
    blocked = np.zeros(len(lines), dtype=bool)
    blocked[line[~shapely.touches(lines[line], np.asarray(polygons, dtype=object)[polygon])]] = True
    lengths = np.linalg.norm(nodes[i] - nodes[j], axis=1)
    free = ~blocked
    graph = csr_matrix((lengths[free], (i[free], j[free])), shape=(len(nodes), len(nodes)))
    return dijkstra(graph, directed=False, indices=np.arange(len(points)))[:, :len(points)]


@pytest.fixture(scope="module")
def world():
    options = WorldOptions(map_size=50.0, obstacle_count=110, clutter=0.2, customers=3, recharge_stations=1,
                           vehicles=1, max_regions=None)
    scenario = random_world(1, options=options).scenario
    assert len(scenario.obstacles) >= 100 and scenario.dimension == 2 and scenario.body_radius == 0
    return scenario, build_geometry(scenario)


def test_the_test_oracle_goes_round_a_square_by_its_two_corners():
    square = SimpleNamespace(vertices=np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]]))
    world = SimpleNamespace(obstacles=[square], bounds_min=np.array([-5.0, -5.0]), bounds_max=np.array([5.0, 5.0]))
    lengths = shortest_lengths(world, np.array([[-3.0, 0.0], [3.0, 0.0], [-3.0, 2.0]]))
    assert lengths[0, 1] == pytest.approx(2 * np.sqrt(5.0) + 2.0)  # to a corner, along the side, down again
    assert lengths[0, 2] == pytest.approx(2.0)  # nothing in the way: the straight line
    assert lengths[1, 2] == pytest.approx(np.hypot(2.0, 1.0) + np.hypot(4.0, 1.0))  # over the corner (1, 1)


def test_every_flown_path_is_within_3_percent_of_the_exact_shortest_and_the_median_within_half_a_percent(world):
    scenario, geometry = world
    options = MissionOptions()
    names = sorted(scenario.roi_names)
    points = np.array([geometry.cover.roi_points[name] for name in names])
    exact = shortest_lengths(scenario, points)
    ratios, flights = [], []
    for (a, name_a), (b, name_b) in itertools.combinations(enumerate(names), 2):
        linear = geometry.distances.paths[(name_a, name_b)]
        np.testing.assert_allclose(linear.waypoints[[0, -1]], points[[a, b]], atol=1e-9)
        path = solve_smooth_path(linear, geometry.cover, options=options)
        quality = check_path(scenario, linear, path, None)
        assert quality.valid, (name_a, name_b)  # C2, obstacle free, inside the map, from roi to roi
        assert linear.length >= exact[a, b] * (1 - 1e-6)  # the test's oracle is a true lower bound
        ratios.append(path_length(path) / exact[a, b])
        flights.append(FlownPath(schedule_index=len(flights), vehicle="v", origin=name_a, destination=name_b,
                                 linear=linear, smooth=path, quality=quality))
    assert len(ratios) >= 10
    assert max(ratios) <= 1.03, sorted(ratios)[-3:]
    assert statistics.median(ratios) <= 1.005, statistics.median(ratios)
    # the mission's own measure of each flight (the project's oracle) agrees with the test's
    measured = with_shortest_lengths(scenario, tuple(flights), geometry.free_space)
    for flight, ratio in zip(measured, ratios, strict=True):
        assert flight.shortest_ratio == pytest.approx(ratio, rel=1e-6)


def test_a_path_that_strays_from_its_linear_path_is_re_solved_shorter(world):
    scenario, geometry = world
    paper = BezierOptions(variant="paper")  # the paper's QP, which detours on this world
    options = MissionOptions(bezier=paper)
    limit = flown_length_limit(options)
    strays = 0
    for (a, b), linear in sorted(geometry.distances.paths.items()):
        if a > b:
            continue
        regions = [geometry.cover.regions[i] for i in linear.region_path]
        raw = path_length(solve_bezier_path(regions, linear.waypoints[0], linear.waypoints[-1], options=paper))
        path = solve_smooth_path(linear, geometry.cover, options=options)
        assert check_path(scenario, linear, path, None).valid
        if raw > limit * linear.length * (1 + 1e-9):
            strays += 1
            assert path.message.startswith("re-solved") and path_length(path) < raw
        else:
            assert path_length(path) == pytest.approx(raw)
    assert strays > 0  # the paper's weights do stray here, so the re-solve ran


def test_plan_json_records_every_flights_ratio_to_the_shortest_free_path():
    plan = plan_mission(load_scenario(example_path("two_rooms")))
    document = json.loads(json.dumps(plan_to_json(plan)))
    assert document["paths"] and all(1 - 1e-6 <= p["flown_to_shortest"] <= 1.03 for p in document["paths"])
    summary = document["flown_paths"]
    assert summary["tolerance"] == 0.03 and summary["misses"] == []
    assert summary["worst_flown_to_shortest"] == pytest.approx(max(p["flown_to_shortest"] for p in document["paths"]))
    assert "within 3.0%" in plan.flown_note
    first = plan.paths[0]  # told its shortest path is half what it flies, the plan names that flight
    doctored = replace(plan, paths=(replace(first, shortest_length=first.quality.length / 2), *plan.paths[1:]))
    assert doctored.flown_misses == (doctored.paths[0],)
    assert f"{first.vehicle} {first.origin}->{first.destination}, by 100.0%" in doctored.flown_note
    assert plan_to_json(doctored)["flown_paths"]["misses"][0]["flown_to_shortest"] == pytest.approx(2.0)
