"""The drake-mapp command: the paper mission's files, and bad input answered in one line, no traceback.

Each mission is planned once for the module (the paper mission; two quadcopters twice, with and without the figure
helper; a mission refused after its geometry, over a directory holding a plan; one refused by a geometric stage) and
the tests read what those runs wrote, printed and drew: a ``drake-mapp plan`` costs seconds, most of it in the
figures."""

from __future__ import annotations

import io
import json
import os
import shutil
import subprocess
import sys
from contextlib import redirect_stderr, redirect_stdout
from dataclasses import dataclass
from math import comb
from pathlib import Path

import numpy as np
import pytest
from unified_planning.io import PDDLReader

from drake_mapp.activity.engines.registry import validate_plan
from drake_mapp.cli import main
from drake_mapp.scenario.examples import example_path

REPO = Path(__file__).resolve().parents[2]


def run_cli(*args: str, cwd: Path = REPO) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "drake_mapp.cli", *args], cwd=cwd, capture_output=True,
                          text=True, timeout=300)


def bezier_points(control_points: np.ndarray, samples: int) -> np.ndarray:
    """Evaluate a Bezier curve from its control points alone (what a reader without this package does)."""
    degree = len(control_points) - 1
    s = np.linspace(0.0, 1.0, samples)[:, None]
    basis = np.hstack([comb(degree, k) * s**k * (1 - s) ** (degree - k) for k in range(degree + 1)])
    return basis @ control_points


@pytest.fixture(scope="module")
def paper_out(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    code = main(["plan", "--out", str(out)])
    assert code == 0
    return out


def test_plan_writes_every_file_the_users_expect(paper_out):
    for name in ("plan.json", "domain.pddl", "problem.pddl", "plan.txt", "schedule.md", "regions.npz",
                 "figures/mission.png", "figures/schedule.png", "figures/scenario.png", "figures/regions.png",
                 "figures/region_graph.png", "figures/linear_paths.png"):
        assert (paper_out / name).is_file() and (paper_out / name).stat().st_size > 0, name


def test_plan_json_paths_are_self_contained_and_obstacle_free(paper_out):
    from matplotlib.path import Path as PolygonPath

    from drake_mapp.scenario import load_scenario

    document = json.loads((paper_out / "plan.json").read_text())
    assert document["scenario"] == "paper_delivery" and document["status"] == "consistent"
    schedule = document["schedule"]
    assert document["makespan_s"] == pytest.approx(max(a["start_s"] + a["duration_s"] for a in schedule))
    obstacles = [PolygonPath(o.vertices) for o in load_scenario(example_path("paper_delivery")).obstacles]
    for path in document["paths"]:
        action = schedule[path["schedule_index"]]
        assert action["action"] == "navigate" and action["parameters"] == [path["vehicle"], path["from"], path["to"]]
        assert sum(s["duration_s"] for s in path["segments"]) == pytest.approx(action["duration_s"], rel=1e-9)
        points = np.vstack([bezier_points(np.array(s["control_points"]), 400) for s in path["segments"]])
        assert not any(o.contains_points(points).any() for o in obstacles), path["from"] + "->" + path["to"]
        length = float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum())
        assert length == pytest.approx(path["length"], rel=1e-3)
    assert min(e["energy"] for e in document["energy"]) >= 0.0
    # the planner's proven bound (one vehicle: the exact optimum, without the 0.001 s separations) and gap
    planned = document["iterations"][-1]["planned_makespan_s"]
    assert 0 < document["planner_lower_bound_s"] <= planned + 1e-9
    assert 0 <= document["planner_gap"] < 0.01


def test_written_pddl_and_plan_validate_together(paper_out):
    problem = PDDLReader().parse_problem(str(paper_out / "domain.pddl"), str(paper_out / "problem.pddl"))
    plan = PDDLReader().parse_plan_string(problem, (paper_out / "plan.txt").read_text())
    ok, why = validate_plan(problem, plan)
    assert ok, why


@pytest.mark.parametrize(("text", "expected"), [
    (None, "no such file"),
    ("bounds: [unclosed\n", "valid YAML"),
    ("bounds: {min: [0, 0], max: [10, 10]}\nregions_of_interest: {}\nvehicles: []\n", "at least one"),
])
def test_bad_scenarios_exit_non_zero_with_one_readable_message(tmp_path, capsys, text, expected):
    path = tmp_path / "bad.yaml"
    if text is not None:
        path.write_text(text)
    assert main(["plan", str(path), "--out", str(tmp_path / "out")]) == 2
    captured = capsys.readouterr()
    assert expected in captured.err and str(path) in captured.err
    assert "Traceback" not in captured.err + captured.out


