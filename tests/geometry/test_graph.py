"""The region graph: symmetric, edges exactly where regions overlap, the paper's region-of-interest rule,
Floyd-Warshall against breadth-first search, region paths made of overlapping regions, connectivity."""

from __future__ import annotations

import itertools
from collections import deque
from dataclasses import replace

import numpy as np
import pytest

from drake_mapp.exceptions import GeometryError
from drake_mapp.geometry.cover.builder import build_region_cover, roi_polyhedron
from drake_mapp.geometry.graph import build_region_graph
from drake_mapp.geometry.linear import shortest_free_polylines
from drake_mapp.geometry.region_paths import (
    candidate_region_paths,
    endpoint_regions,
    hop_count_region_path,
    region_path_along,
)
from drake_mapp.scenario.examples import example_path
from drake_mapp.testing.builders import two_rooms

PAPER = example_path("paper_delivery")


def bfs_hops(adjacency: np.ndarray, start: int) -> np.ndarray:
    hops = np.full(len(adjacency), np.inf)
    hops[start] = 0
    queue = deque([start])
    while queue:
        i = queue.popleft()
        for j in np.flatnonzero(adjacency[i]):
            if hops[j] == np.inf:
                hops[j] = hops[i] + 1
                queue.append(j)
    return hops


def test_graph_is_symmetric_and_edges_match(paper):
    _, cover, graph = paper
    n = len(cover.regions)
    assert graph.adjacency.shape == (n, n)
    assert np.array_equal(graph.adjacency, graph.adjacency.T)
    assert not graph.adjacency.diagonal().any()
    pairs = itertools.combinations(range(n), 2)
    assert set(graph.edges) == {(i, j) for i, j in pairs if graph.adjacency[i, j]}
    assert graph.centers.shape == (n, 2)


def test_edges_exactly_where_regions_overlap(paper):
    _, cover, graph = paper
    for i, j in itertools.combinations(range(len(cover.regions)), 2):
        a, b = cover.regions[i], cover.regions[j]
        if graph.adjacency[i, j]:
            point = graph.transition_points[(i, j)]
            np.testing.assert_array_equal(point, graph.transition_points[(j, i)])
            assert a.PointInSet(point, 1e-7) and b.PointInSet(point, 1e-7)
        else:
            assert a.Intersection(b).IsEmpty(), f"regions {i} and {j} overlap but have no edge"


def test_roi_regions_and_the_paper_rule(paper):
    scenario, cover, graph = paper
    for roi in scenario.regions_of_interest:
        polyhedron = roi_polyhedron(roi)
        touching = graph.roi_regions[roi.name]
        for i, region in enumerate(cover.regions):
            assert (i in touching) == (not region.Intersection(polyhedron).IsEmpty())
        # The largest intersection, estimated on a fine grid of the region of interest.
        lo, hi = roi.vertices.min(axis=0), roi.vertices.max(axis=0)
        grid = np.stack(np.meshgrid(*[np.linspace(lo[k], hi[k], 121) for k in range(2)]), -1).reshape(-1, 2)
        counts = {i: int(np.all(grid @ cover.regions[i].A().T <= cover.regions[i].b(), axis=1).sum())
                  for i in touching}
        assert counts[graph.roi_region[roi.name]] >= max(counts.values()) * 0.99
        holding = graph.roi_point_regions[roi.name]
        assert holding and set(holding) <= set(touching)
        assert all(cover.regions[i].PointInSet(cover.roi_points[roi.name], 1e-7) for i in holding)


def test_floyd_warshall_matches_breadth_first_search(paper):
    _, _, graph = paper
    for start in range(graph.region_count):
        np.testing.assert_array_equal(graph.hops[start], bfs_hops(graph.adjacency, start))


def test_every_roi_connected_to_every_other(paper):
    scenario, _, graph = paper
    for a, b in itertools.permutations(scenario.roi_names, 2):
        assert np.isfinite(graph.hops[graph.roi_region[a], graph.roi_region[b]])
        path = hop_count_region_path(graph, a, b)
        assert path[0] == graph.roi_region[a] and path[-1] == graph.roi_region[b]
        assert len(path) == graph.hops[path[0], path[-1]] + 1
        assert all(graph.adjacency[i, j] for i, j in itertools.pairwise(path))


@pytest.mark.parametrize("endpoints", ["fixed", "free"])
def test_candidate_paths_are_loop_free_chains_of_overlaps(paper, endpoints):
    scenario, _, graph = paper
    for a, b in itertools.combinations(scenario.roi_names, 2):
        candidates = candidate_region_paths(graph, a, b, endpoints=endpoints, count=4)
        assert candidates[0] == hop_count_region_path(graph, a, b, endpoints=endpoints)
        assert len(set(candidates)) == len(candidates) <= 5
        for path in candidates:
            assert len(set(path)) == len(path)
            assert path[0] in endpoint_regions(graph, a, endpoints)
            assert path[-1] in endpoint_regions(graph, b, endpoints)
            assert all(graph.adjacency[i, j] for i, j in itertools.pairwise(path))


def test_region_path_along_the_shortest_paths_holds_them(paper):
    # The cover's shortcut phase puts a chain of regions along every exact shortest free path (corners
    # rounded 0.2 out); the region path along it must hold that polyline, stretch by stretch, in order.
    scenario, cover, graph = paper
    guides = shortest_free_polylines(scenario, cover)
    for (a, b), polyline in guides.items():
        path = region_path_along(graph, cover.regions, polyline, a, b, endpoints="fixed")
        assert path is not None, (a, b)
        assert path[0] in graph.roi_point_regions[a] and path[-1] in graph.roi_point_regions[b]
        assert all(graph.adjacency[i, j] for i, j in itertools.pairwise(path))
        # every point along the polyline lies in some region of the path, and they come in order
        t = np.linspace(0.0, 1.0, 50)[:, None]
        points = np.vstack([(1 - t) * p + t * q for p, q in itertools.pairwise(polyline)])
        holding = [[k for k, r in enumerate(path) if cover.regions[r].PointInSet(x, 1e-7)] for x in points]
        current = 0
        for now in holding:  # a monotone walk through the path's regions covers the polyline
            later = [k for k in now if k >= current]
            assert later, (a, b)
            current = min(later)
        assert current == len(path) - 1 or cover.regions[path[-1]].PointInSet(polyline[-1], 1e-7)
    # a straight line through an obstacle (opcenter -> a crosses obstacle1) lies in no chain of regions
    straight = np.vstack([cover.roi_points["opcenter"], cover.roi_points["a"]])
    assert region_path_along(graph, cover.regions, straight, "opcenter", "a") is None


def test_two_rooms_connect_through_the_door():
    scenario = two_rooms()
    cover = build_region_cover(scenario)
    graph = build_region_graph(scenario, cover)
    path = hop_count_region_path(graph, "depot", "shop")
    assert len(path) >= 2  # no convex region spans both rooms through a door of width 1
    assert np.array_equal(graph.adjacency, graph.adjacency.T)


def test_rooms_without_a_door_are_not_connected():
    scenario = two_rooms(door=False)
    cover = build_region_cover(scenario)
    with pytest.raises(GeometryError, match="not connected"):
        build_region_graph(scenario, cover)


def test_uncovered_roi_raises():
    scenario = two_rooms()
    cover = build_region_cover(scenario)
    only_depot = replace(cover, regions=cover.regions[:1], seeds=cover.seeds[:1],
                         seed_kinds=cover.seed_kinds[:1])
    with pytest.raises(GeometryError, match="'shop' is not covered"):
        build_region_graph(scenario, only_depot)
