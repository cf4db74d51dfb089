"""The mixed-integer baseline (Deits and Tedrake 2015, as the paper used it), on Drake and SCIP.

Takes the candidate safe regions (the region path's, as the paper restricted them), a start and a goal
(points or ``HPolyhedron``); gives a :class:`SmoothPath` whose segments are the polynomials converted
exactly to Bezier control points. The program is :mod:`.model`'s (``segments`` cubics, one binary per
(segment, region), C2, squared jerk; ``containment`` sos = the paper's exact containment, or bezier).

What makes it finish on open solvers (measured on the paper's Table I; ``benchmarks/bench_misocp.py``), all
keeping the model's optimum:

1. ``formulation="hull"``: the convex hull (perspective) formulation of each segment's region choice with
   the transition inequalities, instead of the paper's big-M (:mod:`.model`);
2. ``candidates``: ``reachable`` drops the regions a segment cannot reach; ``bound`` (default) also drops
   segment j in region r when the relaxation with that choice costs more than the incumbent
   (:mod:`.regions`);
3. ``incumbent``: a feasible assignment (the shortest polyline through the regions flown with the
   minimum-jerk profile, or a relaxation-guided dive; then a local search), with its exact convex solution,
   handed to SCIP as its first solution;
4. ``scip_parameters``: SCIP's optimisation-based bound tightening and its NLP heuristics (mpec, subnlp) off:
   on this model they took most of the time and found nothing (the incumbent is already there).

Solvers (``MisocpOptions.solver``): ``scip`` (default; PyPI pyscipopt through :func:`solve_with_scip`, a
small faithful bridge from Drake's program with real time and gap limits), ``branch_and_bound`` (Drake's
``MixedIntegerBranchAndBound`` over Clarabel, run in a child process under a timeout, since its binding
has no time limit), ``gurobi`` / ``mosek`` (through Drake, only when available and licensed).
"""

from __future__ import annotations

import multiprocessing
import time
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
from pydrake.geometry.optimization import HPolyhedron
from pydrake.solvers import SolverOptions

from drake_mapp.exceptions import OptionsError
from drake_mapp.trajectory.common import (
    BezierSegment,
    Endpoint,
    SmoothPath,
    check_inputs,
    failed_path,
    make_solver,
    power_to_bezier_matrix,
)
from drake_mapp.trajectory.misocp.model import (
    MisocpProgram,
    MisocpShape,
    formulate_misocp,
    region_adjacency,
    sos_certificate,
)
from drake_mapp.trajectory.misocp.regions import (
    Relaxation,
    find_incumbent,
    profile_seed,
    proportional_seed,
    prune_by_bound,
    reachable_candidates,
    shortest_polyline,
)
from drake_mapp.trajectory.misocp.scip_bridge import ScipSolution, solve_with_scip

SOLVERS = ("scip", "branch_and_bound", "gurobi", "mosek")
CANDIDATES = ("bound", "reachable", "all")
SCIP_PARAMETERS = (("propagating/obbt/freq", -1), ("heuristics/mpec/freq", -1), ("heuristics/subnlp/freq", -1))
"""Measured on Table I (see this module's text, item 4)."""


@dataclass(frozen=True, kw_only=True)
class MisocpOptions:
    """Options of :func:`solve_misocp_path` (defaults: the paper's model, SCIP with a 1 % gap, the tractable
    formulation of the module text)."""

    segments: int = 10
    degree: int = 3
    """Polynomial degree; the ``sos`` containment needs 3."""
    containment: str = "sos"
    formulation: str = "hull"
    """``hull`` (convex hull of each segment's choice) or ``big_m`` (the paper's); the same optimum."""
    candidates: str = "bound"
    """Regions each segment may use: ``bound`` (reachable and not ruled out by the incumbent's cost; needs
    ``incumbent``), ``reachable``, or ``all`` (the paper's: every region of the region path)."""
    incumbent: bool = True
    """Find a first feasible assignment (the regions in order, a relaxation-guided dive; Clarabel) and start
    SCIP from it."""
    local_search_moves: int = 8
    """Improving moves at most in the incumbent's local search (each: the first cheaper neighbour)."""
    bound_tolerance: float = 1e-4
    """``candidates='bound'`` drops a choice only when its bound exceeds the incumbent by this fraction."""
    solver: str = "scip"
    time_limit_s: float = 120.0
    relative_gap: float = 0.01
    warm_start: bool = False
    """sos + scip: also solve the (fast) bezier-containment model first and use its assignment as an
    incumbent (big_m: as the paper-formulation warm start, an exact SOS point); the time includes both."""
    scip_parameters: tuple[tuple[str, object], ...] = SCIP_PARAMETERS
    """SCIP parameters set on every solve, as (name, value) pairs."""
    segment_duration_s: float = 0.5
    """Duration given to each segment in the result (the seed's 0.5 s; retime the path as needed)."""

    @property
    def shape(self) -> MisocpShape:
        """The model's choices (checked: a :class:`ValueError` names a wrong one)."""
        return MisocpShape(self.segments, self.degree, self.containment, self.formulation)


