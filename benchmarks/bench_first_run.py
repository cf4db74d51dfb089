"""Speed of a first run (issue 17): ``drake-mapp plan`` as a user types it, on the paper mission and on the
200-obstacle, 3-vehicle mission, each run a fresh process, wall time imports included, with a breakdown.

    python benchmarks/bench_first_run.py [--missions paper 200] [--repeats 5] [--packages 3] [--figures]
                                         [--sources DIR [DIR ...]]

Per mission it prints the median wall time of ``python -m drake_mapp.cli plan SCENARIO --out DIR`` over the
repeats (min and max beside it) and the median of each part of a run:

- ``import cli``: ``import drake_mapp.cli`` alone, in a fresh process of its own (the same repeats);
- ``imports``: every import of a whole run, from one more run under ``python -X importtime`` (its self times
  summed; that run is slower than the others, so this part is an upper bound), and the heaviest packages: those
  of the main process (its critical path) apart from those of its forked helpers (each helper's import times
  written to a file of its own: ``drake_mapp.environment.fork_helper`` wrapped, in that run only);
- the planning stages and ``files and figures``, as the CLI reports them (``  name  seconds s`` lines);
- ``rest``: the wall time less the stages (interpreter start, imports outside a stage, loading the scenario);
- ``CPU``: user + system seconds of the run (and of the processes it waited for): on a loaded machine the wall
  time grows with the load, the CPU time much less; ``main CPU``: those of the main process alone (its critical
  path, without its helpers), which it reports as it exits (the run is ``python -c`` running the module
  ``drake_mapp.cli`` as ``-m`` does, with an exit handler that prints it).

The 200-obstacle mission is ``benchmarks/bench_scaling.py --mission 200``'s world (random world, seed 1, 183
obstacles after the culling, 13 regions of interest, 3 vehicles), written as a YAML file first. ``--figures``
adds, per mission, the time of every file the report writes (median over the repeats, in this process: the
plan is made once, the files written ``--repeats`` times), from the ``drake_mapp.report`` logger's records.
``--sources`` times other checkouts of the package beside this one (each a directory holding ``drake_mapp/``,
put first on ``PYTHONPATH``), their runs interleaved so that each sees the same load: a before and an after
measured together. The machine and the load average before and after are in the header.
"""

from __future__ import annotations

import argparse
import logging
import os
import re
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from dataclasses import replace
from pathlib import Path

from drake_mapp.environment import machine_description

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_scaling import world_options  # noqa: E402  (the same world as bench_scaling.py --mission)

REPO = Path(__file__).resolve().parents[1]
STAGE_LINE = re.compile(r"^  (?P<name>\S.*?)\s+(?P<seconds>\d+\.\d+) s$")
IMPORT_LINE = re.compile(r"^import time:\s+(?P<self>\d+) \|\s+(?P<cumulative>\d+) \|(?P<indent>\s*)(?P<name>\S+)")
PARTS = ("exact free space", "free space (IRIS)", "region graph", "linear paths", "refinement (visibility)",
         "smooth paths", "activity plan", "flown paths checked", "separation", "files and figures")
SHORT = {"exact free space": "exact", "free space (IRIS)": "IRIS", "region graph": "graph",
         "linear paths": "linear", "refinement (visibility)": "refine", "smooth paths": "smooth",
         "activity plan": "activity", "flown paths checked": "checks", "separation": "separation",
         "files and figures": "files+figures"}


def load_average() -> str:
    return "{:.2f} {:.2f} {:.2f}".format(*os.getloadavg()) if hasattr(os, "getloadavg") else "-"


def scenario_file(mission: str, folder: Path, packages: int | None) -> Path:
    """The scenario file of a mission: the bundled paper mission, or the N-obstacle random world as YAML."""
    from drake_mapp.scenario.examples import example_path

    if mission == "paper":
        return example_path("paper_delivery")
    from drake_mapp.scenario import dump_scenario
    from drake_mapp.testing.worlds import random_world

    world = random_world(1, options=replace(world_options(int(mission)), packages=packages))
    return dump_scenario(world.scenario, folder / f"random_{mission}.yaml")


