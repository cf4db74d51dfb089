"""The portfolio: engines run within one time budget, the best validated plan kept.

Takes a mission (scenario + path lengths, written as a planning problem by :mod:`drake_mapp.activity.model.problem`)
or any PDDL domain + problem pair, and gives back an :class:`~drake_mapp.activity.schedule.ActivityPlan`:
the validated plan of shortest makespan and an :class:`~drake_mapp.activity.engines.registry.EngineReport` per engine.
The engines themselves (by name, how each runs in its own process) are in
:mod:`drake_mapp.activity.engines.registry`; this module supervises their processes within the budget
(:func:`run_engines`), :mod:`~drake_mapp.activity.portfolio.judge` validates and ranks the plans they return, and
:mod:`~drake_mapp.activity.portfolio.options` holds the options. The in-process engines (the exact search and the
fleet optimiser, :mod:`~drake_mapp.activity.portfolio.in_process`) run first, the UP engines get the rest of the
budget. A mission with several vehicles skips the exact search when
the fleet optimiser is in the portfolio: the exact search tries every assignment, the fleet optimiser decides the
same optimum faster and also weighs the turns at full places.
"""

from __future__ import annotations

import dataclasses
import multiprocessing
import time
from collections.abc import Mapping, Sequence
from multiprocessing.connection import wait
from pathlib import Path
from typing import TYPE_CHECKING

from drake_mapp.activity.airspace import Airspace, FlightExclusion
from drake_mapp.activity.capacity import serialise_places
from drake_mapp.activity.diagnosis import diagnose_mission
from drake_mapp.activity.engines.checks import overlapping_instances
from drake_mapp.activity.engines.registry import (
    GRACE_S,
    IN_PROCESS,
    PDDL_ENGINES,
    Candidate,
    EngineReport,
    end_process_group,
    engine_spec,
    engine_worker,
    import_engines,
    plan_of,
    plan_rows,
    timed_actions,
)
from drake_mapp.activity.engines.validation import validate_plan
from drake_mapp.activity.model.options import MissionModelOptions
from drake_mapp.activity.model.problem import Lengths, MissionModel, build_mission_model
from drake_mapp.activity.portfolio.in_process import FLEET_FIRST, Mission, run_in_process
from drake_mapp.activity.portfolio.judge import Check, EngineRun, best_activity_plan, judge_runs, proven_gap
from drake_mapp.activity.portfolio.options import PortfolioOptions
from drake_mapp.activity.schedule import ActivityPlan, ScheduledAction, replay
from drake_mapp.status import EngineStatus

if TYPE_CHECKING:  # the PDDL reader (UP's, with pyparsing's grammars) is imported by solve_pddl alone
    from drake_mapp.activity.pddl.reader import PddlInput

__all__ = ["plan_activities", "solve_pddl", "run_portfolio", "run_engines"]

_PROOFS = (EngineStatus.OPTIMAL, EngineStatus.UNSOLVABLE)
"""An in-process engine's answer that needs no other engine: the optimum, or that no plan exists."""


