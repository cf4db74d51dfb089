"""The smooth-path benchmark (the paper's Table I, with every method side by side).

Takes a scenario file; builds its regions, region graph and linear paths (the geometry stage), then times
every smooth-path method on every navigate action of the paper's plan (the paper scenario) or on every
pair of regions of interest (any other scenario). Gives rows
``{navigate, method, status, solve_time_s, length, max_curvature, snap, clearance, ...}`` and a Markdown
report with the paper's figures beside ours and the machine in the header. Fast methods are run
``repeats`` times and the median time kept; GCS over the whole graph and the mixed-integer methods run once
(the latter under ``time_limit_s``). The command line is ``benchmarks/bench_paths.py`` (and ``drake-mapp bench``);
:func:`write_path_benchmark` writes the files under the names they have in ``docs/benchmarks/``.

Snap and jerk (integrals of their squares) are compared in one timing for all methods: each path retimed to
its own length / the vehicle's speed (the mission's timing).
"""

from __future__ import annotations

import json
import math
import statistics
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np

from drake_mapp.scenario import Scenario, load_scenario
from drake_mapp.status import PathStatus
from drake_mapp.trajectory.bezier import BezierOptions, solve_bezier_path
from drake_mapp.trajectory.common import SmoothPath
from drake_mapp.trajectory.gcs import solve_gcs_graph, solve_gcs_restriction
from drake_mapp.trajectory.metrics import evaluate_path, snap_integral, squared_derivative_integral
from drake_mapp.trajectory.misocp import MisocpOptions, solve_misocp_path

FAST_METHODS = ("bezier_paper", "bezier_time_scaled", "gcs_restriction")
"""Run ``repeats`` times; the median time is kept."""
SLOW_METHODS = ("gcs_graph", "misocp_bezier", "misocp_sos", "misocp_sos_warm", "misocp_sos_bnb")
"""Run once (the mixed-integer ones under ``time_limit_s``)."""
METHODS = FAST_METHODS + SLOW_METHODS
DEFAULT_METHODS = METHODS

PAPER_TABLE_I = {  # navigate: (Bezier s, MISOCP s, linear length, Bezier length, MISOCP length), 2014 hardware
    "opcenter->recharge1": (3.15, 154.39, 28.6077, 34.105, 32.4496),
    "recharge1->b": (2.60, 99.84, 17.7726, 20.4864, 19.6327),
    "b->c": (2.06, 34.20, 34.6589, 38.2354, 38.502),
    "c->a": (2.09, 35.50, 25.3665, 28.0289, 28.0329),
    "a->e": (2.70, 84.87, 50.6393, 68.7678, 53.9823),
    "e->recharge1": (3.36, 173.73, 17.4512, 25.5982, 19.1764),
    "recharge1->d": (2.19, 53.27, 15.6019, 16.774, 16.5305),
    "d->a": (2.81, 83.25, 46.3457, 49.8953, 50.9478),
    "a->opcenter": (2.85, 69.44, 32.1886, 38.1208, 35.876),
}
"""Table I and the recomputed path lengths of the paper (MATLAB + YALMIP + Gurobi, 2014)."""


@dataclass(frozen=True)
class BenchmarkRow:
    navigate: str
    method: str
    status: PathStatus
    solve_time_s: float
    length: float
    linear_length: float
    length_ratio: float
    max_curvature: float
    snap: float
    jerk: float
    clearance: float
    obstacle_free: bool
    c2_continuous: bool
    solver: str
    gap: float
    runs: int
    message: str = ""
    turning_radius_ok: bool | None = None
    """max curvature <= 1 / the vehicle's min_turning_radius (None: the vehicle has no such limit)."""
    shortest_length: float = float("nan")
    """The exact shortest free path between the pair's end points (2D; the free-space oracle)."""
    shortest_ratio: float = float("nan")
    """Flown (smooth) length / ``shortest_length``."""

    def __post_init__(self):
        object.__setattr__(self, "status", PathStatus(self.status))


