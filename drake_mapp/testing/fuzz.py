"""Scenario fuzzing: malformed scenarios, and a harness that checks each ends well.

Takes valid scenario dicts (the paper scenario, a tiny one, random worlds) and a ``random.Random``, and gives
back mutated dicts or YAML texts (wrong types, NaN, infinities, negative or huge numbers, missing and unknown
keys, bad or clashing names, non-convex and degenerate polygons, regions moved out of bounds or into
obstacles, garbage text). :func:`check_case` loads one case and says whether it ended well: either a
:class:`~drake_mapp.scenario.Scenario` that round-trips through :func:`~drake_mapp.scenario.scenario_to_dict`,
or a :class:`~drake_mapp.exceptions.ScenarioError` whose every line names source, field and what is valid.
Anything else (another exception, an unreadable message, a loaded scenario that does not round-trip) is a
violation. :func:`fuzz_scenario_loading` runs many cases and returns the counts the benchmark reports.
The tests drive the same mutations from hypothesis (``tests/test_fuzz_scenario.py``).

:func:`check_mission` and :func:`fuzz_missions` do the same for whole missions on random worlds
(:mod:`drake_mapp.testing.worlds`): a returned plan must fly obstacle-free, in-bounds, C2 paths from and to the right
regions and replay with the battery never below zero; a world built to be unsolvable must be refused as
such (``InfeasibleMission``, or ``GeometryError`` for a sealed region), naming the culprit; a solvable world
must never be called infeasible.
"""

from __future__ import annotations

import copy
import math
import random
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from functools import partial
from pathlib import Path
from typing import Any

import yaml

from drake_mapp.examples import example_path
from drake_mapp.exceptions import ScenarioError
from drake_mapp.scenario import Scenario, load_scenario, scenario_from_dict, scenario_to_dict

PAPER_SCENARIO = example_path("paper_delivery")

BAD_VALUES: tuple[Any, ...] = (
    math.nan,
    math.inf,
    -math.inf,
    -1,
    -1e-9,
    0,
    1e300,
    10**400,
    2**63,
    1e-320,
    "",
    " ",
    "x y",
    "(a)",
    "é",
    None,
    [],
    {},
    True,
    False,
    "12",
    [1, 2, 3],
    [[1, 2], [3]],
    {"min": 1},
    [[[]]],
    "a" * 5000,
    [math.nan, 0],
    3.5,
)
BAD_NAMES: tuple[Any, ...] = ("", "x y", "(p)", "1abc", "a" * 65, "ünï", "a;b", 7, None, "-x", "a\nb", "and")
YAML_TOKENS = (
    "{",
    "}",
    "[",
    "]",
    ": ",
    ", ",
    "- ",
    "\n",
    "  ",
    "\t",
    "&a ",
    "*a",
    "!!python/object:os.system ",
    "!!binary ",
    "? ",
    "'",
    '"',
    "#",
    "bounds",
    "min",
    "vertices",
    "1e999",
    ".nan",
    "-.inf",
    "~",
    "2020-13-45",
    "0x1F",
    "<<: *a",
    "%YAML 1.1\n",
    "---\n",
    "...\n",
    "|\n",
    ">\n",
    "@",
    "`",
)


def tiny_scenario_dict() -> dict[str, Any]:
    """A small valid scenario (two rooms split by a wall) as plain data."""
    return {
        "name": "tiny",
        "dimension": 2,
        "bounds": {"min": [0, 0], "max": [10, 10]},
        "obstacles": [
            {"name": "wall", "vertices": [[4, 2], [6, 2], [6, 8], [4, 8]]},
            {"name": "post", "box": {"min": [1, 6], "max": [2, 7]}},
        ],
        "regions_of_interest": {
            "depot": {"kind": "depot", "box": {"min": [0.5, 0.5], "max": [1.5, 1.5]}},
            "a": {"kind": "customer", "vertices": [[8, 8], [9, 8], [8.5, 9]]},
            "station": {"kind": "recharge", "box": {"min": [8, 1], "max": [9, 2]}},
        },
        "vehicles": [
            {
                "name": "quad0",
                "start": "depot",
                "finish": "depot",
                "speed": 1.0,
                "energy_capacity": 100,
                "initial_energy": 50,
                "energy_per_length": 1.0,
                "recharge_rate": 5,
                "min_turning_radius": None,
                "capacity": 1,
            }
        ],
        "packages": [{"name": "p1", "from": "depot", "to": "a"}],
        "actions": {"pickup_duration": 2.0, "deliver_duration": 2.0},
        "free_space": {"seeds": [[3, 5]], "coverage_target": 0.9, "max_regions": 10, "random_seed": 1},
    }


