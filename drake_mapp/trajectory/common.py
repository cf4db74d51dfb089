"""Shared types and exact Bezier algebra for the smooth-path stage.

Takes nothing from other stages; gives :class:`BezierSegment` and :class:`SmoothPath` (the result type of
every smooth-path method: the Bezier QP, the mixed-integer baseline and GCS) and the small exact matrices
they are built from: Bernstein Gram matrices, Bezier derivative (difference) matrices, the power-basis to
Bezier conversion, and the continuity rows between two segments in time.

A path is a sequence of Bezier segments, each with its own duration; segment ``i`` spans
``[t_i, t_i + duration_i]`` and is ``x(t) = sum_k B_{k,n}((t - t_i) / duration_i) P_k``. The Drake view
is :attr:`SmoothPath.trajectory`: a ``CompositeTrajectory`` of ``BezierCurve`` pieces in time.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from functools import lru_cache
from math import comb

import numpy as np
from pydrake.geometry.optimization import HPolyhedron
from pydrake.trajectories import BezierCurve, CompositeTrajectory

from drake_mapp.exceptions import GeometryError
from drake_mapp.status import PathStatus

STATUSES = tuple(status.value for status in PathStatus)
"""Every status a smooth-path method reports: ``optimal`` (solver proved optimal, or within the gap asked
for), ``time_limit`` (stopped by the time limit with a feasible path; see ``gap``), ``suboptimal`` (feasible,
not proven optimal), ``failed`` (no path; ``segments`` is empty)."""

Endpoint = np.ndarray | HPolyhedron
"""A start or goal: a fixed point, or a convex set (the endpoint is free inside it)."""


@dataclass(frozen=True)
class BezierSegment:
    """One Bezier piece of a path: ``control_points`` has shape ``(degree + 1, dimension)``."""

    duration_s: float
    control_points: np.ndarray

    @property
    def degree(self) -> int:
        return self.control_points.shape[0] - 1


@dataclass(frozen=True)
class SmoothPath:
    """A smooth path from one of the methods, as Bezier segments in time.

    Attributes:
        method: e.g. ``bezier_paper``, ``bezier_time_scaled``, ``misocp_sos``, ``gcs_restriction``.
        status: one of :data:`STATUSES`.
        segments: the Bezier pieces in order (empty when ``status == 'failed'``).
        solver: the solver's name.
        solve_time_s: wall time of building and solving the program.
        region_path: indices (into the caller's region list) of the region each segment lies in, if known.
        cost: the optimiser's objective value (NaN if none).
        gap: relative optimality gap for mixed-integer solves (0 when proven optimal, NaN if unknown).
        message: a short human-readable note from the solver (why it failed, node count, ...).
    """

    method: str
    status: PathStatus
    segments: tuple[BezierSegment, ...]
    solver: str
    solve_time_s: float
    region_path: tuple[int, ...] = ()
    cost: float = float("nan")
    gap: float = float("nan")
    message: str = ""
    _trajectory: CompositeTrajectory | None = field(default=None, repr=False, compare=False)
    _measured: dict = field(default_factory=dict, init=False, repr=False, compare=False)
    """Measures of the curve computed once (:func:`~drake_mapp.trajectory.metrics.segment_lengths`); a path made
    from this one by ``dataclasses.replace`` (another timing, other segments) starts without them."""

    def __post_init__(self):
        object.__setattr__(self, "status", PathStatus(self.status))

    @property
    def ok(self) -> bool:
        return self.status.ok and len(self.segments) > 0

    @property
    def durations(self) -> np.ndarray:
        return np.array([s.duration_s for s in self.segments])

    @property
    def total_duration_s(self) -> float:
        return float(self.durations.sum())

    @property
    def trajectory(self) -> CompositeTrajectory:
        """The path as a Drake ``CompositeTrajectory`` of ``BezierCurve`` pieces, starting at t = 0."""
        if self._trajectory is None:
            object.__setattr__(self, "_trajectory", segments_to_trajectory(self.segments))
        return self._trajectory

    def reversed(self) -> SmoothPath:
        """The same curve flown the other way: the segments in reverse order, each one's control points reversed
        (a Bezier curve's reversal), the durations kept; the method, status, solver and cost are this path's."""
        segments = tuple(BezierSegment(s.duration_s, s.control_points[::-1].copy()) for s in self.segments[::-1])
        return replace(self, segments=segments, region_path=self.region_path[::-1], _trajectory=None,
                       message=f"{self.message}; reversed" if self.message else "reversed")

    def retimed(self, total_duration_s: float) -> SmoothPath:
        """The same curve traversed in ``total_duration_s`` seconds (every duration scaled alike)."""
        if not self.ok:
            return self
        if not total_duration_s > 0:
            raise ValueError(f"total_duration_s must be > 0, got {total_duration_s}")
        scale = total_duration_s / self.total_duration_s
        segments = tuple(BezierSegment(s.duration_s * scale, s.control_points) for s in self.segments)
        return replace(self, segments=segments, _trajectory=None)


def segments_to_trajectory(segments: Sequence[BezierSegment]) -> CompositeTrajectory:
    """Stack Bezier segments end to end in time, from t = 0."""
    pieces, start = [], 0.0
    for segment in segments:
        end = start + segment.duration_s
        pieces.append(BezierCurve(start, end, np.asarray(segment.control_points, dtype=float).T))
        start = end
    return CompositeTrajectory(pieces)


def trajectory_to_segments(trajectory: CompositeTrajectory) -> tuple[BezierSegment, ...]:
    """The Bezier pieces of a Drake trajectory (every piece must be a ``BezierCurve``)."""
    segments = []
    for i in range(trajectory.get_number_of_segments()):
        piece = trajectory.segment(i)
        if not isinstance(piece, BezierCurve):
            raise TypeError(f"segment {i} is a {type(piece).__name__}, not a BezierCurve")
        segments.append(BezierSegment(piece.end_time() - piece.start_time(), np.array(piece.control_points()).T))
    return tuple(segments)


def evenly_sampled(trajectory, count: int = 400) -> np.ndarray:
    """``count`` points of a Drake trajectory evenly spaced in time, shape (count, dimension) (a figure's line)."""
    times = np.linspace(trajectory.start_time(), trajectory.end_time(), count)
    return np.asarray(trajectory.vector_values(times)).T


# ---- exact Bezier algebra ------------------------------------------------------------------------

@lru_cache(maxsize=64)
def bernstein_gram(degree: int) -> np.ndarray:
    """``G[i, j] = integral_0^1 B_{i,n}(s) B_{j,n}(s) ds``, exactly."""
    n = degree
    gram = np.empty((n + 1, n + 1))
    for i in range(n + 1):
        for j in range(n + 1):
            gram[i, j] = comb(n, i) * comb(n, j) / ((2 * n + 1) * comb(2 * n, i + j))
    gram.flags.writeable = False
    return gram


@lru_cache(maxsize=64)
def derivative_matrix(degree: int, order: int) -> np.ndarray:
    """``D`` of shape ``(n - k + 1, n + 1)``: the control points of the k-th derivative in the curve
    parameter s in [0, 1] are ``D @ P`` (a Bezier curve of degree n - k)."""
    n, k = degree, order
    if k > n:
        return np.zeros((1, n + 1))
    matrix = np.eye(n + 1)
    for m in range(n, n - k, -1):  # one difference step: m * (P_{i+1} - P_i)
        step = np.zeros((m, m + 1))
        step[np.arange(m), np.arange(m)] = -m
        step[np.arange(m), np.arange(1, m + 1)] = m
        matrix = step @ matrix
    matrix.flags.writeable = False
    return matrix


def squared_derivative_integral_matrix(degree: int, order: int, duration_s: float) -> np.ndarray:
    """``M`` with ``integral_0^T |d^k x/dt^k|^2 dt = sum_over_coordinates P[:, c]^T M P[:, c]``, exactly."""
    if order > degree:
        return np.zeros((degree + 1, degree + 1))
    d = derivative_matrix(degree, order)
    return d.T @ bernstein_gram(degree - order) @ d * duration_s ** (1 - 2 * order)


def bernstein_values(degree: int, s: np.ndarray) -> np.ndarray:
    """``V[q, i] = B_{i,n}(s_q)``."""
    s = np.asarray(s, dtype=float)[:, None]
    i = np.arange(degree + 1)[None, :]
    binomials = np.array([comb(degree, k) for k in range(degree + 1)])[None, :]
    return binomials * s**i * (1 - s) ** (degree - i)


@lru_cache(maxsize=64)
def power_to_bezier_matrix(degree: int) -> np.ndarray:
    """``C`` with Bezier control points ``P = C @ c`` for the polynomial ``sum_j c_j s^j`` on s in [0, 1]."""
    n = degree
    matrix = np.zeros((n + 1, n + 1))
    for i in range(n + 1):
        for j in range(i + 1):
            matrix[i, j] = comb(i, j) / comb(n, j)
    matrix.flags.writeable = False
    return matrix


def end_derivative_rows(degree: int, order: int, duration_s: float, at_end: bool) -> np.ndarray:
    """Row vector ``r`` (length n + 1) with ``d^k x/dt^k`` at the segment's start or end ``= r @ P``."""
    if order > degree:
        return np.zeros(degree + 1)
    d = derivative_matrix(degree, order)
    row = d[-1] if at_end else d[0]
    return row / duration_s**order


def hpolyhedron_box(lower: Sequence[float], upper: Sequence[float]) -> HPolyhedron:
    """An axis-aligned box as an ``HPolyhedron`` (handy for fixtures and regions of interest)."""
    return HPolyhedron.MakeBox(np.asarray(lower, dtype=float), np.asarray(upper, dtype=float))


def check_inputs(regions: Sequence[HPolyhedron], start: Endpoint, goal: Endpoint) -> int:
    """Check the common preconditions of every method and return the dimension.

    Raises:
        GeometryError: no regions, mixed dimensions, or a point start/goal outside its end region.
    """
    if len(regions) == 0:
        raise GeometryError("smooth path: the region path is empty; give at least one region")
    dimension = regions[0].ambient_dimension()
    if any(r.ambient_dimension() != dimension for r in regions):
        raise GeometryError("smooth path: the regions do not all have the same dimension")
    for name, endpoint, region in (("start", start, regions[0]), ("goal", goal, regions[-1])):
        if isinstance(endpoint, HPolyhedron):
            if endpoint.ambient_dimension() != dimension:
                raise GeometryError(f"smooth path: the {name} set has dimension {endpoint.ambient_dimension()}, "
                                    f"the regions {dimension}")
            if not endpoint.IntersectsWith(region):
                raise GeometryError(f"smooth path: the {name} set does not meet the {name} region")
        else:
            point = np.asarray(endpoint, dtype=float)
            if point.shape != (dimension,):
                raise GeometryError(f"smooth path: the {name} point must have shape ({dimension},), got {point.shape}")
            if not region.PointInSet(point, 1e-7):
                raise GeometryError(f"smooth path: the {name} point {point.tolist()} is not inside the {name} region")
    return dimension


def failed_path(method: str, solver: str, solve_time_s: float, message: str,
                region_path: Sequence[int] = ()) -> SmoothPath:
    """A ``failed`` result (no segments) carrying the reason."""
    return SmoothPath(method=method, status="failed", segments=(), solver=solver, solve_time_s=solve_time_s,
                      region_path=tuple(region_path), message=message)


def make_solver(name: str):
    """A Drake solver by name, for the smooth-path stage (see :func:`drake_mapp.solvers.make_solver`)."""
    from drake_mapp.solvers import make_solver as make_named_solver

    return make_named_solver(name, stage="smooth path")