def part_of(name: str) -> str | None:
    """The part a CLI progress line belongs to ("smooth paths (56)" -> "smooth paths"), or None."""
    for part in PARTS:
        if name == part or name.startswith(part + " (") or name.endswith(part):
            return part
    return None


def environment(source: Path) -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": os.pathsep.join([str(source), os.environ.get("PYTHONPATH", "")])}


NEUTRAL = Path(tempfile.gettempdir())
"""The runs' working directory: ``python -m`` puts it first on the path, so it must hold no ``drake_mapp``."""


def check_source(source: Path) -> None:
    """Refuse a source tree whose runs would import another ``drake_mapp`` (an editable install, say)."""
    result = subprocess.run([sys.executable, "-c", "import drake_mapp; print(drake_mapp.__file__)"], cwd=NEUTRAL,
                            capture_output=True, text=True, check=True, env=environment(source))
    found = Path(result.stdout.strip()).resolve()
    if not found.is_relative_to(source.resolve()):
        raise SystemExit(f"{source}: the runs would import drake_mapp from {found}")


def children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


_TRACED_RUN = """
import os, sys
import drake_mapp.environment as environment

fork_helper, folder = environment.fork_helper, sys.argv.pop(1)


def fork_traced(target, *args, **kwargs):  # each helper's -X importtime lines to a file of its own
    def traced(*ends):
        os.dup2(os.open(os.path.join(folder, f"helper-{os.getpid()}.txt"), os.O_WRONLY | os.O_CREAT), 2)
        target(*ends)
    return fork_helper(traced, *args, **kwargs)


environment.fork_helper = fork_traced  # before the modules that fork import it
from drake_mapp.cli.main import run
sys.argv[0] = "drake-mapp"
run()
"""
"""``python -X importtime -c _TRACED_RUN FOLDER plan ...``: the CLI, its helpers' import times apart."""


_RUN = """
import atexit, os, runpy, sys, time

pid = os.getpid()  # a forked helper that exits through this handler prints nothing
atexit.register(lambda: os.getpid() == pid and print(f"main-process CPU {time.process_time():.3f} s", file=sys.stderr))
runpy.run_module("drake_mapp.cli", run_name="__main__", alter_sys=True)
"""
"""``python -c _RUN plan ...``: ``python -m drake_mapp.cli plan ...``, the main process's CPU seconds printed last."""
MAIN_CPU = re.compile(r"^main-process CPU (?P<seconds>\d+\.\d+) s$", re.MULTILINE)


def run_plan(source: Path, scenario: Path, out: Path, *, helpers_traced_in: Path | None = None
             ) -> tuple[float, float, dict[str, float], subprocess.CompletedProcess]:
    """Wall and CPU seconds (user + system, the run and the processes it waited for) of one run, its parts (and the
    main process's CPU seconds, ``main CPU``). ``helpers_traced_in``: run under ``-X importtime``, each helper's
    import times in a file of that folder."""
    how = (["-c", _RUN] if helpers_traced_in is None else
           ["-X", "importtime", "-c", _TRACED_RUN, str(helpers_traced_in)])
    command = [sys.executable, *how, "plan", str(scenario), "--out", str(out)]
    started, cpu = time.perf_counter(), children_cpu()
    result = subprocess.run(command, capture_output=True, text=True, check=False, env=environment(source),
                            cwd=NEUTRAL)
    wall, cpu = time.perf_counter() - started, children_cpu() - cpu
    if result.returncode != 0:
        raise SystemExit(f"{' '.join(command)} exited {result.returncode}:\n{result.stdout}\n{result.stderr}")
    parts: dict[str, float] = defaultdict(float)
    for line in result.stdout.splitlines():
        match = STAGE_LINE.match(line)
        if match and (part := part_of(match["name"])) is not None:
            parts[part] += float(match["seconds"])
    if (main := MAIN_CPU.search(result.stderr)) is not None:
        parts["main CPU"] = float(main["seconds"])
    return wall, cpu, dict(parts), result


