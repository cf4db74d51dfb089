"""Drake's GCS trajectory optimisation, the modern peer of the Bezier QP and the mixed-integer baseline.

Takes safe regions (``HPolyhedron``), a start and a goal (points or ``HPolyhedron``); gives a
:class:`SmoothPath`. Two uses of Drake's ``GcsTrajectoryOptimization``:

* :func:`solve_gcs_restriction`: the same region path the Bezier QP gets (``SolveConvexRestriction``),
* :func:`solve_gcs_graph`: over the whole region graph (``SolvePath``: convex relaxation and rounding),
  choosing the region path jointly with a curve, then the restriction on that path for the final curve.

Costs: path length (plus a small time cost, with velocity bounds so durations stay meaningful). C1/C2
are imposed on the path r(s) (``AddPathContinuityConstraints``), which is convex; the result is then
given with unit segment durations (``NormalizeSegmentTimes``), in which the path is C2 in time too. The
start/goal points (order-0 pieces) are dropped from the result. Open solvers by default (Clarabel).
"""

from __future__ import annotations

import logging
import time
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
from pydrake.geometry.optimization import GraphOfConvexSetsOptions, HPolyhedron, Point

from drake_mapp.exceptions import GeometryError
from drake_mapp.trajectory.common import (
    BezierSegment,
    Endpoint,
    SmoothPath,
    check_inputs,
    failed_path,
    make_solver,
    trajectory_to_segments,
)

_LOG = logging.getLogger(__name__)
"""Progress of the whole-graph search (it can take seconds); the CLI shows it on stderr."""

@dataclass(frozen=True, kw_only=True)
class GcsOptions:
    """Options of the GCS methods."""

    order: int = 5
    """Bezier order of each piece (>= 3 to carry C2 joins with freedom left)."""
    continuity: int = 2
    """Path continuity order imposed at the joints."""
    length_weight: float = 1.0
    time_weight: float = 0.01
    energy_weight: float = 0.01
    """Weight of ``AddPathEnergyCost`` (sum of squared control-point steps): spreads the control points. It
    favours equal steps in every segment, so a heavy weight makes short segments bulge: at 1.0 the flown paths
    of a 200-obstacle world were up to 2.7 % (median 0.64 %) longer than the exact shortest, at 0.01 0.5 %
    (median 0.10 %)."""
    max_speed: float = 1.0
    """Per-coordinate velocity bound of the optimisation's own timing (the result is retimed anyway)."""
    h_min: float = 1e-3
    h_max: float = 100.0
    solver: str = "clarabel"
    max_rounded_paths: int = 20
    """solve_gcs_graph: how many paths the rounding tries (the rounding is randomised; 5 was measured to pick
    region paths up to 57 % longer than the linear path's on the paper scenario, 20 costs ~0.1 s more)."""
    graph_order: int = 1
    """solve_gcs_graph: Bezier order in the graph search phase (the final curve uses ``order``)."""
    graph_continuity: int = 0
    """solve_gcs_graph: path continuity in the graph search phase. 0 (a shortest polyline through the graph)
    picks sensible region paths; C2 at order 3 there was measured to pick detours of up to +78 % length."""


def _build(regions: Sequence[HPolyhedron], edges, start: Endpoint, goal: Endpoint, options: GcsOptions):
    from pydrake.planning import GcsTrajectoryOptimization  # here: 0.15 s to import, for the gcs methods only

    dimension = regions[0].ambient_dimension()
    gcs = GcsTrajectoryOptimization(dimension)
    if edges is None:
        main = gcs.AddRegions(list(regions), order=options.order, h_min=options.h_min, h_max=options.h_max)
    else:
        main = gcs.AddRegions(list(regions), edges, order=options.order, h_min=options.h_min,
                              h_max=options.h_max)
    def endpoint_set(endpoint):
        return endpoint if isinstance(endpoint, HPolyhedron) else Point(np.asarray(endpoint, dtype=float))
    source = gcs.AddRegions([endpoint_set(start)], order=0, name="start")
    target = gcs.AddRegions([endpoint_set(goal)], order=0, name="goal")
    gcs.AddEdges(source, main)
    gcs.AddEdges(main, target)
    if options.length_weight > 0:
        gcs.AddPathLengthCost(options.length_weight)
    if options.energy_weight > 0:
        gcs.AddPathEnergyCost(options.energy_weight)
    if options.time_weight > 0:
        gcs.AddTimeCost(options.time_weight)
    speed = np.full(dimension, options.max_speed)
    main.AddVelocityBounds(-speed, speed)
    for order in range(1, options.continuity + 1):
        gcs.AddPathContinuityConstraints(order)
    return gcs, main, source, target


def _graph_options(options: GcsOptions, *, relaxation: bool) -> GraphOfConvexSetsOptions:
    graph_options = GraphOfConvexSetsOptions()
    graph_options.solver = make_solver(options.solver)
    if relaxation:
        graph_options.convex_relaxation = True
        graph_options.max_rounded_paths = options.max_rounded_paths
        graph_options.preprocessing = True
    return graph_options


