"""The mixed-integer baseline (Deits and Tedrake 2015, as the paper used it), on Drake and SCIP.

Takes the candidate safe regions (the region path's, as the paper restricted them), a start and a goal
(points or ``HPolyhedron``); gives a :class:`SmoothPath` whose segments are the polynomials converted
exactly to Bezier control points.

The program (one Drake ``MathematicalProgram``, built by :func:`build_misocp_program`): ``segments``
polynomials of ``degree`` in s in [0, 1] (power basis), one binary per (segment, region) with each segment in
exactly one region, C2 continuity, zero velocity and acceleration at both ends, objective the sum of the
squared jerk (one cost term per squared quantity). Containment, ``containment``:

* ``sos`` (the paper's): for each face ``a.x <= b`` of each region r, ``b - a.p(s) + M (1 - H) =
  s s1(s) + (1 - s) s2(s)`` with s1, s2 quadratic SOS, each the small cone ``c1^2 <= 4 c0 c2``: exact
  containment of a cubic on [0, 1] when H = 1, vacuous when H = 0 (M from the regions' vertices).
* ``bezier``: the Bezier control points of the segment in the region, ``A P <= b + M (1 - H)``:
  linear big-M, an MIQP (sufficient, slightly conservative).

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
from pydrake.geometry.optimization import HPolyhedron, VPolytope
from pydrake.solvers import MathematicalProgram, SolverOptions

from drake_mapp.trajectory.common import (
    BezierSegment,
    Endpoint,
    SmoothPath,
    check_inputs,
    failed_path,
    make_solver,
    power_to_bezier_matrix,
)
from drake_mapp.trajectory.scip_bridge import ScipSolution, solve_with_scip

CONTAINMENTS = ("sos", "bezier")
SOLVERS = ("scip", "branch_and_bound", "gurobi", "mosek")


@dataclass(frozen=True, kw_only=True)
class MisocpOptions:
    """Options of :func:`solve_misocp_path` (defaults: the paper's setup, SCIP with a 1 % gap)."""

    segments: int = 10
    degree: int = 3
    """Polynomial degree; the ``sos`` containment needs 3."""
    containment: str = "sos"
    solver: str = "scip"
    time_limit_s: float = 120.0
    relative_gap: float = 0.01
    warm_start: bool = False
    """sos + scip: first solve the (fast) bezier-containment model and give SCIP its assignment and
    coefficients as a partial solution (feasible for the SOS model too); the time reported includes both."""
    segment_duration_s: float = 0.5
    """Duration given to each segment in the result (the seed's 0.5 s; retime the path as needed)."""


@dataclass(frozen=True)
class MisocpProgram:
    """The built program and the handles to read its solution back."""

    program: MathematicalProgram
    coefficients: np.ndarray
    """Decision variables, shape (segments, degree + 1, dimension): power-basis coefficients."""
    assignment: np.ndarray
    """Binary variables, shape (segments, regions)."""
    certificates: tuple = ()
    """sos: per (segment, region, face), ``(j, r, f, variables c0 c1 c2 e0 e1 e2)`` of the SOS multipliers."""
    big_m: tuple = ()


def _face_big_m(regions: Sequence[HPolyhedron]) -> list[np.ndarray]:
    """Per region, per face: max over every candidate region's vertices of a.x - b (>= 0)."""
    vertices = np.hstack([VPolytope(r).vertices() for r in regions]).T
    return [np.maximum((vertices @ r.A().T - r.b()).max(axis=0), 0.0) + 1e-6 for r in regions]


def build_misocp_program(regions: Sequence[HPolyhedron], start: Endpoint, goal: Endpoint,
                         options: MisocpOptions) -> MisocpProgram:
    """Formulate the mixed-integer program once, as a Drake ``MathematicalProgram``."""
    dimension = check_inputs(regions, start, goal)
    m, n = options.segments, options.degree
    if options.containment not in CONTAINMENTS:
        raise ValueError(f"containment must be one of {CONTAINMENTS}, got {options.containment!r}")
    if options.containment == "sos" and n != 3:
        raise ValueError("the sos containment is written for cubic segments (degree 3)")
    if n < 3 or m < 1:
        raise ValueError("need at least one segment of degree >= 3 (C2 joins, jerk objective)")
    program = MathematicalProgram()
    coefficients = np.array([program.NewContinuousVariables(n + 1, dimension, f"c{j}") for j in range(m)])
    assignment = program.NewBinaryVariables(m, len(regions), "H")
    big_m = _face_big_m(regions)

    def derivative_row(order: int, s: float) -> np.ndarray:  # d^k/ds^k of sum c_j s^j, as a row on c
        row = np.zeros(n + 1)
        for j in range(order, n + 1):
            row[j] = np.prod(np.arange(j - order + 1, j + 1)) * s ** (j - order)
        return row

    eye = np.eye(dimension)
    for c in range(dimension):  # boundary: position, zero velocity and acceleration at both ends
        for order in (1, 2):
            program.AddLinearEqualityConstraint(derivative_row(order, 0.0)[None], [0.0], coefficients[0, :, c])
            program.AddLinearEqualityConstraint(derivative_row(order, 1.0)[None], [0.0], coefficients[-1, :, c])
    for endpoint, j, s in ((start, 0, 0.0), (goal, m - 1, 1.0)):
        row = derivative_row(0, s)
        position = np.kron(eye, row[None])  # (d, (n+1) d) acting on coefficients[j].T.ravel()
        variables = coefficients[j].T.ravel()
        if isinstance(endpoint, HPolyhedron):
            program.AddLinearConstraint(endpoint.A() @ position, np.full(endpoint.b().size, -np.inf),
                                        endpoint.b(), variables)
        else:
            program.AddLinearEqualityConstraint(position, np.asarray(endpoint, dtype=float), variables)
    for j in range(m - 1):  # C0, C1, C2
        for order in range(3):
            row = np.concatenate([derivative_row(order, 1.0), -derivative_row(order, 0.0)])
            for c in range(dimension):
                program.AddLinearEqualityConstraint(
                    row[None], [0.0], np.concatenate([coefficients[j, :, c], coefficients[j + 1, :, c]]))
    for j in range(m):
        program.AddLinearEqualityConstraint(np.ones((1, len(regions))), [1.0], assignment[j])

    to_bezier = power_to_bezier_matrix(n)
    certificates = []
    for j in range(m):
        for r, region in enumerate(regions):
            a, b, big = region.A(), region.b(), big_m[r]
            if options.containment == "bezier":
                # a_f . (to_bezier @ C)_k - b_f <= M_f (1 - H): rows over (k, f); vars [C.T.ravel(), H].
                for k in range(n + 1):
                    lhs = np.hstack([np.kron(a, to_bezier[k][None]), big[:, None]])
                    program.AddLinearConstraint(lhs, np.full(b.size, -np.inf), b + big,
                                                np.concatenate([coefficients[j].T.ravel(), [assignment[j, r]]]))
                continue
            for f in range(a.shape[0]):
                # q(s) = b + M (1 - H) - a . p(s) = s (c0 + c1 s + c2 s^2) + (1 - s)(e0 + e1 s + e2 s^2)
                sos = program.NewContinuousVariables(6, f"s{j}_{r}_{f}")  # c0 c1 c2 e0 e1 e2
                certificates.append((j, r, f, sos))
                q = [-sum(a[f, c] * coefficients[j, k, c] for c in range(dimension)) for k in range(n + 1)]
                q[0] = q[0] + b[f] + big[f] * (1 - assignment[j, r])
                c0, c1, c2, e0, e1, e2 = sos
                for lhs, rhs in ((e0, q[0]), (c0 + e1 - e0, q[1]), (c1 + e2 - e1, q[2]), (c2 - e2, q[3])):
                    program.AddLinearEqualityConstraint(lhs - rhs == 0)
                # (2 c0)(2 c2) >= c1^2, i.e. c1^2 - 4 c0 c2 <= 0 (and c0, c2 >= 0).
                cone = np.array([[2.0, 0, 0], [0, 0, 2.0], [0, 1.0, 0]])
                program.AddRotatedLorentzConeConstraint(cone, np.zeros(3), sos[:3])
                program.AddRotatedLorentzConeConstraint(cone, np.zeros(3), sos[3:])

    # Objective: integral over s in [0, 1] of |p'''(s)|^2, one cost per squared quantity.
    jerk_gram = np.zeros((n + 1, n + 1))
    for i in range(3, n + 1):
        for k in range(3, n + 1):
            jerk_gram[i, k] = (i * (i - 1) * (i - 2)) * (k * (k - 1) * (k - 2)) / (i + k - 5)
    eigenvalues, vectors = np.linalg.eigh(jerk_gram)
    for j in range(m):
        for c in range(dimension):
            for value, vector in zip(eigenvalues, vectors.T, strict=True):
                if value > 1e-12:
                    program.AddQuadraticCost(2 * value * np.outer(vector, vector), np.zeros(n + 1),
                                             coefficients[j, :, c], is_convex=True)
    return MisocpProgram(program, coefficients, assignment, tuple(certificates), tuple(big_m))


def sos_certificate(built: MisocpProgram, regions: Sequence[HPolyhedron], values: np.ndarray,
                    assignment: np.ndarray) -> dict[int, float]:
    """A complete feasible point of the sos program from a bezier-containment solution, exactly.

    With Bernstein coefficients beta_k = b + M (1 - H) - a.P_k >= 0 (control points contained),
    q = s (beta3 s^2 + 3 beta1 (1 - s)^2) + (1 - s)(beta0 (1 - s)^2 + 3 beta2 s^2): both multipliers are sums
    of squares with non-negative weights, so every cone holds.
    """
    to_bezier = power_to_bezier_matrix(3)
    index = built.program.FindDecisionVariableIndices
    point = dict(zip(index(built.coefficients.ravel()), values.ravel(), strict=True))
    point.update(zip(index(built.assignment.ravel()), assignment.ravel(), strict=True))
    for j, r, f, sos in built.certificates:
        a, b = regions[r].A()[f], regions[r].b()[f]
        beta = b + built.big_m[r][f] * (1 - assignment[j, r]) - (to_bezier @ values[j]) @ a
        beta = np.maximum(beta, 0.0)
        c = [3 * beta[1], -6 * beta[1], 3 * beta[1] + beta[3], beta[0], -2 * beta[0], beta[0] + 3 * beta[2]]
        point.update(zip(index(sos), c, strict=True))
    return point


def _segments(values: np.ndarray, options: MisocpOptions) -> tuple[BezierSegment, ...]:
    to_bezier = power_to_bezier_matrix(options.degree)
    return tuple(BezierSegment(options.segment_duration_s, to_bezier @ values[j]) for j in range(values.shape[0]))


def _result(method, solver_name, status, values, assignment, cost, gap, elapsed, message, options,
            region_path) -> SmoothPath:
    if values is None:
        return failed_path(method, solver_name, elapsed, message, region_path)
    chosen = tuple(int(np.argmax(row)) for row in assignment)
    segment_regions = tuple(region_path[i] for i in chosen) if region_path else chosen
    return SmoothPath(method=method, status=status, segments=_segments(values, options), solver=solver_name,
                      solve_time_s=elapsed, region_path=segment_regions, cost=cost, gap=gap, message=message)


def solve_misocp_path(regions: Sequence[HPolyhedron], start: Endpoint, goal: Endpoint, *,
                      options: MisocpOptions | None = None, region_path: Sequence[int] = ()) -> SmoothPath:
    """Solve the mixed-integer baseline through ``regions`` (each segment picks one of them).

    Returns a :class:`SmoothPath` with method ``misocp_<containment>``; status ``optimal`` (within the gap),
    ``time_limit`` (a feasible path when time ran out; ``gap`` says how far from proven) or ``failed``.
    ``region_path`` in the result lists, per segment, the region it was assigned (caller's indices).

    Raises:
        SolverFailure: the requested solver is not available here (gurobi/mosek unlicensed).
    """
    options = options or MisocpOptions()
    if options.solver not in SOLVERS:
        raise ValueError(f"solver must be one of {SOLVERS}, got {options.solver!r}")
    method = f"misocp_{options.containment}"
    clock = time.perf_counter()
    if options.solver == "branch_and_bound":
        return _solve_branch_and_bound(regions, start, goal, options, region_path, method, clock)
    built = build_misocp_program(regions, start, goal, options)
    shape = built.coefficients.shape
    if options.solver == "scip":
        index = built.program.FindDecisionVariableIndices
        partial = None
        if options.warm_start and options.containment == "sos":
            remaining = max(options.time_limit_s - (time.perf_counter() - clock), 1.0)
            first = solve_misocp_path(regions, start, goal, options=replace(
                options, containment="bezier", warm_start=False, time_limit_s=remaining))
            if first.ok:
                to_power = np.linalg.inv(power_to_bezier_matrix(options.degree))
                values = np.array([to_power @ s.control_points for s in first.segments])
                chosen = np.zeros(built.assignment.shape)
                chosen[np.arange(shape[0]), list(first.region_path)] = 1  # local indices: no region_path given
                partial = sos_certificate(built, regions, values, chosen)
        remaining = max(options.time_limit_s - (time.perf_counter() - clock), 1.0)
        solution: ScipSolution = solve_with_scip(built.program, time_limit_s=remaining,
                                                 relative_gap=options.relative_gap, partial_solution=partial)
        elapsed = time.perf_counter() - clock
        if solution.values is None:
            return failed_path(method, "scip", elapsed, solution.message, region_path)
        values = solution.values[index(built.coefficients.ravel())].reshape(shape)
        assignment = solution.values[index(built.assignment.ravel())].reshape(built.assignment.shape)
        return _result(method, "scip", solution.status, values, assignment, solution.objective, solution.gap,
                       elapsed, solution.message, options, region_path)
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
    return _result(method, options.solver, "optimal", result.GetSolution(built.coefficients),
                   result.GetSolution(built.assignment), float(result.get_optimal_cost()), float("nan"), elapsed,
                   "", options, region_path)


def _branch_and_bound_child(arrays, start, goal, options, queue) -> None:
    """Child process: rebuild the program from plain arrays and run Drake's branch and bound."""
    from pydrake.solvers import ClarabelSolver, MixedIntegerBranchAndBound

    regions = [HPolyhedron(a, b) for a, b in arrays]
    def as_endpoint(e):
        return (HPolyhedron(*e) if isinstance(e, tuple) else e)
    built = build_misocp_program(regions, as_endpoint(start), as_endpoint(goal), options)
    bnb = MixedIntegerBranchAndBound(built.program, ClarabelSolver().solver_id())
    outcome = bnb.Solve()
    if outcome.name != "kSolutionFound":
        queue.put((None, None, float("nan"), str(outcome)))
        return
    values = np.array([[[bnb.GetSolution(v) for v in row] for row in seg] for seg in built.coefficients])
    assignment = np.array([[bnb.GetSolution(v) for v in row] for row in built.assignment])
    queue.put((values, assignment, float(bnb.GetOptimalCost()), ""))


def _solve_branch_and_bound(regions, start, goal, options, region_path, method, clock) -> SmoothPath:
    check_inputs(regions, start, goal)
    def pack(e):
        return ((e.A(), e.b()) if isinstance(e, HPolyhedron) else np.asarray(e, dtype=float))
    context = multiprocessing.get_context("spawn")
    queue = context.Queue()
    child = context.Process(target=_branch_and_bound_child,
                            args=([(r.A(), r.b()) for r in regions], pack(start), pack(goal), options, queue))
    child.start()
    values, assignment, cost = None, None, float("nan")
    message = f"branch and bound: no answer within the {options.time_limit_s:g} s process timeout"
    deadline = time.perf_counter() + options.time_limit_s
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
    return _result(method, "drake_branch_and_bound_clarabel", status, values, assignment, cost, 0.0, elapsed,
                   message, options, region_path)