def build_misocp_program(regions: Sequence[HPolyhedron], start: Endpoint, goal: Endpoint, options: MisocpOptions,
                         candidates=None, adjacency=None, relaxed: bool = False) -> MisocpProgram:
    """:func:`~drake_mapp.trajectory.misocp.model.formulate_misocp` with the options' model choices."""
    return formulate_misocp(regions, start, goal, options.shape, candidates=candidates, adjacency=adjacency,
                            relaxed=relaxed)


@dataclass(frozen=True)
class Preparation:
    """What :func:`prepare_assignment` found before the mixed-integer solve."""

    candidates: tuple[tuple[int, ...], ...]
    adjacency: np.ndarray
    incumbent: tuple[float, tuple[int, ...]] | None
    """(exact cost, region per segment) of the best feasible assignment found, if any."""
    pairs: tuple[int, int]
    """(segment, region) pairs kept, of all."""
    relaxations: int
    bezier_path: SmoothPath | None = None
    """``warm_start``: the bezier-containment path (its control points lie in their regions)."""

    @property
    def note(self) -> str:
        found = f"incumbent {self.incumbent[0]:.6g}" if self.incumbent else "no incumbent"
        return f"{self.pairs[0]}/{self.pairs[1]} segment-region pairs kept, {found}, {self.relaxations} relaxations"


def prepare_assignment(regions, start, goal, options: MisocpOptions, deadline: float) -> Preparation:
    """Candidates and incumbent per the options (items 2 and 3 of the module text)."""
    if options.candidates not in CANDIDATES:
        raise OptionsError(f"candidates must be one of {CANDIDATES}, got {options.candidates!r}")
    adjacency = region_adjacency(regions)
    candidates = (tuple(range(len(regions))),) * options.segments if options.candidates == "all" else (
        reachable_candidates(regions, start, goal, options.segments, adjacency))
    incumbent, solves, first = None, 0, None
    if not all(candidates):  # no path at all: nothing to prepare
        return Preparation(candidates, adjacency, None, (0, options.segments * len(regions)), 0)
    if options.warm_start and options.containment == "sos":
        first = solve_misocp_path(regions, start, goal, options=replace(
            options, containment="bezier", warm_start=False, time_limit_s=max(deadline - time.perf_counter(), 1.0)))
        first = first if first.ok else None
    if options.incumbent or (first is not None and options.candidates == "bound"):
        relaxation = Relaxation(regions, start, goal, options.shape, candidates=candidates, adjacency=adjacency)
        if options.incumbent:
            polyline = shortest_polyline(regions, start, goal)
            seeds = [] if polyline is None else [
                profile_seed(polyline, options.segments, rest_to_rest=True),
                profile_seed(polyline, options.segments, rest_to_rest=False),
                proportional_seed(polyline, options.segments)]
            incumbent = find_incumbent(relaxation, adjacency, seeds, local_search_moves=options.local_search_moves,
                                       deadline=deadline)
        if first is not None:
            exact = relaxation.solve_assignment(first.region_path)
            if np.isfinite(exact.cost) and (incumbent is None or exact.cost < incumbent[0]):
                incumbent = (exact.cost, tuple(first.region_path))
        if options.candidates == "bound" and incumbent is not None:
            kept = prune_by_bound(relaxation, incumbent[0], tolerance=options.bound_tolerance, deadline=deadline)
            candidates = tuple(tuple(sorted({*c, incumbent[1][j]})) for j, c in enumerate(kept))
        solves = relaxation.solves
    pairs = (sum(len(c) for c in candidates), options.segments * len(regions))
    return Preparation(candidates, adjacency, incumbent, pairs, solves, first)


def _power(path: SmoothPath, degree: int) -> np.ndarray:
    to_power = np.linalg.inv(power_to_bezier_matrix(degree))
    return np.array([to_power @ s.control_points for s in path.segments])


