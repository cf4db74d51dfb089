"""The region graph across the adaptive stage's rounds: built from the overlaps and boxes the cover found as it
grew, and reusing the last round's overlap centres, it is the graph found afresh with Drake's ``IntersectsWith``;
the region path along a polyline is that of a brute-force check of every point against every region."""

from __future__ import annotations

import itertools
from dataclasses import replace

import numpy as np
import pytest
from pydrake.geometry.optimization import VPolytope

from drake_mapp.geometry.graph import build_region_graph, endpoint_regions, region_path_along
from drake_mapp.geometry.linear import shortest_free_polylines


def assert_same_graph(graph, other):
    assert np.array_equal(graph.adjacency, other.adjacency) and graph.edges == other.edges
    assert graph.transition_points.keys() == other.transition_points.keys()
    for edge, point in graph.transition_points.items():
        assert np.array_equal(point, other.transition_points[edge]), edge
    assert (graph.roi_region, graph.roi_regions, graph.roi_point_regions) == (
        other.roi_region, other.roi_regions, other.roi_point_regions)
    assert np.array_equal(graph.hops, other.hops) and np.array_equal(graph.centers, other.centers)


def test_the_covers_overlaps_and_boxes_are_drakes(rounds):
    scenario, free_space, _, cover, _ = rounds
    assert len(cover.overlaps) == len(cover.regions) == len(cover.box_low)
    for i, j in itertools.combinations(range(len(cover.regions)), 2):
        meets = cover.regions[i].IntersectsWith(cover.regions[j])
        assert (j in cover.overlaps[i]) == (i in cover.overlaps[j]) == meets, (i, j)
    for region, low, high in zip(cover.regions, cover.box_low, cover.box_high, strict=True):
        vertices = VPolytope(region).vertices().T
        assert np.all(vertices >= low - 1e-12) and np.all(vertices <= high + 1e-12)
        assert np.allclose(vertices.min(axis=0), low) and np.allclose(vertices.max(axis=0), high)
    # without them the graph finds the same overlaps itself
    unknown = replace(cover, overlaps=(), box_low=None, box_high=None)
    assert_same_graph(build_region_graph(scenario, cover, free_space=free_space),
                      build_region_graph(scenario, unknown, free_space=free_space))


def test_the_last_rounds_overlap_centres_give_the_graph_built_afresh(rounds):
    scenario, free_space, first, grown, _ = rounds
    assert len(grown.regions) > len(first.regions)
    assert all(a is b for a, b in zip(first.regions, grown.regions, strict=False))
    previous = build_region_graph(scenario, first, free_space=free_space)
    again = build_region_graph(scenario, grown, free_space=free_space, previous=previous)
    fresh = build_region_graph(scenario, replace(grown, overlaps=(), box_low=None, box_high=None))
    assert_same_graph(again, fresh)
    # a graph of other regions shares none of them: every centre is found again
    assert_same_graph(build_region_graph(scenario, first, previous=again),
                      build_region_graph(scenario, first))


def _along_by_brute_force(graph, regions, polyline, origin, destination, endpoints, spacing=0.1):
    """Every check point against every region, then the greedy walk one point at a time."""
    polyline = np.asarray(polyline, dtype=float)
    spacing = max(spacing, float(np.linalg.norm(np.diff(polyline, axis=0), axis=1).sum()) / 1_000)
    points = []
    for start, end in itertools.pairwise(polyline):
        steps = max(1, int(np.ceil(np.linalg.norm(end - start) / spacing)))
        points += [(1 - t) * start + t * end for t in np.linspace(0.0, 1.0, steps + 1)[:-1]]
    points.append(polyline[-1])
    points = np.array(points)
    inside = np.column_stack([np.all(points @ region.A().T <= region.b() + 1e-9, axis=1) for region in regions])

    def reach(k, r):  # the last point of the run of points in region r from point k (-1: k not in r)
        if not inside[k, r]:
            return -1
        out = np.flatnonzero(~inside[k:, r])
        return k + int(out[0]) - 1 if len(out) else len(points) - 1

    path, position, allowed = [], 0, list(endpoint_regions(graph, origin, endpoints))
    while True:
        best = max(allowed, key=lambda r: (reach(position, r), -r))
        if reach(position, best) <= position and position < len(points) - 1:
            return None
        if path and not graph.adjacency[path[-1], best]:
            return None
        path.append(best)
        position = reach(position, best)
        if position >= len(points) - 1:
            break
        allowed = range(len(regions))
    return tuple(path) if path[-1] in endpoint_regions(graph, destination, endpoints) else None


@pytest.mark.parametrize("endpoints", ["fixed", "free"])
def test_the_region_path_along_a_polyline_is_the_brute_force_ones(paper, endpoints):
    scenario, cover, graph = paper
    polylines = shortest_free_polylines(scenario, cover)
    straight = {pair: np.vstack([cover.roi_points[pair[0]], cover.roi_points[pair[1]]]) for pair in polylines}
    found = 0
    for (a, b), polyline in itertools.chain(polylines.items(), straight.items()):
        expected = _along_by_brute_force(graph, cover.regions, polyline, a, b, endpoints)
        assert region_path_along(graph, cover.regions, polyline, a, b, endpoints=endpoints) == expected, (a, b)
        found += expected is not None
    assert found >= len(polylines)  # the shortest paths all have one; some straight lines cross obstacles
