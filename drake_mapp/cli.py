"""The ``drake-mapp`` command: ``plan``, ``bench``, ``solve-pddl``, ``check``, ``batch``, ``simulate``.

The CLI only combines stages. Every error of the project's own (bad input, infeasible mission, solver
failure) is printed as one line and exits non-zero, without a traceback; whatever was computed before a
failure is still written to the output directory.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

EXIT_OK = 0
EXIT_FAILED = 1
"""The mission is infeasible, a solver failed, or the plan is not consistent."""
EXIT_BAD_INPUT = 2
"""The scenario or the command line is wrong."""


def default_scenario() -> Path:
    """The bundled paper scenario (``scenarios/paper_delivery.yaml``, found by the examples registry)."""
    from drake_mapp.examples import example_path

    return example_path("paper_delivery")


def _scenario(text: str) -> Path:
    """A scenario argument: a YAML file, or the name of a bundled example (``drake-mapp plan two_rooms``)."""
    path = Path(text)
    if path.suffix.lower() in (".yaml", ".yml", ".json") or path.exists():
        return path
    from drake_mapp.examples import EXAMPLES, example_path

    if text in EXAMPLES:
        return example_path(text)
    return path  # load_scenario names the missing file


def _positive_int(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be a whole number of at least 1, not {text}")
    return value


def _positive_float(text: str) -> float:
    value = float(text)
    if not value > 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"must be a positive number of seconds, not {text}")
    return value


def _positive_rate(text: str) -> float:
    value = float(text)
    if not value > 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"must be a positive number of samples per second, not {text}")
    return value


def _nonnegative_metres(text: str) -> float:
    value = float(text)
    if not 0 <= value < float("inf"):
        raise argparse.ArgumentTypeError(f"must be a distance of 0 metres or more, not {text}")
    return value


def _engine(text: str) -> str:
    from drake_mapp.activity.engines import ENGINES, engine_spec
    from drake_mapp.exceptions import DrakeMappError

    try:
        return engine_spec(text).name
    except DrakeMappError:
        raise argparse.ArgumentTypeError(f"unknown planner {text!r}; known: {', '.join(ENGINES)}") from None


def _portfolio(engines: list[str] | None, budget_s: float | None):
    """The default portfolio with the engines and budget given on the command line, if any."""
    from dataclasses import replace

    from drake_mapp.activity.engines import PortfolioOptions

    overrides = {"engines": tuple(engines)} if engines else {}
    if budget_s is not None:
        overrides["time_budget_s"] = budget_s
    return replace(PortfolioOptions(), **overrides)


def _mission_methods() -> tuple[str, ...]:
    from drake_mapp.mission import METHODS

    return METHODS


def _bench_methods() -> tuple[str, ...]:
    from drake_mapp.trajectory.benchmark import METHODS

    return tuple(METHODS)


def _example_names() -> str:
    from drake_mapp.examples import EXAMPLES

    return ", ".join(EXAMPLES)


_SCENARIO_HELP = "scenario YAML, or a bundled example's name (default: paper_delivery)"


def _batch_keys() -> str:
    from drake_mapp.batch import OPTION_KEYS

    return "; ".join(f"{key} ({meaning})" for key, meaning in OPTION_KEYS.items())


def _default_budget() -> float:
    from drake_mapp.activity.engines import PortfolioOptions

    return PortfolioOptions().time_budget_s


def _engines_help() -> str:
    from drake_mapp.activity.engines import DEFAULT_ENGINES, ENGINES, PortfolioOptions

    return (f"engines: {', '.join(ENGINES)} (default portfolio: {' + '.join(DEFAULT_ENGINES)}, "
            f"{PortfolioOptions().time_budget_s:g} s a round; 'reference' is the exact search)")


def _overview() -> str:
    return "\n".join([
        "smooth-path methods (plan --method): bezier (default; the paper's QP, time-scaled), misocp (Deits-Tedrake "
        "mixed-integer, SCIP), gcs (Drake GCS on the region path)",
        "benchmark methods (bench --methods): " + ", ".join(_bench_methods()),
        "planner " + _engines_help(),
        "bundled examples (give a name where a scenario is asked for): " + _example_names(),
        f"exit codes: {EXIT_OK} plan consistent / done, {EXIT_FAILED} infeasible, solver failure or inconsistent "
        f"plan, {EXIT_BAD_INPUT} bad input, 130 interrupted (partial results written)",
        "each command has its own --help",
    ])


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="drake-mapp", description="Plan missions that mix activities with smooth, obstacle-free motion.",
        epilog=_overview(), formatter_class=argparse.RawDescriptionHelpFormatter)
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    plan = commands.add_parser("plan", help="plan a mission end to end and write its files")
    plan.add_argument("scenario", nargs="?", type=_scenario, help=_SCENARIO_HELP)
    plan.add_argument("--out", type=Path, help="output directory (default: out/<scenario name>/)")
    plan.add_argument("--method", choices=_mission_methods(), default="bezier",
                      help="smooth-path method for every navigate action: bezier (the paper's QP, time-scaled), "
                           "misocp (mixed-integer, SCIP, a line per path), gcs (default: bezier)")
    plan.add_argument("--planner", action="append", metavar="NAME", type=_engine,
                      help="activity planner engine, repeat for a portfolio; " + _engines_help())
    plan.add_argument("--planner-time", type=_positive_float, default=None, metavar="S",
                      help=f"time budget of the planner portfolio per round, seconds (default: {_default_budget():g})")
    plan.add_argument("--radius", type=_nonnegative_metres, default=None, metavar="R",
                      help="every vehicle's body radius (overrides the scenario's; 0: a point); every flown path "
                           "keeps at least R plus the scenario's clearance from the obstacles "
                           "(default: each vehicle's own)")
    plan.add_argument("--max-iterations", type=_positive_int, default=6, metavar="N",
                      help="plan-fly-replay rounds before giving up on consistency (default: 6)")
    plan.add_argument("--simulate", action="store_true",
                      help="fly the mission in a Drake simulation: simulation.json and figures/simulation_*.png")
    plan.add_argument("--animate", action="store_true",
                      help="write mission.html: the mission in 3D (Meshcat), opens in a browser with no server")
    plan.add_argument("--setpoint-rate", type=_positive_rate, default=50.0, metavar="HZ",
                      help="samples per second of the setpoints_<vehicle>.csv files (default: 50)")
    plan.add_argument("--frame", choices=("enu", "ned"), default="enu",
                      help="frame of the setpoints: enu (the map's, default) or ned (PX4's)")
    plan.add_argument("--rest-to-rest", action="store_true",
                      help="every flight starts and ends at rest (zero velocity and acceleration), joining the hovers "
                           "without a jump, as a quadrotor that stops must (bezier method, degree 5)")

    bench = commands.add_parser("bench", help="time every smooth-path method on the mission's flights")
    bench.add_argument("scenario", nargs="?", type=_scenario, help=_SCENARIO_HELP)
    bench.add_argument("--methods", nargs="+", default=None, metavar="METHOD", choices=_bench_methods(),
                       help=f"methods to compare (default: all of {', '.join(_bench_methods())})")
    bench.add_argument("--repeats", type=_positive_int, default=5,
                       help="runs per fast method; the median is kept (default: 5)")
    bench.add_argument("--time-limit", type=_positive_float, default=60.0, metavar="S",
                       help="time limit per mixed-integer solve, seconds (default: 60)")
    bench.add_argument("--out", type=Path,
                       help="directory for paths.md (the Markdown tables) and paths_rows.json (default: print only)")

    solve = commands.add_parser("solve-pddl", help="solve any PDDL domain and problem with the planner portfolio")
    solve.add_argument("domain", type=Path, help="PDDL domain file")
    solve.add_argument("problem", type=Path, help="PDDL problem file")
    solve.add_argument("--planner", action="append", metavar="NAME", type=_engine,
                       help="engine, repeat for a portfolio (default here: kairos, lpg, tamer); " + _engines_help())
    solve.add_argument("--time", type=_positive_float, default=None, metavar="S",
                       help=f"time budget of the portfolio, seconds (default: {_default_budget():g})")
    solve.add_argument("--out", type=Path, help="write the plan here (default: print it only)")

    batch = commands.add_parser(
        "batch", help="run many missions (files, globs, examples, random worlds) x a grid of options on Dask",
        description="Run every scenario under every combination of --grid values on Dask distributed; one JSON line "
                    "per run in OUT/runs.jsonl, OUT/summary.md and OUT/summary.png. A re-run skips recorded runs.")
    batch.add_argument("sources", nargs="+", metavar="SOURCE",
                       help="scenario YAML, glob ('maps/*.yaml'), bundled example name, random:COUNT[:FIRST_SEED] "
                            "(random worlds solvable by construction) or random-mixed:COUNT[:FIRST_SEED] (some built "
                            "unsolvable)")
    batch.add_argument("--grid", action="append", default=[], metavar="KEY=V1,V2",
                       help="option values to try, repeat for a grid (default: none, each scenario once with plan's "
                            "defaults); keys: " + _batch_keys())
    batch.add_argument("--out", type=Path, default=Path("out/batch"), help="output directory (default: out/batch)")
    batch.add_argument("--scheduler", metavar="ADDRESS", default=None,
                       help="Dask scheduler address, e.g. tcp://host:8786 (default: a LocalCluster here)")
    batch.add_argument("--workers", type=_positive_int, default=2, metavar="N",
                       help="LocalCluster workers, one process each (default: 2)")
    batch.add_argument("--timeout", type=_positive_float, default=600.0, metavar="S",
                       help="wall-clock limit of one run, seconds; a run over it is a timed_out row (default: 600)")
    batch.add_argument("--retry-failed", action="store_true",
                       help="run again the recorded runs that crashed, timed out or failed (default: skip them)")
    batch.add_argument("--no-progress", action="store_true", help="no progress bar")

    simulate = commands.add_parser("simulate", help="fly a planned mission (plan.json) in a Drake simulation")
    simulate.add_argument("plan_dir", type=Path, metavar="PLAN_DIR", help="a directory drake-mapp plan wrote")
    simulate.add_argument("--scenario", type=Path, help="the scenario (default: the one plan.json carries)")
    simulate.add_argument("--out", type=Path, help="output directory (default: PLAN_DIR)")
    simulate.add_argument("--control-rate", type=_positive_float, default=200.0, metavar="HZ",
                          help="the tracking controller's rate (default: 200 Hz)")
    simulate.add_argument("--radius", type=_nonnegative_metres, default=None, metavar="M",
                          help="a flight closer than this to an obstacle fails (default: the vehicle's radius, or 0)")
    simulate.add_argument("--animate", action="store_true", help="also write mission.html (Meshcat, in 3D)")

    check = commands.add_parser("check", help="validate a scenario file and print what it holds")
    check.add_argument("scenario", type=_scenario, help="scenario YAML, or a bundled example's name")
    return parser


def _progress(name: str, seconds: float) -> None:
    print(f"  {name:<22s} {seconds:8.3f} s", flush=True)


def _command_plan(args) -> int:
    from drake_mapp.exceptions import DrakeMappError
    from drake_mapp.mission import MissionOptions, plan_mission
    from drake_mapp.report import prepare_output, remove_mission_files, write_geometry_files, write_mission_files
    from drake_mapp.scenario import load_scenario

    scenario = load_scenario(args.scenario or default_scenario())
    if args.radius is not None:
        scenario = _with_radius(scenario, args.radius)
    out = prepare_output(args.out or Path("out") / scenario.name)
    options = MissionOptions(method=args.method, planner=_portfolio(args.planner, args.planner_time),
                             max_iterations=args.max_iterations)
    if args.rest_to_rest:
        if args.method != "bezier":
            print(f"error: --rest-to-rest needs --method bezier (the {args.method} paths have free end velocities)",
                  file=sys.stderr)
            return EXIT_BAD_INPUT
        from dataclasses import replace

        options = replace(options, bezier=replace(options.bezier, rest_at_ends=2, degree=5))
    print(f"drake-mapp plan: {scenario.name} ({scenario.source}), method {args.method}", flush=True)
    try:
        plan = plan_mission(scenario, options=options, progress=_progress)
    except (DrakeMappError, KeyboardInterrupt) as error:
        partial = getattr(error, "partial", None)
        if partial:
            remove_mission_files(out)
            written = write_geometry_files(out, partial)
            print(f"partial results written to {out}/ ({len(written)} files)", file=sys.stderr)
        raise
    started = time.perf_counter()
    from drake_mapp.flight.setpoints import SetpointOptions

    setpoints = SetpointOptions(rate_hz=args.setpoint_rate, frame=args.frame)
    written = write_mission_files(plan, out, setpoints=setpoints)
    _progress("files and figures", time.perf_counter() - started)
    _print_limits(plan)
    for iteration in plan.iterations:
        if not iteration.violations and not iteration.replanned_pairs:
            state = "holds"
        elif iteration.violations:
            state = (f"{len(iteration.violations)} violation(s) when flown ({iteration.violations[0]}); replanned "
                     f"with {len(iteration.replanned_pairs)} smooth length(s)")
        else:
            state = f"holds, but {len(iteration.replanned_pairs)} smooth length(s) differ: replanned with them"
        print(f"  round {iteration.index + 1}: planned makespan {iteration.makespan:.2f} s "
              f"({iteration.planner}), flown {iteration.flown_makespan:.2f} s: {state}")
    print(f"wrote {len(written)} files to {out}/")
    flown_ok = True
    if args.simulate or args.animate:
        from drake_mapp.flight.timeline import mission_flights

        flown_ok = _fly(scenario, mission_flights(plan), out, simulate=args.simulate, animate=args.animate)
    if not plan.ok:
        last = plan.iterations[-1]
        reason = last.violations[0] if last.violations else "smooth lengths still differ from the planned ones"
        print(f"error: the plan is not consistent after {len(plan.iterations)} rounds: {reason}", file=sys.stderr)
        return EXIT_FAILED
    print(f"consistent plan: makespan {plan.makespan:.2f} s, {len(plan.paths)} smooth paths, "
          f"lowest battery {min(e for trace in plan.replay.energy.values() for _, e in trace):.2f}")
    separation = plan.separation
    if separation is not None and separation.closest is not None:
        closest = separation.closest
        print(f"separation {closest.required:.3g}: closest approach in the air {closest.distance:.3f} "
              f"({closest.first_vehicle}, {closest.second_vehicle} at t={closest.time_s:.2f} s); "
              f"{len(separation.conflicts)} conflict(s) resolved by {len(separation.waits)} wait(s) on the "
              f"ground, makespan +{separation.makespan_cost_s:.2f} s")
    if plan.paths:
        body = plan.scenario.body_radius
        print(f"clearance of the flown paths from the obstacles: {min(p.quality.clearance for p in plan.paths):.3f} "
              f"(body radius + clearance {body:g}); geometry: {plan.geometry_note}")
    return EXIT_OK if flown_ok else EXIT_FAILED


def _fly(scenario, flights, out: Path, *, simulate: bool, animate: bool, control_rate_hz: float = 200.0,
         radius: float | None = None) -> bool:
    """Simulate and/or animate the flights, write their files, print a line per flight; False if one failed."""
    from drake_mapp.flight.animation import animate_mission
    from drake_mapp.flight.simulation import SimulationOptions, simulate_mission
    from drake_mapp.report import write_simulation_files

    tracks, ok = None, True
    if simulate:
        started = time.perf_counter()
        options = SimulationOptions(control_rate_hz=control_rate_hz, radius=radius)
        simulation = simulate_mission(scenario, flights, options=options)
        _progress("simulation (Drake)", time.perf_counter() - started)
        written = write_simulation_files(simulation, scenario, out)
        for f in simulation.flights:
            print(f"  flight {f.schedule_index:>2d} {f.vehicle} {f.origin}->{f.destination}: {f.status.value:<9s} "
                  f"tracking error max {f.max_error_m:.4f} m, RMS {f.rms_error_m:.4f} m; clearance "
                  f"{f.clearance_m:.4f} m (planned {f.planned_clearance_m:.4f}, radius {f.radius_m:g}); "
                  f"tilt <= {f.max_tilt_deg:.1f} deg")
        print(f"simulation: {simulation.status.value}; wrote {', '.join(str(p.relative_to(out)) for p in written)}")
        tracks = {name: v.track for name, v in simulation.vehicles.items()}
        if not simulation.ok:
            bad = next(f for f in simulation.flights if f.status.value != "clear")
            print(f"error: simulation: flight {bad.schedule_index} ({bad.origin}->{bad.destination}) is "
                  f"{bad.status.value}: clearance {bad.clearance_m:.4f} m against a radius of {bad.radius_m:g} m, "
                  f"tracking error up to {bad.max_error_m:.4f} m; a vehicle radius (inflated obstacles) or a "
                  "slower flight would help", file=sys.stderr)
            ok = False
    if animate:
        started = time.perf_counter()
        animation = animate_mission(scenario, flights, tracks=tracks)
        path = animation.save(out / "mission.html")
        _progress("animation (Meshcat)", time.perf_counter() - started)
        print(f"animation: {path} ({animation.frames} frames, {animation.playback_duration_s:.0f} s of playback "
              f"for {animation.mission_duration_s:.0f} s of mission)")
    return ok


def _print_limits(plan) -> None:
    """Each limited flight's slow-down and the peak of every limit against its bound (issue 11)."""
    for flown in plan.paths:
        if flown.limits is None:
            continue
        k = plan.slowdowns.get((flown.origin, flown.destination), 1.0)
        state = "held" if flown.limits.ok else "BROKEN"
        print(f"  limits {flown.vehicle} {flown.origin}->{flown.destination} ({flown.smooth.total_duration_s:.1f} s, "
              f"slowed {k:.3g} x): {state}: {flown.limits.describe()}")
    quadrotor_flights = [f for f in plan.paths if plan.scenario.vehicle(f.vehicle).model == "quadrotor"]
    end_speeds = [float((f.smooth.trajectory.EvalDerivative(t, 1) ** 2).sum() ** 0.5) for f in quadrotor_flights
                  for t in (f.smooth.trajectory.start_time(), f.smooth.trajectory.end_time())]
    if end_speeds and max(end_speeds) > 1e-6:
        print(f"  note: quadrotor flights start or end at up to {max(end_speeds):.3g} m/s, so the setpoints jump from "
              "and to the hovers; --rest-to-rest makes every flight start and stop at rest")


