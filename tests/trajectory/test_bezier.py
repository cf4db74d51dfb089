"""The Bezier QP: exact algebra, paths that the independent checks accept, the paper's and time-scaled variants."""

from __future__ import annotations

import numpy as np
import pytest

from drake_mapp.testing.builders import CORRIDOR_GOALS, CORRIDOR_REGIONS, CORRIDOR_START, corridor_scenario
from drake_mapp.trajectory.bezier import BezierOptions, solve_bezier_path
from drake_mapp.trajectory.common import (
    BezierSegment,
    SmoothPath,
    hpolyhedron_box,
    power_to_bezier_matrix,
    squared_derivative_integral_matrix,
)
from drake_mapp.trajectory.metrics import evaluate_path, max_curvature, path_length, snap_integral

L_REGIONS, U_REGIONS = CORRIDOR_REGIONS["L"], CORRIDOR_REGIONS["U"]
START = CORRIDOR_START
L_GOAL, U_GOAL = CORRIDOR_GOALS["L"], CORRIDOR_GOALS["U"]
CASES = [("L", L_REGIONS, L_GOAL), ("U", U_REGIONS, U_GOAL)]


def test_snap_matrix_matches_hand_computed_integral():
    # x(t) = (t / T)^4 on [0, T]: the snap is 24 / T^4, its squared integral 576 / T^7.
    for duration in (1.0, 2.0, 0.5):
        points = power_to_bezier_matrix(4) @ np.array([0, 0, 0, 0, 1.0])
        matrix = squared_derivative_integral_matrix(4, 4, duration)
        assert points @ matrix @ points == pytest.approx(576 / duration**7)
        path = SmoothPath("hand", "optimal", (BezierSegment(duration, np.c_[points, 0 * points]),), "-", 0.0)
        assert snap_integral(path) == pytest.approx(576 / duration**7)


def test_one_segment_qp_matches_hand_computed_optimum():
    # One free box: the best curve is the straight line at constant speed (snap 0, integral |v|^2 = |goal|^2),
    # so the objective is 25 and the control points are evenly spaced on the line.
    path = solve_bezier_path([hpolyhedron_box([-10, -10], [10, 10])], np.zeros(2), np.array([3.0, 4.0]))
    assert path.status == "optimal"
    assert path.cost == pytest.approx(25.0, rel=1e-6)
    expected = np.outer(np.linspace(0, 1, 5), [3.0, 4.0])
    np.testing.assert_allclose(path.segments[0].control_points, expected, atol=1e-5)
    assert snap_integral(path) == pytest.approx(0.0, abs=1e-6)


@pytest.mark.parametrize("variant", ["paper", "time_scaled"])
@pytest.mark.parametrize("kind, regions, goal", CASES)
def test_path_is_valid_by_the_independent_checks(variant, kind, regions, goal):
    scenario = corridor_scenario(kind)
    path = solve_bezier_path(regions, START, goal, options=BezierOptions(variant=variant))
    assert path.status == "optimal" and len(path.segments) == len(regions)
    quality = evaluate_path(path, scenario, start_roi="start", goal_roi="goal")
    assert quality.obstacle_free and quality.clearance > 0.05
    assert quality.inside_bounds and quality.starts_in_roi and quality.ends_in_roi
    assert quality.c2_continuous, quality.max_joint_jump
    trajectory = path.trajectory
    np.testing.assert_allclose(trajectory.value(trajectory.start_time()).ravel(), START, atol=1e-6)
    np.testing.assert_allclose(trajectory.value(trajectory.end_time()).ravel(), goal, atol=1e-6)
    for segment, region in zip(path.segments, regions, strict=True):  # convex hull property's premise
        assert all(region.PointInSet(p, 1e-6) for p in segment.control_points)


def test_time_scaled_uses_the_linear_path_lengths_and_stays_c2_in_time():
    linear = BezierOptions(variant="time_scaled", durations_from="linear")
    waypoints = np.array([START, [9.0, 1.0], [9.0, 9.0], U_GOAL])  # segment lengths 8, 8, 8 -> equal
    path = solve_bezier_path(U_REGIONS, START, U_GOAL, waypoints=waypoints, options=linear)
    np.testing.assert_allclose(path.durations, [1, 1, 1])
    skewed = np.array([START, [9.0, 1.0], [9.0, 6.0], U_GOAL])  # 8, 5, 8.5: the middle segment is shorter
    path = solve_bezier_path(U_REGIONS, START, U_GOAL, waypoints=skewed, options=linear)
    assert path.durations[1] < path.durations[0] and path.durations.mean() == pytest.approx(1.0)
    assert evaluate_path(path, corridor_scenario("U"), start_roi="start", goal_roi="goal").c2_continuous


def test_time_scaled_takes_durations_from_the_paper_variants_arc_lengths():
    from drake_mapp.trajectory.metrics import segment_lengths

    paper = solve_bezier_path(U_REGIONS, START, U_GOAL)
    path = solve_bezier_path(U_REGIONS, START, U_GOAL,
                             options=BezierOptions(variant="time_scaled", durations_from="paper_arcs"))
    lengths = segment_lengths(paper)
    np.testing.assert_allclose(path.durations, lengths / lengths.mean())
    quality = evaluate_path(path, corridor_scenario("U"), start_roi="start", goal_roi="goal")
    assert quality.valid and path_length(path) <= path_length(paper) + 1e-6


def test_degree_4_c2_is_stiff_and_degree_5_frees_it():
    # A short middle segment: degree 4 pins its middle control point from both joints (C2 fixes three
    # control points at each end), so the QP is infeasible; degree 5 leaves room.
    durations = (1.0, 0.5, 1.0)
    stiff = solve_bezier_path(U_REGIONS, START, U_GOAL, options=BezierOptions(durations=durations))
    assert stiff.status == "failed"
    path = solve_bezier_path(U_REGIONS, START, U_GOAL, options=BezierOptions(durations=durations, degree=5))
    assert path.status == "optimal"
    assert evaluate_path(path, corridor_scenario("U"), start_roi="start", goal_roi="goal").c2_continuous


def test_set_endpoints_degrees_and_retiming():
    start_set, goal_set = hpolyhedron_box([0.5, 0.5], [1.5, 1.5]), hpolyhedron_box([0.5, 8.5], [1.5, 9.5])
    path = solve_bezier_path(U_REGIONS, start_set, goal_set, options=BezierOptions(degree=(5, 4, 6)))
    assert [s.degree for s in path.segments] == [5, 4, 6]
    assert start_set.PointInSet(path.segments[0].control_points[0], 1e-6)
    assert goal_set.PointInSet(path.segments[-1].control_points[-1], 1e-6)
    slow = path.retimed(100.0)
    assert slow.total_duration_s == pytest.approx(100.0)
    assert path_length(slow) == pytest.approx(path_length(path))
    assert max_curvature(slow) == pytest.approx(max_curvature(path), rel=1e-6)
    assert evaluate_path(slow, corridor_scenario("U"), start_roi="start", goal_roi="goal").c2_continuous


def test_disjoint_regions_fail_honestly():
    regions = [hpolyhedron_box([0, 0], [1, 1]), hpolyhedron_box([5, 5], [6, 6])]
    path = solve_bezier_path(regions, np.array([0.5, 0.5]), np.array([5.5, 5.5]))
    assert path.status == "failed" and not path.ok and path.message
