"""A minimum turning radius: the tightened Bezier path meets it, checked by the independent path checks."""

from __future__ import annotations

import pytest

from drake_mapp.exceptions import OptionsError
from drake_mapp.testing.builders import CORRIDOR_GOALS, CORRIDOR_REGIONS, CORRIDOR_START, corridor_scenario
from drake_mapp.trajectory.bezier import BezierOptions, solve_bezier_path
from drake_mapp.trajectory.metrics import evaluate_path, max_curvature
from drake_mapp.trajectory.turning import TighteningOptions, enforce_turning_radius

U_REGIONS, U_GOAL = CORRIDOR_REGIONS["U"], CORRIDOR_GOALS["U"]


def test_turning_radius_is_enforced_by_a_heavier_acceleration_weight():
    radius = 2.5
    plain = solve_bezier_path(U_REGIONS, CORRIDOR_START, U_GOAL, options=BezierOptions(variant="time_scaled"))
    assert max_curvature(plain) > 1 / radius  # the default path turns too tightly
    result = enforce_turning_radius(U_REGIONS, CORRIDOR_START, U_GOAL, radius)
    assert result.satisfied and result.max_curvature <= 1 / radius
    assert len(result.k_acceleration_history) > 1 and result.k_acceleration_history[0] == 0
    quality = evaluate_path(result.path, corridor_scenario("U"), start_roi="start", goal_roi="goal",
                            min_turning_radius=radius)
    assert quality.turning_radius_ok and quality.valid


def test_an_unreachable_radius_is_reported_unmet_with_the_least_curved_path():
    tightening = TighteningOptions(max_iterations=3)
    result = enforce_turning_radius(U_REGIONS, CORRIDOR_START, U_GOAL, 1e3, tightening=tightening)
    assert not result.satisfied and len(result.curvature_history) == 3
    assert result.k_acceleration_history == (0.0, 1.0, 4.0)
    assert result.max_curvature == pytest.approx(min(result.curvature_history))
    assert max_curvature(result.path) == pytest.approx(result.max_curvature)


def test_tightening_that_cannot_tighten_is_refused():
    with pytest.raises(OptionsError, match="growth > 1"):
        TighteningOptions(growth=1.0)
