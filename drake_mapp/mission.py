"""The whole mission: scenario in, a consistent plan with one smooth path per flight out.

Takes a :class:`~drake_mapp.scenario.Scenario` and :class:`MissionOptions`; gives a frozen
:class:`MissionPlan` holding every stage's result (regions, graph, linear distance table, activity plan,
smooth paths, energy replay) and their times.

The consistency loop closes what the paper left open (its smooth paths were 4-46 % longer than the linear
paths the planner was told about, so the planned mission could run out of battery):

1. plan the activities with the current length table (first: the linear paths);
2. fly a smooth path for every navigate action of that plan;
3. replay the schedule as flown (each navigate lasting smooth length / speed and costing
   energy per length x smooth length, later actions of that vehicle shifted);
   then, where two vehicles flying at the same time would come closer than the scenario's separation, delay
   departures (the vehicle waits on the ground where it stands; :mod:`drake_mapp.flight.separation`) and replay
   that schedule again with battery and goals;
4. where a flown pair's smooth length differs from the length the planner used, put the smooth length into
   the table and plan again; stop when every flown pair was planned with the length actually flown.

So the final schedule's navigate durations and energies are those of the smooth paths, and the replay
that accepts it uses those same lengths. The loop ends within ``max_iterations``; otherwise the plan is
returned with status ``inconsistent`` and the violation.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace

from drake_mapp.activity.engines import PortfolioOptions
from drake_mapp.activity.model import diagnose_mission
from drake_mapp.activity.portfolio import plan_activities
from drake_mapp.activity.schedule import ActivityPlan, Replay, ScheduledAction, replay
from drake_mapp.exceptions import DrakeMappError, GeometryError, InfeasibleMission, SolverFailure
from drake_mapp.flight.limits import FlightTimes, LimitCheck, LimitOptions, check_limits, has_limits
from drake_mapp.flight.separation import SeparationOptions, SeparationResult, separate_flights
from drake_mapp.geometry.adaptive import GeometryOptions, build_geometry
from drake_mapp.geometry.free_space import FreeSpace, free_space_oracle
from drake_mapp.geometry.graph import RegionGraph, build_region_graph, cover_remedy
from drake_mapp.geometry.inflation import inflate_scenario
from drake_mapp.geometry.linear import DistanceTable, LinearPath, LinearPathOptions, build_distance_table
from drake_mapp.geometry.regions import RegionCover, RegionCoverOptions
from drake_mapp.scenario import Scenario
from drake_mapp.status import MissionStatus
from drake_mapp.trajectory.bezier import BezierOptions, enforce_turning_radius, solve_bezier_path
from drake_mapp.trajectory.common import SmoothPath
from drake_mapp.trajectory.gcs import GcsOptions, solve_gcs_restriction
from drake_mapp.trajectory.metrics import PathQuality, evaluate_path, path_length
from drake_mapp.trajectory.misocp import MisocpOptions, solve_misocp_path

METHODS = ("bezier", "misocp", "gcs")
LENGTH_TOLERANCE = 1e-9
"""Relative: a flown length within this of the planned one counts as planned."""


@dataclass(frozen=True, kw_only=True)
class MissionOptions:
    """Options of :func:`plan_mission`; every stage's own options are fields here."""

    method: str = "bezier"
    """Smooth-path method for every navigate action: bezier (the paper's QP), misocp (Deits-Tedrake), gcs."""
    bezier: BezierOptions = field(default_factory=lambda: BezierOptions(variant="time_scaled"))
    misocp: MisocpOptions = field(default_factory=lambda: MisocpOptions(containment="bezier", time_limit_s=60.0))
    """The mixed-integer baseline inside a mission: Bezier containment (0.5-4 s a path on the paper scenario; the
    paper's SOS containment took 15-60 s or failed on the longer region paths, see the path benchmark)."""
    gcs: GcsOptions = field(default_factory=GcsOptions)
    planner: PortfolioOptions = field(default_factory=PortfolioOptions)
    region_cover: RegionCoverOptions | None = None
    """None: the scenario's free_space options."""
    linear: LinearPathOptions = field(default_factory=LinearPathOptions)
    energy_reserve: float = 0.01
    """Fraction of each vehicle's capacity the plan never uses: the battery stays at or above it. The paper's
    plan drained the battery to exactly zero, so a rounded printout of it failed VAL; 0 reproduces that."""
    max_iterations: int = 6
    """Plan-fly-replay rounds before giving up on consistency."""
    path_tolerance: float = 0.01
    """The cover grows until every linear path is within this fraction of the exact shortest free path (2D;
    see :mod:`drake_mapp.geometry.adaptive`) or its cap is reached."""
    first_lengths: str | None = None
    """What the first planning round is told: 'smooth' (the smooth path of every pair, solved up front, so the
    first plan is usually consistent) or 'linear' (the paper's linear lengths, repaired by the loop). None:
    'smooth' for the fast methods (bezier, gcs), 'linear' for misocp (one mixed-integer solve per flown pair)."""
    separation: SeparationOptions = field(default_factory=SeparationOptions)
    """Vehicles flying at the same time keep ``Scenario.separation`` apart: departures are delayed (waiting on
    the ground) until the flown paths are clear, then the schedule is replayed (see flight/separation.py)."""

    @property
    def first_round_lengths(self) -> str:
        """``first_lengths`` with the method's default filled in."""
        if self.first_lengths is not None:
            return self.first_lengths
        return "linear" if self.method == "misocp" else "smooth"

    limits: LimitOptions = field(default_factory=LimitOptions)
    """How flights are checked against the vehicles' limits and slowed down until they hold them."""

    def __post_init__(self):
        if self.method not in METHODS:
            raise ValueError(f"method must be one of {', '.join(METHODS)}, not {self.method!r}")
        if self.first_lengths not in (None, "smooth", "linear"):
            raise ValueError(f"first_lengths must be 'smooth' or 'linear', not {self.first_lengths!r}")
        if not 0.0 <= self.energy_reserve < 1.0:
            raise ValueError(f"energy_reserve is a fraction of capacity in [0, 1), not {self.energy_reserve!r}")
        if self.max_iterations < 1:
            raise ValueError(f"max_iterations must be at least 1, not {self.max_iterations}")


