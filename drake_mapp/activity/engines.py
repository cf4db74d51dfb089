"""Planning engines by name, and a portfolio that runs them within one time budget.

Takes a mission (scenario + path lengths, written as a planning problem by
:mod:`drake_mapp.activity.model`) or any PDDL domain + problem pair, and gives back an
:class:`~drake_mapp.activity.schedule.ActivityPlan`: the validated plan of shortest makespan and an
:class:`EngineReport` per engine.

Every engine runs in its own forked process and process group (so it can be stopped with whatever it
started, and so two of them use both cores); anytime engines send each improved plan as they find it,
so the best plan so far survives the end of the budget. Each plan is checked with UP's validator on
the problem the engine solved and, for missions, by the independent :func:`~drake_mapp.activity.schedule.replay`;
only plans that pass are kept. Engines whose package is not installed are reported ``unavailable``.

Engines: 'reference' is this project's exact search (:mod:`drake_mapp.activity.reference`, run in
this process, first), 'fleet' its fleet optimiser (:mod:`drake_mapp.activity.fleet`, in this process,
next: a proven lower bound and gap, carried into the plan); the others are UP engines. Measured on the paper mission
(``benchmarks/bench_planners.py``): Kairos (anytime, planner-chosen recharge) finds a first plan in
~0.2 s and its best in ~3-5 s; Tamer solves only with fixed recharge durations and no metric, in
~1-4 s; Aries reads only the integer variant and times out; ENHSP has no durative actions;
up-nextflap ships a Python 3.10-only binary. LPG-td (up-lpg's binary, read back by
:mod:`drake_mapp.activity.lpg_engine`) adds coverage on IPC temporal domains (``benchmarks/bench_ipc.py``),
so PDDL pairs get :data:`PDDL_ENGINES`.
"""

from __future__ import annotations

import dataclasses
import importlib
import math
import multiprocessing
import os
import signal
import time
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from multiprocessing.connection import wait
from pathlib import Path

import unified_planning.shortcuts as up_shortcuts
from unified_planning.engines import PlanGenerationResultStatus as UpStatus
from unified_planning.plans import ActionInstance, SequentialPlan, TimeTriggeredPlan

from drake_mapp.activity.model import Lengths, MissionModel, MissionModelOptions, build_mission_model
from drake_mapp.activity.pddl_input import PddlInput, read_pddl
from drake_mapp.activity.plan_checks import (
    exact_plan,
    overlapping_instances,
    plan_changed,
    unchecked_durative_conditions,
)
from drake_mapp.activity.schedule import ActivityPlan, ScheduledAction, replay
from drake_mapp.exceptions import DrakeMappError
from drake_mapp.status import EngineStatus

_GRACE_S = 2.0
"""Seconds an engine may overrun the budget before its process group is killed."""


@dataclass(frozen=True)
class EngineSpec:
    """How to run one engine: its UP name, the package that provides it and the model variant it can read."""

    name: str
    up_name: str
    module: str
    model: MissionModelOptions
    anytime: bool = False
    params: Mapping[str, object] = field(default_factory=dict)


ENGINES: dict[str, EngineSpec] = {
    # this project's exact search (drake_mapp.activity.reference), run in this process, first
    "reference": EngineSpec("reference", "", "drake_mapp.activity.reference", MissionModelOptions()),
    # the fleet optimiser (drake_mapp.activity.fleet): proven bound and gap, run in this process after 'reference'
    "fleet": EngineSpec("fleet", "", "drake_mapp.activity.fleet", MissionModelOptions()),
    "kairos": EngineSpec("kairos", "kairos", "up_kairos", MissionModelOptions(), anytime=True),
    "tamer": EngineSpec(
        "tamer", "tamer", "up_tamer", MissionModelOptions(recharge="fixed", stations="fluent", metric=False)
    ),
    "aries": EngineSpec(
        "aries", "aries", "up_aries", MissionModelOptions(recharge="fixed", durations="table", integer_units=True)
    ),
    "nextflap": EngineSpec("nextflap", "nextflap", "up_nextflap", MissionModelOptions(recharge="full")),
    # LPG-td through up-lpg's binary, with a plan reader that understands its temporal plans
    "lpg": EngineSpec("lpg", "lpg-td", "drake_mapp.activity.lpg_engine", MissionModelOptions(recharge="full")),
    "enhsp": EngineSpec("enhsp", "enhsp", "up_enhsp", MissionModelOptions(recharge="full")),
}
"""Known engines. Names may also be given with the package prefix (``up-kairos``)."""

