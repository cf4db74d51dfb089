"""Linear paths across the adaptive stage's rounds: with the programs of the last round kept
(:class:`~drake_mapp.geometry.linear.SolvedPrograms`), the table is the one solved afresh, and no program is
solved twice."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from drake_mapp.geometry import linear
from drake_mapp.geometry.graph import build_region_graph
from drake_mapp.geometry.linear import SolvedPrograms, build_distance_table


@pytest.fixture
def solves(monkeypatch):
    """How many linear programs are solved."""
    count = [0]
    real = linear.solve_linear_path

    def counted(*args, **kwargs):
        count[0] += 1
        return real(*args, **kwargs)

    monkeypatch.setattr(linear, "solve_linear_path", counted)
    return count


def assert_same_table(table, other):
    assert table.paths.keys() == other.paths.keys()
    for pair, path in table.paths.items():
        again = other.paths[pair]
        assert (path.length, path.region_path, path.hop_count_region_path) == (
            again.length, again.region_path, again.hop_count_region_path), pair
        assert np.array_equal(path.waypoints, again.waypoints), pair


def test_a_grown_cover_reuses_the_last_rounds_programs_and_gives_the_same_table(rounds, solves):
    scenario, free_space, first, grown, _ = rounds
    guides = {pair: [path] for pair, path in free_space.guides.items()}
    first_graph = build_region_graph(scenario, first, free_space=free_space)
    grown_graph = build_region_graph(scenario, grown, free_space=free_space)
    fresh = build_distance_table(scenario, grown, grown_graph, guides=guides)
    afresh = solves[0]
    solved = SolvedPrograms()
    build_distance_table(scenario, first, first_graph, guides=guides, solved=solved)
    before = solves[0]
    kept = build_distance_table(scenario, grown, grown_graph, guides=guides, solved=solved)
    assert_same_table(kept, fresh)
    assert solves[0] - before < afresh  # the region paths of the first round were not solved again
    again = solves[0]
    assert_same_table(build_distance_table(scenario, grown, grown_graph, guides=guides, solved=solved), fresh)
    assert solves[0] == again  # the same cover: nothing solved


def test_a_cover_that_does_not_extend_the_last_one_is_solved_afresh(rounds, solves):
    scenario, free_space, first, grown, _ = rounds
    solved = SolvedPrograms()
    graph = build_region_graph(scenario, grown, free_space=free_space)
    build_distance_table(scenario, grown, graph, solved=solved)
    # the same regions in another order: the region indices name other regions now
    shuffled = replace(grown, regions=grown.regions[::-1], overlaps=(), box_low=None, box_high=None)
    other_graph = build_region_graph(scenario, shuffled, free_space=free_space)
    before = solves[0]
    kept = build_distance_table(scenario, shuffled, other_graph, solved=solved)
    assert solves[0] > before
    assert_same_table(kept, build_distance_table(scenario, shuffled, other_graph))
    # other free points (the same regions): solved again too
    moved = replace(grown, roi_points={name: point + 1e-3 for name, point in grown.roi_points.items()})
    build_distance_table(scenario, grown, graph, solved=solved)
    assert len(solved) > 0
    solved.attach(moved)
    assert len(solved) == 0