@dataclass(frozen=True)
class FlownPath:
    """The smooth path of one navigate action, timed at the vehicle's cruise speed."""

    schedule_index: int
    vehicle: str
    origin: str
    destination: str
    linear: LinearPath
    smooth: SmoothPath
    quality: PathQuality
    limits: LimitCheck | None = None
    """The vehicle's limits checked on ``smooth`` as flown (None: a point vehicle without limits)."""


@dataclass(frozen=True)
class Iteration:
    """One plan-fly-replay round of the consistency loop."""

    index: int
    makespan: float
    """Makespan of the plan as the planner saw it."""
    flown_makespan: float
    """Makespan once every navigate takes its smooth path's time."""
    violations: tuple[str, ...]
    """What the replay with the smooth lengths found wrong (empty: the plan held)."""
    replanned_pairs: tuple[tuple[str, str], ...]
    """Pairs whose smooth length went into the table for the next round."""
    planner: str


@dataclass(frozen=True)
class MissionPlan:
    """Everything :func:`plan_mission` computed. ``status`` is 'consistent' or 'inconsistent' (MissionStatus)."""

    status: MissionStatus
    scenario: Scenario
    cover: RegionCover
    graph: RegionGraph
    distances: DistanceTable
    activity: ActivityPlan
    schedule: tuple[ScheduledAction, ...]
    """The final schedule (navigate durations are the smooth paths')."""
    paths: tuple[FlownPath, ...]
    replay: Replay
    """The independent replay of ``schedule`` with the smooth lengths."""
    iterations: tuple[Iteration, ...]
    lengths: Mapping[tuple[str, str], float]
    """The length table of the final planning round (smooth where flown)."""
    refused_pairs: Mapping[tuple[str, str], str]
    """Pairs left out of the table because no acceptable smooth path joins them, with the reason."""
    stage_times_s: Mapping[str, float]
    slowdowns: Mapping[tuple[str, str], float] = field(default_factory=dict)
    """Per flown pair, the factor k >= 1 by which its flights were slowed to hold the vehicles' limits (the
    planner was told length x k, so each navigate lasts k x length / speed; energy stays per length)."""
    separation: SeparationResult | None = None
    """Conflicts between flying vehicles found in the plan as flown, the waits that resolved them, and the
    closest approach in ``schedule``."""

    free_space: FreeSpace | None = None
    """The exact free-space oracle (for the body: obstacles inflated by ``scenario.body_radius``)."""
    geometry_note: str = ""
    """What the adaptive geometry reached (e.g. every linear path within 1 % of the exact shortest)."""

    def __post_init__(self):
        object.__setattr__(self, "status", MissionStatus(self.status))

    @property
    def ok(self) -> bool:
        return self.status.ok

    @property
    def makespan(self) -> float:
        return max((a.end for a in self.schedule), default=0.0)