IN_PROCESS = ("reference", "fleet")
"""Engines of this project, run in this process, in this order, before the UP engines."""
DEFAULT_ENGINES = ("reference", "fleet", "kairos", "tamer")
"""Measured (benchmarks/bench_planners.py): the exact search proves the optimum of the paper mission in
~0.05 s (Kairos is 0.7-0.8 % above it after 20 s, Tamer 32 %), and of a 2-vehicle, 5-package mission in
~1.3 s (591 s, where Kairos returns 2031 s in 15 s). Kairos (anytime) and Tamer (fixed recharges) run
when the exact search cannot finish in half the budget. The fleet optimiser (benchmarks/bench_fleet.py)
runs when the exact search gives up or cannot prove its fleet plan (vehicles taking turns at a station): it
proves 3 vehicles x 8 packages optimal in 2-8 s where the exact search and both UP engines return nothing
in 10 s, and proves the 2-quadcopter, 5-package mission (591 s) in ~0.2 s."""
PDDL_ENGINES = ("kairos", "lpg", "tamer")
"""solve_pddl's default (measured on the IPC-2002 temporal domains, benchmarks/bench_ipc.py): Kairos
solves most; LPG-td (the ``lpg`` extra) the depots problems where Kairos times out; Tamer only
domains without type hierarchies (up-tamer 1.1.6 rejects an object of a subtype as a parameter)."""
VALIDATORS = ("up_time_triggered_validator", "kairos-val")


def engine_spec(name: str) -> EngineSpec:
    key = name.lower().removeprefix("up-").removeprefix("up_")
    if key not in ENGINES:
        raise DrakeMappError(f"unknown planning engine {name!r}; known: {', '.join(ENGINES)}")
    return ENGINES[key]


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


@dataclass(frozen=True, kw_only=True)
class PortfolioOptions:
    """Which engines run, and for how long."""

    engines: tuple[str, ...] = DEFAULT_ENGINES
    """Engine names (see ENGINES), started in this order."""
    time_budget_s: float = 10.0
    """Wall-clock seconds for the whole portfolio; anytime engines improve until then."""
    max_parallel: int = 2
    """Engines running at once (one per core)."""
    stop_when_optimal: bool = True
    """Stop every engine once one proves its plan optimal."""

    def __post_init__(self):
        if not self.engines:
            raise ValueError(f"name at least one engine; known: {', '.join(ENGINES)}")
        for name in self.engines:
            engine_spec(name)  # an unknown name raises, listing the known ones
        if not self.time_budget_s > 0:
            raise ValueError(f"time_budget_s must be a positive number of seconds, not {self.time_budget_s!r}")
        if self.max_parallel < 1:
            raise ValueError(f"max_parallel must be at least 1, not {self.max_parallel!r}")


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
class _Candidate:
    engine: str
    makespan: float
    plan: TimeTriggeredPlan
    found_s: float


# --- the engine process ---------------------------------------------------------------------


def _timed(plan) -> list[tuple[Fraction, ActionInstance, Fraction | None]]:
    """(start, action, duration) of a time-triggered plan; a sequential plan's steps at 0, 1, 2, ..."""
    if isinstance(plan, SequentialPlan):
        return [(Fraction(i), instance, None) for i, instance in enumerate(plan.actions)]
    return list(plan.timed_actions)


def _rows(plan) -> tuple[bool, list[tuple[str, str, list[str], str | None]]]:
    """A plan as plain data (sent from the engine's process): (sequential?, rows)."""
    return isinstance(plan, SequentialPlan), [
        (
            str(start),
            instance.action.name,
            [str(p) for p in instance.actual_parameters],
            None if duration is None else str(duration),
        )
        for start, instance, duration in _timed(plan)
    ]


def _worker(spec: EngineSpec, problem, timeout: float, connection) -> None:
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
                        connection.send(("plan", time.monotonic() - started, _rows(result.plan)))
        else:
            with up_shortcuts.OneshotPlanner(name=spec.up_name, params=dict(spec.params)) as planner:
                result = planner.solve(problem, timeout=timeout)
            if result.plan is not None:
                connection.send(("plan", time.monotonic() - started, _rows(result.plan)))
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


def _end_group(process) -> None:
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
    does not evaluate (:func:`~drake_mapp.activity.plan_checks.unchecked_durative_conditions`).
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