def _starting_point(regions, start, goal, options, prepared: Preparation,
                    built: MisocpProgram) -> dict[int, float] | None:
    """A first solution for SCIP in ``built``'s variables: hull - the incumbent's exact convex solution (the
    relaxed program has the same variables); big_m - the bezier path with its exact SOS certificate
    (``warm_start``), else the incumbent's coefficients and binaries (SCIP completes the rest)."""
    index = built.program.FindDecisionVariableIndices
    if options.formulation == "big_m" and prepared.bezier_path is not None and options.containment == "sos":
        chosen = np.zeros(built.assignment.shape)
        chosen[np.arange(options.segments), list(prepared.bezier_path.region_path)] = 1
        return sos_certificate(built, regions, _power(prepared.bezier_path, options.degree), chosen)
    if prepared.incumbent is None:
        return None
    relaxation = Relaxation(regions, start, goal, options.shape, candidates=prepared.candidates,
                            adjacency=prepared.adjacency)
    exact = relaxation.solve_assignment(prepared.incumbent[1])
    if exact.result is None:
        return None
    if options.formulation == "hull":
        return dict(enumerate(np.asarray(exact.result.get_x_val(), dtype=float)))
    chosen = np.zeros(built.assignment.shape)
    chosen[np.arange(options.segments), list(prepared.incumbent[1])] = 1
    coefficients = exact.result.GetSolution(relaxation.built.coefficients.ravel())
    point = dict(zip(index(built.coefficients.ravel()), coefficients, strict=True))
    point.update(zip(index(built.assignment.ravel()), chosen.ravel(), strict=True))
    return point


def _segments(values: np.ndarray, options: MisocpOptions) -> tuple[BezierSegment, ...]:
    to_bezier = power_to_bezier_matrix(options.degree)
    return tuple(BezierSegment(options.segment_duration_s, to_bezier @ values[j]) for j in range(values.shape[0]))


@dataclass(frozen=True)
class _Answer:
    """What a solver gave: the coefficients (None: no solution) and the assignment of segments to regions."""

    status: str
    values: np.ndarray | None
    assignment: np.ndarray | None
    cost: float
    gap: float
    message: str


def _result(answer: _Answer, *, method: str, solver_name: str, elapsed: float, options: MisocpOptions,
            region_path: Sequence[int]) -> SmoothPath:
    """The answer as a smooth path: its segments, and the regions they lie in (in the caller's cover)."""
    if answer.values is None:
        return failed_path(method, solver_name, elapsed, answer.message, region_path)
    chosen = tuple(int(np.argmax(row)) for row in answer.assignment)
    segment_regions = tuple(region_path[i] for i in chosen) if region_path else chosen
    return SmoothPath(method=method, status=answer.status, segments=_segments(answer.values, options),
                      solver=solver_name, solve_time_s=elapsed, region_path=segment_regions, cost=answer.cost,
                      gap=answer.gap, message=answer.message)