Progress = Callable[[str, float], None]
"""Called after each stage with its name and wall time (the CLI prints it)."""


class _Stages:
    """Times named stages (summed over repeats) and reports them to a progress callback."""

    def __init__(self, progress: Progress | None):
        self.progress = progress
        self.times: dict[str, float] = {}

    def __call__(self, name: str, run, *, report: bool = True):
        started = time.perf_counter()
        value = run()
        elapsed = time.perf_counter() - started
        self.times[name] = self.times.get(name, 0.0) + elapsed
        if report:
            self.report(name, elapsed)
        return value

    def report(self, name: str, seconds: float) -> None:
        if self.progress is not None:
            self.progress(name, seconds)


def plan_mission(scenario: Scenario, *, options: MissionOptions | None = None, cover: RegionCover | None = None,
                 progress: Progress | None = None) -> MissionPlan:
    """Plan the mission of ``scenario`` end to end.

    Args:
        scenario: the map and mission.
        options: :class:`MissionOptions` (defaults: time-scaled Bezier paths, the default planner portfolio).
        cover: a precomputed region cover (e.g. loaded from a file) to skip IRIS.
        progress: called with (stage name, seconds) after each stage.

    Raises:
        InfeasibleMission: the mission cannot be done (diagnosed from the data or by the planners).
        GeometryError: the free space does not connect the regions of interest.
        SolverFailure: a planner or path optimiser failed; ``partial`` on the exception holds what was computed.
    """
    options = options or MissionOptions()
    stage = _Stages(progress)
    partial: dict[str, object] = {"scenario": scenario}
    try:
        # the geometric stages plan a point among the obstacles inflated by the body (radius 0: the scenario)
        body = stage("body inflation", lambda: inflate_scenario(scenario), report=False)
        if cover is None:
            cover_options = options.region_cover or RegionCoverOptions.from_scenario(body)
            geometry = build_geometry(body, options=GeometryOptions(
                cover=cover_options, linear=options.linear, path_tolerance=options.path_tolerance))
            for name, seconds in geometry.stage_times_s.items():
                stage.times[name] = stage.times.get(name, 0.0) + seconds
                stage.report(name, seconds)
            free_space, cover, graph = geometry.free_space, geometry.cover, geometry.graph
            distances, note = geometry.distances, geometry.note
        else:
            free_space = stage("exact free space", lambda: free_space_oracle(body, points=cover.roi_points))
            graph = stage("region graph", lambda: build_region_graph(body, cover, free_space=free_space))
            distances = stage("linear paths", lambda: build_distance_table(body, cover, graph, options=options.linear))
            note = "a given cover"
        partial.update(cover=cover, graph=graph, distances=distances, free_space=free_space)
        plan = _consistency_loop(scenario, cover, graph, distances, options, stage, partial, free_space, note)
        return replace(plan, free_space=free_space, geometry_note=note)
    except (DrakeMappError, KeyboardInterrupt) as error:
        error.partial = partial  # nothing computed is lost (a failure, or Ctrl-C): the CLI writes what is there
        raise


def with_reserve(scenario: Scenario, fraction: float) -> Scenario:
    """The scenario the planner sees: each battery shrunk by ``fraction`` of its capacity, so that a plan
    for it keeps that reserve in the real battery (a plan valid here is valid for ``scenario``)."""
    if fraction == 0:
        return scenario
    vehicles = []
    for vehicle in scenario.vehicles:
        reserve = fraction * vehicle.energy_capacity
        if vehicle.initial_energy < reserve:
            raise InfeasibleMission(f"{vehicle.name} starts with {vehicle.initial_energy:g} energy, below the "
                                    f"reserve of {reserve:g} ({fraction:.0%} of capacity); lower "
                                    "MissionOptions.energy_reserve or charge the vehicle")
        vehicles.append(replace(vehicle, initial_energy=vehicle.initial_energy - reserve,
                                energy_capacity=vehicle.energy_capacity - reserve))
    return replace(scenario, vehicles=tuple(vehicles))