def _makespan(plan) -> float:
    """The end of the last action (a sequential plan: its number of steps)."""
    if isinstance(plan, SequentialPlan):
        return float(len(plan.actions))
    return max((float(start) + float(duration or 0) for start, _, duration in plan.timed_actions), default=0.0)


def _plan_of(problem, data):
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


# --- the portfolio --------------------------------------------------------------------------


def run_portfolio(
    problems: Mapping[str, object], *, options: PortfolioOptions | None = None, check=None
) -> tuple[list[_Candidate], list[EngineReport]]:
    """Run each engine on its problem (engine name -> UP problem) within the budget.

    ``check(engine, plan) -> (ok, message)`` adds a check beyond UP's validator (the replay).
    Returns the validated plans and one report per engine, in the order given.
    """
    options = options or PortfolioOptions()
    context = multiprocessing.get_context("fork")
    t0 = time.monotonic()
    deadline = t0 + options.time_budget_s
    pending = list(problems)
    running: dict[object, tuple[str, object, float]] = {}
    found: dict[str, list[tuple[float, list]]] = {name: [] for name in problems}
    final: dict[str, tuple[str, str, float]] = {}
    while pending or running:
        while pending and len(running) < max(1, options.max_parallel) and time.monotonic() < deadline - 0.05:
            name = pending.pop(0)
            receiver, sender = context.Pipe(duplex=False)
            process = context.Process(
                target=_worker,
                daemon=True,
                args=(engine_spec(name), problems[name], max(0.1, deadline - time.monotonic()), sender),
            )
            process.start()
            sender.close()
            running[receiver] = (name, process, time.monotonic())
        if not running:
            break
        for receiver in wait(list(running), timeout=0.1):
            name, process, started = running[receiver]
            try:
                message = receiver.recv()
            except (EOFError, OSError):
                code = process.exitcode
                final.setdefault(
                    name, ("error", f"engine process ended (exit code {code})", time.monotonic() - started)
                )
                message = None
            if message is not None and message[0] == "plan":
                found[name].append((message[1], message[2]))
                continue
            if message is not None:
                final[name] = (message[1], message[2], time.monotonic() - started)
            del running[receiver]
            _end_group(process)
            if options.stop_when_optimal and final.get(name, ("",))[0] == "optimal":
                pending.clear()
                for other, (other_name, other_process, other_started) in list(running.items()):
                    _end_group(other_process)
                    final.setdefault(
                        other_name,
                        ("stopped", f"{name} proved its plan optimal", time.monotonic() - other_started),
                    )
                    del running[other]
        if time.monotonic() > deadline + _GRACE_S:
            for receiver, (name, process, started) in list(running.items()):
                _end_group(process)
                final.setdefault(name, ("timeout", "stopped at the end of the budget", time.monotonic() - started))
                del running[receiver]
    candidates, reports = [], []
    for name in problems:
        status, message, spent = final.get(name, ("not-run", "the budget was spent before it started", 0.0))
        valid, validated = [], []
        notes = [message] if message else []
        for found_s, rows in found[name]:
            try:
                plan = _plan_of(problems[name], rows)
            except Exception as error:  # a plan naming what the problem lacks
                notes.append(f"plan not readable: {error}")
                continue
            ok, why = validate_plan(problems[name], plan)
            if not ok and isinstance(plan, TimeTriggeredPlan):  # times printed as rounded decimals?
                for tolerance in (1e-6, 1e-4):  # Kairos prints 9 decimals, LPG-td 4
                    exact = exact_plan(problems[name], plan, tolerance=tolerance)
                    if plan_changed(plan, exact):
                        exact_ok, exact_why = validate_plan(problems[name], exact)
                        if exact_ok:
                            plan, ok, why = exact, True, f"{exact_why} after snapping times to exact fractions"
                            break
            accepted_by = why
            if ok and check is not None:
                ok, why = check(name, plan)
            if ok:
                valid.append(_Candidate(name, _makespan(plan), plan, found_s))
                if accepted_by not in validated:
                    validated.append(accepted_by)
            else:
                notes.append(f"plan rejected: {why}")
        if found[name] and not valid:
            status = "invalid"
        elif valid and status in ("timeout", "error", "not-run", "stopped"):
            status = "solved"
        best = min(valid, key=lambda c: c.makespan) if valid else None
        notes += [f"valid by {v}" for v in validated if v]
        candidates.extend(valid)
        reports.append(
            EngineReport(
                engine=name,
                status=status,
                time_s=round(spent, 3),
                makespan=best.makespan if best else None,
                plans_found=len(found[name]),
                plans_valid=len(valid),
                first_plan_s=found[name][0][0] if found[name] else None,
                best_plan_s=best.found_s if best else None,
                message=" | ".join(notes)[:500],
            )
        )
    return candidates, reports


