"""A minimum turning radius for the Bezier QP: re-solve with a heavier acceleration term until it holds.

Curvature is geometric (retiming cannot change it), and the snap term is nearly zero at the optimum (the
pieces come out almost cubic), so a heavier snap weight does nothing (measured). What works is an acceleration
term ``k_acceleration * integral |a|^2``, a curvature proxy at near-constant speed.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
from pydrake.geometry.optimization import HPolyhedron

from drake_mapp.exceptions import OptionsError
from drake_mapp.trajectory.bezier import BezierOptions, solve_bezier_path
from drake_mapp.trajectory.common import Endpoint, SmoothPath


@dataclass(frozen=True)
class TighteningOptions:
    """How :func:`enforce_turning_radius` raises the acceleration weight: ``first_weight`` after the given
    options' weight, then ``growth`` times more each round, for at most ``max_iterations`` solves."""

    first_weight: float = 1.0
    growth: float = 4.0
    max_iterations: int = 8

    def __post_init__(self) -> None:
        if not (self.first_weight > 0 and self.growth > 1 and self.max_iterations >= 1):
            raise OptionsError("tightening needs first_weight > 0, growth > 1 and max_iterations >= 1, got "
                               f"{self.first_weight}, {self.growth} and {self.max_iterations}")


@dataclass(frozen=True)
class TurningRadiusResult:
    """What :func:`enforce_turning_radius` did: the final path, whether it meets the bound, the history."""

    path: SmoothPath
    satisfied: bool
    max_curvature: float
    k_acceleration_history: tuple[float, ...]
    curvature_history: tuple[float, ...]


def enforce_turning_radius(regions: Sequence[HPolyhedron], start: Endpoint, goal: Endpoint,
                           min_turning_radius: float, *, waypoints: np.ndarray | None = None,
                           options: BezierOptions | None = None,
                           tightening: TighteningOptions = TighteningOptions()) -> TurningRadiusResult:
    """Resolve the Bezier QP, tightening until max curvature <= 1 / ``min_turning_radius``.

    Solves with the given weight, then heavier ones (``tightening``). Stops when the bound holds (checked on
    dense samples), the QP fails, or after ``tightening.max_iterations`` solves; ``satisfied`` says honestly
    whether it was met (a region path may not admit the radius at all), and the path is the least curved one.
    """
    from drake_mapp.trajectory.metrics import max_curvature

    options = options or BezierOptions(variant="time_scaled")
    bound = 1.0 / min_turning_radius
    weights, curvatures = [], []
    best, path = None, None
    for _ in range(tightening.max_iterations):
        path = solve_bezier_path(regions, start, goal, waypoints=waypoints, options=options)
        if not path.ok:
            break
        curvature = max_curvature(path)
        weights.append(options.k_acceleration)
        curvatures.append(curvature)
        if best is None or curvature < best[1]:
            best = (path, curvature)
        if curvature <= bound:
            return TurningRadiusResult(path, True, curvature, tuple(weights), tuple(curvatures))
        weight = (tightening.first_weight if options.k_acceleration <= 0
                  else options.k_acceleration * tightening.growth)
        options = replace(options, k_acceleration=weight)
    if best is None:
        return TurningRadiusResult(path, False, float("inf"), tuple(weights), tuple(curvatures))
    return TurningRadiusResult(best[0], False, best[1], tuple(weights), tuple(curvatures))
