"""The consistency loop: plan the activities, fly them, replay them as flown, plan again until they agree.

Takes the scenario, its cover, region graph and linear distance table,
:class:`~drake_mapp.mission.options.MissionOptions` and the :class:`~drake_mapp.progress.StageTimer` of
:func:`~drake_mapp.mission.plan_mission`; gives the :class:`~drake_mapp.mission.results.MissionPlan` (status
``consistent``, or ``inconsistent`` with the violation after ``max_iterations``). The steps are those listed in
:mod:`drake_mapp.mission`, one method each of :class:`ConsistencyLoop`, and every round ends in a frozen
:class:`RoundOutcome`; where the post-hoc separation waits cost makespan, the conflicts go back to the planner
as flight exclusions (:mod:`drake_mapp.mission.separation_rounds`) and the separated, replayed schedule of
lowest makespan is kept, recorded in ``MissionPlan.separation_rounds``. Its records are in
:mod:`drake_mapp.mission.rounds`, the schedules as planned and as flown (:func:`with_reserve`, :func:`as_flown`,
re-exported here) in :mod:`drake_mapp.mission.flown`.
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from dataclasses import replace

from drake_mapp.activity.airspace import FlightExclusion
from drake_mapp.activity.model.problem import diagnose_mission
from drake_mapp.activity.portfolio.supervisor import plan_activities
from drake_mapp.activity.schedule import TIME_TOLERANCE, ActivityPlan, ScheduledAction, replay
from drake_mapp.exceptions import GeometryError, InfeasibleMission, SolverFailure
from drake_mapp.flight.limits import FlightTimes
from drake_mapp.flight.separation import SeparationResult, separate_flights
from drake_mapp.geometry.graph import cover_remedy
from drake_mapp.mission.flown import as_flown, timed_trajectories, with_reserve
from drake_mapp.mission.options import MissionOptions
from drake_mapp.mission.paths import check_path, flown_back, flown_path, path_faults, solve_smooth_path, with_limits
from drake_mapp.mission.results import Iteration, MissionPlan
from drake_mapp.mission.rounds import Kept, LoopGeometry, Pair, RoundOutcome, Separated
from drake_mapp.mission.separation_rounds import (
    Resolution,
    SeparationRounds,
    learn_exclusions,
    round_label,
    without_planned_waits,
)
from drake_mapp.progress import StageTimer
from drake_mapp.scenario import Scenario
from drake_mapp.status import MissionStatus
from drake_mapp.trajectory.common import SmoothPath
from drake_mapp.trajectory.metrics import PathQuality, path_length

__all__ = ["LENGTH_TOLERANCE", "ConsistencyLoop", "RoundOutcome", "with_reserve", "as_flown"]

LENGTH_TOLERANCE = 1e-9
"""Relative: a flown length within this of the planned one counts as planned."""


class ConsistencyLoop:
    """The plan-fly-replay rounds of one mission, one method per step; :meth:`run` plays them.

    Args:
        scenario: the mission as given (the replay and the path checks judge against it).
        geometry: the geometric stages' results (cover, region graph, linear paths, the exact oracle).
        options: the mission's options.
        stage: times the steps and reports progress.
        partial: filled in as results arrive (``activity``, ``smooth_paths``), so a failure loses nothing.
    """

    def __init__(self, scenario: Scenario, geometry: LoopGeometry, *, options: MissionOptions, stage: StageTimer,
                 partial: dict[str, object]):
        self.scenario, self.geometry = scenario, geometry
        self.options, self.stage, self.partial = options, stage, partial
        self.cover, self.distances = geometry.cover, geometry.distances
        self.lengths: dict[Pair, float] = dict(self.distances.lengths())
        """The planner's length table: linear first, smooth where flown."""
        self.linear: dict[Pair, float] = dict(self.lengths)
        """The linear lengths: the diagnosis passes on these, so a later refusal blames the paths, not the mission."""
        self.planned = with_reserve(scenario, options.energy_reserve)
        # Smooth paths are shared by the vehicles, so they honour the largest turning radius of the fleet.
        radii = [v.min_turning_radius for v in scenario.vehicles if v.min_turning_radius is not None]
        self.radius: float | None = max(radii) if radii else None
        self.smooth: dict[Pair, SmoothPath] = {}
        self.checked: dict[Pair, PathQuality] = {}
        self.refused: dict[Pair, str] = {}
        """Pairs with no acceptable smooth path (the optimiser failed, or the independent check refused it)."""
        self.slow = FlightTimes(scenario, options.limits)
        """Flights slowed to hold the vehicles' limits, and the planner's tables with their longer durations."""
        self.iterations: list[Iteration] = []
        self.airspace: tuple[FlightExclusion, ...] = ()
        """Flights the planner must keep apart, learned from conflicts."""
        self.rounds_left = options.separation.planner_rounds
        self.kept: list[Kept] = []
        """Every consistent, separated schedule, in the order found."""
        self.index = -1
        self.tries = 0
        """Rounds since the exclusions last changed (at most ``max_iterations``)."""

    def run(self) -> MissionPlan:
        """Diagnose, then play rounds until a consistent schedule stands or the rounds run out.

        Raises:
            InfeasibleMission: the mission cannot be done (on the shortest free paths, or without the refused pairs).
            GeometryError: the mission passes on the shortest free paths but not on the cover's linear paths.
            SolverFailure: the planner found no plan, or the smooth paths alone make it impossible.
        """
        self.diagnose()
        if self.options.first_round_lengths == "smooth":
            self.fly_every_pair()
        outcome = None
        while self.tries < self.options.max_iterations:
            self.index, self.tries = self.index + 1, self.tries + 1
            outcome = self.play_round()
            if outcome.activity is None:
                break
            if outcome.unflyable:
                continue
            if not outcome.stale:
                if outcome.replay.ok:
                    self.keep(outcome)
                if self.planner_round(outcome):
                    continue
                if outcome.replay.ok:
                    break
            self.adopt_flown_lengths()
        else:
            if outcome.unflyable and not self.kept:
                raise SolverFailure("smooth paths", self.options.method, self.iterations[-1].violations[0])
        return self.result(outcome)

    def diagnose(self) -> None:
        """Infeasibility that shows in the linear lengths (the shortest there are) is reported before any path."""
        if self.geometry.free_space is None:
            self.stage("mission diagnosis", lambda: diagnose_mission(self.planned, self.lengths), report=False)
        else:
            self.stage("mission diagnosis", self._diagnose_on_free_space, report=False)

    def _diagnose_on_free_space(self) -> None:
        """Infeasibility judged on the exact (or, 3D, lower-bound) shortest free paths first: only then is the
        mission impossible. If it passes there but not on the cover's linear paths, the cover is to blame."""
        free_space = self.geometry.free_space
        true_lengths = {pair: free_space.lengths.get(pair, length) for pair, length in self.lengths.items()}
        kind = "exact shortest free paths" if free_space.exact else "lower bounds of the shortest free paths"
        try:
            diagnose_mission(self.planned, true_lengths)
        except InfeasibleMission as error:
            raise InfeasibleMission(f"{error.reason} (judged on the {kind}, {free_space.method})") from None
        try:
            diagnose_mission(self.planned, self.lengths)
        except InfeasibleMission as error:
            remedy = (cover_remedy(self.cover) if self.cover.cap_reached
                      else "lower MissionOptions.path_tolerance or add free_space.seeds along the paths")
            raise GeometryError(f"the mission passes on the {kind} but not on the cover's linear paths "
                                f"({self.geometry.note}): {error.reason}; the cover is to blame: {remedy}") from None

    def fly(self, pair: Pair) -> bool:
        """Solve the smooth path of ``pair`` once (cached; or :func:`~drake_mapp.mission.paths.flown_back`) and slow
        it to the vehicles' limits; False if it has none or was refused."""
        if pair in self.refused:
            return False
        if pair in self.smooth:
            return True
        options, stage = self.options, self.stage
        path = flown_back(self.smooth, pair, options) or stage("smooth paths", lambda: solve_smooth_path(
            self.distances.paths[pair], self.cover, method=options.method, options=options,
            min_turning_radius=self.radius), report=False)
        if options.method == "misocp":  # seconds to minutes a path: a line each, so long work shows
            stage.report(f"  path {pair[0]}->{pair[1]}: {path.status}", path.solve_time_s)
        if not path.ok:
            self.refused[pair] = f"{path.solver}: {path.message or path.status}"
            return False
        resolve = None
        if options.method == "bezier" and self.radius is None:  # re-solves with other weights (LimitOptions.reweights)
            def resolve(k_snap: float, k_acceleration: float) -> SmoothPath:
                bezier = replace(options.bezier, k_snap=k_snap, k_acceleration=k_acceleration)
                return solve_smooth_path(self.distances.paths[pair], self.cover,
                                         options=replace(options, bezier=bezier))
        refusal, path = stage("flight limits", lambda: self.slow.admit(pair, path, resolve), report=False)
        if refusal:
            self.refused[pair] = refusal
            return False
        self.smooth[pair] = path
        return True

    def fly_every_pair(self) -> None:
        """The first round is told the smooth length of every pair (``first_lengths='smooth'``)."""
        started = time.perf_counter()
        for pair in sorted(self.lengths):
            if self.fly(pair):
                self.lengths[pair] = path_length(self.smooth[pair])
        self.stage.report(f"smooth paths ({len(self.smooth)})", time.perf_counter() - started)

    def play_round(self) -> RoundOutcome:
        """Plan, fly the plan's flights, separate and replay them as flown, compare the lengths."""
        for pair in self.refused:
            self.lengths.pop(pair, None)
        planned_slow = dict(self.slow.factors)
        activity = self.plan()
        if activity is None:
            return RoundOutcome(index=self.index, activity=None)
        flown_pairs, unflyable = self.fly_plan(activity)
        if unflyable:
            self._record(activity, float("nan"), tuple(f"{a}->{b}: no smooth path: {self.refused[(a, b)]}"
                                                       for a, b in unflyable), unflyable)
            return RoundOutcome(index=self.index, activity=activity, flown_pairs=flown_pairs, unflyable=unflyable)
        flown_lengths = dict(self.lengths)
        flown_lengths.update({pair: quality.length for pair, quality in self.checked.items()})
        variants = self.separate(activity, flown_lengths)
        chosen = min(variants, key=lambda found: (not (found.replay.ok and found.separation.ok),
                                                  found.separation.makespan))
        check = chosen.replay
        if not chosen.separation.ok:
            check = replace(check, ok=False, violations=check.violations + _conflicts(chosen.separation))
        stale = self.compare_lengths(flown_pairs, flown_lengths, planned_slow)
        self._record(activity, check.makespan, check.violations, stale)
        return RoundOutcome(index=self.index, activity=activity, flown_pairs=flown_pairs,
                            flown=chosen.separation.schedule, replay=check, separation=chosen.separation,
                            stale=stale, variants=variants)

    def plan(self) -> ActivityPlan | None:
        """The activity plan for the current tables and exclusions (None: a planner-aware round found none and
        the schedules kept so far stand).

        Raises:
            InfeasibleMission, SolverFailure: no plan and nothing kept (the message says what is to blame).
        """
        lengths, slow = self.lengths, self.slow
        try:
            activity = self.stage("activity plan", lambda: plan_activities(
                self.planned, slow.lengths(lengths), energies=slow.energies(lengths), options=self.options.planner,
                airspace=self.airspace or None))
        except InfeasibleMission as error:
            if self.kept:
                self._round_failed(error.reason)
                return None
            longer = [pair for pair, length in lengths.items() if length > self.linear.get(pair, length) * (1 + 1e-9)]
            if not self.refused and longer:  # the linear lengths passed the diagnosis: the smooth paths are to blame
                raise SolverFailure("smooth paths", self.options.method, f"{error.reason}, judged on the smooth "
                                    f"paths' lengths ({len(longer)} pairs longer than their linear paths), while the "
                                    "linear lengths pass: paths closer to the linear ones (free end velocities "
                                    "instead of rest_at_ends, or method 'gcs') or a larger battery would help"
                                    ) from None
            if not self.refused:
                raise
            unflown = "; ".join(f"{a}->{b}: {why}" for (a, b), why in sorted(self.refused.items()))
            raise InfeasibleMission(f"{error.reason} (flights without an acceptable smooth path: {unflown})"
                                    ) from None
        self.partial["activity"] = activity
        if not activity.ok and self.kept:
            self._round_failed(_planner_reason(activity))
            return None
        if not activity.ok:
            raise SolverFailure("activity plan", activity.engine or "portfolio", _planner_reason(activity))
        return activity

    def fly_plan(self, activity: ActivityPlan) -> tuple[tuple[Pair, ...], tuple[Pair, ...]]:
        """Fly and independently check every pair the plan navigates: (the flown pairs, those left unflyable)."""
        flights = [a for a in activity.schedule if a.action == "navigate"]
        flown_pairs = tuple(sorted({(a.parameters[1], a.parameters[2]) for a in flights}))
        started = time.perf_counter()
        for pair in flown_pairs:
            if self.fly(pair) and pair not in self.checked:
                self._check(pair)
        self.stage.report(f"{len(flights)} flown paths checked", time.perf_counter() - started)
        self.partial["smooth_paths"] = dict(self.smooth)
        return flown_pairs, tuple(pair for pair in flown_pairs if pair in self.refused)

    def _check(self, pair: Pair) -> None:
        """The independent check of ``pair``'s smooth path (against the obstacle polygons): checked or refused."""
        path = self.smooth[pair]
        quality = self.stage("path checks", lambda: check_path(self.scenario, self.distances.paths[pair], path,
                                                               self.radius), report=False)
        if quality.valid:
            self.checked[pair] = quality
        else:
            self.refused[pair] = f"the independent check refused the {path.method} path: {path_faults(quality)}"

    def separate(self, activity: ActivityPlan, flown_lengths: Mapping[Pair, float]) -> tuple[Separated, ...]:
        """The plan as flown, with ground waits where flights come too close, each replayed.

        In a planner-aware round the resolver may also place the waits itself in the planner's assignment and
        order; both candidates are returned.
        """
        scenario = self.scenario
        flown_at, flown_energies = self.slow.lengths(flown_lengths), self.slow.energies(flown_lengths)

        def admissible(waited: Sequence[ScheduledAction]) -> bool:
            return replay(scenario, waited, flown_at, energies=flown_energies).ok

        plans = [activity.schedule]
        if self.airspace:
            plans.append(without_planned_waits(scenario, activity.schedule))
        variants = []
        for plan in plans:
            flown = as_flown(scenario, plan, flown_at)
            timed = timed_trajectories(flown, self.smooth)
            separation = self.stage("separation", lambda f=flown, t=timed: separate_flights(
                scenario, f, t, options=self.options.separation, admissible=admissible), report=False)
            variants.append(Separated(unseparated=flown, trajectories=timed, separation=separation,
                                      replay=replay(scenario, separation.schedule, flown_at, energies=flown_energies)))
        return tuple(variants)

    def compare_lengths(self, flown_pairs: Sequence[Pair], flown_lengths: Mapping[Pair, float],
                        planned_slow: Mapping[Pair, float]) -> tuple[Pair, ...]:
        """The flown pairs planned with another length (or slow-down) than they were flown with."""
        factors = self.slow.factors
        return tuple(pair for pair in flown_pairs if not _same(self.lengths[pair], flown_lengths[pair])
                     or factors.get(pair, 1.0) != planned_slow.get(pair, 1.0))

    def keep(self, outcome: RoundOutcome) -> None:
        """A consistent round's separated schedule becomes a candidate for the final plan."""
        separation, check = outcome.separation, outcome.replay
        index = self.options.separation.planner_rounds - self.rounds_left
        resolution = Resolution(label=round_label(len(self.airspace), index), exclusions=len(self.airspace),
                                planner=outcome.activity.engine, planned_makespan_s=outcome.activity.makespan,
                                unseparated_makespan_s=separation.makespan_before, makespan_s=check.makespan,
                                waits=len(separation.waits))
        self.kept.append(Kept(resolution=resolution, activity=outcome.activity, flown=outcome.flown, replay=check,
                              separation=separation))

    def planner_round(self, outcome: RoundOutcome) -> bool:
        """Where the waits cost makespan, or placed after the fact broke the replay (a vehicle delayed into a full
        place), tell the planner about the conflicts, which it schedules with the places. True: new exclusions
        were learned and the rounds start again."""
        learned = self.airspace
        for variant in outcome.variants if self.rounds_left else ():
            waited = variant.separation
            if waited.conflicts and (waited.makespan_cost_s > TIME_TOLERANCE or not variant.replay.ok):
                learned = self.stage("separation", lambda v=variant, known=learned: learn_exclusions(
                    self.scenario, v.unseparated, v.trajectories, v.separation.conflicts, known,
                    options=self.options.separation), report=False)
        if learned == self.airspace:
            return False
        self.airspace, self.rounds_left, self.tries = learned, self.rounds_left - 1, 0
        return True

    def adopt_flown_lengths(self) -> None:
        """The next round is told every checked pair's flown length."""
        self.lengths.update({pair: quality.length for pair, quality in self.checked.items()})

    def best(self) -> Kept:
        """The kept schedule of lowest makespan (the earliest on a tie: post hoc unless a planner-aware round
        beats it)."""
        best = self.kept[0]
        for candidate in self.kept[1:]:
            if candidate.resolution.makespan_s < best.resolution.makespan_s - TIME_TOLERANCE:
                best = candidate
        return best

    def result(self, last: RoundOutcome) -> MissionPlan:
        """The mission plan of the best kept schedule, or of the last round when none was kept; its flights are
        indexed in the final schedule (as flown), so schedule_index and durations are those of ``schedule``."""
        rounds = None
        if self.kept:
            best = self.best()
            activity, flown, check, separation = best.activity, best.flown, best.replay, best.separation
            self.partial["activity"], consistent = activity, check.ok
            if len(self.kept) > 1 or self.airspace:
                rounds = SeparationRounds(winner=best.resolution.label,
                                          resolutions=tuple(k.resolution for k in self.kept), exclusions=self.airspace)
            flown_pairs = {(a.parameters[1], a.parameters[2]) for a in flown if a.action == "navigate"}
        else:
            activity, flown, check, separation = last.activity, last.flown, last.replay, last.separation
            consistent, flown_pairs = last.consistent, set(last.flown_pairs)
        scenario, limits = self.scenario, self.options.limits
        paths = tuple(flown_path(i, a, self.distances, self.smooth, self.checked)
                      for i, a in enumerate(flown) if a.action == "navigate")
        paths = tuple(self.stage("flight limits", lambda p=p: with_limits(scenario, p, limits), report=False)
                      for p in paths)
        return MissionPlan(status=MissionStatus.CONSISTENT if consistent else MissionStatus.INCONSISTENT,
                           scenario=scenario, cover=self.cover, graph=self.geometry.graph, distances=self.distances,
                           activity=activity, schedule=flown, paths=paths, replay=check, separation=separation,
                           iterations=tuple(self.iterations), lengths=dict(self.lengths),
                           refused_pairs=dict(self.refused), stage_times_s=dict(self.stage.times),
                           slowdowns={pair: k for pair, k in self.slow.factors.items() if pair in flown_pairs},
                           separation_rounds=rounds)

    def _record(self, activity: ActivityPlan, flown_makespan: float, violations: tuple[str, ...],
                replanned: tuple[Pair, ...]) -> None:
        self.iterations.append(Iteration(index=self.index, makespan=activity.makespan, flown_makespan=flown_makespan,
                                         violations=violations, replanned_pairs=replanned, planner=activity.engine,
                                         exclusions=len(self.airspace)))

    def _round_failed(self, reason: str) -> None:
        self.iterations.append(Iteration(index=self.index, makespan=float("nan"), flown_makespan=float("nan"),
                                         violations=(f"planner-aware round: no plan ({reason}); the best schedule "
                                                     "so far is kept",), replanned_pairs=(), planner="",
                                         exclusions=len(self.airspace)))


def _conflicts(separation: SeparationResult) -> tuple[str, ...]:
    closest = separation.closest
    return tuple(f"{a.first_vehicle} and {a.second_vehicle} come within {a.lower_bound:.4g} of each other at "
                 f"t={a.time_s:.3f} (separation {a.required:.4g})"
                 for a in ([closest] if closest is not None and closest.conflict else []))


def _same(planned: float, flown: float) -> bool:
    return abs(planned - flown) <= LENGTH_TOLERANCE * max(1.0, abs(flown))


def _planner_reason(activity: ActivityPlan) -> str:
    parts = [f"{r.engine}: {r.status}" + (f" ({r.message})" if r.message else "") for r in activity.reports]
    return f"no validated plan ({activity.status}); " + "; ".join(parts) if parts else activity.status