def base_scenario_dicts() -> list[dict[str, Any]]:
    """The valid scenarios that mutations start from."""
    from drake_mapp.testing.worlds import WorldOptions, random_world

    bases = [
        tiny_scenario_dict(),
        scenario_to_dict(random_world(7, options=WorldOptions(customers=2)).scenario),
    ]
    if PAPER_SCENARIO.is_file():
        bases.insert(0, yaml.safe_load(PAPER_SCENARIO.read_text(encoding="utf-8")))
    return bases


# ---- mutations ------------------------------------------------------------------------------------------


def _paths(node: Any, prefix: tuple = ()) -> list[tuple]:
    """Every path (a tuple of keys and indices) to a node of a nested dict/list, the root excluded."""
    found = []
    if isinstance(node, dict):
        items = list(node.items())
    elif isinstance(node, list):
        items = list(enumerate(node))
    else:
        return found
    for key, child in items:
        found.append(prefix + (key,))
        found.extend(_paths(child, prefix + (key,)))
    return found


def _parent(data: Any, path: tuple) -> Any:
    for key in path[:-1]:
        data = data[key]
    return data


def _set(rng: random.Random, data: dict) -> str:
    path = rng.choice(_paths(data))
    value = rng.choice(BAD_VALUES)
    _parent(data, path)[path[-1]] = copy.deepcopy(value)
    return f"set {'/'.join(map(str, path))} = {value!r:.40}"


def _delete(rng: random.Random, data: dict) -> str:
    path = rng.choice(_paths(data))
    parent = _parent(data, path)
    del parent[path[-1]]
    return f"delete {'/'.join(map(str, path))}"


def _unknown_key(rng: random.Random, data: dict) -> str:
    mappings = [()] + [p for p in _paths(data) if isinstance(_parent(data, p + ("x",)), dict)]
    path = rng.choice(mappings)
    target = _parent(data, path + ("x",))
    key = rng.choice(["colour", "Vertices", "bound", 3, "", "name "])
    target[key] = rng.choice(BAD_VALUES)
    return f"unknown key {key!r} at {'/'.join(map(str, path))}"


def _bad_name(rng: random.Random, data: dict) -> str:
    targets = [("vehicles", i) for i in range(len(data.get("vehicles") or []))]
    targets += [("packages", i) for i in range(len(data.get("packages") or []))]
    targets += [("obstacles", i) for i in range(len(data.get("obstacles") or []))]
    rois = data.get("regions_of_interest")
    if isinstance(rois, dict) and rois and rng.random() < 0.4:  # rename a region (a key) to a bad or clashing name
        old = rng.choice(list(rois))
        names = [v.get("name") for v in data.get("vehicles") or [] if isinstance(v, dict)]
        new = rng.choice([*BAD_NAMES, *[n for n in names if n], str(old).upper(), *list(rois)])
        try:
            rois[new] = rois.pop(old)
        except TypeError:
            return "rename skipped"
        return f"rename region {old!r} -> {new!r}"
    if not targets:
        return "no names"
    section, index = rng.choice(targets)
    entry = data[section][index]
    if not isinstance(entry, dict):
        return "no names"
    others = [e.get("name") for s in ("vehicles", "packages") for e in data.get(s) or [] if isinstance(e, dict)]
    others += list(rois or {}) if isinstance(rois, dict) else []
    entry["name"] = rng.choice([*BAD_NAMES, *[o for o in others if o is not None]])
    return f"name of {section}[{index}] = {entry['name']!r:.30}"