def test_the_installed_command_exits_non_zero_without_a_traceback(tmp_path):
    """Once through a real process (``python -m drake_mapp.cli``): the exit code and stderr a shell sees."""
    path = tmp_path / "bad.yaml"
    path.write_text("bounds: [unclosed\n")
    result = run_cli("plan", str(path), "--out", str(tmp_path / "out"))
    assert result.returncode == 2 and "valid YAML" in result.stderr and str(path) in result.stderr
    assert "Traceback" not in result.stderr + result.stdout


def test_check_describes_a_valid_scenario(capsys):
    assert main(["check", str(example_path("paper_delivery"))]) == 0
    out = capsys.readouterr().out
    assert "24 obstacles" in out and "8 regions of interest" in out


@pytest.mark.parametrize("args", [["plan", "--planner", "nosuch"], ["plan", "--planner", ""],
                                  ["solve-pddl", "d.pddl", "p.pddl", "--planner", ""],
                                  ["plan", "--max-iterations", "0"],
                                  ["plan", "--planner-time", "-1"], ["plan", "--chord-tolerance", "0"],
                                  ["bench", "--methods", "nosuch"],
                                  ["bench", "--repeats", "0"]])
def test_bad_options_are_refused_before_any_work(args, capsys):
    with pytest.raises(SystemExit) as stop:
        main(args)
    assert stop.value.code == 2 and "error: argument" in capsys.readouterr().err


def test_an_output_path_that_is_a_file_is_refused_before_planning(tmp_path, capsys):
    blocker = tmp_path / "taken"
    blocker.write_text("")
    assert main(["plan", str(example_path("two_rooms")), "--out", str(blocker)]) == 2
    assert "not a directory" in capsys.readouterr().err