def _with_radius(scenario, radius: float):
    """The scenario with every vehicle's radius set to ``radius``, validated again (regions of interest too
    small for the body are a scenario error)."""
    from drake_mapp.scenario import scenario_from_dict, scenario_to_dict

    data = scenario_to_dict(scenario)
    for vehicle in data["vehicles"]:
        vehicle["radius"] = radius
    return scenario_from_dict(data, source=f"{scenario.source} with --radius {radius:g}")


def _command_bench(args) -> int:
    from drake_mapp.environment import machine_description
    from drake_mapp.trajectory.benchmark import markdown_report, print_row, run_path_benchmark, write_path_benchmark

    scenario = args.scenario or default_scenario()
    methods = args.methods or _bench_methods()
    rows = run_path_benchmark(scenario, methods=methods, repeats=args.repeats, time_limit_s=args.time_limit,
                              progress=print_row)
    report = markdown_report(rows, scenario_path=str(scenario), repeats=args.repeats, time_limit_s=args.time_limit,
                             machine=machine_description())
    print(report)
    if args.out:
        for path in write_path_benchmark(rows, report, args.out):
            print(f"wrote {path}")
    return EXIT_OK


def _command_solve_pddl(args) -> int:
    from drake_mapp.activity.engines import PDDL_ENGINES
    from drake_mapp.activity.pddl_input import PddlInputError, read_pddl
    from drake_mapp.activity.plan_checks import val_verdict
    from drake_mapp.activity.portfolio import solve_pddl
    from drake_mapp.activity.schedule import plan_text
    from drake_mapp.exceptions import DrakeMappError
    from drake_mapp.report import prepare_output

    options = _portfolio(args.planner or list(PDDL_ENGINES), args.time)
    for path in (args.domain, args.problem):
        if not path.is_file():
            print(f"error: {path}: no such file; give a PDDL domain and a PDDL problem", file=sys.stderr)
            return EXIT_BAD_INPUT
    if args.out:
        prepare_output(args.out.parent)
    try:
        pddl = read_pddl(args.domain, args.problem)
    except PddlInputError as error:
        print(f"error: {args.domain} / {args.problem}: not a PDDL pair that can be read: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    print(f"read: {pddl.route} (UP's PDDL reader{' after equivalent rewrites' if pddl.rewrites else ''})")
    for note in pddl.rewrites:
        print(f"  rewrite: {note}")
    if pddl.planning_variant is not None:
        print("  engines plan on a variant that reads ?duration at the end; a plan counts once valid on the rewrite")
    try:
        result = solve_pddl(args.domain, args.problem, options=options, pddl=pddl)
    except DrakeMappError:
        raise
    for report in result.reports:
        makespan = "-" if report.makespan is None else f"{report.makespan:.3f}"
        print(f"  {report.engine:<12s} {report.status:<12s} {report.time_s:8.2f} s  makespan {makespan}"
              + (f"  ({' '.join(report.message.split())[:160]})" if report.message else ""))
    if not result.ok:
        print(f"error: no engine found a valid plan ({result.status})", file=sys.stderr)
        return EXIT_FAILED
    text = plan_text(result.schedule)
    print(f"best: {result.engine}, makespan {result.makespan:.3f} s")
    verdict = val_verdict(args.domain, args.problem, result.schedule)
    if verdict is None:
        print("VAL: Validate is not on PATH (https://github.com/KCL-Planning/VAL); UP's validator's verdict stands")
    else:
        print(f"VAL: {'valid' if verdict[0] else 'INVALID'}: {verdict[1]}")
    print(text)
    if args.out:
        args.out.write_text(text, encoding="utf-8")
    return EXIT_OK


def _command_batch(args) -> int:
    from drake_mapp.batch import BatchOptions, run_batch

    grid: dict[str, list[str]] = {}
    for item in args.grid:
        key, sep, values = item.partition("=")
        if not sep or not values:
            print(f"error: --grid {item}: write KEY=V1,V2 (keys: {_batch_keys()})", file=sys.stderr)
            return EXIT_BAD_INPUT
        grid.setdefault(key.strip().replace("-", "_"), []).extend(v.strip() for v in values.split(","))
    options = BatchOptions(out=args.out, scheduler=args.scheduler, workers=args.workers, timeout_s=args.timeout,
                           retry_failed=args.retry_failed, progress=not args.no_progress)
    try:
        result = run_batch(args.sources, grid, options=options)
    except (ValueError, ImportError) as error:
        print(f"error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    counts: dict[str, int] = {}
    for row in result.rows:
        counts[row["status"]] = counts.get(row["status"], 0) + 1
    print(f"{len(result.rows)} runs ({result.ran} now, {result.skipped} already recorded) in {result.wall_s:.1f} s: "
          + ", ".join(f"{n} {status}" for status, n in sorted(counts.items())))
    print("wrote " + ", ".join(str(path) for path in result.files))
    if not result.ok:
        print("interrupted: the finished runs are written; run the same command again to do the rest",
              file=sys.stderr)
        return 130
    return EXIT_OK


def _command_check(args) -> int:
    from drake_mapp.scenario import load_scenario

    scenario = load_scenario(args.scenario)
    print(f"{scenario.source}: valid scenario {scenario.name!r}: {scenario.dimension}D, "
          f"{len(scenario.obstacles)} obstacles, {len(scenario.regions_of_interest)} regions of interest, "
          f"{len(scenario.vehicles)} vehicle(s), {len(scenario.packages)} package(s)")
    for vehicle in scenario.vehicles:
        if vehicle.model != "point" or vehicle.limits.given():
            limits = ", ".join(f"{k} {v:g}" for k, v in vehicle.limits.given().items()) or "no limits"
            print(f"  {vehicle.name}: {vehicle.model}, cruise {vehicle.speed:g} m/s; {limits}")
    return EXIT_OK


def _command_simulate(args) -> int:
    from drake_mapp.report import prepare_output, read_plan_file
    from drake_mapp.scenario import load_scenario

    scenario, flights = read_plan_file(args.plan_dir, load_scenario(args.scenario) if args.scenario else None)
    out = prepare_output(args.out or (args.plan_dir if args.plan_dir.is_dir() else args.plan_dir.parent))
    print(f"drake-mapp simulate: {scenario.name}, {len(flights)} flight(s), controller at {args.control_rate:g} Hz",
          flush=True)
    ok = _fly(scenario, flights, out, simulate=True, animate=args.animate, control_rate_hz=args.control_rate,
              radius=args.radius)
    return EXIT_OK if ok else EXIT_FAILED


COMMANDS = {"plan": _command_plan, "bench": _command_bench, "solve-pddl": _command_solve_pddl,
            "check": _command_check, "batch": _command_batch, "simulate": _command_simulate}


def main(argv: list[str] | None = None) -> int:
    """Run the CLI; returns the exit code (0 on success)."""
    args = _parser().parse_args(argv)
    from drake_mapp.exceptions import DrakeMappError, ScenarioError

    try:
        return COMMANDS[args.command](args)
    except ScenarioError as error:
        print(f"error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except DrakeMappError as error:
        print(f"error: {error}", file=sys.stderr)
        return EXIT_FAILED
    except OSError as error:  # an output directory that cannot be written
        print(f"error: {error.filename or ''}: {error.strerror or error}; give a writable directory with --out",
              file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