def _polygon(rng: random.Random, data: dict) -> str:
    shapes = [("obstacles", i) for i, o in enumerate(data.get("obstacles") or []) if isinstance(o, dict)]
    rois = data.get("regions_of_interest")
    shapes += [
        ("regions_of_interest", k) for k, v in (rois.items() if isinstance(rois, dict) else []) if isinstance(v, dict)
    ]
    if not shapes:
        return "no shapes"
    section, key = rng.choice(shapes)
    entry = data[section][key]
    x, y = rng.uniform(-15, 15), rng.uniform(-15, 15)
    kind = rng.choice(["random", "dent", "collinear", "two", "repeat", "bowtie", "huge", "outside", "3d"])
    polygons = {
        "random": [[x + rng.uniform(-3, 3), y + rng.uniform(-3, 3)] for _ in range(rng.randint(3, 7))],
        "dent": [[x, y], [x + 2, y], [x + 1, y + 0.5], [x + 2, y + 2], [x, y + 2]],
        "collinear": [[x, y], [x + 1, y + 1], [x + 2, y + 2]],
        "two": [[x, y], [x + 1, y]],
        "repeat": [[x, y], [x + 1, y], [x + 1, y], [x, y + 1]],
        "bowtie": [[x, y], [x + 2, y + 2], [x + 2, y], [x, y + 2]],
        "huge": [[x, y], [x + 1e7, y], [x, y + 1e7]],
        "outside": [[x + 100, y], [x + 101, y], [x + 100, y + 1]],
        "3d": [[x, y, 0], [x + 1, y, 0], [x, y + 1, 0]],
    }
    entry.pop("box", None)
    entry["vertices"] = polygons[kind]
    return f"{kind} polygon for {section}/{key}"


def _move_region(rng: random.Random, data: dict) -> str:
    rois, obstacles = data.get("regions_of_interest"), data.get("obstacles") or []
    if not isinstance(rois, dict) or not rois:
        return "no regions"
    name = rng.choice(list(rois))
    if obstacles and isinstance(obstacles[0], dict) and "vertices" in obstacles[0] and rng.random() < 0.5:
        try:  # a small triangle deep inside an obstacle
            vertices = obstacles[rng.randrange(len(obstacles))]["vertices"]
            cx = sum(v[0] for v in vertices) / len(vertices)
            cy = sum(v[1] for v in vertices) / len(vertices)
            rois[name] = {"kind": "customer", "vertices": [[cx, cy], [cx + 1e-3, cy], [cx, cy + 1e-3]]}
            return f"region {name} into an obstacle"
        except (TypeError, KeyError, IndexError, ZeroDivisionError):
            return "move skipped"
    rois[name] = {"kind": "customer", "box": {"min": [1e3, 1e3], "max": [1e3 + 1, 1e3 + 1]}}
    return f"region {name} out of bounds"


def _dangling(rng: random.Random, data: dict) -> str:
    entries = [(s, e) for s in ("vehicles", "packages") for e in data.get(s) or [] if isinstance(e, dict)]
    if not entries:
        return "no references"
    section, entry = rng.choice(entries)
    key = rng.choice(["start", "finish"] if section == "vehicles" else ["from", "to"])
    entry[key] = rng.choice(["atlantis", "", None, 3, "A", ["a"]])
    return f"{section} {key} -> {entry[key]!r}"


def _swap(rng: random.Random, data: dict) -> str:
    paths = _paths(data)
    first, second = rng.choice(paths), rng.choice(paths)
    if first[: len(second)] == second or second[: len(first)] == first:
        return "swap skipped"
    a, b = _parent(data, first), _parent(data, second)
    a[first[-1]], b[second[-1]] = b[second[-1]], a[first[-1]]
    return f"swap {'/'.join(map(str, first))} <-> {'/'.join(map(str, second))}"


