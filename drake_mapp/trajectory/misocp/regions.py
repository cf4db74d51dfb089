"""Which regions each segment of the mixed-integer baseline may use, and a first feasible assignment.

Takes the regions, start and goal of :mod:`.model`; gives per-segment candidate regions that provably
keep the optimum, and an incumbent (a feasible path of the exact model, with its cost), all from convex
programs solved by Clarabel (an interior-point conic solver: exact relaxations, no outer approximation):

* :func:`reachable_candidates` - consecutive segments share an end point, so segment j can only be in a
  region that is at most j steps (in the graph of regions that meet) from one holding the start and at most
  ``segments - 1 - j`` steps from one holding the goal. Exact: it removes only assignments with no path.
* :class:`Relaxation` - the hull formulation with the binaries continuous, built once; each solve fixes some
  binaries through their bounds. With every binary fixed it is the exact convex program of that assignment.
* :func:`find_incumbent` - first assignments: the shortest polyline through the regions in order flown in
  equal-time segments with the minimum-jerk rest-to-rest profile or at constant speed
  (:func:`profile_seed`), every region in order with segments in proportion to its piece
  (:func:`proportional_seed`), and a relaxation-guided dive (fix the segment whose relaxed choice is most decided,
  re-solve; an infeasible fix is flipped to 0); then a local search from the cheapest (move one segment to
  another region, or from one run of equal regions to another) while the cost falls. Gives a feasible
  assignment and its exact cost U.
* :func:`prune_by_bound` - segment j in region r is dropped when the relaxation with ``H[j, r] = 1`` costs
  more than U (or is infeasible): every solution using it costs at least that bound, so more than a known
  solution, and the optimum never uses it. Repeated while it drops something (each drop tightens the
  next relaxations); what is kept contains every solution that costs at most U, so the optimum is kept.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
from pydrake.geometry.optimization import HPolyhedron
from pydrake.solvers import ClarabelSolver, MathematicalProgramResult, SolutionResult

from drake_mapp.trajectory.common import Endpoint
from drake_mapp.trajectory.misocp.model import MisocpProgram, MisocpShape, formulate_misocp

Candidates = tuple[tuple[int, ...], ...]


def _touches(endpoint: Endpoint, region: HPolyhedron, tolerance: float) -> bool:
    if isinstance(endpoint, HPolyhedron):
        meet = endpoint.Intersection(region)
        return not HPolyhedron(meet.A(), meet.b() + tolerance).IsEmpty()
    return region.PointInSet(np.asarray(endpoint, dtype=float), tolerance)


def reachable_candidates(regions: Sequence[HPolyhedron], start: Endpoint, goal: Endpoint, segments: int,
                         adjacency: np.ndarray, tolerance: float = 1e-6) -> Candidates:
    """Per segment, the regions a feasible path can use there (see the module text)."""
    import networkx as nx  # here, not at import: only the mixed-integer method needs it (0.3 s to import)

    graph = nx.from_numpy_array(adjacency.astype(int))
    sources = [r for r, region in enumerate(regions) if _touches(start, region, tolerance)]
    targets = [r for r, region in enumerate(regions) if _touches(goal, region, tolerance)]
    from_start = nx.multi_source_dijkstra_path_length(graph, sources, weight=None) if sources else {}
    to_goal = nx.multi_source_dijkstra_path_length(graph, targets, weight=None) if targets else {}
    far = segments + 1
    return tuple(tuple(r for r in range(len(regions))
                       if from_start.get(r, far) <= j and to_goal.get(r, far) <= segments - 1 - j)
                 for j in range(segments))


@dataclass(frozen=True)
class Relaxed:
    """One solve of the relaxation: ``cost`` is inf when it is infeasible, NaN when the solver failed."""

    cost: float
    assignment: np.ndarray | None
    result: MathematicalProgramResult | None

    @property
    def infeasible(self) -> bool:
        return self.cost == np.inf


class Relaxation:
    """The hull formulation with continuous binaries, built once and re-solved under fixings."""

    def __init__(self, regions, start, goal, shape: MisocpShape, *, candidates: Candidates, adjacency: np.ndarray):
        self.built: MisocpProgram = formulate_misocp(regions, start, goal, replace(shape, formulation="hull"),
                                                     candidates=candidates, adjacency=adjacency, relaxed=True)
        self.solver = ClarabelSolver()
        self.solves = 0

    def solve(self, fixed: dict[tuple[int, int], float]) -> Relaxed:
        """Solve with ``H[j, r]`` fixed to ``fixed[j, r]`` (0 or 1) and every other candidate free in [0, 1]."""
        for key, binding in self.built.assignment_bounds.items():
            value = fixed.get(key)
            binding.evaluator().set_bounds([0.0 if value is None else value], [1.0 if value is None else value])
        self.solves += 1
        result = self.solver.Solve(self.built.program)
        if result.is_success():
            return Relaxed(float(result.get_optimal_cost()), result.GetSolution(self.built.assignment), result)
        infeasible = result.get_solution_result() in (SolutionResult.kInfeasibleConstraints,
                                                      SolutionResult.kInfeasibleOrUnbounded)
        return Relaxed(np.inf if infeasible else float("nan"), None, None)

    def solve_assignment(self, sequence: Sequence[int]) -> Relaxed:
        """The exact convex program of one assignment (segment j in region ``sequence[j]``)."""
        fixed = {key: float(sequence[key[0]] == key[1]) for key in self.built.assignment_bounds}
        if any(sequence[j] not in self.built.candidates[j] for j in range(len(sequence))):
            return Relaxed(np.inf, None, None)
        return self.solve(fixed)


def _walk(sequence: Sequence[int], adjacency: np.ndarray) -> bool:
    return all(adjacency[a, b] for a, b in zip(sequence, sequence[1:], strict=False))


def shortest_polyline(regions: Sequence[HPolyhedron], start: Endpoint, goal: Endpoint) -> np.ndarray | None:
    """The shortest polyline start - x_1 - ... - x_{k-1} - goal with x_i in regions i-1 and i (so piece i lies
    in region i), by a small second-order cone program; None when it has no solution."""
    from pydrake.solvers import MathematicalProgram

    count, dimension = len(regions), regions[0].ambient_dimension()
    program = MathematicalProgram()
    points = program.NewContinuousVariables(count + 1, dimension, "x")
    for i, endpoint in ((0, start), (count, goal)):
        if isinstance(endpoint, HPolyhedron):
            program.AddLinearConstraint(endpoint.A(), np.full(endpoint.b().size, -np.inf), endpoint.b(), points[i])
        else:
            program.AddLinearEqualityConstraint(np.eye(dimension), np.asarray(endpoint, float), points[i])
    for i, region in enumerate(regions):
        for k in (i, i + 1):
            program.AddLinearConstraint(region.A(), np.full(region.b().size, -np.inf), region.b(), points[k])
    lengths = program.NewContinuousVariables(count, "l")
    cone = np.zeros((dimension + 1, 2 * dimension + 1))  # (l_i, x_{i+1} - x_i) on (l_i, x_i, x_{i+1})
    cone[0, 0] = 1.0
    cone[1:, 1:dimension + 1], cone[1:, dimension + 1:] = -np.eye(dimension), np.eye(dimension)
    for i in range(count):
        program.AddLorentzConeConstraint(cone, np.zeros(dimension + 1),
                                         np.concatenate([[lengths[i]], points[i], points[i + 1]]))
    program.AddLinearCost(np.ones(count), lengths)
    result = ClarabelSolver().Solve(program)
    return result.GetSolution(points) if result.is_success() else None


def proportional_seed(polyline: np.ndarray, segments: int) -> tuple[int, ...] | None:
    """Every region in order, each with segments in proportion to the length of its piece of ``polyline``
    (at least one each); None when there are more regions than segments."""
    count = len(polyline) - 1
    if count > segments:
        return None
    lengths = np.linalg.norm(np.diff(polyline, axis=0), axis=1) + 1e-9
    counts = np.ones(count, dtype=int)
    for _ in range(segments - count):
        counts[np.argmax(lengths / lengths.sum() * segments - counts)] += 1
    return tuple(r for r, n in enumerate(counts) for _ in range(n))


def profile_seed(polyline: np.ndarray, segments: int, *, rest_to_rest: bool = True) -> tuple[int, ...]:
    """Region per segment when the path follows ``polyline`` (piece i in region i) in equal-time segments:
    segment j covers the arc from sigma(j / m) to sigma((j + 1) / m) of the length, with sigma the
    rest-to-rest minimum-jerk profile 10 t^3 - 15 t^4 + 6 t^5 (or t), and takes the region of the piece
    holding the middle of that arc."""
    ends = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(polyline, axis=0), axis=1))])
    def sigma(t):
        return 10 * t**3 - 15 * t**4 + 6 * t**5 if rest_to_rest else t
    middles = [(sigma(j / segments) + sigma((j + 1) / segments)) / 2 * ends[-1] for j in range(segments)]
    pieces = len(polyline) - 1
    return tuple(int(min(np.searchsorted(ends, x, side="right") - 1, pieces - 1)) for x in middles)


def find_incumbent(relaxation: Relaxation, adjacency: np.ndarray, seeds: Sequence[Sequence[int]] = (), *,
                   local_search_moves: int = 2, deadline: float = np.inf) -> tuple[float, tuple[int, ...]] | None:
    """A feasible assignment and its exact cost, or None (see the module text)."""
    found = [_dive(relaxation, deadline)]
    for seed in dict.fromkeys(tuple(seed) for seed in seeds if seed is not None):
        exact = relaxation.solve_assignment(seed)
        found.append((exact.cost, seed) if np.isfinite(exact.cost) else None)
    found = [f for f in found if f is not None]
    if not found:
        return None
    best = min(found)
    candidates = relaxation.built.candidates
    for _ in range(local_search_moves):
        improved = False
        for sequence in _neighbours(best[1], candidates):
            if time.perf_counter() > deadline:
                break
            if not _walk(sequence, adjacency):
                continue
            trial = relaxation.solve_assignment(sequence)
            if np.isfinite(trial.cost) and trial.cost < best[0] * (1 - 1e-9):
                best, improved = (trial.cost, sequence), True
                break  # first improvement: the neighbourhood of the new best next
        if not improved:
            break
    return best


def _neighbours(sequence: tuple[int, ...], candidates: Candidates):
    """Assignments one move away: one segment to another candidate region, or one segment taken from a run
    of equal regions and given to another run (the runs between shift by one; a run can vanish)."""
    seen = {sequence}
    def fresh(other):
        other = tuple(other)
        if other not in seen and all(r in candidates[j] for j, r in enumerate(other)):
            seen.add(other)
            return True
        return False
    for j, choices in enumerate(candidates):
        for r in choices:
            moved = sequence[:j] + (r,) + sequence[j + 1:]
            if fresh(moved):
                yield moved
    runs = [[sequence[0], 1]]
    for r in sequence[1:]:
        if r == runs[-1][0]:
            runs[-1][1] += 1
        else:
            runs.append([r, 1])
    for source in range(len(runs)):
        for target in range(len(runs)):
            if source == target:
                continue
            counts = [n for _, n in runs]
            counts[source] -= 1
            counts[target] += 1
            moved = tuple(r for (r, _), n in zip(runs, counts, strict=True) for _ in range(n))
            if fresh(moved):
                yield moved


def _dive(relaxation: Relaxation, deadline: float) -> tuple[float, tuple[int, ...]] | None:
    candidates = relaxation.built.candidates
    fixed: dict[tuple[int, int], float] = {}
    decided: dict[int, int] = {j: c[0] for j, c in enumerate(candidates) if len(c) == 1}
    for j, r in decided.items():
        fixed[j, r] = 1.0
    current = relaxation.solve(fixed)
    while len(decided) < len(candidates):
        if time.perf_counter() > deadline or not np.isfinite(current.cost):
            return None
        open_pairs = [(current.assignment[j, r], j, r) for j, c in enumerate(candidates) if j not in decided
                      for r in c if (j, r) not in fixed]
        if not open_pairs:
            return None
        _, j, r = max(open_pairs)
        trial = relaxation.solve({**fixed, (j, r): 1.0})
        if np.isfinite(trial.cost):
            fixed[j, r] = 1.0
            decided[j] = r
            current = trial
        else:  # this choice cannot be completed (or the solver failed on it): forbid it and go on
            fixed[j, r] = 0.0
            current = relaxation.solve(fixed)
    return current.cost, tuple(decided[j] for j in range(len(candidates)))


def prune_by_bound(relaxation: Relaxation, bound: float, *, tolerance: float = 1e-4,
                   deadline: float = np.inf) -> Candidates:
    """The candidates kept after dropping every (j, r) whose relaxation with H[j, r] = 1 costs more than
    ``bound * (1 + tolerance)`` or is infeasible, repeated until nothing more drops (or the deadline)."""
    keep = {j: list(c) for j, c in enumerate(relaxation.built.candidates)}
    dropped: dict[tuple[int, int], float] = {}
    changed = True
    while changed and time.perf_counter() < deadline:
        changed = False
        for j in keep:
            for r in list(keep[j]):
                if len(keep[j]) == 1 or time.perf_counter() > deadline:
                    continue
                probe = relaxation.solve({**dropped, (j, r): 1.0})
                if probe.infeasible or probe.cost > bound * (1 + tolerance):
                    keep[j].remove(r)
                    dropped[j, r] = 0.0
                    changed = True
    return tuple(tuple(keep[j]) for j in sorted(keep))