class _Processes:
    """The engine processes of one portfolio run: started while the budget and ``max_parallel`` allow, their
    messages received, stopped at the end of the budget or when one proves its plan optimal."""

    def __init__(self, problems: Mapping[str, object], options: PortfolioOptions):
        self.problems, self.options = problems, options
        self.context = multiprocessing.get_context("fork")
        self.deadline = time.monotonic() + options.time_budget_s
        self.pending = list(problems)
        self.running: dict[object, tuple[str, object, float]] = {}
        """Per receiving end of an engine's pipe: (engine, process, its start)."""
        self.found: dict[str, list[tuple[float, list]]] = {name: [] for name in problems}
        self.final: dict[str, tuple[str, str, float]] = {}
        """Per engine: (its last word, the message, seconds it ran)."""

    def run(self) -> list[EngineRun]:
        """Run every engine within the budget: what each did, in the order given."""
        while self.pending or self.running:
            self.start()
            if not self.running:
                break
            self.receive()
            if time.monotonic() > self.deadline + GRACE_S:
                self.stop_all(EngineStatus.TIMEOUT, "stopped at the end of the budget")
        runs = []
        for name in self.problems:
            status, message, spent = self.final.get(name, (EngineStatus.NOT_RUN,
                                                           "the budget was spent before it started", 0.0))
            runs.append(EngineRun(engine=name, status=status, message=message, time_s=spent,
                                  found=tuple(self.found[name])))
        return runs

    def start(self) -> None:
        """Start pending engines while a process slot is free and the budget lasts."""
        while (self.pending and len(self.running) < max(1, self.options.max_parallel)
               and time.monotonic() < self.deadline - 0.05):
            name = self.pending.pop(0)
            receiver, sender = self.context.Pipe(duplex=False)
            process = self.context.Process(target=engine_worker, daemon=True, args=(
                engine_spec(name), self.problems[name], max(0.1, self.deadline - time.monotonic()), sender))
            process.start()
            sender.close()
            self.running[receiver] = (name, process, time.monotonic())

    def receive(self) -> None:
        """Read every message ready: a plan is kept, a last word ends the engine's process."""
        for receiver in wait(list(self.running), timeout=0.1):
            name, process, started = self.running[receiver]
            try:
                message = receiver.recv()
            except (EOFError, OSError):
                self.final.setdefault(name, (EngineStatus.ERROR, f"engine process ended (exit code "
                                             f"{process.exitcode})", time.monotonic() - started))
                message = None
            if message is not None and message[0] == "plan":
                self.found[name].append((message[1], message[2]))
                continue
            if message is not None:
                self.final[name] = (message[1], message[2], time.monotonic() - started)
            del self.running[receiver]
            end_process_group(process)
            if self.options.stop_when_optimal and self.final.get(name, ("",))[0] == EngineStatus.OPTIMAL:
                self.pending.clear()
                self.stop_all(EngineStatus.STOPPED, f"{name} proved its plan optimal")

    def stop_all(self, status: EngineStatus, why: str) -> None:
        """End every running engine's process group, recording ``status`` for those without a last word."""
        for receiver, (name, process, started) in list(self.running.items()):
            end_process_group(process)
            self.final.setdefault(name, (status, why, time.monotonic() - started))
            del self.running[receiver]


def run_engines(problems: Mapping[str, object], *, options: PortfolioOptions | None = None) -> list[EngineRun]:
    """Run each engine on its problem (engine name -> UP problem), each in its own process, within the budget;
    what each did (its plans unjudged), in the order given. The engines' packages are imported here first, so
    that every engine's process starts with them."""
    import_engines(list(problems))
    return _Processes(problems, options or PortfolioOptions()).run()


def run_portfolio(problems: Mapping[str, object], *, options: PortfolioOptions | None = None,
                  check: Check | None = None) -> tuple[list[Candidate], list[EngineReport]]:
    """Run each engine on its problem (engine name -> UP problem) within the budget and judge its plans.

    ``check(engine, plan) -> (ok, message)`` adds a check beyond UP's validator (the replay).
    Returns the validated plans and one report per engine, in the order given.
    """
    return judge_runs(problems, run_engines(problems, options=options), check=check)


def plan_activities(
    scenario,
    lengths: Lengths,
    *,
    energies: Lengths | None = None,
    options: PortfolioOptions | None = None,
    airspace: Airspace | Sequence[FlightExclusion] | None = None,
) -> ActivityPlan:
    """Plan a scenario's mission with the portfolio.

    Each engine gets the model variant it can read (``ENGINES[name].model``), built when an engine first
    needs it and shared by the engines reading the same variant; every returned plan has passed UP's validator
    and the independent replay. The 'reference' engine (exact) runs first, in this process, for at most half the
    budget; when it proves the optimum and ``stop_when_optimal`` is set, the UP engines are not started.
    ``airspace`` (:class:`~drake_mapp.activity.airspace.Airspace`: flights two vehicles may not fly at some
    relative times) reaches the in-process engines only (the exact search and the fleet optimiser schedule around
    it); the UP engines' plans ignore it.

    Raises:
        InfeasibleMission: the data shows the mission cannot be done (before any engine runs).
    """
    run = _MissionRun(scenario, lengths, energies, options or PortfolioOptions(), airspace)
    run.run_in_process()
    stop = run.why_not_up_engines()
    if stop is not None:
        run.reports.update({n: EngineReport(n, EngineStatus.NOT_RUN, 0.0, message=stop) for n in run.up_engines})
    elif run.up_engines:
        run.run_up_engines()
    return run.best()


