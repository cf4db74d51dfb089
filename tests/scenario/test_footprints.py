"""Footprints (drake_mapp.scenario.footprints): which YAML obstacles are footprints, a footprint checked as a
simple polygon with its holes, its convex pieces (2D polygons or 3D prisms) that together are exactly the
footprint, and the polygons the independent checks measure against. Expected areas are worked by hand and the
pieces are measured with Shapely, apart from the decomposition."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from shapely.geometry import Polygon

from drake_mapp.exceptions import ScenarioError
from drake_mapp.scenario import scenario_from_dict
from drake_mapp.scenario.field_checks import Checker, Invalid
from drake_mapp.scenario.footprints import (
    footprint_obstacles,
    footprint_polygon,
    obstacle_footprint,
    original_polygons,
    written_as_polygon,
)
from drake_mapp.scenario.schema import Footprint

#: An L of area 10*4 + 4*6 = 64 (corners counter-clockwise), and a 10 x 10 court with a 2 x 2 hole (area 96).
ELL = [[0, 0], [10, 0], [10, 4], [4, 4], [4, 10], [0, 10]]
COURT = [[0, 0], [10, 0], [10, 10], [0, 10]]
HOLE = [[4, 4], [4, 6], [6, 6], [6, 4]]


def checker() -> Checker:
    return Checker("test.yaml", [])


def is_convex_polygon(vertices: np.ndarray) -> bool:
    polygon = Polygon(vertices)
    return polygon.is_valid and polygon.area > 0 and polygon.convex_hull.area == pytest.approx(polygon.area)


def test_a_footprint_polygon_keeps_its_holes():
    polygon = footprint_polygon(Footprint("court", np.array(COURT, float), (np.array(HOLE, float),)))
    assert polygon.area == pytest.approx(96.0)
    assert len(polygon.interiors) == 1
    assert not polygon.contains(shapely.Point(5, 5)) and polygon.contains(shapely.Point(2, 2))


@pytest.mark.parametrize("data, dimension, expected", [
    ({"vertices": COURT}, 2, False),                      # convex: an ordinary obstacle
    ({"vertices": ELL}, 2, True),                         # non-convex: a footprint
    ({"vertices": COURT, "holes": [HOLE]}, 2, True),      # convex with holes: a footprint
    ({"vertices": ELL}, 3, False),                        # 3D: always convex (its hull)
    ({"box": {"min": [0, 0], "max": [1, 1]}}, 2, False),  # a box is convex
    ({"vertices": [["a", 0], [1, 0], [1, 1]]}, 2, False),  # not numbers: the convex shape check reports it
    ({"vertices": [[0, 0], [1, 0]]}, 2, False),           # too few: the convex shape check reports it
    ({"vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0]]}, 2, False),  # 3D points in 2D: reported there too
    ({"vertices": [[0, 0], [10**400, 1], [1, 0], [0, 1]]}, 2, False),  # beyond a float: the magnitude check
])
def test_which_yaml_obstacles_are_footprints(data, dimension, expected):
    assert written_as_polygon(data, dimension) is expected


def test_a_crossed_obstacle_with_a_coordinate_beyond_a_float_is_a_scenario_error_naming_it():
    data = {"dimension": 2, "bounds": {"min": [0, 0], "max": [10, 10]},
            "obstacles": [{"name": "bowtie", "vertices": [[1, 1], [10**400, 2], [2, 1], [1, 2]]}],
            "regions_of_interest": {"a": {"kind": "start", "vertices": [[8, 8], [9, 8], [9, 9], [8, 9]]}},
            "vehicles": [{"name": "uav", "start": "a", "finish": "a"}], "packages": []}
    with pytest.raises(ScenarioError, match=r"obstacles\[0\]\.vertices\[1\]\[0\].*large"):
        scenario_from_dict(data)


def test_an_obstacle_footprint_is_a_simple_polygon_with_its_holes_inside():
    check = checker()
    footprint = obstacle_footprint(check, "court", np.array(COURT, float), [HOLE], "obstacles[0]")
    assert not check.problems
    assert (footprint.name, footprint.kind, footprint.source) == ("court", "obstacle", "obstacles[0]")
    assert np.array_equal(footprint.exterior, COURT) and np.array_equal(footprint.holes[0], HOLE)
    assert footprint_polygon(footprint).area == pytest.approx(96.0)
    assert obstacle_footprint(check, "ell", np.array(ELL, float), None, "obstacles[1]").holes == ()


@pytest.mark.parametrize("vertices, holes, field, reason", [
    ([[0, 0], [10, 10], [10, 0], [0, 10]], None, "obstacles[0].vertices", "not a simple polygon (no area)"),
    ([[0, 0], [10, 10], [10, 0], [0, 5]], None, "obstacles[0].vertices", "not a simple polygon (Self-intersection"),
    (COURT, [[[8, 8], [12, 8], [12, 12], [8, 12]]], "obstacles[0].vertices", "not a simple polygon ("),
    (COURT, [[[4, 4], [6, 6]]], "obstacles[0].holes[0].vertices", "at least 3 vertices"),
    (COURT, "not a list", "obstacles[0].holes", "list"),
])
def test_a_broken_obstacle_footprint_names_its_field_and_why(vertices, holes, field, reason):
    check = checker()
    with pytest.raises(Invalid):
        obstacle_footprint(check, "bad", np.array(vertices, float), holes, "obstacles[0]")
    assert [p.field for p in check.problems] == [field]
    assert reason in check.problems[0].expected


@pytest.mark.parametrize("exterior, holes, area", [(ELL, (), 64.0), (COURT, (HOLE,), 96.0)])
def test_the_convex_pieces_are_exactly_the_footprint(exterior, holes, area):
    footprint = Footprint("f", np.array(exterior, float), tuple(np.array(h, float) for h in holes))
    pieces = footprint_obstacles(footprint)
    assert len(pieces) >= 2  # neither an L nor a court with a hole is one convex piece
    assert [p.name for p in pieces] == [f"f_p{j}" for j in range(len(pieces))]
    assert all(p.footprint == "f" and p.vertices.shape[1] == 2 for p in pieces)
    assert all(is_convex_polygon(p.vertices) for p in pieces)
    polygons = [Polygon(p.vertices) for p in pieces]
    assert sum(p.area for p in polygons) == pytest.approx(area)  # no overlap ...
    union = shapely.unary_union(polygons)
    expected = Polygon(exterior, list(holes))
    assert union.symmetric_difference(expected).area == pytest.approx(0.0, abs=1e-9)  # ... and no gap


def test_in_three_dimensions_the_pieces_are_prisms_from_the_ground_to_the_top():
    footprint = Footprint("ell", np.array(ELL, float))
    flat = footprint_obstacles(footprint)
    prisms = footprint_obstacles(footprint, top=12.5)
    assert [p.name for p in prisms] == [p.name for p in flat]
    for piece, prism in zip(flat, prisms, strict=True):
        count = len(piece.vertices)
        assert prism.vertices.shape == (2 * count, 3)
        assert np.array_equal(prism.vertices[:count, :2], piece.vertices)
        assert np.array_equal(prism.vertices[count:, :2], piece.vertices)
        assert set(prism.vertices[:count, 2]) == {0.0} and set(prism.vertices[count:, 2]) == {12.5}


def test_an_invalid_footprint_cannot_be_cut():
    with pytest.raises(ValueError):
        footprint_obstacles(Footprint("bow", np.array([[0, 0], [10, 10], [10, 0], [0, 10]], float)))


def test_the_checks_measure_the_footprints_and_the_convex_obstacles_never_the_pieces():
    data = {"bounds": {"min": [0, 0], "max": [40, 20]},
            "obstacles": [{"name": "ell", "vertices": ELL},
                          {"name": "court", "vertices": [[x + 20, y] for x, y in COURT], "holes": [
                              [[x + 20, y] for x, y in HOLE]]},
                          {"name": "post", "box": {"min": [12, 12], "max": [14, 15]}}],
            "regions_of_interest": {"depot": {"kind": "depot", "box": {"min": [35, 15], "max": [37, 17]}},
                                    "a": {"kind": "customer", "box": {"min": [1, 15], "max": [3, 17]}}},
            "vehicles": [{"name": "q", "start": "depot", "finish": "depot", "speed": 1, "energy_capacity": 100,
                          "initial_energy": 100, "energy_per_length": 1, "recharge_rate": 1}]}
    scenario = scenario_from_dict(data)
    assert len(scenario.obstacles) > 3  # the planner sees the pieces
    polygons = original_polygons(scenario)
    assert sorted(round(p.area, 9) for p in polygons) == [6.0, 64.0, 96.0]  # the post is 2 x 3
    court = next(p for p in polygons if p.area == pytest.approx(96.0))
    assert len(court.interiors) == 1 and not court.contains(shapely.Point(25, 5))
