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

import importlib
import os
import signal
import time
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction

import unified_planning.shortcuts as up_shortcuts
from unified_planning.engines import PlanGenerationResultStatus as UpStatus
from unified_planning.plans import ActionInstance, SequentialPlan, TimeTriggeredPlan

from drake_mapp.activity.engines.catalogue import (  # noqa: F401 - the catalogue's names, importable from here too
    DEFAULT_ENGINES,
    ENGINES,
    IN_PROCESS,
    PDDL_ENGINES,
    EngineSpec,
    engine_spec,
)
from drake_mapp.activity.engines.checks import unchecked_durative_conditions
from drake_mapp.status import EngineStatus

GRACE_S = 2.0
"""Seconds an engine may overrun the budget before its process group is killed."""


VALIDATORS = ("up_time_triggered_validator", "kairos-val")


def engine_available(name: str) -> tuple[bool, str]:
    """Whether an engine's package imports here (and why not)."""
    spec = engine_spec(name)
    try:
        _load(spec)
    except Exception as error:  # an engine package may fail to import in many ways (ABI, missing binary)
        return False, f"{type(error).__name__}: {error}"
    return True, ""


def _load(spec: EngineSpec) -> None:
    module = importlib.import_module(spec.module)
    env = up_shortcuts.get_environment()
    env.credits_stream = None
    if hasattr(module, "register") and spec.up_name not in env.factory.engines:
        module.register()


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
        factory = up_shortcuts.get_environment().factory
        engine_class = factory.engine(spec.up_name)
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
        status = _STATUS.get(result.status, result.status.name.lower()) if result is not None else "error"
        logs = "; ".join(str(m) for m in (result.log_messages or [])[:3]) if result is not None else ""
        connection.send(("done", status, "; ".join(x for x in (note, logs) if x)))
    except Exception as error:  # any engine failure becomes a report, never a crash of the portfolio
        connection.send(("done", "error", f"{type(error).__name__}: {str(error)[:300]}"))


_STATUS = {
    UpStatus.SOLVED_OPTIMALLY: "optimal",
    UpStatus.SOLVED_SATISFICING: "solved",
    UpStatus.UNSOLVABLE_PROVEN: "unsolvable",
    UpStatus.UNSOLVABLE_INCOMPLETELY: "no-plan",
    UpStatus.TIMEOUT: "timeout",
    UpStatus.MEMOUT: "error",
    UpStatus.INTERNAL_ERROR: "error",
    UpStatus.UNSUPPORTED_PROBLEM: "unsupported",
    UpStatus.INTERMEDIATE: "solved",
}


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


# --- validation -----------------------------------------------------------------------------


def validate_plan(problem, plan: TimeTriggeredPlan | SequentialPlan) -> tuple[bool, str]:
    """UP's validator on a plan: (valid, which validator and what it said).

    UP's own time-triggered validator first; Kairos' (VAL-like) validator where that one cannot
    read the problem. A plan UP's validator accepts is also checked for the ``over all`` conditions it
    does not evaluate (:func:`~drake_mapp.activity.engines.checks.unchecked_durative_conditions`).
    UP 1.3's own validator ignores continuous effects (it rejects a correct plan whose battery rises
    during a recharge), so problems with them go to Kairos' validator only.
    """
    try:  # Kairos' validator, when installed, reads what UP's own cannot (continuous effects)
        _load(ENGINES["kairos"])
    except Exception:  # noqa: BLE001 - without it, UP's own validator alone
        pass
    messages = []
    kind = problem.kind
    continuous = kind.has_increase_continuous_effects() or kind.has_decrease_continuous_effects()
    if isinstance(plan, SequentialPlan):
        names = ("sequential_plan_validator", "kairos-val")
    else:
        names = VALIDATORS[1:] if continuous else VALIDATORS
    for name in names:
        if name not in up_shortcuts.get_environment().factory.engines:
            continue
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                with up_shortcuts.PlanValidator(name=name) as validator:
                    result = validator.validate(problem, plan)
        except Exception as error:  # a validator that cannot read this problem: try the next one
            messages.append(f"{name}: {type(error).__name__}")
            continue
        if result.status.name == "VALID":
            skipped = (
                unchecked_durative_conditions(problem, plan, result.trace)
                if name == "up_time_triggered_validator"
                else []
            )
            if skipped:  # UP 1.3 does not evaluate some over-all conditions (plan_checks)
                return False, f"{name} accepted it, but: {'; '.join(skipped[:2])}"
            return True, name
        if result.status.name == "INVALID":
            reason = "; ".join(str(m) for m in (result.log_messages or [])[:2])
            return False, f"{name}: invalid ({result.reason}) {reason}"
        messages.append(f"{name}: {result.status.name.lower()}")
    return False, "no validator could check the plan: " + "; ".join(messages)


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