def _solve(method: str, regions, start, goal, waypoints, region_path, cover_regions, time_limit_s) -> SmoothPath:
    if method in ("bezier_paper", "bezier_time_scaled"):
        variant = method.removeprefix("bezier_")
        return solve_bezier_path(regions, start, goal, waypoints=waypoints, region_path=region_path,
                                 options=BezierOptions(variant=variant))
    if method == "gcs_restriction":
        return solve_gcs_restriction(regions, start, goal, region_path=region_path)
    if method == "gcs_graph":
        return solve_gcs_graph(cover_regions, start, goal)
    containment = "bezier" if method == "misocp_bezier" else "sos"
    solver = "branch_and_bound" if method == "misocp_sos_bnb" else "scip"
    options = MisocpOptions(containment=containment, solver=solver, time_limit_s=time_limit_s,
                            warm_start=method == "misocp_sos_warm")
    path = solve_misocp_path(regions, start, goal, region_path=region_path, options=options)
    return replace(path, method=method) if method == "misocp_sos_warm" else path


def scaling_world_options(obstacles: int):
    """The scaling benchmark's random world (issue 9): 13 regions of interest, 3 vehicles, 30 % clutter, an
    80 x 80 map at 200 obstacles scaled in area with the count."""
    from drake_mapp.testing.worlds import WorldOptions

    return WorldOptions(map_size=80.0 * math.sqrt(obstacles / 200), obstacle_count=obstacles, clutter=0.3,
                        customers=9, recharge_stations=3, vehicles=3, max_regions=None)


def scaling_world(obstacles: int, seed: int = 1) -> Scenario:
    """The scenario of :func:`scaling_world_options` with ``seed``."""
    from drake_mapp.testing.worlds import random_world

    return random_world(seed, options=scaling_world_options(obstacles)).scenario


def navigate_pairs(scenario: Scenario) -> list[tuple[str, str]]:
    """The paper's nine navigate actions for the paper scenario, else every unordered pair of rois."""
    names = set(scenario.roi_names)
    paper = [tuple(k.split("->")) for k in PAPER_TABLE_I]
    if all(a in names and b in names for a, b in paper) and scenario.name.startswith("paper"):
        return paper
    ordered = sorted(names)
    return [(a, b) for i, a in enumerate(ordered) for b in ordered[i + 1:]]


def run_path_benchmark(scenario_path: str | Path | Scenario, *, methods: Sequence[str] = DEFAULT_METHODS,
                       repeats: int = 5, time_limit_s: float = 60.0, pairs: Sequence[tuple[str, str]] | None = None,
                       progress=None, adaptive: bool = False, cover=None, table=None) -> list[BenchmarkRow]:
    """Run every method on every navigate pair; returns one row per (pair, method).

    ``adaptive``: the regions and linear paths of the mission's geometric stage (grown until every linear path
    is within 1 % of the exact shortest free path, :func:`~drake_mapp.geometry.stage.build_geometry`) instead
    of the scenario's plain cover. Either way each row's ``shortest_ratio`` is against the exact oracle (2D).
    ``cover`` and ``table``: the scenario's plain cover and its distance table when they are built already (a
    notebook's), instead of building them again here; give both or neither.
    """
    from drake_mapp.geometry import build_distance_table, build_region_cover, build_region_graph
    from drake_mapp.geometry.free_space import free_space_oracle
    from drake_mapp.geometry.stage import build_geometry

    unknown = [m for m in methods if m not in METHODS]
    if unknown:
        raise ValueError(f"unknown method(s) {unknown}; known: {', '.join(METHODS)}")
    if (cover is None) != (table is None) or (adaptive and cover is not None):
        raise ValueError("give the plain cover and its distance table together, and neither with adaptive=True")
    scenario = scenario_path if isinstance(scenario_path, Scenario) else load_scenario(scenario_path)
    if adaptive:
        geometry = build_geometry(scenario)
        cover, table, free_space = geometry.cover, geometry.distances, geometry.free_space
    else:
        if cover is None:
            cover = build_region_cover(scenario)
            table = build_distance_table(scenario, cover, build_region_graph(scenario, cover))
        free_space = free_space_oracle(scenario, points=cover.roi_points) if scenario.dimension == 2 else None
    shortest = free_space.lengths if free_space is not None and free_space.exact else {}
    speed = scenario.vehicles[0].speed if scenario.vehicles else 1.0
    rows = []
    for origin, destination in pairs or navigate_pairs(scenario):
        linear = table.paths[(origin, destination)]
        regions = [cover.regions[i] for i in linear.region_path]
        start, goal = linear.waypoints[0], linear.waypoints[-1]
        for method in methods:
            runs = max(1, repeats) if method in FAST_METHODS else 1
            times, path = [], None
            for _ in range(runs):
                path = _solve(method, regions, start, goal, linear.waypoints, linear.region_path, cover.regions,
                              time_limit_s)
                times.append(path.solve_time_s)
            row = _row(f"{origin}->{destination}", method, path, statistics.median(times), runs, scenario, linear,
                       speed)
            exact = shortest.get((origin, destination), float("nan"))
            rows.append(replace(row, shortest_length=exact, shortest_ratio=row.length / exact))
            if progress:
                progress(rows[-1])
    return rows