def _activity_plan(candidates, reports, schedule_of, started: float, replay_of=None) -> ActivityPlan:
    elapsed = time.monotonic() - started
    if not candidates:
        status = "infeasible" if any(r.status == "unsolvable" for r in reports) else "unsolved"
        return ActivityPlan(
            status=status,
            schedule=(),
            makespan=math.inf,
            engine="",
            reports=tuple(reports),
            solve_time_s=elapsed,
        )
    best = min(candidates, key=lambda c: (c.makespan, c.found_s))
    schedule = schedule_of(best)
    # a bound one engine proved holds for every engine's plan (the fleet optimiser's, or an exact optimum)
    bounds = [r.lower_bound for r in reports if getattr(r, "lower_bound", None) is not None]
    bound = max(bounds) if bounds else None
    return ActivityPlan(
        status="solved",
        schedule=schedule,
        makespan=best.makespan,
        engine=best.engine,
        reports=tuple(reports),
        replay=replay_of(schedule) if replay_of else None,
        solve_time_s=elapsed,
        objective_value=best.makespan,
        lower_bound=bound,
        gap=None if bound is None or best.makespan <= 0 else max(0.0, (best.makespan - bound) / best.makespan),
    )


def plan_activities(
    scenario, lengths: Lengths, *, energies: Lengths | None = None, options: PortfolioOptions | None = None
) -> ActivityPlan:
    """Plan a scenario's mission with the portfolio.

    Each engine gets the model variant it can read (``ENGINES[name].model``); every returned plan has
    passed UP's validator and the independent replay. The 'reference' engine (exact) runs first, in
    this process, for at most half the budget; when it proves the optimum and ``stop_when_optimal`` is
    set, the UP engines are not started.

    Raises:
        InfeasibleMission: the data shows the mission cannot be done (before any engine runs).
    """
    options = options or PortfolioOptions()
    started = time.monotonic()
    names = [engine_spec(name).name for name in options.engines]
    models: dict[str, MissionModel] = {}
    for index, name in enumerate(names):
        models[name] = build_mission_model(
            scenario, lengths, energies=energies, options=engine_spec(name).model, diagnose=index == 0
        )

    def check(name, plan):
        result = replay(scenario, models[name].schedule_from_plan(plan), lengths, energies=energies)
        return result.ok, "; ".join(result.violations[:3])

    candidates, reports = [], {}
    for name in [n for n in IN_PROCESS if n in models]:
        if any(r.status in ("optimal", "unsolvable") for r in reports.values()):
            reports[name] = EngineReport(name, "not-run", 0.0, message="an exact engine already proved the answer")
            continue
        left = options.time_budget_s - (time.monotonic() - started)
        candidate, reports[name] = _run_in_process(name, scenario, lengths, energies, models[name], left / 2, check)
        candidates += [candidate] if candidate else []
    engines = [n for n in names if n not in IN_PROCESS]
    proved = any(r.status in ("optimal", "unsolvable") for r in reports.values())
    if proved and options.stop_when_optimal:
        why = "an exact engine proved " + ("the optimum" if candidates else "that no plan exists")
        reports.update({n: EngineReport(n, "not-run", 0.0, message=why) for n in engines})
    elif engines:
        left = max(0.1, options.time_budget_s - (time.monotonic() - started))
        found, ran = run_portfolio(
            {n: models[n].problem for n in engines},
            options=dataclasses.replace(options, time_budget_s=left),
            check=check,
        )
        candidates += found
        reports.update({r.engine: r for r in ran})
    return _activity_plan(
        candidates,
        [reports[n] for n in names],
        lambda c: models[c.engine].schedule_from_plan(c.plan),
        started,
        lambda s: replay(scenario, s, lengths, energies=energies),
    )


