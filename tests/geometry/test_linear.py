"""Linear paths: they start and end in the right regions of interest, every segment (first and last
included) lies in its safe region and misses every obstacle polygon (sampled, checked without the
solver), the length-aware choice is never longer than the paper's hop-count one, and the table is whole."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from pydrake.geometry.optimization import HPolyhedron

from drake_mapp.exceptions import OptionsError, SolverFailure
from drake_mapp.geometry.cover.builder import RegionCover, build_region_cover
from drake_mapp.geometry.graph import RegionGraph, build_region_graph
from drake_mapp.geometry.linear import (
    DistanceTable,
    LinearPathOptions,
    build_distance_table,
    linear_path,
    solve_linear_path,
)
from drake_mapp.scenario import Scenario
from drake_mapp.scenario.examples import example_path
from drake_mapp.testing.builders import two_rooms
from drake_mapp.testing.oracles import shortest_free_lengths, strictly_inside_polygon
from drake_mapp.testing.worlds import random_world

PAPER = example_path("paper_delivery")


def in_box(roi_vertices: np.ndarray, point: np.ndarray, tol: float = 1e-6) -> bool:
    low, high = roi_vertices.min(axis=0) - tol, roi_vertices.max(axis=0) + tol
    return bool(np.all(point >= low) and np.all(point <= high))


def assert_path_is_safe(scenario: Scenario, cover: RegionCover, graph: RegionGraph, table: DistanceTable,
                        endpoints: str) -> None:
    names = scenario.roi_names
    assert set(table.paths) == set(itertools.permutations(names, 2))
    for (origin, destination), path in table.paths.items():
        assert (path.origin, path.destination) == (origin, destination)
        waypoints = path.waypoints
        assert waypoints.shape == (len(path.region_path) + 1, scenario.dimension)
        # the right regions of interest (all rois of these scenarios are boxes)
        assert in_box(scenario.region_of_interest(origin).vertices, waypoints[0])
        assert in_box(scenario.region_of_interest(destination).vertices, waypoints[-1])
        if endpoints == "fixed":
            np.testing.assert_allclose(waypoints[0], cover.roi_points[origin], atol=1e-6)
            np.testing.assert_allclose(waypoints[-1], cover.roi_points[destination], atol=1e-6)
        assert all(graph.adjacency[i, j] for i, j in itertools.pairwise(path.region_path))
        # every segment, sampled, in its region and out of every obstacle (each obstacle asked once for the
        # samples of every segment)
        t = np.linspace(0.0, 1.0, 41)[:, None]
        segments = np.stack([(1 - t) * waypoints[k] + t * waypoints[k + 1] for k in range(len(path.region_path))])
        for k, region_index in enumerate(path.region_path):
            region = cover.regions[region_index]
            assert np.all(segments[k] @ region.A().T <= region.b() + 1e-6), (origin, destination, k)
        for obstacle in scenario.obstacles:
            hits = strictly_inside_polygon(obstacle.vertices, segments.reshape(-1, segments.shape[-1]))
            entering = hits.reshape(len(segments), -1).any(axis=1)
            assert not entering.any(), (origin, destination, obstacle.name, np.flatnonzero(entering))
        polyline = float(np.sum(np.linalg.norm(np.diff(waypoints, axis=0), axis=1)))
        assert path.length == pytest.approx(polyline, rel=1e-9)
        assert table.length(origin, destination) == pytest.approx(table.length(destination, origin), rel=1e-9)
        assert path.length >= np.linalg.norm(waypoints[-1] - waypoints[0]) - 1e-9


@pytest.fixture(scope="module")
def paper_tables(paper) -> dict[str, DistanceTable]:
    return {
        "length_aware": build_distance_table(*paper),
        "hop_count": build_distance_table(*paper, options=LinearPathOptions(region_paths="hop_count")),
    }


def test_paper_table_has_28_pairs_each_way_and_safe_paths(paper, paper_tables):
    scenario, cover, graph = paper
    table = paper_tables["length_aware"]
    assert len(table.lengths()) == 56 and len(set(itertools.combinations(scenario.roi_names, 2))) == 28
    assert_path_is_safe(scenario, cover, graph, table, "fixed")
    assert_path_is_safe(scenario, cover, graph, paper_tables["hop_count"], "fixed")


def test_paper_linear_paths_are_nearly_the_true_shortest_paths(paper, paper_tables):
    # The independent exact shortest free path (visibility graph over the obstacle polygons, no regions)
    # between the same fixed end points bounds every linear path from below; the cover's shortcut regions
    # and the visibility-guided region paths bring every pair within 2 % of it (measured: 0.3 % at worst,
    # 744.02 against 743.80 summed over the 28 pairs; before the shortcut phase 112 % and 850.43).
    scenario, cover, _ = paper
    table = paper_tables["length_aware"]
    shortest = shortest_free_lengths(scenario, cover.roi_points)
    pairs = list(itertools.combinations(scenario.roi_names, 2))
    for pair in pairs:
        assert shortest[pair] - 1e-6 <= table.length(*pair) <= 1.02 * shortest[pair], pair
    assert sum(table.length(*pair) for pair in pairs) <= 1.005 * sum(shortest[pair] for pair in pairs)


def test_length_aware_never_longer_than_hop_count(paper_tables):
    aware, hops = paper_tables["length_aware"], paper_tables["hop_count"]
    shorter = 0
    for pair, length in aware.lengths().items():
        assert length <= hops.length(*pair) + 1e-6, pair
        assert aware.paths[pair].hop_count_length == pytest.approx(hops.length(*pair), rel=1e-5)
        shorter += length < hops.length(*pair) - 1e-3
    assert shorter > 0  # on the paper map the fewest regions is often not the shortest way


def test_free_endpoints_inside_roi_and_first_region_and_not_longer(paper, paper_tables):
    scenario, cover, graph = paper
    table = build_distance_table(scenario, cover, graph, options=LinearPathOptions(endpoints="free"))
    assert_path_is_safe(scenario, cover, graph, table, "free")
    fixed = paper_tables["length_aware"]
    # Free end points may only shorten a path (up to the candidate sets, which differ: allow slack).
    longer = [pair for pair, length in table.lengths().items() if length > fixed.length(*pair) + 1e-6]
    assert len(longer) <= 2


def test_squared_objective_is_never_shorter_than_the_length_objective(paper):
    scenario, cover, graph = paper
    for origin, destination in [("a", "e"), ("opcenter", "recharge1"), ("c", "a")]:
        path = linear_path(scenario, cover, graph, origin, destination,
                           options=LinearPathOptions(region_paths="hop_count"))
        regions = [cover.regions[i] for i in path.region_path]
        start, goal = cover.roi_points[origin], cover.roi_points[destination]
        squared = solve_linear_path(regions, start, goal, objective="squared")
        length = solve_linear_path(regions, start, goal, objective="length")
        assert length.length == pytest.approx(path.length, rel=1e-6)
        assert squared.length >= length.length - 1e-6
        # and the squared objective is what it says
        assert squared.cost == pytest.approx(float(np.sum(np.diff(squared.waypoints, axis=0) ** 2)), rel=1e-5)


def test_two_rooms_straight_through_the_door():
    scenario = two_rooms(corner=True)
    cover = build_region_cover(scenario)
    graph = build_region_graph(scenario, cover)
    table = build_distance_table(scenario, cover, graph)
    assert_path_is_safe(scenario, cover, graph, table, "fixed")
    # depot centre (1.5, 1.5) to shop centre (8.5, 3.5): the straight line passes the door; nothing is shorter
    straight = float(np.hypot(7.0, 2.0))
    assert straight - 1e-6 <= table.length("depot", "shop") <= 1.1 * straight
    # corner (1.5, 4) to shop (8.5, 3.5) must dip to the door (y <= 3 for x in [4.5, 5.5])
    path = table.paths[("corner", "shop")]
    crossing = [p for p in np.linspace(path.waypoints[:-1], path.waypoints[1:], 200).reshape(-1, 2)
                if 4.5 <= p[0] <= 5.5]
    assert crossing and max(p[1] for p in crossing) <= 3.0 + 1e-6
    assert path.length > np.linalg.norm(path.waypoints[-1] - path.waypoints[0]) + 1e-3


@pytest.mark.parametrize("solver", ["Clarabel", "SCS"])
def test_solver_is_a_parameter(solver):
    box = HPolyhedron.MakeBox([0, 0], [2, 1])
    upper = HPolyhedron.MakeBox([1, 0], [2, 3])
    solution = solve_linear_path([box, upper], np.array([0.0, 0.5]), np.array([1.5, 3.0]), solver=solver)
    assert solution.solver == solver
    # optimal: the corner (1, 1) bends the path: |(0,.5)->(1,1)| + |(1,1)->(1.5,3)|
    expected = np.hypot(1.0, 0.5) + np.hypot(0.5, 2.0)
    assert solution.length == pytest.approx(expected, rel=1e-3)


def test_endpoint_may_be_a_set():
    box = HPolyhedron.MakeBox([0, 0], [4, 4])
    goal = HPolyhedron.MakeBox([3, 3], [4, 4])
    solution = solve_linear_path([box], np.array([0.0, 0.0]), goal)
    np.testing.assert_allclose(solution.waypoints[-1], [3, 3], atol=1e-5)


def test_disjoint_regions_fail_clearly():
    with pytest.raises(SolverFailure, match="linear path"):
        solve_linear_path([HPolyhedron.MakeBox([0, 0], [1, 1]), HPolyhedron.MakeBox([2, 2], [3, 3])],
                          np.array([0.5, 0.5]), np.array([2.5, 2.5]))


def test_options_are_checked():
    with pytest.raises(ValueError, match="objective"):
        LinearPathOptions(objective="cubic")
    with pytest.raises(OptionsError, match="known: "):
        LinearPathOptions(solver="NoSuchSolver")
    with pytest.raises(KeyError, match="no linear path"):
        DistanceTable(paths={}).length("a", "b")


@pytest.mark.parametrize("seed", [0, 11])
def test_random_worlds_give_safe_paths(seed):
    # Seed 11 once made Clarabel fail inside IRIS with HPolyhedron obstacles (the VPolytope retry covers it).
    world = random_world(seed)
    scenario = world.scenario
    cover = build_region_cover(scenario)
    graph = build_region_graph(scenario, cover)
    table = build_distance_table(scenario, cover, graph)
    assert_path_is_safe(scenario, cover, graph, table, "fixed")


def test_solver_names_are_one_table_for_every_stage_in_any_case():
    from drake_mapp.trajectory.bezier import BezierOptions, solve_bezier_path

    box = HPolyhedron.MakeBox([0.0, 0.0], [2.0, 2.0])
    for name in ("clarabel", "Clarabel", "CLARABEL"):
        LinearPathOptions(solver=name)
        assert solve_linear_path([box], np.array([0.5, 0.5]), np.array([1.5, 1.5]), solver=name).length > 0
        assert solve_bezier_path([box], np.array([0.5, 0.5]), np.array([1.5, 1.5]),
                                 options=BezierOptions(solver=name)).ok