class _MissionRun:
    """One :func:`plan_activities` call: its engines' model variants (each built when an engine first needs it,
    once), the plans found so far and a report per engine, in the steps the portfolio takes them."""

    def __init__(self, scenario, lengths: Lengths, energies: Lengths | None, options: PortfolioOptions,
                 airspace: Airspace | Sequence[FlightExclusion] | None):
        self.scenario, self.lengths, self.energies = scenario, lengths, energies
        self.options, self.airspace = options, airspace
        self.started = time.monotonic()
        self.names = [engine_spec(name).name for name in options.engines]
        self.up_engines = [n for n in self.names if n not in IN_PROCESS]
        diagnose_mission(scenario, lengths, energies=energies)
        self.built: dict[MissionModelOptions, MissionModel] = {}
        self.candidates: list[Candidate] = []
        self.reports: dict[str, EngineReport] = {}

    def left_s(self) -> float:
        return self.options.time_budget_s - (time.monotonic() - self.started)

    def model_of(self, name: str) -> MissionModel:
        """The model variant engine ``name`` reads, built when an engine first needs it (engines that are not
        run need none), once per variant (engines reading the same variant share it)."""
        variant = engine_spec(name).model
        if variant not in self.built:
            self.built[variant] = build_mission_model(self.scenario, self.lengths, energies=self.energies,
                                                      options=variant, diagnose=False)
        return self.built[variant]

    def replay(self, schedule):
        return replay(self.scenario, schedule, self.lengths, energies=self.energies)

    def check(self, name: str, plan) -> tuple[bool, str]:
        """The independent replay of engine ``name``'s plan, beyond UP's validator."""
        result = self.replay(self.model_of(name).schedule_from_plan(plan))
        return result.ok, "; ".join(result.violations[:3])

    def run_in_process(self) -> None:
        """The exact search and the fleet optimiser, in this process, each for at most half the time left;
        none once another proved the answer, and not the exact search on a fleet the fleet optimiser takes."""
        mission = Mission(scenario=self.scenario, lengths=self.lengths, energies=self.energies,
                          airspace=self.airspace)
        for name in [n for n in IN_PROCESS if n in self.names]:
            if any(r.status in _PROOFS for r in self.reports.values()):
                self.reports[name] = EngineReport(name, EngineStatus.NOT_RUN, 0.0,
                                                  message="an exact engine already proved the answer")
            elif name == "reference" and len(self.scenario.vehicles) > 1 and "fleet" in self.names:
                self.reports[name] = EngineReport(name, EngineStatus.NOT_RUN, 0.0, message=FLEET_FIRST)
            else:
                candidate, self.reports[name] = run_in_process(name, mission, self.model_of(name),
                                                               time_limit_s=self.left_s() / 2, check=self.check)
                self.candidates += [candidate] if candidate else []

    def why_not_up_engines(self) -> str | None:
        """Why the UP engines are not started (a proof, or a plan proven close enough), or None."""
        if not self.options.stop_when_optimal:
            return None
        if any(r.status in _PROOFS for r in self.reports.values()):
            return "an exact engine proved " + ("the optimum" if self.candidates else "that no plan exists")
        gap = proven_gap(self.reports.values())
        if gap is not None and gap <= self.options.stop_within_gap:
            return (f"a plan is proven within {gap:.1%} of the optimum (PortfolioOptions.stop_within_gap "
                    f"{self.options.stop_within_gap:g}; 0 runs the UP engines until a proof)")
        return None

    def run_up_engines(self) -> None:
        """The UP engines, each in its own process, for the time left."""
        found, ran = run_portfolio(
            {n: self.model_of(n).problem for n in self.up_engines},
            options=dataclasses.replace(self.options, time_budget_s=max(0.1, self.left_s())),
            check=self.check,
        )
        self.candidates += found
        self.reports.update({r.engine: r for r in ran})

    def schedule_of(self, candidate: Candidate):
        return self.model_of(candidate.engine).schedule_from_plan(candidate.plan)

    def rank(self, candidate: Candidate) -> float:
        """A plan's makespan once it waits for the exclusions (as a UP engine's plan will, post hoc)."""
        return serialise_places(self.scenario, self.schedule_of(candidate), airspace=self.airspace).makespan

    def best(self) -> ActivityPlan:
        return best_activity_plan(self.candidates, [self.reports[n] for n in self.names], self.schedule_of,
                                  solve_time_s=time.monotonic() - self.started, replay_of=self.replay,
                                  rank=self.rank if self.airspace else None)


