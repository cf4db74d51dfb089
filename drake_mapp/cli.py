"""The ``drake-mapp`` command: ``plan``, ``bench``, ``solve-pddl``, ``check``.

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


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="drake-mapp", description="Plan missions that mix activities with smooth, obstacle-free motion.")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    plan = commands.add_parser("plan", help="plan a mission end to end and write its files")
    plan.add_argument("scenario", nargs="?", type=Path, help="scenario YAML (default: the paper's)")
    plan.add_argument("--out", type=Path, help="output directory (default: out/<scenario name>/)")
    plan.add_argument("--method", choices=_mission_methods(), default="bezier",
                      help="smooth-path method for every navigate action (default: bezier)")
    plan.add_argument("--planner", action="append", metavar="NAME", type=_engine,
                      help="activity planner engine (repeat for a portfolio; default: the built-in portfolio)")
    plan.add_argument("--planner-time", type=_positive_float, default=None, metavar="S",
                      help="time budget of the planner portfolio per round, seconds")
    plan.add_argument("--max-iterations", type=_positive_int, default=6, metavar="N",
                      help="plan-fly-replay rounds before giving up on consistency (default: 6)")

    bench = commands.add_parser("bench", help="time every smooth-path method on the mission's flights")
    bench.add_argument("scenario", nargs="?", type=Path, help="scenario YAML (default: the paper's)")
    bench.add_argument("--methods", nargs="+", default=None, metavar="METHOD", choices=_bench_methods(),
                       help=f"methods to compare (default: all of {', '.join(_bench_methods())})")
    bench.add_argument("--repeats", type=_positive_int, default=5, help="runs per fast method; the median is kept")
    bench.add_argument("--time-limit", type=_positive_float, default=60.0, metavar="S",
                       help="time limit per mixed-integer solve, seconds")
    bench.add_argument("--out", type=Path, help="directory for the Markdown table and JSON rows")

    solve = commands.add_parser("solve-pddl", help="solve any PDDL domain and problem with the planner portfolio")
    solve.add_argument("domain", type=Path)
    solve.add_argument("problem", type=Path)
    solve.add_argument("--planner", action="append", metavar="NAME", type=_engine,
                       help="engine (repeat for a portfolio; default: kairos, lpg, tamer)")
    solve.add_argument("--time", type=_positive_float, default=None, metavar="S", help="time budget, seconds")
    solve.add_argument("--out", type=Path, help="write the plan here")

    check = commands.add_parser("check", help="validate a scenario file and print what it holds")
    check.add_argument("scenario", type=Path)
    return parser


def _progress(name: str, seconds: float) -> None:
    print(f"  {name:<22s} {seconds:8.3f} s", flush=True)


def _command_plan(args) -> int:
    from drake_mapp.exceptions import DrakeMappError
    from drake_mapp.mission import MissionOptions, plan_mission
    from drake_mapp.report import prepare_output, remove_mission_files, write_geometry_files, write_mission_files
    from drake_mapp.scenario import load_scenario

    scenario = load_scenario(args.scenario or default_scenario())
    out = prepare_output(args.out or Path("out") / scenario.name)
    options = MissionOptions(method=args.method, planner=_portfolio(args.planner, args.planner_time),
                             max_iterations=args.max_iterations)
    print(f"drake-mapp plan: {scenario.name} ({scenario.source}), method {args.method}", flush=True)
    try:
        plan = plan_mission(scenario, options=options, progress=_progress)
    except DrakeMappError as error:
        partial = getattr(error, "partial", None)
        if partial:
            remove_mission_files(out)
            written = write_geometry_files(out, partial)
            print(f"partial results written to {out}/ ({len(written)} files)", file=sys.stderr)
        raise
    started = time.perf_counter()
    written = write_mission_files(plan, out)
    _progress("files and figures", time.perf_counter() - started)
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
    if not plan.ok:
        last = plan.iterations[-1]
        reason = last.violations[0] if last.violations else "smooth lengths still differ from the planned ones"
        print(f"error: the plan is not consistent after {len(plan.iterations)} rounds: {reason}", file=sys.stderr)
        return EXIT_FAILED
    print(f"consistent plan: makespan {plan.makespan:.2f} s, {len(plan.paths)} smooth paths, "
          f"lowest battery {min(e for trace in plan.replay.energy.values() for _, e in trace):.2f}")
    return EXIT_OK


def _command_bench(args) -> int:
    from drake_mapp.trajectory.benchmark import main as bench_main

    argv = [str(args.scenario or default_scenario()), "--repeats", str(args.repeats),
            "--time-limit", str(args.time_limit)]
    if args.methods:
        argv += ["--methods", *args.methods]
    if args.out:
        argv += ["--out", str(args.out)]
    return bench_main(argv)


def _command_solve_pddl(args) -> int:
    from drake_mapp.activity.engines import PDDL_ENGINES, solve_pddl
    from drake_mapp.activity.pddl_input import PddlInputError, read_pddl
    from drake_mapp.activity.plan_checks import val_verdict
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


def _command_check(args) -> int:
    from drake_mapp.scenario import load_scenario

    scenario = load_scenario(args.scenario)
    print(f"{scenario.source}: valid scenario {scenario.name!r}: {scenario.dimension}D, "
          f"{len(scenario.obstacles)} obstacles, {len(scenario.regions_of_interest)} regions of interest, "
          f"{len(scenario.vehicles)} vehicle(s), {len(scenario.packages)} package(s)")
    return EXIT_OK


COMMANDS = {"plan": _command_plan, "bench": _command_bench, "solve-pddl": _command_solve_pddl,
            "check": _command_check}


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
