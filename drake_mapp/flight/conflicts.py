"""Conflicts between flying vehicles: the closest approach of two timed flights, with a certified bound.

Takes two flights (:class:`Flight`: a vehicle, a start time and a Drake trajectory of ``BezierCurve`` pieces
timed from 0, built by :func:`flight_of` from a navigate action), the separation they need and a tolerance;
gives an :class:`Approach`: when they come closest while both fly, how close, and a lower bound that holds for
the continuous curves (None when they do not fly at the same time).

Closest approach of two flights: a branch and bound in time over the window both fly. On an interval whose
ends have offsets ``r_a, r_b`` (first minus second), the distance stays above two certified bounds built from
the Bezier control points (convex hull property): ``(|r_a| + |r_b| - v * width) / 2`` with ``v`` the two speed
bounds summed (largest derivative control points), and the chord's distance from 0 less ``a * width^2 / 8``
with ``a`` the acceleration bounds summed (second derivative control points; plus ``width / 4`` times any jump of
velocity at a joint). The second bound keeps the search short for vehicles flying together. Intervals that
might hold a distance more than ``tolerance`` below the best sample are split until none is left; the best
sample is then polished by a bounded scalar minimisation. A conflict is a certified lower bound below the
separation, so a pair called clear is clear for the continuous curves.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from drake_mapp.activity.schedule import TIME_TOLERANCE, ScheduledAction


@dataclass(frozen=True)
class Approach:
    """The closest approach of two flights while both are in the air."""

    first: int
    second: int
    """Schedule indices of the two navigate actions."""
    first_vehicle: str
    second_vehicle: str
    time_s: float
    """Mission time of the closest approach."""
    distance: float
    """Distance at ``time_s`` (an attained value: the true minimum is at most this)."""
    lower_bound: float
    """Certified: the distance never falls below this while both fly."""
    required: float

    @property
    def margin(self) -> float:
        return self.distance - self.required

    @property
    def conflict(self) -> bool:
        return self.lower_bound < self.required



@dataclass(frozen=True)
class Flight:
    """One navigate action in the air: from ``start`` for ``duration`` seconds along ``trajectory``."""

    index: int
    vehicle: str
    start: float
    duration: float
    trajectory: object
    max_speed: float
    """A bound on the speed: the largest derivative control point of the pieces (convex hull property)."""
    max_acceleration: float
    """Likewise for the acceleration."""
    velocity_jumps: float
    """The sum over the joints of the jump in velocity (0 for a C1 path; solver round-off otherwise)."""
    breaks: np.ndarray
    """Piece start times from the flight's start, then its duration."""
    boxes: np.ndarray
    """Per piece, the box ``[lower, upper]`` of its control points (it holds the piece: convex hull property)."""

    @property
    def end(self) -> float:
        return self.start + self.duration

    def positions(self, times: np.ndarray) -> np.ndarray:
        local = np.clip(np.asarray(times, dtype=float) - self.start, 0.0, self.duration)
        return np.asarray(self.trajectory.vector_values(local)).T

    def box(self, lower: float, upper: float) -> np.ndarray:
        """A box holding the flight over mission times [lower, upper]."""
        first = max(0, int(np.searchsorted(self.breaks, lower - self.start, side="right")) - 1)
        last = max(first + 1, int(np.searchsorted(self.breaks, upper - self.start, side="left")))
        pieces = self.boxes[first:last]
        return np.stack([pieces[:, 0].min(axis=0), pieces[:, 1].max(axis=0)])


def flight_of(index: int, action: ScheduledAction, trajectory) -> Flight:
    """The flight of navigate ``index`` of a schedule, with the bounds of its pieces."""
    speeds, accelerations, breaks, boxes, velocity_jump = [0.0], [0.0], [], [], 0.0
    previous_velocity = None
    for i in range(trajectory.get_number_of_segments()):
        piece = trajectory.segment(i)
        if not hasattr(piece, "MakeDerivative") or not hasattr(piece, "control_points"):
            raise TypeError(f"flight trajectories must be Bezier pieces, not {type(piece).__name__}")
        points = np.asarray(piece.control_points())
        breaks.append(piece.start_time() - trajectory.start_time())
        boxes.append(np.stack([points.min(axis=1), points.max(axis=1)]))
        if piece.end_time() - piece.start_time() > 0 and points.shape[1] > 1:
            velocity = np.asarray(piece.MakeDerivative().control_points())
            speeds.append(float(np.linalg.norm(velocity, axis=0).max()))
            if points.shape[1] > 2:
                acceleration = np.asarray(piece.MakeDerivative(2).control_points())
                accelerations.append(float(np.linalg.norm(acceleration, axis=0).max()))
            if previous_velocity is not None:
                velocity_jump += float(np.linalg.norm(velocity[:, 0] - previous_velocity))
            previous_velocity = velocity[:, -1]
    breaks.append(trajectory.end_time() - trajectory.start_time())
    return Flight(index, action.vehicle, action.start, action.duration, trajectory, max(speeds),
                   max(accelerations), velocity_jump, np.array(breaks), np.array(boxes))


