"""Writing a mission's files: takes a :class:`~drake_mapp.mission.MissionPlan` (or what was computed before
a failure) and writes ``plan.json``, the PDDL files, ``schedule.md`` and the figures into a directory.

``plan.json`` is self-contained: every path is a chain of Bezier segments (control points in map
coordinates, a duration each), which a reader can evaluate without this package.

Each file written is logged at DEBUG level on the ``drake_mapp.report`` logger with the seconds it took
(``extra``: ``file_name``, ``file_seconds``; ``benchmarks/bench_first_run.py --figures`` collects them). A
figure is drawn once and its PNG encoded while the next one is drawn (:class:`~drake_mapp.report.png.PngWriter`);
when the CPU allows, a forked helper draws figures meanwhile (:mod:`drake_mapp.report.drawing`): the geometry's,
or, started while the mission was planned (:class:`~drake_mapp.report.figures.FiguresAhead`), all of them. Which
figures there are and what each is drawn from: :mod:`drake_mapp.report.figures`. A figure's seconds are its
making, drawing and encoding, wherever they ran, so they overlap other files' seconds.
"""

from __future__ import annotations

import json
import logging
import math
import time
import warnings
from collections.abc import Callable, Mapping
from pathlib import Path

import numpy as np

from drake_mapp.report.drawing import FigureHelper, helper_wanted
from drake_mapp.report.figures import FiguresAhead, geometry_figures, inputs_figure, mission_figures
from drake_mapp.report.png import FIGURE_DPI, PNG_COMPRESSION, PngWriter, collector_paused, encode_png, figure_pixels
from drake_mapp.scenario import scenario_from_dict, scenario_to_dict

__all__ = ["FIGURE_DPI", "PNG_COMPRESSION", "MISSION_FILES", "PLAN_FORMAT", "plan_to_json", "prepare_output",
           "read_plan_file", "remove_mission_files", "save_figure", "separation_to_json", "write_geometry_files",
           "write_map_files", "write_mission_files", "write_simulation_files"]

PLAN_FORMAT = "drake_mapp.plan.v1"

_log = logging.getLogger(__name__)


def _number(value: float) -> float | None:
    value = float(value)
    return value if math.isfinite(value) else None


MISSION_FILES = ("plan.json", "domain.pddl", "problem.pddl", "plan.txt", "schedule.md", "figures/mission.png",
                 "figures/schedule.png", "figures/flight_inputs.png", "plan.geojson")
"""What only a successful run writes; a failed run removes them so no stale plan sits beside new geometry."""


def prepare_output(out: str | Path) -> Path:
    """Create the output directory now, so that a bad ``--out`` fails before any planning.

    Raises:
        OSError: the directory cannot be created (for example, a file has that name).
    """
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise NotADirectoryError(20, "exists and is not a directory", str(out))
    out.mkdir(parents=True, exist_ok=True)
    return out


def remove_mission_files(out: Path) -> None:
    for name in MISSION_FILES:
        (out / name).unlink(missing_ok=True)
    for stale in [*out.glob("setpoints_*.csv"), *out.glob("mission_*.plan")]:  # one per vehicle (issues 11, 18)
        stale.unlink()


