"""Writing a mission's files: takes a :class:`~drake_mapp.mission.MissionPlan` (or what was computed before
a failure) and writes ``plan.json``, the PDDL files, ``schedule.md`` and the figures into a directory.

``plan.json`` is self-contained: every path is a chain of Bezier segments (control points in map
coordinates, a duration each), which a reader can evaluate without this package.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from drake_mapp.activity.model import build_mission_model
from drake_mapp.activity.schedule import markdown_table, plan_text
from drake_mapp.geometry.regions import save_region_cover

PLAN_FORMAT = "drake_mapp.plan.v1"


def _number(value: float) -> float | None:
    value = float(value)
    return value if math.isfinite(value) else None


def plan_to_json(plan) -> dict:
    """The ``plan.json`` document of a mission plan (timings are in ``stage_times_s`` only)."""
    schedule = [{"start_s": a.start, "duration_s": a.duration, "action": a.action,
                 "parameters": list(a.parameters)} for a in plan.schedule]
    paths = []
    for flown in plan.paths:
        q = flown.quality
        paths.append({
            "schedule_index": flown.schedule_index, "vehicle": flown.vehicle, "from": flown.origin,
            "to": flown.destination, "method": flown.smooth.method, "status": flown.smooth.status,
            "solver": flown.smooth.solver, "linear_length": flown.linear.length, "length": q.length,
            "max_curvature": _number(q.max_curvature), "snap": _number(q.snap), "clearance": _number(q.clearance),
            "region_path": list(flown.linear.region_path),
            "segments": [{"duration_s": s.duration_s, "control_points": np.asarray(s.control_points).tolist()}
                         for s in flown.smooth.segments],
        })
    energy = [{"vehicle": vehicle, "time_s": t, "energy": e}
              for vehicle, trace in plan.replay.energy.items() for t, e in trace]
    return {
        "format": PLAN_FORMAT,
        "scenario": plan.scenario.name,
        "status": plan.status,
        "makespan_s": plan.makespan,
        "planner": plan.activity.engine,
        "schedule": schedule,
        "paths": paths,
        "energy": energy,
        "iterations": [{"index": it.index, "planned_makespan_s": it.makespan,
                        "flown_makespan_s": it.flown_makespan, "violations": list(it.violations),
                        "replanned_pairs": [list(p) for p in it.replanned_pairs], "planner": it.planner}
                       for it in plan.iterations],
        "regions": len(plan.cover.regions),
        "coverage": plan.cover.coverage,
        "stage_times_s": dict(plan.stage_times_s),
    }


def write_geometry_files(out: Path, partial: Mapping) -> list[Path]:
    """What the geometry stages computed (regions, linear paths) and their figures."""
    from drake_mapp.plotting.geometry import plot_linear_paths, plot_region_graph, plot_regions, plot_scenario

    written = []
    scenario = partial["scenario"]
    figures = out / "figures"
    figures.mkdir(parents=True, exist_ok=True)
    written.append(_save(plot_scenario(scenario), figures / "scenario.png"))
    cover = partial.get("cover")
    if cover is not None:
        written.append(save_region_cover(cover, out / "regions.npz"))
        written.append(_save(plot_regions(scenario, cover), figures / "regions.png"))
    graph = partial.get("graph")
    if graph is not None:
        written.append(_save(plot_region_graph(scenario, cover, graph), figures / "region_graph.png"))
    distances = partial.get("distances")
    if distances is not None:
        rows = [{"from": a, "to": b, "length": p.length, "region_path": list(p.region_path),
                 "waypoints": np.asarray(p.waypoints).tolist()} for (a, b), p in sorted(distances.paths.items())]
        path = out / "linear_paths.json"
        path.write_text(json.dumps(rows, indent=1), encoding="utf-8")
        written.append(path)
        written.append(_save(plot_linear_paths(scenario, cover, distances), figures / "linear_paths.png"))
    return written


def write_mission_files(plan, out: str | Path) -> list[Path]:
    """Write every file of a consistent (or inconsistent) mission plan; returns the paths written."""
    from drake_mapp.plotting.mission import plot_mission
    from drake_mapp.plotting.schedule import plot_schedule

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    written = write_geometry_files(out, {"scenario": plan.scenario, "cover": plan.cover, "graph": plan.graph,
                                         "distances": plan.distances})
    document = plan_to_json(plan)
    (out / "plan.json").write_text(json.dumps(document, indent=1), encoding="utf-8")
    written.append(out / "plan.json")
    model = build_mission_model(plan.scenario, plan.lengths)
    written.extend(model.write_pddl(out).values())
    (out / "plan.txt").write_text(plan_text(plan.schedule, names=model.up_names), encoding="utf-8")
    written.append(out / "plan.txt")
    (out / "schedule.md").write_text(markdown_table(plan.schedule, energy=plan.replay.energy) + "\n",
                                     encoding="utf-8")
    written.append(out / "schedule.md")
    written.append(_save(plot_mission(plan), out / "figures" / "mission.png"))
    capacities = {v.name: v.energy_capacity for v in plan.scenario.vehicles}
    figure = plot_schedule(plan.schedule, plan.replay, capacities=capacities,
                           title=f"{plan.scenario.name}: schedule as flown (smooth paths), battery below")
    written.append(_save(figure, out / "figures" / "schedule.png"))
    return written


def _save(figure, path: Path) -> Path:
    import matplotlib.pyplot as plt

    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(figure)
    return path