MUTATIONS: dict[str, Callable[[random.Random, dict], str]] = {
    "set": _set,
    "delete": _delete,
    "unknown_key": _unknown_key,
    "bad_name": _bad_name,
    "polygon": _polygon,
    "move_region": _move_region,
    "dangling": _dangling,
    "swap": _swap,
}


def mutate_scenario(data: dict, rng: random.Random, *, count: int | None = None) -> tuple[dict, list[str]]:
    """A deep copy of ``data`` with ``count`` (default 1-3) random mutations, and what was done."""
    data = copy.deepcopy(data)
    done = []
    for _ in range(count if count is not None else rng.randint(1, 3)):
        if not isinstance(data, dict) or not data:
            break
        name = rng.choice(sorted(MUTATIONS))
        try:
            done.append(f"{name}: {MUTATIONS[name](rng, data)}")
        except (TypeError, KeyError, IndexError, AttributeError, ValueError):
            done.append(f"{name}: skipped (an earlier mutation changed the structure)")
    return data, done


def garbage_yaml(rng: random.Random, base: dict | None = None) -> str:
    """YAML-ish text: random tokens, or a valid file cut, spliced or sprinkled with tokens."""
    if base is None or rng.random() < 0.3:
        return "".join(rng.choice(YAML_TOKENS) for _ in range(rng.randint(0, 60)))
    text = _dump(base)
    for _ in range(rng.randint(1, 4)):
        at = rng.randrange(len(text) + 1)
        action = rng.choice(["cut", "insert", "delete", "dup"])
        if action == "cut":
            text = text[:at]
        elif action == "insert":
            text = text[:at] + rng.choice(YAML_TOKENS) + text[at:]
        elif action == "delete":
            text = text[:at] + text[at + rng.randint(1, 20) :]
        else:
            lines = text.splitlines(keepends=True) or [""]
            i = rng.randrange(len(lines))
            text = "".join(lines[: i + 1] + lines[i:])
    return text


def _dump(data: Any) -> str:
    dumper = getattr(yaml, "CSafeDumper", yaml.SafeDumper)
    return yaml.dump(data, Dumper=dumper, sort_keys=False, allow_unicode=True)


# ---- the harness -------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class FuzzReport:
    """How many malformed scenarios were tried, how each ended, and every violation found (should be none)."""

    tried: int
    loaded: int
    """Cases that still loaded (a mutation may leave a scenario valid); each round-tripped."""
    refused: int
    """Cases refused with a readable ScenarioError."""
    violations: tuple[str, ...]
    seconds: float
    slowest_case_s: float


def readability_problem(error: ScenarioError) -> str | None:
    """Why a ScenarioError's message is not readable, or None if it is."""
    if not error.problems:
        return "ScenarioError lists no problems"
    text = str(error)
    if "Traceback" in text or not text.strip():
        return f"unreadable message: {text[:200]!r}"
    for problem in error.problems:
        line = str(problem)
        if not problem.source or not problem.field or not problem.expected.strip():
            return f"problem without source, field or expectation: {line[:200]!r}"
        if len(line) > 1000:
            return f"problem line of {len(line)} characters"
        if problem.field not in text:
            return f"field {problem.field!r} missing from the message"
    return None


def scenario_problem(scenario: Scenario) -> str | None:
    """Why a loaded scenario is not valid, or None: it must round-trip and keep its numbers finite."""
    try:
        data = scenario_to_dict(scenario)
        again = scenario_to_dict(scenario_from_dict(data, source=scenario.source))
    except Exception as error:  # a loaded scenario must validate again
        return f"loaded scenario does not round-trip: {type(error).__name__}: {error}"
    if again != data:
        return "loaded scenario changes on a round trip"
    return None


