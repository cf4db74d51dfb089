"""Linear paths: the shortest polyline through a region path, and the all-pairs distance table.

Takes a scenario, its :class:`~drake_mapp.geometry.cover.builder.RegionCover` and
:class:`~drake_mapp.geometry.graph.RegionGraph` and gives back a frozen :class:`DistanceTable` holding one
:class:`LinearPath` per ordered pair of regions of interest; the task planner reads only
``DistanceTable.lengths()``.

For a region path R_0..R_{k-1} the waypoints x_0..x_k are the variables of a Drake ``MathematicalProgram``:
x_0 lies in R_0 and at the origin, x_i in R_{i-1} ∩ R_i, x_k in R_{k-1} and at the destination, so every
segment x_i -> x_{i+1} lies in the convex, obstacle-free R_i -- the first and last segments included (the
paper's code left those two unconstrained). "At" is the free point of the region of interest
(``endpoints='fixed'``, default: consecutive flights then join up and the table's lengths add up to what is
flown) or anywhere in the region of interest (``'free'``, the paper's choice). Objectives: ``'length'``,
the true length (sum of segment norms, an SOCP; default) or ``'squared'``, the paper's sum of squared
segment lengths (a QP).

Region paths: ``'hop_count'`` is the paper's fewest-regions path; ``'length_aware'`` (default) solves the
hop-count path and a few more candidates from :func:`~drake_mapp.geometry.region_paths.candidate_region_paths`
and keeps the shortest polyline, so it is never longer than the paper's choice; in 2D it also tries the
regions along the exact shortest free path between the two free points (:func:`shortest_free_polylines`,
:func:`~drake_mapp.geometry.region_paths.region_path_along`), which the cover's shortcut regions make available.
The problem is symmetric, so each unordered pair is solved once and reversed.
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from pydrake.geometry.optimization import HPolyhedron
from pydrake.solvers import MathematicalProgram

from drake_mapp.exceptions import GeometryError, OptionsError, SolverFailure
from drake_mapp.geometry.cover.builder import RegionCover, roi_polyhedron
from drake_mapp.geometry.graph import RegionGraph
from drake_mapp.geometry.region_paths import candidate_region_paths, hop_count_region_path, region_path_along
from drake_mapp.geometry.visibility import visibility_paths
from drake_mapp.scenario import Scenario
from drake_mapp.solvers import check_solver_name, make_solver
from drake_mapp.status import PathStatus

OBJECTIVES = ("length", "squared")
REGION_PATH_RULES = ("length_aware", "hop_count")
_STAGE = "linear path"


@dataclass(frozen=True, kw_only=True)
class LinearPathOptions:
    """How linear paths are found."""

    objective: str = "length"
    """'length' (sum of segment lengths, SOCP) or 'squared' (sum of squared lengths, the paper's QP)."""
    endpoints: str = "fixed"
    """'fixed' (at each region of interest's free point) or 'free' (anywhere in it and its safe region)."""
    region_paths: str = "length_aware"
    """'length_aware' (shortest of several candidates) or 'hop_count' (the paper's fewest regions)."""
    candidate_count: int = 5
    """Candidates besides the hop-count path that 'length_aware' solves per pair."""
    visibility_guided: bool = True
    """'length_aware' also tries the regions along the shortest free path between the two free points
    (exact visibility graph among the obstacles, 2D only), when the cover has a chain of regions there."""
    guide_clearance: float = 0.2
    """That shortest path rounds obstacle corners this far out (the cover's ``shortcut_clearance``)."""
    solver: str | None = None
    """A Drake solver name ('Clarabel', 'OSQP', 'SCS', 'Mosek', 'Gurobi', ...); None lets Drake choose."""

    def __post_init__(self):
        if self.objective not in OBJECTIVES:
            raise OptionsError(f"objective = {self.objective!r}: must be one of {OBJECTIVES}")
        if self.endpoints not in ("fixed", "free"):
            raise OptionsError(f"endpoints = {self.endpoints!r}: must be 'fixed' or 'free'")
        if self.region_paths not in REGION_PATH_RULES:
            raise OptionsError(f"region_paths = {self.region_paths!r}: must be one of {REGION_PATH_RULES}")
        check_solver_name(self.solver)


@dataclass(frozen=True)
class WaypointSolution:
    """The optimal waypoints through one region path."""

    waypoints: np.ndarray
    """Shape (len(regions) + 1, d)."""
    cost: float
    """The objective's optimal value."""
    length: float
    """True polyline length."""
    status: PathStatus
    solver: str
    solve_time_s: float

    def __post_init__(self):
        object.__setattr__(self, "status", PathStatus(self.status))


@dataclass(frozen=True)
class LinearPath:
    """The shortest obstacle-free polyline from one region of interest to another."""

    origin: str
    destination: str
    region_path: tuple[int, ...]
    """Indices into cover.regions; segment i lies in cover.regions[region_path[i]]."""
    waypoints: np.ndarray
    """Shape (len(region_path) + 1, d); waypoints[0] in the origin, waypoints[-1] in the destination."""
    length: float
    """True polyline length."""
    status: PathStatus
    solver: str
    solve_time_s: float
    """Solver time summed over every candidate region path tried."""
    objective: str = "length"
    cost: float = float("nan")
    hop_count_region_path: tuple[int, ...] = ()
    """The paper's fewest-regions path, for comparison."""
    hop_count_length: float = float("nan")
    """Length of the linear path through hop_count_region_path (same objective and endpoints)."""
    candidates_evaluated: int = 1

    def __post_init__(self):
        object.__setattr__(self, "status", PathStatus(self.status))

    def reversed(self) -> LinearPath:
        """The same path flown from destination to origin."""
        return LinearPath(self.destination, self.origin, self.region_path[::-1], self.waypoints[::-1].copy(),
                          self.length, self.status, self.solver, self.solve_time_s, self.objective, self.cost,
                          self.hop_count_region_path[::-1], self.hop_count_length, self.candidates_evaluated)


@dataclass(frozen=True)
class DistanceTable:
    """A linear path for every ordered pair of distinct regions of interest."""

    paths: Mapping[tuple[str, str], LinearPath]
    build_time_s: float = 0.0
    options: LinearPathOptions = LinearPathOptions()

    def length(self, origin: str, destination: str) -> float:
        """Length of the linear path from ``origin`` to ``destination``."""
        try:
            return self.paths[(origin, destination)].length
        except KeyError:
            raise KeyError(f"no linear path from {origin!r} to {destination!r}") from None

    def lengths(self) -> dict[tuple[str, str], float]:
        """Path length per ordered pair of distinct region-of-interest names (what the planner needs)."""
        return {pair: path.length for pair, path in self.paths.items()}

    @property
    def solve_time_s(self) -> float:
        return sum(path.solve_time_s for path in self.paths.values())


def _polyline_length(waypoints: np.ndarray) -> float:
    return float(np.sum(np.linalg.norm(np.diff(waypoints, axis=0), axis=1)))


def _constrain_in(prog: MathematicalProgram, polyhedron: HPolyhedron, x) -> None:
    A, b = polyhedron.A(), polyhedron.b()
    prog.AddLinearConstraint(A, np.full(len(b), -np.inf), b, x)


def solve_linear_path(regions: Sequence[HPolyhedron], start: np.ndarray | HPolyhedron,
                      goal: np.ndarray | HPolyhedron, *, objective: str = "length",
                      solver: str | None = None) -> WaypointSolution:
    """Shortest polyline through ``regions`` in order, one segment per region.

    ``start`` and ``goal`` are each a point (the waypoint is fixed there) or an ``HPolyhedron`` the
    waypoint must lie in (as well as in the first or last region).

    Raises:
        SolverFailure: the program is infeasible (e.g. a fixed endpoint outside its region, or two
            consecutive regions that do not intersect) or the solver fails.
    """
    if not regions:
        raise GeometryError("a linear path needs at least one region")
    if objective not in OBJECTIVES:
        raise OptionsError(f"objective = {objective!r}: must be one of {OBJECTIVES}")
    dimension = regions[0].ambient_dimension()
    prog = MathematicalProgram()
    x = prog.NewContinuousVariables(len(regions) + 1, dimension, "x")
    for i, region in enumerate(regions):
        _constrain_in(prog, region, x[i])  # segment i runs from x[i] to x[i + 1], both in region i
        _constrain_in(prog, region, x[i + 1])
    for waypoint, end in ((x[0], start), (x[-1], goal)):
        if isinstance(end, HPolyhedron):
            _constrain_in(prog, end, waypoint)
        else:
            point = np.asarray(end, dtype=float)
            prog.AddBoundingBoxConstraint(point, point, waypoint)
    difference = np.hstack([-np.eye(dimension), np.eye(dimension)])
    for i in range(len(regions)):
        segment = np.concatenate([x[i], x[i + 1]])
        if objective == "length":
            prog.AddL2NormCostUsingConicConstraint(difference, np.zeros(dimension), segment)
        else:
            prog.AddQuadraticCost(2 * difference.T @ difference, np.zeros(2 * dimension), segment,
                                  is_convex=True)
    chosen = make_solver(solver, prog, stage=_STAGE)
    began = time.perf_counter()
    result = chosen.Solve(prog)
    elapsed = time.perf_counter() - began
    name = chosen.solver_id().name()
    if not result.is_success():
        reason = f"{result.get_solution_result()} for a path through {len(regions)} regions"
        raise SolverFailure(_STAGE, name, reason)
    waypoints = np.asarray(result.GetSolution(x), dtype=float).reshape(len(regions) + 1, dimension)
    return WaypointSolution(waypoints, float(result.get_optimal_cost()), _polyline_length(waypoints),
                            PathStatus.OPTIMAL, name, elapsed)


class SolvedPrograms:
    """The linear programs solved for one cover as it grows (the adaptive stage's rounds), so that none is solved
    twice: a round only adds regions to the cover, so a region index names the same region in every round, and
    a program is fixed by its region path, its endpoints and the options. Reset when given a cover that does
    not extend the last one (other regions, or other free points)."""

    def __init__(self):
        self._regions: tuple[HPolyhedron, ...] = ()
        self._points: dict[str, np.ndarray] = {}
        self._found: dict[tuple, WaypointSolution | SolverFailure] = {}

    def attach(self, cover: RegionCover) -> None:
        """Keep the solutions if ``cover`` extends the cover they were solved on, else forget them."""
        old, new = self._regions, cover.regions
        extends = len(new) >= len(old) and all(a is b for a, b in zip(old, new, strict=False))
        same_points = self._points.keys() == cover.roi_points.keys() and all(
            np.array_equal(point, cover.roi_points[name]) for name, point in self._points.items())
        if not (extends and same_points):
            self._found.clear()
        self._regions, self._points = new, dict(cover.roi_points)

    def __len__(self) -> int:
        """How many programs are kept."""
        return len(self._found)

    def solve(self, key: tuple, solve) -> WaypointSolution:
        """The solution of the program named by ``key``, from ``solve()`` the first time (a SolverFailure is
        kept and raised again too)."""
        if key not in self._found:
            try:
                self._found[key] = solve()
            except SolverFailure as failure:
                self._found[key] = failure
        found = self._found[key]
        if isinstance(found, SolverFailure):
            raise found
        return found


def _endpoint(scenario: Scenario, cover: RegionCover, roi: str, mode: str) -> np.ndarray | HPolyhedron:
    return cover.roi_points[roi] if mode == "fixed" else roi_polyhedron(scenario.region_of_interest(roi))


def shortest_free_polylines(scenario: Scenario, cover: RegionCover, *,
                            clearance: float = 0.2) -> dict[tuple[str, str], np.ndarray]:
    """Per ordered pair of regions of interest, the shortest free polyline between their free points
    (visibility graph among the obstacles, corners rounded ``clearance`` out); empty in 3D."""
    if scenario.dimension != 2:
        return {}
    names = [name for name in scenario.roi_names if name in cover.roi_points]
    visibility = visibility_paths([o.vertices for o in scenario.obstacles],
                                  np.array([cover.roi_points[n] for n in names]).reshape(-1, 2),
                                  scenario.bounds_min, scenario.bounds_max, clearance=clearance)
    return {(a, b): visibility.path(i, j) for (i, a), (j, b) in itertools.permutations(enumerate(names), 2)}


def linear_path(scenario: Scenario, cover: RegionCover, graph: RegionGraph, origin: str, destination: str, *,
                options: LinearPathOptions | None = None,
                guide: np.ndarray | Sequence[np.ndarray] | None = None,
                solved: SolvedPrograms | None = None) -> LinearPath:
    """The shortest linear path from ``origin`` to ``destination`` (see the module docstring).

    ``guide`` (a free polyline from origin to destination, e.g. from :func:`shortest_free_polylines`, or a
    list of them) adds the regions along each as a candidate region path for 'length_aware'. ``solved``
    (attached to ``cover``) keeps the programs solved for earlier rounds of a growing cover.
    """
    options = options or LinearPathOptions()
    for name in (origin, destination):
        if name not in graph.roi_region:
            raise GeometryError(f"no region of interest named {name!r}; known: {', '.join(graph.roi_region)}")
    start = _endpoint(scenario, cover, origin, options.endpoints)
    goal = _endpoint(scenario, cover, destination, options.endpoints)
    if options.region_paths == "hop_count":
        candidates = (hop_count_region_path(graph, origin, destination, endpoints=options.endpoints),)
    else:
        guides = [] if guide is None else [guide] if isinstance(guide, np.ndarray) else list(guide)
        alongs = [along for polyline in guides
                  if (along := region_path_along(graph, cover.regions, polyline, origin, destination,
                                                 endpoints=options.endpoints)) is not None]
        # with a chain of regions along a (near) shortest free path, one estimated candidate is enough
        candidates = candidate_region_paths(graph, origin, destination, endpoints=options.endpoints,
                                            count=1 if alongs else options.candidate_count)
        for along in alongs:
            if along not in candidates:
                candidates = (*candidates, along)
    best: tuple[WaypointSolution, tuple[int, ...]] | None = None
    hop_solution: WaypointSolution | None = None
    total_time = 0.0
    for index, region_path in enumerate(candidates):
        def solve(region_path=region_path):
            return solve_linear_path([cover.regions[i] for i in region_path], start, goal,
                                     objective=options.objective, solver=options.solver)

        key = (tuple(region_path), origin, destination, options.endpoints, options.objective, options.solver)
        try:
            solution = solve() if solved is None else solved.solve(key, solve)
        except SolverFailure:
            if index == 0:  # the hop-count path must work: its regions overlap by construction
                raise
            continue
        total_time += solution.solve_time_s
        if index == 0:
            hop_solution = solution
        if best is None or solution.length < best[0].length - 1e-9:
            best = (solution, region_path)
    assert best is not None and hop_solution is not None
    solution, region_path = best
    return LinearPath(origin, destination, tuple(region_path), solution.waypoints, solution.length,
                      solution.status, solution.solver, total_time, options.objective, solution.cost,
                      tuple(candidates[0]), hop_solution.length, len(candidates))


def build_distance_table(scenario: Scenario, cover: RegionCover, graph: RegionGraph, *,
                         options: LinearPathOptions | None = None,
                         guides: Mapping[tuple[str, str], np.ndarray | Sequence[np.ndarray]] | None = None,
                         solved: SolvedPrograms | None = None) -> DistanceTable:
    """Linear paths between every ordered pair of distinct regions of interest.

    ``guides`` (per ordered pair, free polylines between the free points, e.g. the exact oracle's) replaces
    :func:`shortest_free_polylines` for 'length_aware' with ``visibility_guided``. ``solved`` keeps the
    programs solved for an earlier version of ``cover`` (the adaptive stage's rounds), so none is solved twice.

    Raises:
        GeometryError: a region of interest is unknown to the graph.
        SolverFailure: a linear program fails.
    """
    began = time.perf_counter()
    options = options or LinearPathOptions()
    if not (options.visibility_guided and options.region_paths == "length_aware"):
        guides = {}
    elif guides is None:
        guides = shortest_free_polylines(scenario, cover, clearance=options.guide_clearance)
    if solved is not None:
        solved.attach(cover)
    paths: dict[tuple[str, str], LinearPath] = {}
    for origin, destination in itertools.combinations(scenario.roi_names, 2):
        path = linear_path(scenario, cover, graph, origin, destination, options=options,
                           guide=guides.get((origin, destination)), solved=solved)
        paths[(origin, destination)] = path
        paths[(destination, origin)] = path.reversed()
    return DistanceTable(paths=paths, build_time_s=time.perf_counter() - began, options=options)