def import_cli_seconds(source: Path) -> float:
    code = "import time; t = time.perf_counter(); import drake_mapp.cli; print(time.perf_counter() - t)"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                            env=environment(source), cwd=NEUTRAL)
    return float(result.stdout.strip())


def imports_of(stderr: str) -> tuple[float, dict[str, float]]:
    """Total self time of every import in ``-X importtime`` output, and the self times by top-level package."""
    by_package: dict[str, float] = defaultdict(float)
    for line in stderr.splitlines():
        match = IMPORT_LINE.match(line)
        if match:
            by_package[match["name"].split(".")[0]] += int(match["self"]) / 1e6
    return sum(by_package.values()), dict(by_package)


def figure_times(scenario: Path, repeats: int) -> dict[str, float]:
    """The median time of every file the report writes (one plan, written ``repeats`` times)."""
    from drake_mapp.mission import plan_mission
    from drake_mapp.report.files import write_mission_files
    from drake_mapp.scenario import load_scenario

    plan = plan_mission(load_scenario(scenario))
    records: list[logging.LogRecord] = []

    class Collect(logging.Handler):
        def emit(self, record: logging.LogRecord) -> None:
            records.append(record)

    logger = logging.getLogger("drake_mapp.report")
    handler = Collect(logging.DEBUG)
    logger.addHandler(handler)
    logger.setLevel(logging.DEBUG)
    times: dict[str, list[float]] = defaultdict(list)
    try:
        for _ in range(repeats):
            with tempfile.TemporaryDirectory() as out:
                records.clear()
                started = time.perf_counter()
                write_mission_files(plan, out)
                times["(all files)"].append(time.perf_counter() - started)
                for record in records:
                    if hasattr(record, "file_seconds"):
                        times[record.file_name].append(record.file_seconds)
    finally:
        logger.removeHandler(handler)
    return {name: statistics.median(values) for name, values in times.items()}


class Runs:
    """The runs of one mission from one source tree."""

    def __init__(self, source: Path):
        self.source = source
        self.walls: list[float] = []
        self.cpus: list[float] = []
        self.main_cpus: list[float] = []
        self.imports_cli: list[float] = []
        self.parts: dict[str, list[float]] = defaultdict(list)
        self.summary: list[str] = []
        self.total_imports, self.by_package = 0.0, {}
        """The main process's import self times: their sum, and by top-level package."""
        self.helper_imports, self.helper_packages = 0.0, {}
        """The same, summed over the forked helpers."""

    def run(self, scenario: Path, out: Path) -> float:
        self.imports_cli.append(import_cli_seconds(self.source))
        wall, cpu, found, result = run_plan(self.source, scenario, out)
        self.walls.append(wall)
        self.cpus.append(cpu)
        self.main_cpus.append(found.pop("main CPU", float("nan")))
        for part in PARTS:
            self.parts[part].append(found.get(part, 0.0))
        self.summary = [line for line in result.stdout.splitlines() if line.startswith("consistent plan")]
        return wall

    def trace_imports(self, scenario: Path, out: Path) -> None:
        helpers = out.parent / f"{out.name}_helpers"
        helpers.mkdir()
        _, _, _, traced = run_plan(self.source, scenario, out, helpers_traced_in=helpers)
        self.total_imports, self.by_package = imports_of(traced.stderr)
        self.helper_imports, self.helper_packages = imports_of(
            "\n".join(path.read_text() for path in sorted(helpers.glob("helper-*.txt"))))

    def shown(self) -> list[str]:
        return [p for p in PARTS if any(self.parts[p])]

    def row(self, shown: list[str]) -> str:
        rest = statistics.median(w - sum(self.parts[p][i] for p in PARTS) for i, w in enumerate(self.walls))
        cells = [str(self.source), f"{statistics.median(self.walls):.2f}", f"{min(self.walls):.2f}-"
                 f"{max(self.walls):.2f}", f"{statistics.median(self.cpus):.2f}",
                 f"{statistics.median(self.main_cpus):.2f}",
                 f"{statistics.median(self.imports_cli):.2f}",
                 *[f"{statistics.median(self.parts[p]):.2f}" for p in shown], f"{rest:.2f}",
                 f"{self.total_imports:.2f}", f"{self.helper_imports:.2f}"]
        return "| " + " | ".join(cells) + " |"

    @staticmethod
    def heaviest(by_package: dict[str, float]) -> str:
        ranked = sorted(by_package.items(), key=lambda item: -item[1])[:8]
        return ", ".join(f"{name} {seconds:.2f}" for name, seconds in ranked) or "-"