def plan_to_json(plan) -> dict:
    """The ``plan.json`` document of a mission plan (timings are in ``stage_times_s`` only)."""
    from drake_mapp.mission.separation_rounds import rounds_to_json

    schedule = [{"start_s": a.start, "duration_s": a.duration, "action": a.action,
                 "parameters": list(a.parameters)} for a in plan.schedule]
    paths = []
    for flown in plan.paths:
        q = flown.quality
        paths.append({
            "schedule_index": flown.schedule_index, "vehicle": flown.vehicle, "from": flown.origin,
            "to": flown.destination, "method": flown.smooth.method, "status": flown.smooth.status,
            "solver": flown.smooth.solver, "linear_length": flown.linear.length, "length": q.length,
            "shortest_length": _number(flown.shortest_length) if flown.shortest_length is not None else None,
            "flown_to_shortest": _number(flown.shortest_ratio) if flown.shortest_ratio is not None else None,
            "path_note": flown.smooth.message,
            "max_curvature": _number(q.max_curvature), "snap": _number(q.snap), "clearance": _number(q.clearance),
            "region_path": list(flown.linear.region_path),
            "segments": [{"duration_s": s.duration_s, "control_points": np.asarray(s.control_points).tolist()}
                         for s in flown.smooth.segments],
            **_limits_json(plan, flown),
        })
    energy = [{"vehicle": vehicle, "time_s": t, "energy": e}
              for vehicle, trace in plan.replay.energy.items() for t, e in trace]
    return {
        "format": PLAN_FORMAT,
        "scenario": plan.scenario.name,
        "status": plan.status,
        "makespan_s": plan.makespan,
        "planner": plan.activity.engine,
        # the proven lower bound on the planned makespan (the fleet optimiser's or an exact optimum) and the gap
        "planner_lower_bound_s": _number(plan.activity.lower_bound) if plan.activity.lower_bound is not None else None,
        "planner_gap": plan.activity.gap,
        "schedule": schedule,
        "paths": paths,
        "flown_paths": {"tolerance": plan.flown_path_tolerance, "note": plan.flown_note,
                        "median_flown_to_shortest": _number(float(np.median(plan.flown_ratios)))
                        if plan.flown_ratios else None,
                        "worst_flown_to_shortest": _number(max(plan.flown_ratios)) if plan.flown_ratios else None,
                        "misses": [{"schedule_index": p.schedule_index, "vehicle": p.vehicle, "from": p.origin,
                                    "to": p.destination, "flown_to_shortest": p.shortest_ratio}
                                   for p in plan.flown_misses]},
        "energy": energy,
        "iterations": [{"index": it.index, "planned_makespan_s": it.makespan,
                        "flown_makespan_s": it.flown_makespan, "violations": list(it.violations),
                        "replanned_pairs": [list(p) for p in it.replanned_pairs], "planner": it.planner,
                        "flight_exclusions": it.exclusions}
                       for it in plan.iterations],
        "separation": separation_to_json(plan.separation),
        "separation_resolution": rounds_to_json(plan.separation_rounds),
        "regions": len(plan.cover.regions),
        "coverage": plan.cover.coverage,
        "stage_times_s": dict(plan.stage_times_s),
        "scenario_definition": scenario_to_dict(plan.scenario),  # so `drake-mapp simulate` needs only this file
    }


def _limits_json(plan, flown) -> dict:
    """The flight's slow-down and its limits as flown (issue 11); nothing for an unlimited point vehicle."""
    if flown.limits is None:
        return {}
    slowdown = plan.slowdowns.get((flown.origin, flown.destination), 1.0)
    return {"slowdown": slowdown, "limits_held": flown.limits.ok,
            "limits": [{"name": m.name, "kind": m.kind, "peak": m.peak, "bound": m.bound, "unit": m.unit,
                        "at_time_s": m.at_time_s, "held": m.held} for m in flown.limits.measures]}


def separation_to_json(separation) -> dict | None:
    """The closest approach between flying vehicles, the separation asked and the waits that keep it."""
    if separation is None:
        return None
    closest = separation.closest
    return {
        "status": separation.status.value,
        "closest_approach": None if closest is None else {
            "distance": closest.distance, "lower_bound": closest.lower_bound, "required": closest.required,
            "time_s": closest.time_s, "vehicles": [closest.first_vehicle, closest.second_vehicle],
            "schedule_indices": [closest.first, closest.second]},
        "conflicts_before_waits": len(separation.conflicts),
        "waits": [{"schedule_index": w.schedule_index, "vehicle": w.vehicle, "at": w.place, "seconds": w.seconds}
                  for w in separation.waits],
        "strategy": separation.strategy,
        "makespan_without_separation_s": separation.makespan_before,
        "makespan_cost_s": separation.makespan_cost_s,
    }


def write_geometry_files(out: Path, partial: Mapping, *, ahead: FiguresAhead | None = None) -> list[Path]:
    """What the geometry stages computed (regions, linear paths), then their figures (2D, or 3D axes in 3D).
    ``ahead``: the :class:`~drake_mapp.report.figures.FiguresAhead` drawing these figures already (the CLI's)."""
    helper = ahead.take(out, partial) if ahead is not None else None
    with helper or FigureHelper() as figures:
        here = geometry_figures(out, partial) if helper is None else []
        return _geometry_data(out, partial) + _finish(figures, here, out)


def _geometry_data(out: Path, partial: Mapping) -> list[Path]:
    """The geometry's data files (``regions.npz``, ``linear_paths.json``), written."""
    from drake_mapp.geometry.cover.io import save_region_cover

    cover, distances = partial.get("cover"), partial.get("distances")
    written = []
    if cover is not None:
        started = time.perf_counter()
        written.append(_logged(save_region_cover(cover, out / "regions.npz"), out, started))
    if distances is not None:
        rows = [{"from": a, "to": b, "length": p.length, "region_path": list(p.region_path),
                 "waypoints": np.asarray(p.waypoints).tolist()} for (a, b), p in sorted(distances.paths.items())]
        written.append(_write_text(out / "linear_paths.json", json.dumps(rows, indent=1)))
    return written