def test_help_names_the_engines_methods_examples_and_every_default():
    import argparse

    from drake_mapp.activity.engines.registry import DEFAULT_ENGINES, ENGINES
    from drake_mapp.bench.paths import METHODS as BENCH_METHODS
    from drake_mapp.cli import _parser
    from drake_mapp.mission import METHODS
    from drake_mapp.scenario.examples import EXAMPLES

    parser = _parser()
    text = parser.format_help()
    for word in [*ENGINES, *METHODS, *BENCH_METHODS, *EXAMPLES, " + ".join(DEFAULT_ENGINES)]:
        assert word in text, word
    (commands,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    assert set(commands.choices) >= {"plan", "bench", "solve-pddl", "check", "batch"}
    for name, command in commands.choices.items():
        for action in command._actions:
            if isinstance(action, (argparse._HelpAction, argparse._StoreTrueAction)):
                continue
            assert action.help, f"{name} {action.dest} has no help"
            if action.option_strings or action.nargs == "?":  # optional: its default must be said
                assert "default" in action.help, f"drake-mapp {name} {action.option_strings or action.dest}"


def test_bench_writes_the_files_under_the_names_they_have_in_docs(tmp_path):
    from drake_mapp.bench.paths import load_rows

    arguments = ["bench", "two_rooms", "--methods", "bezier_time_scaled", "--repeats", "1", "--out", str(tmp_path)]
    assert main(arguments) == 0
    committed = {p.name for p in (REPO / "docs" / "benchmarks").iterdir()}
    written = {p.name for p in tmp_path.iterdir()}
    assert written == {"paths.md", "paths_rows.json"} and written <= committed
    rows = load_rows(tmp_path / "paths_rows.json")
    assert len(rows) == 3 and all(r.method == "bezier_time_scaled" and r.obstacle_free for r in rows)  # 3 roi pairs
    assert "bezier_time_scaled" in (tmp_path / "paths.md").read_text()


@dataclass(frozen=True)
class Run:
    """One ``drake-mapp plan`` in this process: its exit code, what it printed, and each figure it drew with the
    id of the process that drew it."""

    out: Path
    code: int
    stdout: str
    stderr: str
    drawn: tuple[tuple[int, str], ...]


def _plan(scenario: Path, out: Path, *, helper: bool) -> Run:
    """``drake-mapp plan SCENARIO --out OUT``, the figure helper wanted (as on an idle machine with two cores) or
    not, every figure drawn (in whichever process) leaving that process's id and the file's name."""
    import drake_mapp.report.drawing as drawing
    import drake_mapp.report.figures as figures
    import drake_mapp.report.files as files
    from drake_mapp.report.png import PngWriter

    marker, write = out.with_name(f"{out.name}.drawn_by"), PngWriter.write

    def recorded(self, path, make):
        with open(marker, "a", encoding="utf-8") as handle:
            handle.write(f"{os.getpid()} {Path(path).name}\n")
        return write(self, path, make)

    stdout, stderr = io.StringIO(), io.StringIO()
    with pytest.MonkeyPatch.context() as patch, redirect_stdout(stdout), redirect_stderr(stderr):
        for module in (drawing, figures, files):
            patch.setattr(module, "helper_wanted", lambda: helper)
        patch.setattr(PngWriter, "write", recorded)
        code = main(["plan", str(scenario), "--out", str(out)])
    lines = marker.read_text(encoding="utf-8").splitlines() if marker.exists() else []
    drawn = tuple((int(pid), name) for pid, name in (line.split() for line in lines))
    return Run(out, code, stdout.getvalue(), stderr.getvalue(), drawn)


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> dict[str, Run]:
    """Four runs: two quadcopters planned with the figure helper and again without it; the two-room mission with
    no energy to reach anything (refused by the activity stage, after the geometry) written over a copy of the
    second run's directory; and a customer walled in (refused by a geometric stage)."""
    folder = tmp_path_factory.mktemp("runs")
    weak = folder / "weak.yaml"
    weak.write_text(example_path("two_rooms").read_text().replace("initial_energy: 50", "initial_energy: 0.5"))
    found = {"fleet": _plan(example_path("two_quadcopters"), folder / "fleet", helper=True),
             "fleet again": _plan(example_path("two_quadcopters"), folder / "fleet_again", helper=False)}
    shutil.copytree(folder / "fleet_again", folder / "weak")
    found["weak"] = _plan(weak, folder / "weak", helper=True)
    found["walled in"] = _plan(example_path("unreachable_customer"), folder / "walled_in", helper=True)
    return found


def test_the_same_scenario_gives_the_same_plan_json_apart_from_timings(runs):
    first, second = runs["fleet"], runs["fleet again"]
    assert first.code == second.code == 0, first.stderr + second.stderr
    documents = []
    for run in (first, second):
        document = json.loads((run.out / "plan.json").read_text())
        document.pop("stage_times_s")
        documents.append(document)
    assert documents[0] == documents[1]
    assert (first.out / "plan.txt").read_bytes() == (second.out / "plan.txt").read_bytes()


def test_an_infeasible_mission_exits_non_zero_and_keeps_the_geometry(runs):
    run = runs["weak"]
    assert run.code == 1, run.stdout + run.stderr
    assert "recharge station" in run.stderr and "Traceback" not in run.stderr + run.stdout
    assert (run.out / "regions.npz").is_file() and (run.out / "linear_paths.json").is_file()


def test_a_failed_run_removes_the_previous_plan_and_keeps_its_own_geometry(runs):
    from drake_mapp.report.files import MISSION_FILES

    run = runs["weak"]  # written over the directory of a planned mission (two quadcopters)
    assert run.code == 1
    assert not [name for name in MISSION_FILES if (run.out / name).exists()]
    assert not [*run.out.glob("setpoints_*.csv")], "a vehicle's setpoints of the earlier plan are left"
    pairs = {(path["from"], path["to"]) for path in json.loads((run.out / "linear_paths.json").read_text())}
    places = {"depot", "a", "station"}  # the two rooms' own, not the two quadcopters' depot, c1 ... c4
    assert pairs == {(a, b) for a in places for b in places if a != b}


def test_a_cover_reports_its_phases_as_progress_on_stderr(runs):
    run = runs["fleet"]
    phases = [line for line in run.stderr.splitlines() if line.startswith("  IRIS cover:")]
    assert [p.split(":")[1].split(" phase")[0].strip() for p in phases if "phase done" in p] == [
        "regions of interest", "extra seeds", "shortest paths", "coverage", "connection"]
    assert "IRIS cover" not in run.stdout  # the plan's own lines stay on stdout, progress on stderr


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="no forked helper on this platform")
def test_plan_draws_every_figure_in_its_helper_planned_or_failed(runs):
    geometry = ["linear_paths.png", "region_graph.png", "regions.png", "scenario.png"]
    # planned; refused after the geometry (the activities); refused by a geometric stage (only the map is drawn)
    for case, names in (("fleet", [*geometry, "mission.png", "schedule.png"]), ("weak", geometry),
                        ("walled in", ["scenario.png"])):
        run = runs[case]
        assert run.code == (0 if case == "fleet" else 1), run.stderr
        assert sorted(name for _, name in run.drawn) == sorted(names), run.drawn  # each once
        assert all(pid != os.getpid() for pid, _ in run.drawn), run.drawn  # by the helper: none here
        assert sorted(p.name for p in (run.out / "figures").iterdir()) == sorted(names), case
    assert {pid for pid, _ in runs["fleet again"].drawn} == {os.getpid()}  # no helper wanted: every one here