def _row(navigate, method, path, solve_time, runs, scenario, linear, speed) -> BenchmarkRow:
    nan = float("nan")
    if not path.ok:
        return BenchmarkRow(navigate, method, path.status, solve_time, nan, linear.length, nan, nan, nan, nan, nan,
                            False, False, path.solver, path.gap, runs, path.message)
    origin, destination = navigate.split("->")
    radius = scenario.vehicles[0].min_turning_radius if scenario.vehicles else None
    quality = evaluate_path(path, scenario, start_roi=origin, goal_roi=destination, linear_length=linear.length,
                            min_turning_radius=radius)
    cruise = path.retimed(quality.length / speed)
    snap, jerk = snap_integral(cruise), squared_derivative_integral(cruise, 3)
    return BenchmarkRow(navigate, method, path.status, solve_time, quality.length, linear.length,
                        quality.length_ratio, quality.max_curvature, snap, jerk, quality.clearance,
                        quality.obstacle_free, quality.c2_continuous, path.solver, path.gap, runs, path.message,
                        quality.turning_radius_ok)


def _fmt(value: float, digits: int = 2) -> str:
    return "-" if value is None or not np.isfinite(value) else f"{value:.{digits}f}"


def markdown_report(rows: Sequence[BenchmarkRow], *, scenario_path: str, repeats: int, time_limit_s: float,
                    machine: str) -> str:
    methods = list(dict.fromkeys(r.method for r in rows))
    navigates = list(dict.fromkeys(r.navigate for r in rows))
    by = {(r.navigate, r.method): r for r in rows}
    paper = any(n in PAPER_TABLE_I for n in navigates)
    lines = [f"# Smooth-path benchmark: {scenario_path}", "",
             f"Machine: {machine}. Date: {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}.",
             f"Fast methods: median of {repeats} runs, time includes building the program. "
             f"gcs_graph and mixed-integer methods: one run; MI time limit {time_limit_s:g} s, 1 % gap.", ""]
    for title, field, digits in (("Solve time (s)", "solve_time_s", 4), ("Length", "length", 2),
                                 ("Flown length / exact shortest free path", "shortest_ratio", 4),
                                 ("Max curvature (1/unit)", "max_curvature", 3),
                                 ("Min clearance to obstacles", "clearance", 3)):
        header = ["navigate"] + (["paper Bezier", "paper MISOCP"] if paper and field in ("solve_time_s", "length")
                                 else []) + (["linear"] if field == "length" else []) + methods
        lines += [f"## {title}", "", "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
        for n in navigates:
            cells = [n]
            if paper and field in ("solve_time_s", "length"):
                ref = PAPER_TABLE_I.get(n)
                cells += ([_fmt(ref[0]), _fmt(ref[1])] if field == "solve_time_s" else [_fmt(ref[3]), _fmt(ref[4])]
                          ) if ref else ["-", "-"]
            if field == "length":
                cells.append(_fmt(next(by[(n, m)].linear_length for m in methods if (n, m) in by)))
            for m in methods:
                r = by.get((n, m))
                if r is None:
                    cells.append("-")
                    continue
                text = _fmt(getattr(r, field), digits)
                if field == "solve_time_s" and r.status is not PathStatus.OPTIMAL:
                    text += f" ({r.status}" + (f", gap {r.gap:.2g}" if np.isfinite(r.gap) and r.gap > 0 else "") + ")"
                if field == "clearance" and not r.obstacle_free and r.status.ok:
                    text += " (COLLIDES)"
                cells.append(text)
            lines.append("| " + " | ".join(cells) + " |")
        if field == "solve_time_s":
            totals = ["total"] + ([_fmt(sum(v[0] for v in PAPER_TABLE_I.values())),
                                   _fmt(sum(v[1] for v in PAPER_TABLE_I.values()))] if paper else [])
            totals += [_fmt(sum(by[(n, m)].solve_time_s for n in navigates if (n, m) in by), 3) for m in methods]
            medians = ["median"] + (["-", "-"] if paper else [])
            medians += [_fmt(statistics.median(by[(n, m)].solve_time_s for n in navigates if (n, m) in by), 4)
                        for m in methods]
            lines += ["| " + " | ".join(totals) + " |", "| " + " | ".join(medians) + " |"]
        lines.append("")
    lines += ["## Per method", "", "| method | ok | optimal | obstacle free | C2 | mean length ratio | "
              "median / worst flown-to-shortest | > 3 % | median max curvature | median snap | median jerk | "
              "total time s |", "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for m in methods:
        rs = [by[(n, m)] for n in navigates if (n, m) in by]
        ok = [r for r in rs if r.status.ok]
        def stat(values, f=statistics.median):
            values = [v for v in values if np.isfinite(v)]
            return f(values) if values else float("nan")
        ratios = [r.shortest_ratio for r in ok]
        lines.append(f"| {m} | {len(ok)}/{len(rs)} | {sum(r.status is PathStatus.OPTIMAL for r in rs)} | "
                     f"{sum(r.obstacle_free for r in ok)} | {sum(r.c2_continuous for r in ok)} | "
                     f"{_fmt(stat([r.length_ratio for r in ok], statistics.mean), 3)} | "
                     f"{_fmt(stat(ratios), 4)} / {_fmt(stat(ratios, max), 4)} | {sum(r > 1.03 for r in ratios)} | "
                     f"{_fmt(stat([r.max_curvature for r in ok]), 3)} | {stat([r.snap for r in ok]):.3g} | "
                     f"{stat([r.jerk for r in ok]):.3g} | {sum(r.solve_time_s for r in rs):.2f} |")
    pairs = [(by.get((n, "bezier_paper")), by.get((n, "bezier_time_scaled"))) for n in navigates]
    pairs = [(p, t) for p, t in pairs if p and t and p.status.ok and t.status.ok]
    if pairs:
        curvature = [t.max_curvature / p.max_curvature for p, t in pairs]
        length = [t.length / p.length for p, t in pairs]
        lines += ["", f"Time-scaled against the paper's variant ({len(pairs)} paths): max curvature x "
                  f"{statistics.median(curvature):.3f} (median; range {min(curvature):.3f}-{max(curvature):.3f}), "
                  f"length x {statistics.median(length):.4f} (median; range {min(length):.4f}-{max(length):.4f})."]
    return "\n".join(lines) + "\n"


def load_rows(path: str | Path) -> list[BenchmarkRow]:
    """Rows written by :func:`write_path_benchmark` (``paths_rows.json``), e.g. to merge runs or redraw the table."""
    return [BenchmarkRow(**row) for row in json.loads(Path(path).read_text())]


ROWS_FILE = "paths_rows.json"
TABLE_FILE = "paths.md"
"""The names the files have in ``docs/benchmarks/``, where ``benchmarks/bench_paths.py --out docs/benchmarks``
writes them."""


def write_path_benchmark(rows: Sequence[BenchmarkRow], report: str, out: str | Path) -> tuple[Path, Path]:
    """Write the Markdown report and the rows (JSON) into ``out``; returns (table, rows) paths."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    table, data = out / TABLE_FILE, out / ROWS_FILE
    table.write_text(report, encoding="utf-8")
    data.write_text(json.dumps([asdict(r) for r in rows], indent=1, default=float), encoding="utf-8")
    return table, data


def print_row(row: BenchmarkRow) -> None:
    """One progress line per (navigate, method), as each finishes."""
    print(f"  {row.navigate:22s} {row.method:20s} {row.status:10s} {row.solve_time_s:9.4f} s", flush=True)