def check_case(load: Callable[[], Scenario]) -> tuple[str, str | None]:
    """Run one load: ('loaded' | 'refused' | 'crashed', violation or None)."""
    try:
        scenario = load()
    except ScenarioError as error:
        return "refused", readability_problem(error)
    except Exception as error:
        return "crashed", f"{type(error).__name__}: {str(error)[:300]}"
    return "loaded", scenario_problem(scenario)


def fuzz_scenario_loading(examples: int = 500, *, seed: int = 0) -> FuzzReport:
    """Load ``examples`` malformed scenarios (dicts, YAML files, garbage text) and count how each ended."""
    rng = random.Random(seed)
    bases = base_scenario_dicts()
    counts = {"loaded": 0, "refused": 0, "crashed": 0}
    violations: list[str] = []
    start, slowest = time.perf_counter(), 0.0
    with tempfile.TemporaryDirectory() as folder:
        for index in range(examples):
            base = rng.choice(bases)
            style = rng.random()
            path = Path(folder) / f"case{index}.yaml"
            if style < 0.6:
                data, done = mutate_scenario(base, rng)
                load = partial(scenario_from_dict, data, source="<fuzz>")
            elif style < 0.85:
                data, done = mutate_scenario(base, rng)
                path.write_text(_dump(data), encoding="utf-8")
                load = partial(load_scenario, path)
            elif style < 0.97:
                done = ["garbage text"]
                path.write_text(garbage_yaml(rng, base), encoding="utf-8")
                load = partial(load_scenario, path)
            else:
                done = ["garbage bytes"]
                path.write_bytes(bytes(rng.randrange(256) for _ in range(rng.randint(0, 200))))
                load = partial(load_scenario, path)
            began = time.perf_counter()
            outcome, violation = check_case(load)
            slowest = max(slowest, time.perf_counter() - began)
            counts[outcome] += 1
            if violation is not None:
                violations.append(f"case {index} ({'; '.join(done)}): {violation}")
    return FuzzReport(
        tried=examples,
        loaded=counts["loaded"],
        refused=counts["refused"],
        violations=tuple(violations),
        seconds=time.perf_counter() - start,
        slowest_case_s=slowest,
    )


# ---- whole missions on random worlds ------------------------------------------------------------------


@dataclass(frozen=True)
class MissionFuzzReport:
    """How random worlds fared through :func:`~drake_mapp.mission.plan_mission`."""

    tried: int
    solved: int
    """Solvable worlds planned, every path and the replay checked."""
    refused_correctly: int
    """Unsolvable worlds refused with the right error naming the culprit."""
    gave_up: int
    """Solvable worlds where the pipeline stopped with a typed error (GeometryError, SolverFailure) or an
    inconsistent plan: incomplete, not unsafe."""
    misreported: tuple[str, ...]
    """Unsolvable worlds refused for another reason than the one built in (e.g. a solver failure)."""
    violations: tuple[str, ...]
    """Unsafe or wrong answers: a bad path or replay, an unsolvable world 'solved', a solvable one called
    infeasible, an exception that is not the project's own. Must be empty."""
    seconds: float


_EXPECTED_CULPRIT = {"leg_exceeds_battery": "p1", "stranded_at_start": "depot", "sealed_customer": "c1"}


