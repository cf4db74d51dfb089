"""A flight's smooth path and the flight back: the reversed Bezier path is the curve flown backwards (positions
mirrored in time, the same length and regions), and it is what solving the flight back gives, up to the solver's
tolerance; it is used only where that holds."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from drake_mapp.geometry.graph import build_region_graph
from drake_mapp.geometry.linear import build_distance_table
from drake_mapp.mission.options import MissionOptions
from drake_mapp.mission.paths import flown_back, solve_smooth_path
from drake_mapp.trajectory.metrics import path_length


@pytest.fixture(scope="module")
def flights(paper_cover):
    scenario, cover = paper_cover
    table = build_distance_table(scenario, cover, build_region_graph(scenario, cover))
    return cover, table


@pytest.mark.parametrize("pair", [("opcenter", "e"), ("a", "c"), ("d", "b")])
def test_the_flight_back_reversed_is_the_flight_back_solved(flights, pair):
    cover, table = flights
    options = MissionOptions()
    there = solve_smooth_path(table.paths[pair], cover, options=options)
    back = solve_smooth_path(table.paths[pair[::-1]], cover, options=options)
    reversed_path = flown_back({pair: there}, pair[::-1], options)
    assert reversed_path is not None and reversed_path.ok
    assert reversed_path.region_path == back.region_path == tuple(there.region_path[::-1])
    # the curve flown backwards: x_back(t) = x(T - t), evaluated on Drake's trajectories
    total = there.total_duration_s
    times = np.linspace(0.0, total, 201)
    forwards = np.array([there.trajectory.value(total - t).ravel() for t in times])
    backwards = np.array([reversed_path.trajectory.value(t).ravel() for t in times])
    np.testing.assert_allclose(backwards, forwards, atol=1e-12)
    assert path_length(reversed_path) == pytest.approx(path_length(there), rel=1e-12)
    # and the optimum of the flight back, to the solver's tolerance
    assert path_length(reversed_path) == pytest.approx(path_length(back), rel=1e-7)
    solved = np.vstack([s.control_points for s in back.segments])
    np.testing.assert_allclose(np.vstack([s.control_points for s in reversed_path.segments]), solved, atol=1e-3)


def test_no_reversal_where_it_need_not_be_the_optimum(flights):
    cover, table = flights
    pair = ("a", "c")
    there = solve_smooth_path(table.paths[pair], cover, options=MissionOptions())
    known = {pair: there}
    assert flown_back(known, ("c", "a"), MissionOptions(method="gcs")) is None
    assert flown_back(known, ("c", "a"), MissionOptions(method="misocp")) is None
    fixed = MissionOptions(bezier=replace(MissionOptions().bezier, durations=(1.0,) * len(there.segments)))
    assert flown_back(known, ("c", "a"), fixed) is None
    assert flown_back(known, ("e", "a"), MissionOptions()) is None  # the flight back is not solved