def write_mission_files(plan, out: str | Path, *, setpoints=None, exports=None,
                        ahead: FiguresAhead | None = None) -> list[Path]:
    """Write every file of a consistent (or inconsistent) mission plan, data before figures; returns the paths.

    ``setpoints``: the :class:`~drake_mapp.flight.setpoints.SetpointOptions` of the ``setpoints_<vehicle>.csv``
    files (default: 50 Hz, ENU). ``exports``: the :class:`~drake_mapp.report.georef.MapExportOptions` of
    ``plan.geojson`` and ``mission_<vehicle>.plan`` (written only for a scenario with a map frame). ``ahead``:
    the :class:`~drake_mapp.report.figures.FiguresAhead` whose helper has drawn the geometry's figures while the
    mission was planned (the CLI's): it draws the mission's figures too, this process only the data files.

    Otherwise the geometry's figures go to a helper process started now, when one is wanted
    (:func:`~drake_mapp.report.drawing.helper_wanted`), drawn there while this process writes the data files and
    then draws the mission's figures; or every figure is drawn here.
    """
    out = prepare_output(out)
    geometry = {"scenario": plan.scenario, "cover": plan.cover, "graph": plan.graph, "distances": plan.distances}
    helper = ahead.take(out, geometry) if ahead is not None else None
    with helper or FigureHelper() as figures:
        here: list = []  # the figures this process draws, after the data files
        give = figures.send if helper is not None else here.extend  # the mission's figures: sent as soon as known
        if helper is None and helper_wanted():
            import drake_mapp.plotting.geometry  # noqa: F401  (imported before the fork: the helper inherits it)

            figures.start(geometry_figures(out, geometry))
        elif helper is None:
            here.extend(geometry_figures(out, geometry))
        give(mission_figures(plan, out))
        with collector_paused():  # a collection now would scan the whole plan for a few strings' garbage
            written, streams = _mission_data(plan, out, setpoints, exports)
        give(inputs_figure(plan, out, streams))
        return written + _finish(figures, here, out)


def _mission_data(plan, out: Path, setpoints, exports) -> tuple[list[Path], Mapping]:
    """The mission's data files, written (the geometry's too: ``regions.npz``, ``linear_paths.json``), and the
    setpoint streams of the CSV files per vehicle (the inputs figure draws them)."""
    from drake_mapp.activity.engines.up_core import import_up_io
    from drake_mapp.activity.model.problem import build_mission_model
    from drake_mapp.activity.schedule import markdown_table, plan_text
    from drake_mapp.flight.setpoints import mission_setpoints, write_setpoints_csv

    written = [_write_json(out / "plan.json", lambda: plan_to_json(plan))]
    for stale in out.glob("setpoints_*.csv"):
        stale.unlink()
    started = time.perf_counter()
    streams = mission_setpoints(plan, setpoints)
    csvs = [write_setpoints_csv(stream, out / f"setpoints_{name}.csv", scenario_name=plan.scenario.name,
                                origin=plan.scenario.frame) for name, stream in streams.items()]
    written.extend(_logged(path, out, started, share=len(csvs)) for path in csvs)
    started = time.perf_counter()
    maps = write_map_files(plan, out, exports)
    written.extend(_logged(path, out, started, share=len(maps)) for path in maps)
    started = time.perf_counter()
    import_up_io()  # the model's PDDL writer's package, imported without networkx (up_core)
    model = build_mission_model(plan.scenario, plan.lengths)
    with warnings.catch_warnings():
        # UP warns for every real constant it prints as a decimal; the written files are validated together
        # (tests/cli/test_commands.py), and the energy reserve keeps the plan clear of the last decimal.
        warnings.filterwarnings("ignore", message="The PDDL printer cannot exactly represent")
        pddl = list(model.write_pddl(out).values())
    written.extend(_logged(path, out, started, share=len(pddl)) for path in pddl)
    written.append(_write_text(out / "plan.txt", plan_text(plan.schedule, names=model.up_names)))
    written.append(_write_text(out / "schedule.md", markdown_table(plan.schedule, energy=plan.replay.energy) + "\n"))
    written.extend(_geometry_data(out, {"cover": plan.cover, "distances": plan.distances}))
    return written, streams