def _diagnose(planned: Scenario, lengths, free_space: FreeSpace, cover: RegionCover, note: str) -> None:
    """Infeasibility judged on the exact (or, 3D, lower-bound) shortest free paths first: only then is the
    mission impossible. If it passes there but not on the cover's linear paths, the cover is to blame."""
    true_lengths = {pair: free_space.lengths.get(pair, length) for pair, length in lengths.items()}
    kind = "exact shortest free paths" if free_space.exact else "lower bounds of the shortest free paths"
    try:
        diagnose_mission(planned, true_lengths)
    except InfeasibleMission as error:
        raise InfeasibleMission(f"{error.reason} (judged on the {kind}, {free_space.method})") from None
    try:
        diagnose_mission(planned, lengths)
    except InfeasibleMission as error:
        remedy = (cover_remedy(cover) if cover.cap_reached
                  else "lower MissionOptions.path_tolerance or add free_space.seeds along the paths")
        raise GeometryError(f"the mission passes on the {kind} but not on the cover's linear paths ({note}): "
                            f"{error.reason}; the cover is to blame: {remedy}") from None


def _consistency_loop(scenario, cover, graph, distances, options, stage, partial, free_space=None,
                      note="") -> MissionPlan:
    lengths = dict(distances.lengths())
    planned = with_reserve(scenario, options.energy_reserve)
    # Smooth paths are shared by the vehicles, so they honour the largest turning radius of the fleet.
    radii = [v.min_turning_radius for v in scenario.vehicles if v.min_turning_radius is not None]
    radius = max(radii) if radii else None
    # Infeasibility that shows in the linear lengths (the shortest there are) is reported before any path.
    if free_space is None:
        stage("mission diagnosis", lambda: diagnose_mission(planned, lengths), report=False)
    else:
        stage("mission diagnosis", lambda: _diagnose(planned, lengths, free_space, cover, note), report=False)
    smooth: dict[tuple[str, str], SmoothPath] = {}
    checked: dict[tuple[str, str], PathQuality] = {}
    refused: dict[tuple[str, str], str] = {}
    """Pairs with no acceptable smooth path (the optimiser failed, or the independent check refused it)."""

    def fly(pair) -> bool:
        """Solve the smooth path of ``pair`` once (cached); False if it has none or was refused."""
        if pair in refused:
            return False
        if pair not in smooth:
            path = stage("smooth paths", lambda: solve_smooth_path(distances.paths[pair], cover,
                                                                   method=options.method, options=options,
                                                                   min_turning_radius=radius),
                         report=False)
            if options.method == "misocp":  # seconds to minutes a path: a line each, so long work shows
                stage.report(f"  path {pair[0]}->{pair[1]}: {path.status}", path.solve_time_s)
            if not path.ok:
                refused[pair] = f"{path.solver}: {path.message or path.status}"
                return False
            resolve = None
            if options.method == "bezier" and radius is None:  # re-solves with other weights (LimitOptions.reweights)
                def resolve(k_snap, k_acceleration):
                    bezier = replace(options.bezier, k_snap=k_snap, k_acceleration=k_acceleration)
                    return solve_smooth_path(distances.paths[pair], cover, options=replace(options, bezier=bezier))
            refusal, path = stage("flight limits", lambda: slow.admit(pair, path, resolve), report=False)
            if refusal:
                refused[pair] = refusal
                return False
            smooth[pair] = path
        return True

    slow = FlightTimes(scenario, options.limits)
    """Flights slowed to hold the vehicles' limits, and the planner's tables with their longer durations."""

    if options.first_round_lengths == "smooth":
        started = time.perf_counter()
        for pair in sorted(lengths):
            if fly(pair):
                lengths[pair] = path_length(smooth[pair])
        stage.report(f"smooth paths ({len(smooth)})", time.perf_counter() - started)
    iterations: list[Iteration] = []
    for index in range(options.max_iterations):
        for pair in refused:
            lengths.pop(pair, None)
        try:
            planned_slow = dict(slow.factors)
            activity = stage("activity plan", lambda: plan_activities(planned, slow.lengths(lengths),
                                                                      energies=slow.energies(lengths),
                                                                      options=options.planner))
        except InfeasibleMission as error:
            if not refused:
                raise
            unflown = "; ".join(f"{a}->{b}: {why}" for (a, b), why in sorted(refused.items()))
            raise InfeasibleMission(f"{error.reason} (flights without an acceptable smooth path: {unflown})"
                                    ) from None
        partial["activity"] = activity
        if not activity.ok:
            raise SolverFailure("activity plan", activity.engine or "portfolio", _planner_reason(activity))
        flights = [(i, a) for i, a in enumerate(activity.schedule) if a.action == "navigate"]
        flown_pairs = sorted({(a.parameters[1], a.parameters[2]) for _, a in flights})
        started = time.perf_counter()
        for pair in flown_pairs:
            if fly(pair) and pair not in checked:
                quality = stage("path checks", lambda p=pair: _check(scenario, distances.paths[p], smooth[p],
                                                                       radius), report=False)
                if quality.valid:
                    checked[pair] = quality
                else:
                    refused[pair] = f"the independent check refused the {smooth[pair].method} path: {_faults(quality)}"
        stage.report(f"{len(flights)} flown paths checked", time.perf_counter() - started)
        partial["smooth_paths"] = dict(smooth)
        unflyable = [pair for pair in flown_pairs if pair in refused]
        flown_lengths = dict(lengths)
        flown_lengths.update({pair: quality.length for pair, quality in checked.items()})
        if unflyable:
            iterations.append(Iteration(index=index, makespan=activity.makespan, flown_makespan=float("nan"),
                                        violations=tuple(f"{a}->{b}: no smooth path: {refused[(a, b)]}"
                                                         for a, b in unflyable),
                                        replanned_pairs=tuple(unflyable), planner=activity.engine))
            continue
        flown_at, flown_energies = slow.lengths(flown_lengths), slow.energies(flown_lengths)
        flown = as_flown(scenario, activity.schedule, flown_at)
        def admissible(waited, at=flown_at, used=flown_energies) -> bool:
            return replay(scenario, waited, at, energies=used).ok

        separation = stage("separation", lambda f=flown, ok=admissible: separate_flights(
            scenario, f, _trajectories(f, smooth), options=options.separation, admissible=ok), report=False)
        flown = separation.schedule  # the vehicles wait on the ground where a flight would come too close
        check = replay(scenario, flown, flown_at, energies=flown_energies)
        if not separation.ok:
            check = replace(check, ok=False, violations=check.violations + _conflicts(separation))
        stale = [pair for pair in flown_pairs if not _same(lengths[pair], flown_lengths[pair])
                 or slow.factors.get(pair, 1.0) != planned_slow.get(pair, 1.0)]
        iterations.append(Iteration(index=index, makespan=activity.makespan, flown_makespan=check.makespan,
                                    violations=check.violations, replanned_pairs=tuple(stale),
                                    planner=activity.engine))
        if not stale and check.ok:
            break
        lengths.update({pair: flown_lengths[pair] for pair in checked})
    else:
        if unflyable:
            raise SolverFailure("smooth paths", options.method, iterations[-1].violations[0])
    # Index the final schedule (as flown) so that schedule_index and durations are those of MissionPlan.schedule.
    paths = tuple(_flown_path(i, a, distances, smooth, checked) for i, a in enumerate(flown) if a.action == "navigate")
    paths = tuple(stage("flight limits", lambda p=p: _with_limits(scenario, p, options.limits), report=False)
                  for p in paths)
    status = "consistent" if not stale and check.ok else "inconsistent"
    return MissionPlan(status=status, scenario=scenario, cover=cover, graph=graph, distances=distances,
                       activity=activity, schedule=flown, paths=paths, replay=check,
                       iterations=tuple(iterations), lengths=dict(lengths), refused_pairs=dict(refused),
                       stage_times_s=dict(stage.times), separation=separation,
                       slowdowns={pair: k for pair, k in slow.factors.items() if pair in flown_pairs})


