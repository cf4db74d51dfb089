"""The whole mission: scenario in, a consistent plan with one smooth path per flight out (the public face).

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
5. where the waits of step 3 cost makespan, hand the conflicting flights back to the planner as flight
   exclusions (:mod:`drake_mapp.mission.separation_rounds`) and plan again from step 1 (at most
   ``SeparationOptions.planner_rounds`` times); keep the separated, replayed schedule of lowest makespan.
6. measure every flight against the exact shortest free path between its end points (2D; its smooth path was
   re-solved in step 2 if it strayed from its linear path) and name one more than ``flown_path_tolerance``
   longer in ``MissionPlan.flown_note``.

So the final schedule's navigate durations and energies are those of the smooth paths, and the replay
that accepts it uses those same lengths. The loop ends within ``max_iterations``; otherwise the plan is
returned with status ``inconsistent`` and the violation.

This module runs the geometric stages and hands over to the loop; its rooms are :mod:`drake_mapp.mission.options`,
:mod:`drake_mapp.mission.results`, :mod:`drake_mapp.mission.loop` (the loop) and :mod:`drake_mapp.mission.paths`
(one flight's smooth path and its check). Their public names are importable from here.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import replace

from drake_mapp.activity.engines.validation import validation_helper
from drake_mapp.exceptions import DrakeMappError
from drake_mapp.geometry.cover.builder import RegionCover, RegionCoverOptions
from drake_mapp.geometry.free_space import free_space_oracle
from drake_mapp.geometry.graph import build_region_graph
from drake_mapp.geometry.inflation import inflate_scenario
from drake_mapp.geometry.linear import build_distance_table
from drake_mapp.geometry.stage import GeometryOptions, build_geometry
from drake_mapp.mission.flown import as_flown, with_reserve
from drake_mapp.mission.loop import LENGTH_TOLERANCE, ConsistencyLoop
from drake_mapp.mission.options import METHODS, MissionOptions, Progress
from drake_mapp.mission.paths import solve_smooth_path, with_shortest_lengths
from drake_mapp.mission.results import FlownPath, Iteration, MissionPlan
from drake_mapp.mission.rounds import LoopGeometry
from drake_mapp.progress import StageTimer
from drake_mapp.scenario import Scenario

__all__ = [
    "METHODS",
    "LENGTH_TOLERANCE",
    "MissionOptions",
    "FlownPath",
    "Iteration",
    "MissionPlan",
    "Progress",
    "plan_mission",
    "solve_smooth_path",
    "with_reserve",
    "as_flown",
]


@validation_helper()  # each call's plans validated in a helper that imports UP's validators while the geometry runs
def plan_mission(scenario: Scenario, *, options: MissionOptions | None = None, cover: RegionCover | None = None,
                 progress: Progress | None = None,
                 on_geometry: Callable[[Mapping[str, object]], None] | None = None) -> MissionPlan:
    """Plan the mission of ``scenario`` end to end.

    Args:
        scenario: the map and mission.
        options: :class:`MissionOptions` (defaults: time-scaled Bezier paths, the default planner portfolio).
        cover: a precomputed region cover (e.g. loaded from a file) to skip IRIS.
        progress: called with (stage name, seconds) after each stage, as the same timing is logged on the
            ``drake_mapp`` logger (:mod:`drake_mapp.progress`).
        on_geometry: called once the geometric stages are done, before the activities are planned, with their
            results (``scenario``, ``cover``, ``graph``, ``distances``, ``free_space``): e.g. to draw their figures
            meanwhile (:class:`~drake_mapp.report.figures.FiguresAhead`).

    Raises:
        InfeasibleMission: the mission cannot be done (diagnosed from the data or by the planners).
        GeometryError: the free space does not connect the regions of interest.
        SolverFailure: a planner or path optimiser failed; ``partial`` on the exception holds what was computed.
    """
    options = options or MissionOptions()
    stage = StageTimer(progress)
    partial: dict[str, object] = {"scenario": scenario}
    try:
        # the geometric stages plan a point among the obstacles inflated by the body (radius 0: the scenario)
        body = stage("body inflation", lambda: inflate_scenario(scenario), report=False)
        if cover is None:
            cover_options = options.region_cover or RegionCoverOptions.from_scenario(body)
            geometry = build_geometry(body, options=GeometryOptions(
                cover=cover_options, linear=options.linear, path_tolerance=options.path_tolerance), progress=progress)
            for name, seconds in geometry.stage_times_s.items():  # reported by the geometric stage as they ran
                stage.add(name, seconds, report=False)
            free_space, cover, graph = geometry.free_space, geometry.cover, geometry.graph
            distances, note = geometry.distances, geometry.note
        else:
            free_space = stage("exact free space", lambda: free_space_oracle(body, points=cover.roi_points))
            graph = stage("region graph", lambda: build_region_graph(body, cover, free_space=free_space))
            distances = stage("linear paths", lambda: build_distance_table(body, cover, graph, options=options.linear))
            note = "a given cover"
        partial.update(cover=cover, graph=graph, distances=distances, free_space=free_space)
        if on_geometry is not None:
            on_geometry(dict(partial))
        given = LoopGeometry(cover=cover, graph=graph, distances=distances, free_space=free_space, note=note)
        plan = ConsistencyLoop(scenario, given, options=options, stage=stage, partial=partial).run()
        paths = stage("flown lengths", lambda: with_shortest_lengths(body, plan.paths, free_space), report=False)
        return replace(plan, free_space=free_space, geometry_note=note, paths=paths,
                       flown_path_tolerance=options.flown_path_tolerance)
    except (DrakeMappError, KeyboardInterrupt) as error:
        error.partial = partial  # nothing computed is lost (a failure, or Ctrl-C): the CLI writes what is there
        raise
