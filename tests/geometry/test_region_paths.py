"""Region paths: the regions along a polyline are those a brute-force check of every point against every region
gives; the candidates come out in order of their estimated length, each estimate recomputed here."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from drake_mapp.geometry.linear import shortest_free_polylines
from drake_mapp.geometry.region_paths import (
    _estimated_paths,
    candidate_region_paths,
    endpoint_regions,
    region_path_along,
)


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


@pytest.mark.parametrize("endpoints", ["fixed", "free"])
def test_candidates_come_in_order_of_their_estimated_length(paper, endpoints):
    _, cover, graph = paper
    for a, b in itertools.permutations(["opcenter", "a", "c", "e"], 2):
        found = list(itertools.islice(_estimated_paths(graph, a, b, endpoints, 20_000, 3), 6))
        assert found, (a, b)
        costs = [cost for cost, _ in found]
        assert costs == sorted(costs)
        for cost, path in found:
            assert len(set(path)) == len(path) and all(graph.adjacency[i, j] for i, j in itertools.pairwise(path))
            assert path[0] in endpoint_regions(graph, a, endpoints)
            assert path[-1] in endpoint_regions(graph, b, endpoints)
            corners = [graph.roi_points[a], *(graph.transition_points[e] for e in itertools.pairwise(path)),
                       graph.roi_points[b]]
            assert cost == pytest.approx(sum(math.dist(p, q) for p, q in itertools.pairwise(corners)), rel=1e-12)
        candidates = candidate_region_paths(graph, a, b, endpoints=endpoints, count=3)
        assert list(candidates[1:]) == [p for _, p in found if p != candidates[0]][:len(candidates) - 1]