def _trajectories(schedule, smooth) -> dict[int, object]:
    """Each navigate's smooth path, timed over the action (from 0 at its start), by schedule index."""
    return {i: smooth[(a.parameters[1], a.parameters[2])].retimed(a.duration).trajectory
            for i, a in enumerate(schedule) if a.action == "navigate"}


def _conflicts(separation: SeparationResult) -> tuple[str, ...]:
    closest = separation.closest
    return tuple(f"{a.first_vehicle} and {a.second_vehicle} come within {a.lower_bound:.4g} of each other at "
                 f"t={a.time_s:.3f} (separation {a.required:.4g})"
                 for a in ([closest] if closest is not None and closest.conflict else []))


def _same(planned: float, flown: float) -> bool:
    return abs(planned - flown) <= LENGTH_TOLERANCE * max(1.0, abs(flown))


def _planner_reason(activity: ActivityPlan) -> str:
    parts = [f"{r.engine}: {r.status}" + (f" ({r.message})" if r.message else "")
             for r in activity.reports]
    return f"no validated plan ({activity.status}); " + "; ".join(parts) if parts else activity.status


def solve_smooth_path(linear: LinearPath, cover: RegionCover, *, method: str = "bezier",
                      options: MissionOptions | None = None, min_turning_radius: float | None = None) -> SmoothPath:
    """The smooth path of ``method`` through the regions of ``linear``, between its fixed end points.

    With ``min_turning_radius`` the Bezier QP is tightened until curvature <= 1 / radius
    (:func:`~drake_mapp.trajectory.bezier.enforce_turning_radius`); whether the bound holds is for the caller
    to check (:func:`~drake_mapp.trajectory.metrics.evaluate_path`), as for the other methods.
    """
    options = options or MissionOptions(method=method)
    regions = [cover.regions[i] for i in linear.region_path]
    start, goal = linear.waypoints[0], linear.waypoints[-1]
    if method == "bezier" and min_turning_radius is not None:
        tightened = enforce_turning_radius(regions, start, goal, min_turning_radius, waypoints=linear.waypoints,
                                           options=options.bezier)
        return replace(tightened.path, region_path=tuple(linear.region_path))
    if method == "bezier":
        return solve_bezier_path(regions, start, goal, waypoints=linear.waypoints, options=options.bezier,
                                 region_path=linear.region_path)
    if method == "misocp":
        return solve_misocp_path(regions, start, goal, options=options.misocp, region_path=linear.region_path)
    if method == "gcs":
        return solve_gcs_restriction(regions, start, goal, options=options.gcs, region_path=linear.region_path)
    raise ValueError(f"method must be one of {', '.join(METHODS)}, not {method!r}")


