"""The exact Bezier algebra against numbers computed another way (quadrature of sampled Bernstein sums, Drake's
own derivatives), the segments <-> Drake trajectory round trip, retiming, and the preconditions every method
checks."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.solvers import GurobiSolver, MosekSolver
from pydrake.trajectories import BezierCurve, CompositeTrajectory, PiecewisePolynomial

from drake_mapp.exceptions import GeometryError, SolverFailure
from drake_mapp.trajectory.common import (
    BezierSegment,
    SmoothPath,
    bernstein_gram,
    bernstein_values,
    check_inputs,
    derivative_matrix,
    end_derivative_rows,
    failed_path,
    hpolyhedron_box,
    make_solver,
    power_to_bezier_matrix,
    segments_to_trajectory,
    squared_derivative_integral_matrix,
    trajectory_to_segments,
)

S = np.linspace(0.0, 1.0, 20_001)


def _integral(values: np.ndarray) -> float:
    """Trapezoid rule over S (columns: sample points)."""
    return float(np.sum((values[..., 1:] + values[..., :-1]) * np.diff(S)) / 2)


@pytest.mark.parametrize("degree", [1, 3, 5])
def test_the_gram_matrix_is_the_integral_of_bernstein_products(degree):
    values = bernstein_values(degree, S).T  # (n + 1, samples)
    assert np.allclose(values.sum(axis=0), 1.0)  # a partition of unity
    numeric = np.array([[_integral(values[i] * values[j]) for j in range(degree + 1)] for i in range(degree + 1)])
    np.testing.assert_allclose(bernstein_gram(degree), numeric, atol=1e-8)


def test_derivative_and_end_rows_match_drakes_bezier_derivatives():
    rng = np.random.default_rng(0)
    points = rng.normal(size=(6, 2))  # degree 5, 2D
    duration = 2.5
    curve = BezierCurve(0.0, duration, points.T)
    for order in (1, 2, 3):
        derived = (derivative_matrix(5, order) @ points) / duration**order
        drake = np.array(curve.MakeDerivative(order).control_points()).T
        np.testing.assert_allclose(derived, drake, atol=1e-9)
        for at_end, t in ((False, 0.0), (True, duration)):
            np.testing.assert_allclose(end_derivative_rows(5, order, duration, at_end) @ points,
                                       curve.EvalDerivative(t, order).ravel(), atol=1e-9)
    assert not derivative_matrix(2, 3).any() and not squared_derivative_integral_matrix(2, 3, 1.0).any()


def test_the_squared_derivative_integral_matches_quadrature_of_the_curve():
    rng = np.random.default_rng(1)
    points = rng.normal(size=(5, 1))
    duration = 1.7
    curve = BezierCurve(0.0, duration, points.T)
    for order in (1, 2):
        second = np.array([curve.EvalDerivative(s * duration, order).ravel() for s in S]).T  # d/dt
        numeric = _integral(second**2) * duration  # dt = T ds
        exact = float(points[:, 0] @ squared_derivative_integral_matrix(4, order, duration) @ points[:, 0])
        assert exact == pytest.approx(numeric, rel=1e-6)


def test_power_to_bezier_gives_the_same_polynomial():
    coefficients = np.array([0.5, -1.0, 2.0, 3.0])  # 0.5 - s + 2 s^2 + 3 s^3
    control = power_to_bezier_matrix(3) @ coefficients
    polynomial = np.polynomial.polynomial.polyval(S, coefficients)
    np.testing.assert_allclose(bernstein_values(3, S) @ control, polynomial, atol=1e-12)


def test_segments_round_trip_through_a_drake_trajectory_and_retime():
    segments = (BezierSegment(1.0, np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 1.0]])),
                BezierSegment(2.0, np.array([[2.0, 1.0], [3.0, 2.0], [3.0, 4.0]])))
    trajectory = segments_to_trajectory(segments)
    assert trajectory.start_time() == 0.0 and trajectory.end_time() == 3.0
    np.testing.assert_allclose(trajectory.value(1.0).ravel(), [2.0, 1.0])
    back = trajectory_to_segments(trajectory)
    for before, after in zip(segments, back, strict=True):
        assert after.duration_s == pytest.approx(before.duration_s)
        np.testing.assert_allclose(after.control_points, before.control_points)
    path = SmoothPath("hand", "optimal", segments, "-", 0.0)
    slow = path.retimed(6.0)
    assert slow.total_duration_s == pytest.approx(6.0) and list(slow.durations) == pytest.approx([2.0, 4.0])
    np.testing.assert_allclose(slow.trajectory.value(2.0).ravel(), path.trajectory.value(1.0).ravel())
    with pytest.raises(ValueError, match="total_duration_s"):
        path.retimed(0.0)
    failed = failed_path("hand", "-", 0.0, "no luck")
    assert failed.retimed(5.0) is failed and failed.message == "no luck" and not failed.ok
    polynomial = CompositeTrajectory([PiecewisePolynomial.FirstOrderHold([0.0, 1.0], np.eye(2))])
    with pytest.raises(TypeError, match="not a BezierCurve"):
        trajectory_to_segments(polynomial)


def test_check_inputs_names_what_is_wrong():
    box = hpolyhedron_box([0, 0], [1, 1])
    far = hpolyhedron_box([5, 5], [6, 6])
    assert check_inputs([box], np.array([0.5, 0.5]), np.array([1.0, 1.0])) == 2
    assert check_inputs([box], np.array([0.5, 0.5]), hpolyhedron_box([0.5, 0.5], [2, 2])) == 2
    cases = [
        (([], np.zeros(2), np.zeros(2)), "region path is empty"),
        (([box, hpolyhedron_box([0, 0, 0], [1, 1, 1])], np.zeros(2), np.zeros(2)), "same dimension"),
        (([box], np.array([2.0, 0.5]), np.zeros(2)), r"start point \[2.0, 0.5\] is not inside"),
        (([box], np.zeros(2), np.zeros(3)), r"goal point must have shape \(2,\)"),
        (([box], far, np.zeros(2)), "start set does not meet"),
        (([box], np.zeros(2), hpolyhedron_box([0, 0, 0], [1, 1, 1])), "goal set has dimension 3"),
    ]
    for arguments, message in cases:
        with pytest.raises(GeometryError, match=message):
            check_inputs(*arguments)


def test_make_solver_names_the_stage_when_a_solver_is_missing():
    assert make_solver("clarabel").solver_id().name() == "Clarabel"
    missing = next((name for name, solver in (("gurobi", GurobiSolver()), ("mosek", MosekSolver()))
                    if not (solver.available() and solver.enabled())), None)
    if missing is None:
        pytest.skip("Gurobi and Mosek are both licensed here")
    with pytest.raises(SolverFailure, match="smooth path: .* not available or not licensed"):
        make_solver(missing)


def test_evenly_sampled_points_are_the_trajectory_at_evenly_spaced_times():
    from drake_mapp.trajectory.common import evenly_sampled

    segments = (BezierSegment(2.0, np.array([[0.0, 0.0], [1.0, 2.0], [3.0, 2.0]])),
                BezierSegment(1.0, np.array([[3.0, 2.0], [4.0, 2.0], [4.0, 0.0]])))
    trajectory = segments_to_trajectory(segments)
    points = evenly_sampled(trajectory, 7)
    assert points.shape == (7, 2)
    expected = [trajectory.value(t).ravel() for t in np.linspace(0.0, 3.0, 7)]  # Drake, one time at a time
    assert np.allclose(points, expected, atol=1e-12)
    assert np.allclose(points[0], [0.0, 0.0]) and np.allclose(points[-1], [4.0, 0.0])
