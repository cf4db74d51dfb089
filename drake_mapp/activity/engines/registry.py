"""Planning engines by name: what each is, whether it is installed, how it runs, how its plans are judged.

Takes a planning problem (a mission written by :mod:`drake_mapp.activity.model.problem`, or a PDDL pair read by
:mod:`drake_mapp.activity.pddl.reader`) and an engine name, and gives back the engine's validated plans and an
:class:`EngineReport`; :mod:`drake_mapp.activity.portfolio.supervisor` runs several of them within one time budget.

Every engine runs in its own forked process and process group (so it can be stopped with whatever it
started, and so two of them use both cores); anytime engines send each improved plan as they find it,
so the best plan so far survives the end of the budget. Each plan is checked with UP's validator on
the problem the engine solved and, for missions, by the independent :func:`~drake_mapp.activity.schedule.replay`;
only plans that pass are kept. Engines whose package is not installed are reported ``unavailable``.

Engines: 'reference' is this project's exact search (:mod:`drake_mapp.activity.exact.search`, run in
this process, first), 'fleet' its fleet optimiser (:mod:`drake_mapp.activity.fleet.optimiser`, in this process,
next: a proven lower bound and gap, carried into the plan); the others are UP engines. Measured on the paper mission
(``benchmarks/bench_planners.py``): Kairos (anytime, planner-chosen recharge) finds a first plan in
~0.2 s and its best in ~3-5 s; Tamer solves only with fixed recharge durations and no metric, in
~1-4 s; Aries reads only the integer variant and times out; ENHSP has no durative actions;
up-nextflap ships a Python 3.10-only binary. LPG-td (up-lpg's binary, read back by
:mod:`drake_mapp.activity.engines.lpg`) adds coverage on IPC temporal domains (``benchmarks/bench_ipc.py``),
so PDDL pairs get :data:`PDDL_ENGINES`.
"""

from __future__ import annotations

import os
import signal
import time
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction

from unified_planning.plans import ActionInstance, SequentialPlan, TimeTriggeredPlan

from drake_mapp.activity.engines.catalogue import (  # noqa: F401 - the catalogue's names, importable from here too
    DEFAULT_ENGINES,
    ENGINES,
    IN_PROCESS,
    PDDL_ENGINES,
    EngineSpec,
    engine_spec,
)
from drake_mapp.activity.engines.validation import validate_plan  # noqa: F401 - importable from here too
from drake_mapp.activity.model.up_environment import engine_factory, register_engine
from drake_mapp.status import EngineStatus

GRACE_S = 2.0
"""Seconds an engine may overrun the budget before its process group is killed."""


def engine_available(name: str) -> tuple[bool, str]:
    """Whether an engine's package imports here (and why not)."""
    spec = engine_spec(name)
    try:
        _load(spec)
    except Exception as error:  # an engine package may fail to import in many ways (ABI, missing binary)
        return False, f"{type(error).__name__}: {error}"
    return True, ""


def _load(spec: EngineSpec) -> None:
    register_engine(spec.module, spec.up_name)


def import_engines(names: Sequence[str]) -> None:
    """UP's engine factory built and the packages of the engines ``names`` imported, here, so that the engines'
    forked processes start with them (each would import them otherwise: about a second); a package that does not
    import is left for its engine's process to report."""
    engine_factory()
    for name in names:
        try:
            _load(engine_spec(name))
        except Exception:  # noqa: BLE001 - reported 'unavailable' by the engine's process
            pass


@dataclass(frozen=True)
class EngineReport:
    """What one engine did.

    ``status`` (:class:`~drake_mapp.status.EngineStatus`): 'optimal' (proved), 'solved', 'timeout' (no plan in
    time), 'unsolvable' (proved), 'no-plan', 'unsupported', 'unavailable', 'error', 'invalid' (plans found but
    none validated), 'not-run' (the budget was spent before it could start), 'stopped' (another proved optimal).
    """

    engine: str
    status: EngineStatus
    time_s: float
    makespan: float | None = None
    plans_found: int = 0
    plans_valid: int = 0
    first_plan_s: float | None = None
    best_plan_s: float | None = None
    message: str = ""
    lower_bound: float | None = None
    """A proven lower bound on the makespan (the fleet optimiser's), when the engine gives one."""

    def __post_init__(self):
        try:
            status = EngineStatus(self.status)
        except ValueError:  # a word of UP's that this vocabulary lacks: an error, the word kept in the message
            status = EngineStatus.ERROR
            object.__setattr__(self, "message", f"status {self.status}; {self.message}".rstrip("; "))
        object.__setattr__(self, "status", status)


@dataclass(frozen=True)
class Candidate:
    engine: str
    makespan: float
    plan: TimeTriggeredPlan
    found_s: float


# --- the engine process ---------------------------------------------------------------------