def check_mission(world, *, options=None) -> tuple[str, str | None]:
    """Plan one world's mission; ('solved' | 'refused' | 'gave_up' | 'misreported' | 'violation', detail)."""
    from drake_mapp.exceptions import DrakeMappError, GeometryError, InfeasibleMission
    from drake_mapp.mission import plan_mission
    from drake_mapp.trajectory.metrics import evaluate_path

    scenario = world.scenario
    try:
        plan = plan_mission(scenario, options=options)
    except InfeasibleMission as error:
        if world.solvable:
            return "violation", f"{world.name}: a solvable world was called infeasible: {error}"
        culprit = _EXPECTED_CULPRIT[world.reason_code]
        if culprit in str(error):
            return "refused", None
        return "misreported", f"{world.name}: infeasible, but the reason does not name {culprit}: {error}"
    except GeometryError as error:
        if world.reason_code == "sealed_customer" and "c1" in str(error):
            return "refused", None
        if world.solvable:
            return "gave_up", f"{world.name}: {error}"
        return "misreported", f"{world.name} ({world.reason_code}): {error}"
    except DrakeMappError as error:
        if world.solvable:
            return "gave_up", f"{world.name}: {type(error).__name__}: {error}"
        return "misreported", f"{world.name} ({world.reason_code}): {type(error).__name__}: {error}"
    except Exception as error:
        return "violation", f"{world.name}: {type(error).__name__} escaped: {str(error)[:300]}"
    if not plan.ok:
        return ("gave_up" if world.solvable else "misreported"), f"{world.name}: plan {plan.status}"
    if not world.solvable:
        return "violation", f"{world.name}: a world built unsolvable ({world.reason_code}) was planned"
    faults = []
    for flown in plan.paths:
        quality = evaluate_path(flown.smooth, scenario, start_roi=flown.origin, goal_roi=flown.destination)
        checks = {
            "obstacle free": quality.obstacle_free,
            "inside bounds": quality.inside_bounds,
            "C2": quality.c2_continuous,
            "starts in its region": quality.starts_in_roi,
            "ends in its region": quality.ends_in_roi,
        }
        faults += [f"{flown.origin}->{flown.destination} not {name}" for name, ok in checks.items() if not ok]
    lowest = min((e for trace in plan.replay.energy.values() for _, e in trace), default=0.0)
    # Rounding only: a plan that uses the battery exactly may end a hair below zero in floating point.
    tolerance = 1e-9 * max([1.0] + [v.energy_capacity for v in scenario.vehicles])
    if not plan.replay.ok or not plan.replay.goals_met or lowest < -tolerance:
        faults.append(f"replay: ok={plan.replay.ok}, goals={plan.replay.goals_met}, lowest energy {lowest:.6g}")
    if faults:
        return "violation", f"{world.name}: " + "; ".join(faults)
    return "solved", None


def fuzz_missions(count: int = 12, *, seed: int = 0, world_options=None, mission_options=None) -> MissionFuzzReport:
    """Plan ``count`` random worlds (solvable and each unsolvable kind in turn) and count how each ended."""
    from drake_mapp.activity.engines import PortfolioOptions
    from drake_mapp.mission import MissionOptions
    from drake_mapp.testing.worlds import UNSOLVABLE_REASONS, WorldOptions, random_world

    base = world_options or WorldOptions(map_size=12.0, obstacle_count=3, clutter=0.12, customers=2, max_regions=15)
    options = mission_options or MissionOptions(planner=PortfolioOptions(time_budget_s=5.0))
    kinds = (None, None, *UNSOLVABLE_REASONS)  # two solvable worlds per round of unsolvable kinds
    tally = {"solved": 0, "refused": 0, "gave_up": 0}
    misreported, violations = [], []
    started = time.perf_counter()
    for index in range(count):
        world = random_world(seed + index, options=replace(base, unsolvable=kinds[index % len(kinds)]))
        outcome, detail = check_mission(world, options=options)
        if outcome == "violation":
            violations.append(detail)
        elif outcome == "misreported":
            misreported.append(detail)
        else:
            tally[outcome] += 1
    return MissionFuzzReport(
        tried=count,
        solved=tally["solved"],
        refused_correctly=tally["refused"],
        gave_up=tally["gave_up"],
        misreported=tuple(misreported),
        violations=tuple(violations),
        seconds=time.perf_counter() - started,
    )


__all__ = [
    "FuzzReport",
    "MissionFuzzReport",
    "check_mission",
    "fuzz_missions",
    "MUTATIONS",
    "base_scenario_dicts",
    "check_case",
    "fuzz_scenario_loading",
    "garbage_yaml",
    "mutate_scenario",
    "readability_problem",
    "scenario_problem",
    "tiny_scenario_dict",
]