def measure(mission: str, sources: list[Path], repeats: int, packages: int | None, figures: bool) -> None:
    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        scenario = scenario_file(mission, folder, packages)
        runs = [Runs(source) for source in sources]
        for index in range(repeats):
            for number, tree in enumerate(runs):
                wall = tree.run(scenario, folder / f"out{number}_{index}")
                print(f"  {mission}: {tree.source}: run {index + 1}: {wall:.2f} s (CPU {tree.cpus[-1]:.2f} s, main "
                      f"process {tree.main_cpus[-1]:.2f} s, load {load_average()})", flush=True)
        for number, tree in enumerate(runs):
            tree.trace_imports(scenario, folder / f"out{number}_importtime")
        per_file = figure_times(scenario, repeats) if figures else {}
    print(f"\n## {mission}: {scenario.name}, {repeats} fresh processes per source (load average now "
          f"{load_average()})")
    shown = [p for p in PARTS if any(p in tree.shown() for tree in runs)]
    head = ["source", "wall s (median)", "min-max", "CPU s", "main CPU s", "import cli s",
            *[f"{SHORT[p]} s" for p in shown], "rest s", "main imports s", "helper imports s"]
    print("\n| " + " | ".join(head) + " |\n|---|" + "---:|" * (len(head) - 1))
    for tree in runs:
        print(tree.row(shown))
    print()
    for tree in runs:
        print(f"{tree.source}: {'; '.join(tree.summary)}; heaviest imports (self s) of the main process: "
              f"{tree.heaviest(tree.by_package)}; of its helpers: {tree.heaviest(tree.helper_packages)}")
    if figures:
        import drake_mapp

        print(f"\nfiles written by {Path(drake_mapp.__file__).parent.parent} (this process's drake_mapp, "
              f"median of {repeats}):")
        print("\n| file | median s |\n|---|---:|")
        for name, seconds in sorted(per_file.items(), key=lambda item: -item[1]):
            print(f"| {name} | {seconds:.3f} |")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--missions", nargs="+", default=["paper", "200"],
                        help="paper (the bundled paper mission) and/or N (the N-obstacle, 3-vehicle world)")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--packages", type=int, default=3, help="packages of the N-obstacle world (default 3)")
    parser.add_argument("--figures", action="store_true", help="also time every file the report writes")
    parser.add_argument("--sources", nargs="+", type=Path, default=[REPO],
                        help="checkouts to time, interleaved (default: this one)")
    arguments = parser.parse_args(argv)
    print(f"# drake-mapp plan, first run\nmachine: {machine_description()}\nload average before: {load_average()}",
          flush=True)
    for source in arguments.sources:
        check_source(source)
    for mission in arguments.missions:
        measure(mission, arguments.sources, arguments.repeats, arguments.packages, arguments.figures)
    print(f"\nload average after: {load_average()}")


if __name__ == "__main__":
    main()
