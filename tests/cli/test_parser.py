"""The command line's arguments: every default the help states is the value the parser uses, each one agrees
with the options dataclass the command builds, and bad values are refused naming what would be valid."""

from __future__ import annotations

import argparse
from dataclasses import fields

import pytest

from drake_mapp.batch import BatchOptions
from drake_mapp.cli.parser import build_parser
from drake_mapp.flight import SetpointOptions, SimulationOptions
from drake_mapp.mission import MissionOptions
from drake_mapp.report.georef import MapExportOptions


def _commands() -> dict[str, argparse.ArgumentParser]:
    (commands,) = [a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction)]
    return dict(commands.choices)


def _said(default) -> set[str]:
    """How a help text may write a default: 50.0 as '50' or '50.0', a path as its text."""
    text = str(default)
    return {text, text.removesuffix(".0"), f"{default:g}"} if isinstance(default, float) else {text}


def test_every_stated_default_is_the_parsers_own():
    checked = 0
    for name, command in _commands().items():
        for action in command._actions:
            if not action.option_strings or action.default in (None, False, [], argparse.SUPPRESS):
                continue
            assert "default" in action.help and any(text in action.help for text in _said(action.default)), \
                (name, action.option_strings, action.default, action.help)
            checked += 1
    assert checked >= 10


def _default(command: str, option: str):
    (action,) = [a for a in _commands()[command]._actions if option in a.option_strings]
    return action.default


def test_the_defaults_agree_with_the_options_the_commands_build():
    mission, setpoints, batch = MissionOptions(), SetpointOptions(), BatchOptions()
    assert _default("plan", "--max-iterations") == mission.max_iterations
    assert _default("plan", "--method") == mission.method
    assert _default("plan", "--setpoint-rate") == setpoints.rate_hz and _default("plan", "--frame") == setpoints.frame
    assert _default("plan", "--chord-tolerance") == MapExportOptions().chord_tolerance
    assert _default("simulate", "--control-rate") is None  # the simulator's own, read when simulating
    assert f"(default: {SimulationOptions().control_rate_hz:g} Hz)" in _commands()["simulate"].format_help()
    assert {f.name: f.default for f in fields(BatchOptions)}["out"] == _default("batch", "--out")
    assert (_default("batch", "--workers"), _default("batch", "--timeout")) == (batch.workers, batch.timeout_s)


@pytest.mark.parametrize(("argv", "message"), [
    (["plan", "--max-iterations", "0"], "max-iterations"),
    (["plan", "--setpoint-rate", "-5"], "setpoint-rate"),
    (["plan", "--frame", "xyz"], "invalid choice: 'xyz'"),
    (["plan", "--radius", "-1"], "radius"),
    (["batch"], "SOURCE"),
    (["bench", "--methods", "bezier_paper", "nope"], "unknown method 'nope'; known: bezier_paper"),
])
def test_bad_values_are_refused_naming_the_argument(argv, message, capsys):
    with pytest.raises(SystemExit) as stop:
        build_parser().parse_args(argv)
    assert stop.value.code == 2 and message in capsys.readouterr().err


def test_parsing_a_plan_imports_no_planner_solver_or_plotting_library():
    """The help's facts (the engines, the benchmark's methods) are read only when a help text is shown: parsing
    ``plan`` must not import unified-planning (its engine registry pulls ConfigSpace and scipy.stats), matplotlib,
    the benchmark harness or the solvers of the other smooth-path methods."""
    import subprocess
    import sys

    heavy = ("unified_planning", "ConfigSpace", "scipy.stats", "scipy.optimize", "matplotlib", "networkx",
             "pydrake.planning", "drake_mapp.bench.paths", "drake_mapp.mission.plan")
    code = ("import sys; from drake_mapp.cli.parser import build_parser; "
            "build_parser().parse_args(['plan', 'paper_delivery', '--planner', 'reference']); "
            f"print(sorted(m for m in {heavy!r} if m in sys.modules))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert result.stdout.strip() == "[]"