def solve_pddl(
    domain: str | Path,
    problem: str | Path,
    *,
    options: PortfolioOptions | None = None,
    pddl: PddlInput | None = None,
) -> ActivityPlan:
    """Solve any PDDL domain + problem pair with the same portfolio.

    The pair is read by :func:`~drake_mapp.activity.pddl.reader.read_pddl` (UP's reader, after the
    equivalent rewrites of IPC constructs it cannot read), unless ``pddl`` gives what it read already
    (the CLI does, to print the route). The schedule's actions and parameters carry the PDDL names. No
    replay (there is no scenario); every plan is checked by UP's validator (times snapped to exact
    fractions when the engine printed rounded decimals). When the rewrite stored a ``?duration``,
    engines plan on ``pddl.planning_variant`` and each plan must also be valid on the exact rewrite,
    with no overlapping equal instances; an engine's "unsolvable" on the variant becomes 'no-plan'. When
    ``pddl.grounded`` holds a problem (a goal that needs few of the ground actions), the engines whose spec says
    ``grounded`` plan on it, and each of their plans, mapped back to the lifted actions, must be valid on the
    problem read.
    A classical (non-temporal) problem's plan comes back with step i at time i, duration 0, and its
    length as ``makespan``.

    Raises:
        PddlInputError: the pair cannot be read (the message names the construct and the reader's error).
    """
    options = options or PortfolioOptions(engines=PDDL_ENGINES)
    started = time.monotonic()
    from drake_mapp.activity.pddl.reader import read_pddl

    run = _PddlRun.of(pddl or read_pddl(domain, problem), options.engines)
    candidates, reports = (
        run_portfolio(run.problems, options=options, check=run.check if run.checked else None)
        if run.problems
        else ([], [])
    )
    return best_activity_plan(candidates, run.verdicts(reports, options.engines), run.schedule_of,
                              solve_time_s=time.monotonic() - started)


@dataclasses.dataclass(frozen=True)
class _PddlRun:
    """What :func:`solve_pddl` gives each engine to plan on, and how its plans are mapped back and judged."""

    pddl: PddlInput
    problems: Mapping[str, object]  # engine name -> the problem it plans on
    grounded: object | None  # pddl.grounded[0] when an engine plans on the grounded problem

    @classmethod
    def of(cls, pddl: PddlInput, engines: Sequence[str]) -> _PddlRun:
        names = [engine_spec(n).name for n in engines if engine_spec(n).name not in IN_PROCESS]
        grounded = pddl.grounded[0] if any(engine_spec(n).grounded for n in names) else None
        planned = pddl.planning_variant or pddl.problem
        problems = {n: grounded.problem if grounded and engine_spec(n).grounded else planned for n in names}
        return cls(pddl, problems, grounded)

    @property
    def planned(self):
        return self.pddl.planning_variant or self.pddl.problem

    @property
    def checked(self) -> bool:
        return bool(self.pddl.captured_actions) or self.grounded is not None

    def lifted(self, name: str, plan):
        return self.grounded.lifted_plan(plan) if self.problems[name] is not self.planned else plan

    def check(self, name: str, plan) -> tuple[bool, str]:
        parsed = self.pddl.problem
        if self.problems[name] is parsed:  # validated on it already
            return True, ""
        plan = self.lifted(name, plan)
        overlaps = overlapping_instances(plan, self.pddl.captured_actions)
        if overlaps:
            return False, (
                f"equal instances overlap in time ({', '.join(overlaps[:3])}): the ?duration rewrite cannot judge it"
            )
        exact = plan_of(parsed, plan_rows(plan))  # the same plan, on the exact rewrite
        ok, why = validate_plan(parsed, exact)
        return ok, "" if ok else f"valid as planned, not on the problem read: {why}"

    def verdicts(self, reports: Sequence[EngineReport], engines: Sequence[str]) -> list[EngineReport]:
        """The engines' reports as the problem read judges them, the in-process engines' first."""
        if self.pddl.planning_variant is not None:  # a proof on the variant is no proof on the problem
            reports = [
                dataclasses.replace(r, status=EngineStatus.NO_PLAN,
                                    message=f"unsolvable only as planned (variant); {r.message}")
                if r.status is EngineStatus.UNSOLVABLE
                else r
                for r in reports
            ]
        asked = [engine_spec(e).name for e in engines]
        return [
            EngineReport(name, EngineStatus.UNSUPPORTED, 0.0, message="needs a scenario, not PDDL")
            for name in IN_PROCESS if name in asked
        ] + list(reports)

    def schedule_of(self, candidate) -> tuple[ScheduledAction, ...]:
        return tuple(
            sorted(
                (
                    ScheduledAction(
                        start=float(s),
                        duration=float(d or 0),
                        action=self.pddl.original_action(a.action.name),
                        parameters=tuple(str(p) for p in a.actual_parameters),
                    )
                    for s, a, d in timed_actions(self.lifted(candidate.engine, candidate.plan))
                ),
                key=lambda x: x.start,
            )
        )
