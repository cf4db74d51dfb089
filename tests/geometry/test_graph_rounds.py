"""The region graph across the adaptive stage's rounds: built from the overlaps and boxes the cover found as it
grew, and reusing the last round's overlap centres, it is the graph found afresh with Drake's ``IntersectsWith``."""

from __future__ import annotations

import itertools
from dataclasses import replace

import numpy as np
from pydrake.geometry.optimization import VPolytope

from drake_mapp.geometry.graph import build_region_graph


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
