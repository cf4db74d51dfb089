"""The paper's Bezier QP (section III), and a time-scaled, length-minimising variant that fixes its detours.

Takes the region path's safe regions in order (``HPolyhedron``), a start and a goal (each a point or an
``HPolyhedron``), optionally the linear path's waypoints; gives a :class:`SmoothPath`.

One Bezier curve per region, every control point inside its region (so the curve is, by the convex hull
property), C0/C1/C2 at the joints, the first control point at/in the start, the last at/in the goal.
Objective ``k_S * integral |d^4 x|^2 + k_L * integral |dx|^2 + k_P * sum |P_{k+1} - P_k|``: snap, the squared
speed (by Gauss-Legendre quadrature, as the paper; with enough nodes it is exact) and the length of the control
polygons (an upper bound on the curve's length: a second-order cone term). The quadratic terms are built
exactly from Bernstein Gram and difference matrices, as one matrix cost and one matrix constraint of a Drake
``MathematicalProgram`` (no symbolic expressions, no sampling), and solved by an open solver (Clarabel).

Variants (each with its own defaults; an option given explicitly wins):
    ``paper``: every segment has unit duration in the curve parameter, degree 4, ``k_S = 20, k_L = 1, k_P = 0``
    (what the paper did).
    ``time_scaled``: segment i lasts ``T_i`` proportional to the linear path's segment i (mean 1), continuity
    and speed are taken in time, and the cost is the control polygons' length plus the squared-speed term
    normalised to length units (so both weigh alike at any scale), degree 5, no snap term.

Why the paper's cost detours (measured on a 200-obstacle world, see the README): the squared-speed integral of
a segment traversed in time ``T_i`` is at least ``L_i^2 / T_i``, so with equal durations it is least when the
segments are equally long, and a segment in a region where the shortest path is short bulges to be as long as
the others (up to +54 % on the whole path where the linear path is +0.2 %). Durations taken from the paper
variant's arcs inherit the bulge (+46 %); from the linear path they remove most of it, but the snap term
(which grows as ``T_i^-7``, so it dominates on short segments) still makes C2 curves overshoot corners (+14 %;
any ``k_S >= 1e-4`` leaves a +5 % detour). Only a term that is the length itself keeps the curve on the
linear path: with it the worst flown path is within 0.7 % of the exact shortest free path there (median 0.08 %).
The squared-speed term stays as a regulariser at equal weight: at 1 % of it the paths were as short but their
median peak curvature three times higher (0.37 against 0.12 per unit; the old time_scaled's was 0.10).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, replace
from functools import cached_property, lru_cache

import numpy as np
from pydrake.geometry.optimization import HPolyhedron
from pydrake.solvers import MathematicalProgram, SolverOptions

from drake_mapp.exceptions import OptionsError
from drake_mapp.trajectory.common import (
    BezierSegment,
    Endpoint,
    SmoothPath,
    bernstein_values,
    check_inputs,
    derivative_matrix,
    end_derivative_rows,
    failed_path,
    make_solver,
    squared_derivative_integral_matrix,
)

VARIANTS = ("paper", "time_scaled")


VARIANT_DEFAULTS = {
    "paper": {"degree": 4, "k_snap": 20.0, "k_length": 1.0, "k_polygon_length": 0.0},
    "time_scaled": {"degree": 5, "k_snap": 0.0, "k_length": 1.0, "k_polygon_length": 1.0,
                    "durations_from": "linear"},
}
"""What each variant uses for the options left at None (see the module docstring for why)."""


@dataclass(frozen=True, kw_only=True)
class BezierOptions:
    """Options of :func:`solve_bezier_path` (defaults: the paper's; None: the variant's, :data:`VARIANT_DEFAULTS`)."""

    variant: str = "paper"
    """``paper`` (unit durations in the curve parameter) or ``time_scaled`` (durations from the linear path)."""
    degree: int | tuple[int, ...] | None = None
    """Bezier degree, one for all segments or one per segment; must be at least ``continuity + 1``."""
    k_snap: float | None = None
    """Weight of the integral of squared snap."""
    k_length: float | None = None
    """Weight of the squared-speed term (the paper's "length" term). time_scaled divides the term by the
    linear path's length over the total duration, so that it is in length units and ``k_length`` is relative
    to ``k_polygon_length`` at any scale."""
    k_polygon_length: float | None = None
    """Weight of the control polygons' length (sum of ``|P_{k+1} - P_k|``, never less than the curve's length):
    the term that keeps the curve as short as its regions allow. Makes the program an SOCP."""
    k_acceleration: float = 0.0
    """Weight of the integral of squared acceleration (0 in the paper): a curvature proxy, used to enforce a
    turning radius (:func:`~drake_mapp.trajectory.turning.enforce_turning_radius`)."""
    continuity: int = 2
    """Derivatives continuous at the joints (2: C2, continuous curvature)."""
    quadrature_points: int = 20
    """Gauss-Legendre nodes of the length term (the paper: 20)."""
    durations: tuple[float, ...] | None = None
    """Explicit segment durations (overrides the variant's choice)."""
    durations_from: str | None = None
    """time_scaled: ``linear`` (proportional to the linear path's segment lengths; one program) or
    ``paper_arcs`` (solve the paper variant first, durations proportional to its segments' arc lengths: they
    inherit its detours, measured +46 % on a 200-obstacle world)."""
    min_duration_fraction: float = 0.2
    """time_scaled: no segment shorter than this fraction of the mean duration (keeps the QP well scaled)."""
    solver: str = "clarabel"
    """Any Drake QP solver by name: clarabel, osqp, scs, gurobi, mosek (an SOCP one when ``k_polygon_length``)."""
    solver_options: tuple[tuple[str, object], ...] = ()
    rest_at_ends: int = 0
    """Derivatives 1..``rest_at_ends`` are zero at the start and at the goal (0: free, the paper's; 2: the
    flight starts and ends at rest with zero acceleration, so it joins a hover without a jump, as a quadrotor
    that stops to pick up, deliver or recharge must). A one-segment path is raised to degree 2 x rest_at_ends + 1
    if lower (the rest conditions at its two ends need that many control points)."""

    def __post_init__(self):
        if self.variant not in VARIANTS:
            raise OptionsError(f"variant must be one of {VARIANTS}, got {self.variant!r}")
        if self.durations_from not in (None, "linear", "paper_arcs"):
            raise OptionsError(f"durations_from must be linear or paper_arcs, got {self.durations_from!r}")

    def resolved(self) -> BezierOptions:
        """These options with every None replaced by the variant's default."""
        defaults = VARIANT_DEFAULTS[self.variant]
        return replace(self, **{name: value for name, value in defaults.items() if getattr(self, name) is None})

    def degrees(self, count: int) -> tuple[int, ...]:
        degree = self.resolved().degree
        if isinstance(degree, int):
            return (degree,) * count
        if len(degree) != count:
            raise OptionsError(f"degree lists {len(degree)} degrees for {count} segments")
        return tuple(degree)


def segment_durations(regions: Sequence[HPolyhedron], start: Endpoint, goal: Endpoint,
                      waypoints: np.ndarray | None, options: BezierOptions) -> np.ndarray:
    """The durations the variant uses: explicit ones, ones (paper), or the linear path's segment lengths scaled
    to mean 1 (time_scaled; :func:`solve_bezier_path` passes the paper variant's arc lengths as explicit
    durations when ``durations_from == 'paper_arcs'``)."""
    count = len(regions)
    if options.durations is not None:
        durations = np.asarray(options.durations, dtype=float)
        if durations.shape != (count,) or np.any(durations <= 0):
            raise OptionsError(f"durations must be {count} positive numbers")
        return durations
    if options.variant == "paper":
        return np.ones(count)
    return _normalised(linear_segment_lengths(regions, start, goal, waypoints), options)


def linear_segment_lengths(regions: Sequence[HPolyhedron], start: Endpoint, goal: Endpoint,
                           waypoints: np.ndarray | None) -> np.ndarray:
    """The lengths of the linear path's segments (one per region; guessed when no waypoints are given)."""
    if waypoints is None:
        waypoints = _guess_waypoints(regions, start, goal)
    waypoints = np.asarray(waypoints, dtype=float)
    if waypoints.shape[0] != len(regions) + 1:
        raise ValueError(f"waypoints must have {len(regions) + 1} rows (one more than regions), "
                         f"got {waypoints.shape[0]}")
    return np.linalg.norm(np.diff(waypoints, axis=0), axis=1)


def _normalised(lengths: np.ndarray, options: BezierOptions) -> np.ndarray:
    """Durations proportional to ``lengths``, mean 1, none below ``min_duration_fraction``."""
    count = len(lengths)
    if lengths.sum() <= 0:
        return np.ones(count)
    durations = lengths / lengths.mean()
    durations = np.maximum(durations, options.min_duration_fraction)
    return durations / durations.mean()


def _guess_waypoints(regions, start, goal) -> np.ndarray:
    """Start, the centre of each joint intersection, goal: a crude linear path when none is given."""
    def point(endpoint, region):
        if isinstance(endpoint, HPolyhedron):
            return endpoint.Intersection(region).ChebyshevCenter()
        return np.asarray(endpoint, dtype=float)
    joints = [regions[i].Intersection(regions[i + 1]).ChebyshevCenter() for i in range(len(regions) - 1)]
    return np.array([point(start, regions[0]), *joints, point(goal, regions[-1])])


@lru_cache(maxsize=64)
def _speed_quadrature_matrix(degree: int, nodes: int) -> np.ndarray:
    """``S`` with ``sum_q w_q |dx/ds(s_q)|^2 = P^T S P`` on [0, 1] (Gauss-Legendre; exact when nodes >= degree)."""
    points, weights = np.polynomial.legendre.leggauss(nodes)
    points, weights = (points + 1) / 2, weights / 2
    speed = bernstein_values(degree - 1, points) @ derivative_matrix(degree, 1)
    matrix = speed.T @ (weights[:, None] * speed)
    matrix.flags.writeable = False
    return matrix


def solve_bezier_path(regions: Sequence[HPolyhedron], start: Endpoint, goal: Endpoint, *,
                      waypoints: np.ndarray | None = None, options: BezierOptions | None = None,
                      region_path: Sequence[int] = ()) -> SmoothPath:
    """Solve the Bezier QP through ``regions`` from ``start`` to ``goal``.

    Args:
        regions: the safe regions in order; segment i lies in ``regions[i]``.
        start, goal: points (fixed endpoints) or ``HPolyhedron`` (endpoint free inside, and in the end region).
        waypoints: the linear path (``len(regions) + 1`` points) that sets the time_scaled durations.
        options: :class:`BezierOptions`; the paper's settings by default.
        region_path: indices of ``regions`` in the caller's cover, recorded in the result.

    Returns:
        A :class:`SmoothPath` with method ``bezier_<variant>``; ``status == 'failed'`` (and the solver's
        reason in ``message``) when the QP is infeasible, e.g. the C2 joins cannot fit the regions.

    Raises:
        GeometryError: bad inputs (see :func:`~drake_mapp.trajectory.common.check_inputs`).
        ValueError: bad options.
    """
    given = options or BezierOptions()
    options = given.resolved()
    clock = time.perf_counter()
    dimension = check_inputs(regions, start, goal)
    count = len(regions)
    degrees = options.degrees(count)
    if count == 1 and degrees[0] < 2 * options.rest_at_ends + 1:  # room for both ends' rest conditions
        degrees = (2 * options.rest_at_ends + 1,)
    if min(degrees) < options.continuity + 1:
        raise ValueError(f"degree {min(degrees)} cannot carry C{options.continuity} joins; use >= "
                         f"{options.continuity + 1}")
    method = f"bezier_{options.variant}"
    if options.variant == "time_scaled" and options.durations is None and options.durations_from == "paper_arcs":
        from drake_mapp.trajectory.metrics import segment_lengths

        first = solve_bezier_path(regions, start, goal, options=replace(given, variant="paper"))
        if first.ok:
            options = replace(options, durations=tuple(_normalised(segment_lengths(first), options)))
    durations = segment_durations(regions, start, goal, waypoints, options)
    speed_weight = options.k_length
    if options.variant == "time_scaled":  # the squared-speed term in length units: divided by the mean speed
        reference = linear_segment_lengths(regions, start, goal, waypoints).sum()
        speed_weight *= durations.sum() / reference if reference > 0 else 1.0
    solver = make_solver(options.solver)
    layout = _Layout(tuple(degrees), dimension)
    program = MathematicalProgram()
    x = program.NewContinuousVariables(layout.size, "p")
    program.AddQuadraticCost(2.0 * _hessian(layout, durations, speed_weight, options), np.zeros(layout.size), x,
                             is_convex=True)
    rows, upper, equality_rows, equality_values = _containment(layout, regions, start, goal)
    inequality = np.vstack(rows)
    program.AddLinearConstraint(inequality, np.full(inequality.shape[0], -np.inf), np.concatenate(upper), x)
    zero = [_joins(layout, durations, options.continuity), *_rest(layout, durations, options.rest_at_ends)]
    program.AddLinearEqualityConstraint(np.vstack(equality_rows + zero),
                                        np.concatenate(equality_values + [np.zeros(len(z)) for z in zero]), x)
    if options.k_polygon_length > 0:  # k_P |P_{k+1} - P_k| for every edge of every control polygon
        step = np.hstack([-np.eye(dimension), np.eye(dimension)]) * options.k_polygon_length
        for i, n in enumerate(degrees):
            for k in range(n):
                first = layout.offsets[i] + k * dimension
                program.AddL2NormCostUsingConicConstraint(step, np.zeros(dimension), x[first:first + 2 * dimension])
    solver_options = SolverOptions()
    for key, value in options.solver_options:
        solver_options.SetOption(solver.solver_id(), key, value)
    result = solver.Solve(program, None, solver_options)
    elapsed = time.perf_counter() - clock
    if not result.is_success():
        return failed_path(method, options.solver, elapsed, f"{result.get_solution_result()}", region_path)
    values = result.GetSolution(x)
    offsets = layout.offsets
    segments = tuple(
        BezierSegment(float(duration), values[offsets[i]:offsets[i + 1]].reshape(n + 1, dimension))
        for i, (n, duration) in enumerate(zip(degrees, durations, strict=True))
    )
    return SmoothPath(method=method, status="optimal", segments=segments, solver=options.solver,
                      solve_time_s=elapsed, region_path=tuple(region_path), cost=float(result.get_optimal_cost()))


@dataclass(frozen=True)
class _Layout:
    """Where each control point's coordinates sit in the QP's variables: segment i's point k, coordinate c, is
    variable ``offsets[i] + k * dimension + c``."""

    degrees: tuple[int, ...]
    dimension: int

    @cached_property
    def offsets(self) -> np.ndarray:
        return np.cumsum([0, *((n + 1) * self.dimension for n in self.degrees)])

    size = property(lambda self: int(self.offsets[-1]), doc="The number of variables.")

    def coordinate(self, i: int, c: int) -> slice:  # segment i's control points' coordinate c
        return slice(self.offsets[i] + c, self.offsets[i + 1], self.dimension)


def _hessian(layout: _Layout, durations: np.ndarray, speed_weight: float, options: BezierOptions) -> np.ndarray:
    """The cost as 0.5 x^T Q x with Q = 2 * blockdiag(M_i per coordinate): snap, squared speed, acceleration."""
    hessian = np.zeros((layout.size, layout.size))
    for i, (n, duration) in enumerate(zip(layout.degrees, durations, strict=True)):
        block = (options.k_snap * squared_derivative_integral_matrix(n, 4, duration)
                 + speed_weight * _speed_quadrature_matrix(n, options.quadrature_points) / duration)
        if options.k_acceleration > 0:
            block = block + options.k_acceleration * squared_derivative_integral_matrix(n, 2, duration)
        for c in range(layout.dimension):
            index = layout.coordinate(i, c)
            hessian[index, index] = block
    return hessian


def _containment(layout: _Layout, regions: Sequence[HPolyhedron], start: Endpoint, goal: Endpoint):
    """A_r P_k <= b_r for every control point of segment i in its region; a fixed endpoint as equalities, a free
    one inside its polyhedron. Gives (inequality rows, their bounds, equality rows, their values), as lists."""
    dimension, offsets, size = layout.dimension, layout.offsets, layout.size
    rows, upper = [], []
    for i, (n, region) in enumerate(zip(layout.degrees, regions, strict=True)):
        a, b = region.A(), region.b()
        faces = a.shape[0]
        block = np.zeros((faces * (n + 1), size))
        for k in range(n + 1):
            column = offsets[i] + k * dimension
            block[k * faces:(k + 1) * faces, column:column + dimension] = a
        rows.append(block)
        upper.append(np.tile(b, n + 1))
    equality_rows, equality_values = [], []
    for endpoint, column in ((start, offsets[0]), (goal, offsets[-1] - dimension)):
        pick = np.zeros((dimension, size))
        pick[:, column:column + dimension] = np.eye(dimension)
        if isinstance(endpoint, HPolyhedron):
            rows.append(endpoint.A() @ pick)
            upper.append(endpoint.b())
        else:
            equality_rows.append(pick)
            equality_values.append(np.asarray(endpoint, dtype=float))
    return rows, upper, equality_rows, equality_values


def _joins(layout: _Layout, durations: np.ndarray, continuity: int) -> np.ndarray:
    """Continuity in time, d^k x_{i-1}/dt^k (end) == d^k x_i/dt^k (start) for k <= continuity: one row per join,
    order and coordinate (each == 0)."""
    count, dimension, degrees = len(layout.degrees), layout.dimension, layout.degrees
    rows = np.zeros((max(count - 1, 0) * (continuity + 1) * dimension, layout.size))
    row = 0
    for i in range(1, count):
        for order in range(continuity + 1):
            left = end_derivative_rows(degrees[i - 1], order, durations[i - 1], at_end=True)
            right = end_derivative_rows(degrees[i], order, durations[i], at_end=False)
            for c in range(dimension):
                rows[row, layout.coordinate(i - 1, c)] = left
                rows[row, layout.coordinate(i, c)] = -right
                row += 1
    return rows


def _rest(layout: _Layout, durations: np.ndarray, rest_at_ends: int) -> list[np.ndarray]:
    """At rest at both ends: derivatives 1..rest_at_ends zero at the start and the end (blocks of rows, == 0)."""
    blocks, last = [], len(layout.degrees) - 1
    for order in range(1, rest_at_ends + 1):
        for i, at_end in ((0, False), (last, True)):
            rest = np.zeros((layout.dimension, layout.size))
            derivative = end_derivative_rows(layout.degrees[i], order, durations[i], at_end=at_end)
            for c in range(layout.dimension):
                rest[c, layout.coordinate(i, c)] = derivative
            blocks.append(rest)
    return blocks