def write_map_files(plan, out: Path, options=None) -> list[Path]:
    """``plan.geojson`` and ``mission_<vehicle>.plan`` in lon/lat: only for a scenario with a map frame (RFC 7946
    and MAVLink coordinates are WGS84; a map in its own units has none). Stale ones are removed first."""
    from drake_mapp.report.geojson import write_plan_geojson
    from drake_mapp.report.qgc import write_qgc_plans

    (out / "plan.geojson").unlink(missing_ok=True)
    for stale in out.glob("mission_*.plan"):
        stale.unlink()
    if plan.scenario.frame is None:
        return []
    return [write_plan_geojson(plan, out / "plan.geojson", options), *write_qgc_plans(plan, out, options)]


def read_plan_file(plan_dir: str | Path, scenario=None):
    """The scenario and flights of a ``plan.json`` (a directory holding one, or the file itself).

    ``scenario`` overrides the definition the file carries (older files carry none: then it is required).

    Raises:
        ScenarioError: no readable plan.json, or no scenario to fly it in.
    """
    from drake_mapp.exceptions import ScenarioError, ScenarioProblem
    from drake_mapp.flight.timeline import mission_flights_from_document

    path = Path(plan_dir)
    path = path / "plan.json" if path.is_dir() else path
    try:
        document = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as error:
        raise ScenarioError(ScenarioProblem(str(path), "plan.json", type(error).__name__,
                                            "a readable plan.json: give the directory drake-mapp plan wrote")) from None
    if not isinstance(document, dict) or document.get("format") != PLAN_FORMAT:
        found = document.get("format") if isinstance(document, dict) else type(document).__name__
        raise ScenarioError(ScenarioProblem(str(path), "format", found,
                                            f"{PLAN_FORMAT}: give the directory drake-mapp plan wrote"))
    if scenario is None:
        definition = document.get("scenario_definition")
        if definition is None:
            raise ScenarioError(ScenarioProblem(str(path), "scenario_definition", None,
                                                "the scenario (older plan.json files hold none): give it with "
                                                "--scenario FILE"))
        scenario = scenario_from_dict(definition, source=f"{path}: scenario_definition")
    return scenario, mission_flights_from_document(document, source=str(path))


def write_simulation_files(simulation, scenario, out: str | Path) -> list[Path]:
    """``simulation.json`` and, per vehicle, ``figures/simulation_<vehicle>.png`` (planned against flown)."""
    from drake_mapp.plotting.flight_sim import plot_simulation

    out = prepare_output(out)
    written = [_write_text(out / "simulation.json", json.dumps(simulation.to_json(), indent=1))]
    here = [(out / "figures" / f"simulation_{vehicle}.png", lambda v=vehicle: plot_simulation(simulation, scenario, v))
            for vehicle in simulation.vehicles]
    return written + _finish(None, here, out)


def _logged(path: Path, out: Path, started: float, *, share: int = 1) -> Path:
    """Log the time since ``started`` (split evenly over ``share`` files written together) for ``path``."""
    return _log_file(path, out, (time.perf_counter() - started) / share)


def _log_file(path: Path, out: Path, seconds: float) -> Path:
    name = path.relative_to(out).as_posix() if path.is_relative_to(out) else path.name
    _log.debug("wrote %s in %.3f s", name, seconds, extra={"file_name": name, "file_seconds": seconds})
    return path


def _write_json(path: Path, document: Callable[[], object]) -> Path:
    """``document()`` as indented JSON, timed with the making of the document."""
    started = time.perf_counter()
    path.write_text(json.dumps(document(), indent=1), encoding="utf-8")
    return _logged(path, path.parent, started)


def _write_text(path: Path, text: str) -> Path:
    started = time.perf_counter()
    path.write_text(text, encoding="utf-8")
    return _logged(path, path.parent, started)


def save_figure(figure, path: str | Path) -> Path:
    """Write ``figure`` to ``path`` (a PNG at :data:`FIGURE_DPI`), drawn once, and close it. The figures of
    :mod:`drake_mapp.plotting` have fixed layouts, so no tight bounding box is asked for (it would draw each
    figure a second time to measure it)."""
    import matplotlib.pyplot as plt

    try:
        pixels = figure_pixels(figure)
    finally:
        plt.close(figure)
    return encode_png(pixels, path)


def _finish(figures: FigureHelper | None, here, out: Path) -> list[Path]:
    """Draw ``here``'s figures in this process, then wait for those given to ``figures`` (its helper's, or drawn
    here when it has none); every figure logged with its seconds, the helper's first."""
    with PngWriter() as png:
        for path, make in here:
            png.write(path, make)
        mine = png.finish()
    theirs = figures.finish() if figures is not None else []
    return [_log_file(path, out, seconds) for path, seconds in theirs + mine]
