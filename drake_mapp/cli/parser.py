"""The ``drake-mapp`` command line: its argument parser, argument types and help texts.

Takes nothing; gives :func:`build_parser`, the ``argparse`` parser of every sub-command (``plan``, ``bench``,
``solve-pddl``, ``batch``, ``simulate``, ``check``) whose help names the engines, the methods, the bundled
examples and every default, the exit codes, and the argument types that turn a bad value into a usage error (exit 2).
What a help text names is read when it is shown (:data:`_HELP_FACTS`): parsing imports no planner nor the benchmark.
The commands themselves are :mod:`drake_mapp.cli.commands`; :mod:`drake_mapp.cli` runs them.
"""

from __future__ import annotations

import argparse
from pathlib import Path

__all__ = [
    "EXIT_OK",
    "EXIT_FAILED",
    "EXIT_BAD_INPUT",
    "EXIT_INTERRUPTED",
    "build_parser",
    "bench_methods",
    "batch_keys",
]

EXIT_OK = 0
EXIT_FAILED = 1
"""The mission is infeasible, a solver failed, or the plan is not consistent."""
EXIT_BAD_INPUT = 2
"""The scenario or the command line is wrong."""
EXIT_INTERRUPTED = 130
"""Stopped by Ctrl-C (128 + SIGINT, as a shell reports it); what was finished is written."""


def _scenario(text: str) -> Path:
    """A scenario argument: a YAML file, or the name of a bundled example (``drake-mapp plan two_rooms``)."""
    path = Path(text)
    if path.suffix.lower() in (".yaml", ".yml", ".json") or path.exists():
        return path
    from drake_mapp.scenario.examples import EXAMPLES, example_path

    if text in EXAMPLES:
        return example_path(text)
    return path  # load_scenario names the missing file