def _check(scenario: Scenario, linear: LinearPath, path: SmoothPath, radius: float | None) -> PathQuality:
    """Measure a path and check it independently of the optimiser (against the obstacle polygons)."""
    return evaluate_path(path, scenario, start_roi=linear.origin, goal_roi=linear.destination,
                         linear_length=linear.length, min_turning_radius=radius,
                         required_clearance=scenario.body_radius)


def _faults(quality: PathQuality) -> str:
    faults = []
    if not quality.obstacle_free:
        faults.append(f"it comes too close to an obstacle (clearance {quality.clearance:.3g}, needs "
                      f"{quality.required_clearance:.3g})")
    if not quality.inside_bounds:
        faults.append("it leaves the map")
    if not quality.c2_continuous:
        faults.append(f"it is not C2 at a joint (jumps {', '.join(f'{j:.2g}' for j in quality.max_joint_jump)})")
    if not (quality.starts_in_roi and quality.ends_in_roi):
        faults.append("it does not start and end in its regions of interest")
    if quality.turning_radius_ok is False:
        faults.append(f"its curvature {quality.max_curvature:.3g} exceeds 1 / the turning radius")
    return "; ".join(faults)


def _flown_path(index, action, distances, smooth, checked) -> FlownPath:
    vehicle, origin, destination = action.parameters
    pair = (origin, destination)
    return FlownPath(schedule_index=index, vehicle=vehicle, origin=origin, destination=destination,
                     linear=distances.paths[pair], smooth=smooth[pair].retimed(action.duration),
                     quality=checked[pair])


def _with_limits(scenario: Scenario, path: FlownPath, options: LimitOptions) -> FlownPath:
    """The flight with its vehicle's limits checked on it as flown (its own duration)."""
    vehicle = scenario.vehicle(path.vehicle)
    if not has_limits(vehicle):
        return path
    return replace(path, limits=check_limits(path.smooth, vehicle, altitude=scenario.altitude, options=options))


def as_flown(scenario: Scenario, schedule, lengths: Mapping[tuple[str, str], float]
             ) -> tuple[ScheduledAction, ...]:
    """The schedule with every navigate lasting ``lengths / speed``, later actions of its vehicle shifted.

    Vehicles share nothing in the model (each package is handled by one vehicle), so shifting one vehicle's
    actions keeps the others' valid.
    """
    delay: dict[str, float] = {}
    flown = []
    for action in sorted(schedule, key=lambda a: a.start):
        vehicle = action.vehicle
        shift = delay.get(vehicle, 0.0)
        duration = action.duration
        if action.action == "navigate":
            speed = scenario.vehicle(vehicle).speed
            duration = lengths[(action.parameters[1], action.parameters[2])] / speed
            delay[vehicle] = shift + duration - action.duration
        flown.append(replace(action, start=action.start + shift, duration=duration))
    return tuple(flown)