def timed_actions(plan) -> list[tuple[Fraction, ActionInstance, Fraction | None]]:
    """(start, action, duration) of a time-triggered plan; a sequential plan's steps at 0, 1, 2, ..."""
    if isinstance(plan, SequentialPlan):
        return [(Fraction(i), instance, None) for i, instance in enumerate(plan.actions)]
    return list(plan.timed_actions)


def plan_rows(plan) -> tuple[bool, list[tuple[str, str, list[str], str | None]]]:
    """A plan as plain data (sent from the engine's process): (sequential?, rows)."""
    return isinstance(plan, SequentialPlan), [
        (
            str(start),
            instance.action.name,
            [str(p) for p in instance.actual_parameters],
            None if duration is None else str(duration),
        )
        for start, instance, duration in timed_actions(plan)
    ]


def engine_worker(spec: EngineSpec, problem, timeout: float, connection) -> None:
    os.setpgid(0, 0)  # own process group: the parent ends the engine and anything it started
    warnings.filterwarnings("ignore")
    started = time.monotonic()
    try:
        _load(spec)
    except Exception as error:
        connection.send(("done", "unavailable", f"{type(error).__name__}: {error}"))
        return
    try:
        import unified_planning.shortcuts as up_shortcuts

        engine_class = engine_factory().engine(spec.up_name)
        covered = engine_class.supports(problem.kind)
        note = "" if covered else "declared problem kind does not cover this problem; tried anyway"
        if spec.anytime:
            with up_shortcuts.AnytimePlanner(name=spec.up_name, params=dict(spec.params)) as planner:
                result = None
                for result in planner.get_solutions(problem, timeout=timeout):
                    if result.plan is not None:
                        connection.send(("plan", time.monotonic() - started, plan_rows(result.plan)))
        else:
            with up_shortcuts.OneshotPlanner(name=spec.up_name, params=dict(spec.params)) as planner:
                result = planner.solve(problem, timeout=timeout)
            if result.plan is not None:
                connection.send(("plan", time.monotonic() - started, plan_rows(result.plan)))
        status = _STATUS.get(result.status.name, result.status.name.lower()) if result is not None else "error"
        logs = "; ".join(str(m) for m in (result.log_messages or [])[:3]) if result is not None else ""
        connection.send(("done", status, "; ".join(x for x in (note, logs) if x)))
    except Exception as error:  # any engine failure becomes a report, never a crash of the portfolio
        connection.send(("done", "error", f"{type(error).__name__}: {str(error)[:300]}"))


_STATUS = {
    "SOLVED_OPTIMALLY": "optimal",
    "SOLVED_SATISFICING": "solved",
    "UNSOLVABLE_PROVEN": "unsolvable",
    "UNSOLVABLE_INCOMPLETELY": "no-plan",
    "TIMEOUT": "timeout",
    "MEMOUT": "error",
    "INTERNAL_ERROR": "error",
    "UNSUPPORTED_PROBLEM": "unsupported",
    "INTERMEDIATE": "solved",
}
"""Our word for each of UP's ``PlanGenerationResultStatus`` names (by name: the module imports no UP engine)."""


def end_process_group(process) -> None:
    for sig in (signal.SIGTERM, signal.SIGKILL):
        try:
            os.killpg(process.pid, sig)
        except (ProcessLookupError, PermissionError):
            break
        process.join(0.5)
        if not process.is_alive():
            break
    process.join(0.5)
    try:  # whatever the engine started in its group
        os.killpg(process.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass


def plan_makespan(plan) -> float:
    """The end of the last action (a sequential plan: its number of steps)."""
    if isinstance(plan, SequentialPlan):
        return float(len(plan.actions))
    return max((float(start) + float(duration or 0) for start, _, duration in plan.timed_actions), default=0.0)


def plan_of(problem, data):
    sequential, rows = data
    if sequential:
        return SequentialPlan(
            [ActionInstance(problem.action(action), [problem.object(a) for a in args]) for _, action, args, _ in rows],
            problem.environment,
        )
    timed = [
        (
            Fraction(start),
            ActionInstance(problem.action(action), [problem.object(a) for a in args]),
            None if duration is None else Fraction(duration),
        )
        for start, action, args, duration in rows
    ]
    return TimeTriggeredPlan(timed, problem.environment)


def reports_table(reports: Sequence[EngineReport]) -> str:
    """The engine reports as a Markdown table."""
    lines = [
        "| engine | status | time (s) | makespan (s) | plans (valid/found) | first plan (s) | note |",
        "| --- | --- | ---: | ---: | ---: | ---: | --- |",
    ]
    for r in reports:
        makespan = f"{r.makespan:.3f}" if r.makespan is not None else "-"
        first = f"{r.first_plan_s:.2f}" if r.first_plan_s is not None else "-"
        lines.append(
            f"| {r.engine} | {r.status} | {r.time_s:.2f} | {makespan} | {r.plans_valid}/{r.plans_found} "
            f"| {first} | {r.message[:80]} |"
        )
    return "\n".join(lines)