def _positive_int(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be a whole number of at least 1, not {text}")
    return value


def _nonnegative_int(text: str) -> int:
    value = int(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be a whole number of at least 0, not {text}")
    return value


def _positive(unit: str):
    """An argument type for a positive finite number of ``unit`` (the error names the unit the flag takes)."""

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            value = float("nan")
        if not value > 0 or value == float("inf"):
            raise argparse.ArgumentTypeError(f"must be a positive number of {unit}, not {text}")
        return value

    return parse


_positive_seconds = _positive("seconds")
_positive_hertz = _positive("samples per second")
_positive_metres = _positive("metres")


def _nonnegative_metres(text: str) -> float:
    value = float(text)
    if not 0 <= value < float("inf"):
        raise argparse.ArgumentTypeError(f"must be a distance of 0 metres or more, not {text}")
    return value


def _engine(text: str) -> str:
    from drake_mapp.activity.engines.catalogue import ENGINES, engine_spec
    from drake_mapp.exceptions import DrakeMappError

    try:
        return engine_spec(text).name
    except DrakeMappError:
        raise argparse.ArgumentTypeError(f"unknown planner {text!r}; known: {', '.join(ENGINES)}") from None


def _mission_methods() -> tuple[str, ...]:
    from drake_mapp.mission.options import METHODS

    return METHODS


def bench_methods() -> tuple[str, ...]:
    from drake_mapp.bench.paths import METHODS

    return tuple(METHODS)


def _example_names() -> str:
    from drake_mapp.scenario.examples import EXAMPLES

    return ", ".join(EXAMPLES)


_SCENARIO_HELP = "scenario YAML, or a bundled example's name (default: paper_delivery)"
_ENGINES_HELP = ("engines: %(engines)s (default portfolio: %(default_portfolio)s, %(planner_budget)s s a round; "
                 "'reference' is the exact search)")


def batch_keys() -> str:
    from drake_mapp.batch import OPTION_KEYS

    return "; ".join(f"{key} ({meaning})" for key, meaning in OPTION_KEYS.items())


def _engine_catalogue():
    from drake_mapp.activity.engines import catalogue

    return catalogue


def _default_budget() -> float:
    from drake_mapp.activity.portfolio.options import PortfolioOptions

    return PortfolioOptions().time_budget_s


def _default_control_rate() -> float:
    from drake_mapp.flight.simulation import SimulationOptions

    return SimulationOptions().control_rate_hz


def _bench_method(text: str) -> str:
    if text not in bench_methods():
        raise argparse.ArgumentTypeError(f"unknown method {text!r}; known: {', '.join(bench_methods())}")
    return text


_OVERVIEW = "\n".join([
    "smooth-path methods (plan --method): bezier (default; the paper's QP, time-scaled), misocp (Deits-Tedrake "
    "mixed-integer, SCIP), gcs (Drake GCS on the region path)",
    "benchmark methods (bench --methods): %(bench_methods)s",
    "planner " + _ENGINES_HELP,
    "bundled examples (give a name where a scenario is asked for): %(examples)s",
    f"exit codes: {EXIT_OK} plan consistent / done, {EXIT_FAILED} infeasible, solver failure or inconsistent "
    f"plan, {EXIT_BAD_INPUT} bad input, {EXIT_INTERRUPTED} interrupted (partial results written)",
    "each command has its own --help",
])

_HELP_FACTS = {
    "engines": lambda: ", ".join(_engine_catalogue().ENGINES),
    "default_portfolio": lambda: " + ".join(_engine_catalogue().DEFAULT_ENGINES),
    "pddl_portfolio": lambda: ", ".join(_engine_catalogue().PDDL_ENGINES),
    "bench_methods": lambda: ", ".join(bench_methods()),
    "examples": _example_names,
    "planner_budget": lambda: f"{_default_budget():g}",
    "control_rate": lambda: f"{_default_control_rate():g}",
    "batch_keys": batch_keys,
}
"""What a help text names by ``%(key)s``, and the function that reads it. They are read only when a help text
is shown, not each time a command is parsed: the benchmark's methods import every smooth-path solver and the
batch's keys import Dask, about a second each; the simulator's default rate imports Drake's simulator (so
``simulate --control-rate`` defaults to None: the simulator's own default)."""


class _HelpFormatter(argparse.RawDescriptionHelpFormatter):
    """argparse's formatter (the overview's lines kept as written) that fills in :data:`_HELP_FACTS`."""

    @staticmethod
    def _facts(text: str) -> str:
        for key, fact in _HELP_FACTS.items():
            token = f"%({key})s"
            if token in text:
                text = text.replace(token, fact())
        return text

    def _get_help_string(self, action: argparse.Action) -> str:
        return self._facts(super()._get_help_string(action))

    def _format_text(self, text: str) -> str:
        return super()._format_text(self._facts(text))


_Commands = argparse._SubParsersAction  # what add_subparsers gives: each command's parser is added to it


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="drake-mapp", description="Plan missions that mix activities with smooth, obstacle-free motion.",
        epilog=_OVERVIEW, formatter_class=_HelpFormatter)
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for add_arguments in (_plan_command, _bench_command, _solve_pddl_command, _batch_command, _simulate_command,
                          _check_command):
        add_arguments(commands)
    return parser


def _command(commands: _Commands, name: str, **options) -> argparse.ArgumentParser:
    return commands.add_parser(name, formatter_class=_HelpFormatter, **options)

def _plan_command(commands: _Commands) -> None:
    plan = _command(commands, "plan", help="plan a mission end to end and write its files")
    plan.add_argument("scenario", nargs="?", type=_scenario, help=_SCENARIO_HELP)
    plan.add_argument("--out", type=Path, help="output directory (default: out/<scenario name>/)")
    plan.add_argument("--method", choices=_mission_methods(), default="bezier",
                      help="smooth-path method for every navigate action: bezier (the paper's QP, time-scaled), "
                           "misocp (mixed-integer, SCIP, a line per path), gcs (default: bezier)")
    plan.add_argument("--planner", action="append", metavar="NAME", type=_engine,
                      help="activity planner engine, repeat for a portfolio; " + _ENGINES_HELP)
    plan.add_argument("--planner-time", type=_positive_seconds, default=None, metavar="S",
                      help="time budget of the planner portfolio per round, seconds (default: %(planner_budget)s)")
    plan.add_argument("--radius", type=_nonnegative_metres, default=None, metavar="R",
                      help="every vehicle's body radius (overrides the scenario's; 0: a point); every flown path "
                           "keeps at least R plus the scenario's clearance from the obstacles "
                           "(default: each vehicle's own)")
    plan.add_argument("--max-iterations", type=_positive_int, default=6, metavar="N",
                      help="plan-fly-replay rounds before giving up on consistency (default: 6)")
    plan.add_argument("--separation-rounds", type=_nonnegative_int, default=None, metavar="N",
                      help="where the waits that keep flying vehicles apart cost makespan, plan again up to N times "
                           "with the conflicting flights as exclusions and keep the lower makespan "
                           "(0: waits after the fact only; default: 2)")
    plan.add_argument("--simulate", action="store_true",
                      help="fly the mission in a Drake simulation: simulation.json and figures/simulation_*.png")
    plan.add_argument("--animate", action="store_true",
                      help="write mission.html: the mission in 3D (Meshcat), opens in a browser with no server")
    plan.add_argument("--setpoint-rate", type=_positive_hertz, default=50.0, metavar="HZ",
                      help="samples per second of the setpoints_<vehicle>.csv files (default: 50)")
    plan.add_argument("--frame", choices=("enu", "ned"), default="enu",
                      help="frame of the setpoints: enu (the map's, default) or ned (PX4's)")
    plan.add_argument("--chord-tolerance", type=_positive_metres, default=0.5, metavar="M",
                      help="the flights of plan.geojson and mission_<vehicle>.plan (written for a scenario with a "
                           "map) stay within M metres of the flown curves (default: 0.5)")
    plan.add_argument("--rest-to-rest", action="store_true",
                      help="every flight starts and ends at rest (zero velocity and acceleration), joining the hovers "
                           "without a jump, as a quadrotor that stops must (bezier method, degree 5)")


def _bench_command(commands: _Commands) -> None:
    bench = _command(commands, "bench", help="time every smooth-path method on the mission's flights")
    bench.add_argument("scenario", nargs="?", type=_scenario, help=_SCENARIO_HELP)
    bench.add_argument("--methods", nargs="+", default=None, metavar="METHOD", type=_bench_method,
                       help="methods to compare (default: all of %(bench_methods)s)")
    bench.add_argument("--repeats", type=_positive_int, default=5,
                       help="runs per fast method; the median is kept (default: 5)")
    bench.add_argument("--time-limit", type=_positive_seconds, default=60.0, metavar="S",
                       help="time limit per mixed-integer solve, seconds (default: 60)")
    bench.add_argument("--out", type=Path,
                       help="directory for paths.md (the Markdown tables) and paths_rows.json (default: print only)")


def _solve_pddl_command(commands: _Commands) -> None:
    solve = _command(commands, "solve-pddl", help="solve any PDDL domain and problem with the planner portfolio")
    solve.add_argument("domain", type=Path, help="PDDL domain file")
    solve.add_argument("problem", type=Path, help="PDDL problem file")
    solve.add_argument("--planner", action="append", metavar="NAME", type=_engine,
                       help="engine, repeat for a portfolio (default here: %(pddl_portfolio)s); " + _ENGINES_HELP)
    solve.add_argument("--time", type=_positive_seconds, default=None, metavar="S",
                       help="time budget of the portfolio, seconds (default: %(planner_budget)s)")
    solve.add_argument("--out", type=Path, help="write the plan here (default: print it only)")


def _batch_command(commands: _Commands) -> None:
    batch = _command(
        commands, "batch", help="run many missions (files, globs, examples, random worlds) x a grid of options on Dask",
        description="Run every scenario under every combination of --grid values on Dask distributed; one JSON line "
                    "per run in OUT/runs.jsonl, OUT/summary.md and OUT/summary.png. A re-run skips recorded runs.")
    batch.add_argument("sources", nargs="+", metavar="SOURCE",
                       help="scenario YAML, glob ('maps/*.yaml'), bundled example name, random:COUNT[:FIRST_SEED] "
                            "(random worlds solvable by construction) or random-mixed:COUNT[:FIRST_SEED] (some built "
                            "unsolvable)")
    batch.add_argument("--grid", action="append", default=[], metavar="KEY=V1,V2",
                       help="option values to try, repeat for a grid (default: none, each scenario once with plan's "
                            "defaults); keys: %(batch_keys)s")
    batch.add_argument("--out", type=Path, default=Path("out/batch"), help="output directory (default: out/batch)")
    batch.add_argument("--scheduler", metavar="ADDRESS", default=None,
                       help="Dask scheduler address, e.g. tcp://host:8786 (default: a LocalCluster here)")
    batch.add_argument("--workers", type=_positive_int, default=2, metavar="N",
                       help="LocalCluster workers, one process each (default: 2)")
    batch.add_argument("--timeout", type=_positive_seconds, default=600.0, metavar="S",
                       help="wall-clock limit of one run, seconds; a run over it is a timed_out row (default: 600)")
    batch.add_argument("--retry-failed", action="store_true",
                       help="run again the recorded runs that crashed, timed out or failed (default: skip them)")
    batch.add_argument("--no-progress", action="store_true", help="no progress bar")


def _simulate_command(commands: _Commands) -> None:
    simulate = _command(commands, "simulate", help="fly a planned mission (plan.json) in a Drake simulation")
    simulate.add_argument("plan_dir", type=Path, metavar="PLAN_DIR", help="a directory drake-mapp plan wrote")
    simulate.add_argument("--scenario", type=Path, help="the scenario (default: the one plan.json carries)")
    simulate.add_argument("--out", type=Path, help="output directory (default: PLAN_DIR)")
    simulate.add_argument("--control-rate", type=_positive_hertz, default=None, metavar="HZ",
                          help="the tracking controller's rate (default: %(control_rate)s Hz)")
    simulate.add_argument("--radius", type=_nonnegative_metres, default=None, metavar="M",
                          help="a flight closer than this to an obstacle fails (default: the vehicle's radius, or 0)")
    simulate.add_argument("--animate", action="store_true", help="also write mission.html (Meshcat, in 3D)")


def _check_command(commands: _Commands) -> None:
    check = _command(commands, "check", help="validate a scenario file and print what it holds")
    check.add_argument("scenario", type=_scenario, help="scenario YAML, or a bundled example's name")