def _run_in_process(name, scenario, lengths, energies, model, time_limit_s, check):
    """The exact search or the fleet optimiser as a portfolio member: (candidate or None, report)."""
    from drake_mapp.activity.fleet import FleetOptions, optimise_fleet
    from drake_mapp.activity.reference import optimal_plan

    started = time.monotonic()
    limit = max(0.1, time_limit_s)
    try:
        if name == "fleet":
            result = optimise_fleet(scenario, lengths, energies=energies, options=FleetOptions(time_limit_s=limit))
        else:
            result = optimal_plan(scenario, lengths, energies=energies, epsilon=0.001, time_limit_s=limit)
    except DrakeMappError as error:
        return None, EngineReport(name, "timeout", time.monotonic() - started, message=str(error))
    spent = time.monotonic() - started
    bound = "" if result.lower_bound is None else f"; lower bound {result.lower_bound:.6g}, gap {result.gap:.2%}"
    if result.status == "infeasible":
        return None, EngineReport(name, "unsolvable", spent, message="exhaustive search found no plan")
    if result.status not in ("optimal", "solved"):
        why = result.reports[0].stopped_because if result.reports else result.status
        return None, EngineReport(name, "timeout", spent, message=f"no plan: {why}")
    plan = model.plan_from_schedule(result.schedule)
    ok, why = validate_plan(model.problem, plan)
    if ok:
        ok, why = check(name, plan)
    if not ok:
        return None, EngineReport(name, "invalid", spent, plans_found=1, message=f"plan rejected: {why}")
    note = "optimal up to the 0.001 s separation between actions" if result.status == "optimal" else "not proved"
    if result.status != "optimal" and result.reports and hasattr(result.reports[0], "stopped_because"):
        note = result.reports[0].stopped_because
    return _Candidate(name, result.makespan, plan, spent), EngineReport(
        name,
        result.status,
        round(spent, 3),
        result.makespan,
        1,
        1,
        spent,
        spent,
        note + bound,
        lower_bound=result.lower_bound,
    )


def solve_pddl(
    domain: str | Path,
    problem: str | Path,
    *,
    options: PortfolioOptions | None = None,
    pddl: PddlInput | None = None,
) -> ActivityPlan:
    """Solve any PDDL domain + problem pair with the same portfolio.

    The pair is read by :func:`~drake_mapp.activity.pddl_input.read_pddl` (UP's reader, after the
    equivalent rewrites of IPC constructs it cannot read), unless ``pddl`` gives what it read already
    (the CLI does, to print the route). The schedule's actions and parameters carry the PDDL names. No
    replay (there is no scenario); every plan is checked by UP's validator (times snapped to exact
    fractions when the engine printed rounded decimals). When the rewrite stored a ``?duration``,
    engines plan on ``pddl.planning_variant`` and each plan must also be valid on the exact rewrite,
    with no overlapping equal instances; an engine's "unsolvable" on the variant becomes 'no-plan'.
    A classical (non-temporal) problem's plan comes back with step i at time i, duration 0, and its
    length as ``makespan``.

    Raises:
        PddlInputError: the pair cannot be read (the message names the construct and the reader's error).
    """
    options = options or PortfolioOptions(engines=PDDL_ENGINES)
    started = time.monotonic()
    pddl = pddl or read_pddl(domain, problem)
    parsed = pddl.problem
    names = [engine_spec(n).name for n in options.engines if engine_spec(n).name not in IN_PROCESS]

    planned = pddl.planning_variant or parsed

    def check(name, plan):
        overlaps = overlapping_instances(plan, pddl.captured_actions)
        if overlaps:
            return False, (
                f"equal instances overlap in time ({', '.join(overlaps[:3])}): the ?duration rewrite cannot judge it"
            )
        exact = _plan_of(parsed, _rows(plan))  # the same plan, on the exact rewrite
        ok, why = validate_plan(parsed, exact)
        return ok, "" if ok else f"valid on the planning variant, not on the exact rewrite: {why}"

    candidates, reports = (
        run_portfolio({n: planned for n in names}, options=options, check=check if pddl.captured_actions else None)
        if names
        else ([], [])
    )
    if pddl.planning_variant is not None:  # a proof on the variant is no proof on the problem
        reports = [
            dataclasses.replace(r, status="no-plan", message=f"unsolvable only as planned (variant); {r.message}")
            if r.status == "unsolvable"
            else r
            for r in reports
        ]
    for name in reversed([n for n in IN_PROCESS if n in [engine_spec(e).name for e in options.engines]]):
        reports.insert(0, EngineReport(name, "unsupported", 0.0, message="needs a scenario, not PDDL"))

    def schedule_of(candidate):
        return tuple(
            sorted(
                (
                    ScheduledAction(
                        start=float(s),
                        duration=float(d or 0),
                        action=a.action.name,
                        parameters=tuple(str(p) for p in a.actual_parameters),
                    )
                    for s, a, d in _timed(candidate.plan)
                ),
                key=lambda x: x.start,
            )
        )

    return _activity_plan(candidates, reports, schedule_of, started)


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