def solve_misocp_path(regions: Sequence[HPolyhedron], start: Endpoint, goal: Endpoint, *,
                      options: MisocpOptions | None = None, region_path: Sequence[int] = ()) -> SmoothPath:
    """Solve the mixed-integer baseline through ``regions`` (each segment picks one of them).

    Returns a :class:`SmoothPath` with method ``misocp_<containment>``; status ``optimal`` (within the gap),
    ``time_limit`` (a feasible path when time ran out; ``gap`` says how far from proven) or ``failed``.
    ``region_path`` in the result lists, per segment, the region it was assigned (caller's indices). The
    time includes the preparation (candidates, incumbent); the message says what it kept.

    Raises:
        SolverFailure: the requested solver is not available here (gurobi/mosek unlicensed).
    """
    options = options or MisocpOptions()
    if options.solver not in SOLVERS:
        raise OptionsError(f"solver must be one of {SOLVERS}, got {options.solver!r}")
    method = f"misocp_{options.containment}"
    clock = time.perf_counter()
    check_inputs(regions, start, goal)
    prepared = prepare_assignment(regions, start, goal, options, clock + options.time_limit_s)
    if not all(prepared.candidates):
        return failed_path(method, options.solver, time.perf_counter() - clock,
                           f"no sequence of meeting regions joins the start to the goal in {options.segments} "
                           "segments; give more segments", region_path)
    if options.solver == "branch_and_bound":
        return _solve_branch_and_bound(regions, start, goal, options, prepared, region_path, method, clock)
    built = build_misocp_program(regions, start, goal, options, prepared.candidates, prepared.adjacency)
    shape = built.coefficients.shape
    if options.solver == "scip":
        index = built.program.FindDecisionVariableIndices
        point = _starting_point(regions, start, goal, options, prepared, built)
        remaining = max(options.time_limit_s - (time.perf_counter() - clock), 1.0)
        solution: ScipSolution = solve_with_scip(built.program, time_limit_s=remaining,
                                                 relative_gap=options.relative_gap, partial_solution=point,
                                                 parameters=dict(options.scip_parameters))
        elapsed = time.perf_counter() - clock
        message = f"{solution.message}; {prepared.note}"
        if solution.values is None:
            return failed_path(method, "scip", elapsed, message, region_path)
        values = solution.values[index(built.coefficients.ravel())].reshape(shape)
        assignment = solution.values[index(built.assignment.ravel())].reshape(built.assignment.shape)
        return _result(_Answer(solution.status, values, assignment, solution.objective, solution.gap, message),
                       method=method, solver_name="scip", elapsed=elapsed, options=options, region_path=region_path)
    solver = make_solver(options.solver)  # gurobi / mosek: raises SolverFailure when not licensed
    solver_options = SolverOptions()
    if options.solver == "gurobi":
        solver_options.SetOption(solver.solver_id(), "TimeLimit", float(options.time_limit_s))
        solver_options.SetOption(solver.solver_id(), "MIPGap", float(options.relative_gap))
    else:
        solver_options.SetOption(solver.solver_id(), "MSK_DPAR_OPTIMIZER_MAX_TIME", float(options.time_limit_s))
        solver_options.SetOption(solver.solver_id(), "MSK_DPAR_MIO_TOL_REL_GAP", float(options.relative_gap))
    result = solver.Solve(built.program, None, solver_options)
    elapsed = time.perf_counter() - clock
    if not result.is_success():
        return failed_path(method, options.solver, elapsed, f"{result.get_solution_result()}", region_path)
    answer = _Answer("optimal", result.GetSolution(built.coefficients), result.GetSolution(built.assignment),
                     float(result.get_optimal_cost()), float("nan"), prepared.note)
    return _result(answer, method=method, solver_name=options.solver, elapsed=elapsed, options=options,
                   region_path=region_path)


def _branch_and_bound_child(arrays, start, goal, options, candidates, queue) -> None:
    """Child process: rebuild the program from plain arrays and run Drake's branch and bound."""
    from pydrake.solvers import ClarabelSolver, MixedIntegerBranchAndBound

    regions = [HPolyhedron(a, b) for a, b in arrays]
    def as_endpoint(e):
        return (HPolyhedron(*e) if isinstance(e, tuple) else e)
    built = build_misocp_program(regions, as_endpoint(start), as_endpoint(goal), options, candidates)
    bnb = MixedIntegerBranchAndBound(built.program, ClarabelSolver().solver_id())
    outcome = bnb.Solve()
    if outcome.name != "kSolutionFound":
        queue.put((None, None, float("nan"), str(outcome)))
        return
    values = np.array([[[bnb.GetSolution(v) for v in row] for row in seg] for seg in built.coefficients])
    assignment = np.array([[bnb.GetSolution(v) for v in row] for row in built.assignment])
    queue.put((values, assignment, float(bnb.GetOptimalCost()), ""))


def _solve_branch_and_bound(regions, start, goal, options, prepared, region_path, method, clock) -> SmoothPath:
    def pack(e):
        return ((e.A(), e.b()) if isinstance(e, HPolyhedron) else np.asarray(e, dtype=float))
    context = multiprocessing.get_context("spawn")
    queue = context.Queue()
    child = context.Process(target=_branch_and_bound_child,
                            args=([(r.A(), r.b()) for r in regions], pack(start), pack(goal), options,
                                  prepared.candidates, queue))
    child.start()
    values, assignment, cost = None, None, float("nan")
    message = f"branch and bound: no answer within the {options.time_limit_s:g} s process timeout"
    deadline = clock + options.time_limit_s
    try:
        while time.perf_counter() < deadline:
            try:
                values, assignment, cost, message = queue.get(timeout=0.2)
                break
            except Exception:  # queue.Empty: keep waiting while the child lives
                if not child.is_alive() and queue.empty():
                    message = f"branch and bound: the child process died (exit code {child.exitcode})"
                    break
    finally:
        if child.is_alive():
            child.terminate()
        child.join(5)
    elapsed = time.perf_counter() - clock
    status = "optimal" if values is not None else "failed"
    answer = _Answer(status, values, assignment, cost, 0.0, f"{message}; {prepared.note}" if message else prepared.note)
    return _result(answer, method=method, solver_name="drake_branch_and_bound_clarabel", elapsed=elapsed,
                   options=options, region_path=region_path)