def _to_path(trajectory, result, method: str, options: GcsOptions, elapsed: float,
             region_path: Sequence[int], regions: Sequence[HPolyhedron]) -> SmoothPath:
    from pydrake.planning import GcsTrajectoryOptimization

    normalized = GcsTrajectoryOptimization.NormalizeSegmentTimes(trajectory)
    segments = tuple(s for s in trajectory_to_segments(normalized) if s.degree > 0)
    segments = tuple(BezierSegment(1.0, s.control_points) for s in segments)
    if not region_path:  # which region holds each piece (first that contains all its control points)
        found = []
        for segment in segments:
            inside = [i for i, r in enumerate(regions)
                      if all(r.PointInSet(p, 1e-6) for p in segment.control_points)]
            found.append(inside[0] if inside else -1)
        region_path = found
    return SmoothPath(method=method, status="optimal", segments=segments, solver=options.solver,
                      solve_time_s=elapsed, region_path=tuple(region_path),
                      cost=float(result.get_optimal_cost()))


def solve_gcs_restriction(regions: Sequence[HPolyhedron], start: Endpoint, goal: Endpoint, *,
                          options: GcsOptions | None = None, region_path: Sequence[int] = ()) -> SmoothPath:
    """GCS's convex restriction on a fixed region path (one Bezier piece per region, in order)."""
    options = options or GcsOptions()
    clock = time.perf_counter()
    check_inputs(regions, start, goal)
    edges = [(i, i + 1) for i in range(len(regions) - 1)]
    gcs, main, source, target = _build(regions, edges, start, goal, options)
    vertices = [source.Vertices()[0], *main.Vertices(), target.Vertices()[0]]
    try:
        trajectory, result = gcs.SolveConvexRestriction(vertices, _graph_options(options, relaxation=False))
    except RuntimeError as error:
        return failed_path("gcs_restriction", options.solver, time.perf_counter() - clock, str(error), region_path)
    elapsed = time.perf_counter() - clock
    if not result.is_success():
        return failed_path("gcs_restriction", options.solver, elapsed, f"{result.get_solution_result()}",
                           region_path)
    return _to_path(trajectory, result, "gcs_restriction", options, elapsed,
                    tuple(region_path) or tuple(range(len(regions))), regions)


def solve_gcs_graph(regions: Sequence[HPolyhedron], start: Endpoint, goal: Endpoint, *,
                    options: GcsOptions | None = None) -> SmoothPath:
    """GCS over every region (edges where regions intersect), then the curve on the region path it chose.

    Two phases, as Drake recommends for the energy cost: (1) ``SolvePath`` (convex relaxation and rounding)
    with the length and time costs only, at ``graph_order``, picks the region path; (2) the convex
    restriction on that path with every cost (:func:`solve_gcs_restriction`) gives the curve. ``regions``
    is the whole cover; the result's ``region_path`` indexes into it; the time is both phases'.
    """
    options = options or GcsOptions()
    clock = time.perf_counter()
    if not regions:
        check_inputs(regions, start, goal)  # raises
    for name, endpoint in (("start", start), ("goal", goal)):  # only needs to be in some region
        holders = [r for r in regions if (r.IntersectsWith(endpoint) if isinstance(endpoint, HPolyhedron)
                                          else r.PointInSet(np.asarray(endpoint, dtype=float), 1e-7))]
        if not holders:
            raise GeometryError(f"gcs: the {name} is in none of the {len(regions)} regions")
    search = replace(options, order=options.graph_order, energy_weight=0.0,
                     continuity=min(options.continuity, options.graph_continuity))
    gcs, main, source, target = _build(regions, None, start, goal, search)
    _LOG.info("gcs_graph: searching %d regions (convex relaxation and rounding)", len(regions))
    try:
        _, result = gcs.SolvePath(source, target, _graph_options(options, relaxation=True))
        _LOG.info("gcs_graph: search done in %.1f s", time.perf_counter() - clock)
        if not result.is_success():
            return failed_path("gcs_graph", options.solver, time.perf_counter() - clock,
                               f"{result.get_solution_result()}")
        graph = gcs.graph_of_convex_sets()
        edges = graph.GetSolutionPath(source.Vertices()[0], target.Vertices()[0], result)
    except RuntimeError as error:
        return failed_path("gcs_graph", options.solver, time.perf_counter() - clock, str(error))
    index = {vertex.id(): i for i, vertex in enumerate(main.Vertices())}
    region_path = tuple(index[e.v().id()] for e in edges if e.v().id() in index)
    path = solve_gcs_restriction([regions[i] for i in region_path], start, goal, options=options,
                                 region_path=region_path)
    return _replace_method(path, "gcs_graph", time.perf_counter() - clock)


def _replace_method(path: SmoothPath, method: str, elapsed: float) -> SmoothPath:
    return replace(path, method=method, solve_time_s=elapsed)