def closest_approach(first: Flight, second: Flight, required: float, *, tolerance: float = 1e-3,
                     max_samples: int = 200_000, search: bool = False) -> Approach | None:
    """The closest approach of two flights over the time both fly (None if they do not overlap in time).

    Branch and bound on the time: an interval between samples at distances ``d_a, d_b`` keeps the distance
    above ``(d_a + d_b - rate * width) / 2``; intervals that might hold a distance more than ``tolerance`` below
    the best sample are split until none is left, then the best sample is polished by a bounded scalar
    minimisation. With ``search`` it stops as soon as a conflict is certain or excluded (for the resolver).
    """
    lower, upper = max(first.start, second.start), min(first.end, second.end)
    if upper - lower <= TIME_TOLERANCE:
        return None
    tolerance = max(tolerance * required, 1e-6)  # absolute floor: separation 0 only measures
    if search:  # the boxes of their pieces over the overlap keep them apart: clear, no sampling needed
        box_a, box_b = first.box(lower, upper), second.box(lower, upper)
        apart = float(np.linalg.norm(np.maximum(0.0, np.maximum(box_a[0] - box_b[1], box_b[0] - box_a[1]))))
        if apart >= required:
            return Approach(first=first.index, second=second.index, first_vehicle=first.vehicle,
                            second_vehicle=second.vehicle, time_s=lower, distance=math.inf, lower_bound=apart,
                            required=required)

    rate = first.max_speed + second.max_speed
    bend = first.max_acceleration + second.max_acceleration
    kinks = first.velocity_jumps + second.velocity_jumps

    def offsets(times: np.ndarray) -> np.ndarray:
        return first.positions(times) - second.positions(times)

    def gap(times: np.ndarray) -> np.ndarray:
        return np.linalg.norm(offsets(times), axis=1)

    times = np.linspace(lower, upper, 65)
    vectors = offsets(times)
    gaps = np.linalg.norm(vectors, axis=1)
    starts, ends, at_start, at_end = times[:-1], times[1:], vectors[:-1], vectors[1:]
    best = int(np.argmin(gaps))
    when, distance = float(times[best]), float(gaps[best])
    evaluated, pruned = len(times), math.inf
    while True:
        bounds = _interval_bounds(at_start, at_end, ends - starts, rate, bend, kinks)
        open_ = bounds < distance - tolerance
        if search:
            open_ &= bounds < required
        if (~open_).any():
            pruned = min(pruned, float(bounds[~open_].min()))
        if not open_.any():
            break
        if (search and distance < required) or evaluated >= max_samples:
            # a conflict is certain (search), or refining stops: the bound stays certified, only looser
            pruned = min(pruned, float(bounds[open_].min()))
            break
        starts, ends, at_start, at_end = starts[open_], ends[open_], at_start[open_], at_end[open_]
        pieces = 8
        fractions = np.linspace(0.0, 1.0, pieces + 1)
        grid = starts[:, None] + (ends - starts)[:, None] * fractions[None, :]
        values = np.empty(grid.shape + (at_start.shape[1],))
        values[:, 0], values[:, -1] = at_start, at_end
        inner = grid[:, 1:-1].ravel()
        values[:, 1:-1] = offsets(inner).reshape(grid.shape[0], pieces - 1, -1)
        evaluated += inner.size
        norms = np.linalg.norm(values, axis=2)
        k = int(np.argmin(norms))
        if norms.flat[k] < distance:
            when, distance = float(grid.flat[k]), float(norms.flat[k])
        starts, ends = grid[:, :-1].ravel(), grid[:, 1:].ravel()
        at_start = values[:, :-1].reshape(-1, values.shape[2])
        at_end = values[:, 1:].reshape(-1, values.shape[2])
    bound = max(0.0, min(pruned, distance))
    if not search:
        from scipy.optimize import minimize_scalar  # here: scipy.optimize costs ~0.3 s to import

        step = (upper - lower) / 64
        found = minimize_scalar(lambda t: float(gap(np.array([t]))[0]), method="bounded",
                                bounds=(max(lower, when - step), min(upper, when + step)),
                                options={"xatol": 1e-10 * max(1.0, upper)})
        if found.fun < distance:
            when, distance = float(found.x), float(found.fun)
    return Approach(first=first.index, second=second.index, first_vehicle=first.vehicle,
                    second_vehicle=second.vehicle, time_s=when, distance=distance,
                    lower_bound=min(bound, distance), required=required)


def _interval_bounds(at_start: np.ndarray, at_end: np.ndarray, widths: np.ndarray, rate: float,
                     bend: float, kinks: float) -> np.ndarray:
    """Certified lower bounds on ``|r(t)|`` over intervals, from ``r`` at their ends (rows): the larger of the
    first-order bound (``|r'| <= rate``) and the second-order one: with ``|r''| <= bend`` and jumps of ``r'``
    summing to at most ``kinks``, ``r`` stays within ``bend * width^2 / 8 + kinks * width / 4`` of its chord, so
    ``|r|`` stays above the chord's distance from 0 less that."""
    near, far = np.linalg.norm(at_start, axis=1), np.linalg.norm(at_end, axis=1)
    first_order = (near + far - rate * widths) / 2
    chord = at_end - at_start
    length2 = np.einsum("ij,ij->i", chord, chord)
    along = np.clip(-np.einsum("ij,ij->i", at_start, chord) / np.where(length2 > 0, length2, 1.0), 0.0, 1.0)
    to_chord = np.linalg.norm(at_start + along[:, None] * chord, axis=1)
    second_order = to_chord - bend * widths**2 / 8 - kinks * widths / 4
    return np.maximum(0.0, np.maximum(first_order, second_order))
