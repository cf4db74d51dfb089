"""Judging the portfolio's plans: each engine's plans validated, the engine's report written, the best plan ranked.

Takes what the engines returned (:class:`EngineRun`, written by :mod:`~drake_mapp.activity.portfolio.supervisor`:
the plans as rows, the engine's last word, its time) and the problem each engine solved; gives the validated
:class:`~drake_mapp.activity.engines.registry.Candidate` plans with one
:class:`~drake_mapp.activity.engines.registry.EngineReport` per engine (:func:`judge_runs`), and the
:class:`~drake_mapp.activity.schedule.ActivityPlan` of the best candidate (:func:`best_activity_plan`). A plan is
kept only if UP's validator accepts it (its times snapped to exact fractions when the engine printed rounded
decimals) and the caller's check (the mission's independent replay) agrees.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass

from unified_planning.plans import TimeTriggeredPlan

from drake_mapp.activity.engines.checks import exact_plan, plan_changed
from drake_mapp.activity.engines.registry import Candidate, EngineReport, plan_makespan, plan_of
from drake_mapp.activity.engines.validation import validate_plan
from drake_mapp.activity.schedule import ActivityPlan, Replay, ScheduledAction
from drake_mapp.status import ActivityStatus, EngineStatus

__all__ = ["Check", "EngineRun", "best_activity_plan", "gap", "judge_runs", "proven_gap"]

Check = Callable[[str, object], tuple[bool, str]]
"""``check(engine, plan) -> (ok, why)``: a check beyond UP's validator (the mission's replay)."""

_WITHOUT_PLAN = (EngineStatus.TIMEOUT, EngineStatus.ERROR, EngineStatus.NOT_RUN, EngineStatus.STOPPED)
"""An engine's last word that a validated plan overrides: it solved the problem after all."""

_SNAP_TOLERANCES = (1e-6, 1e-4)
"""Times printed as rounded decimals are snapped to exact fractions within these (Kairos prints 9 decimals,
LPG-td 4)."""


@dataclass(frozen=True)
class EngineRun:
    """What one engine did within the budget, before its plans are judged."""

    engine: str
    status: str
    """The engine's last word (an :class:`~drake_mapp.status.EngineStatus` value, or UP's word for it)."""
    message: str
    time_s: float
    found: tuple[tuple[float, list], ...] = ()
    """Each plan it sent: (seconds after its start, the plan as rows)."""


def judge_runs(problems: Mapping[str, object], runs: Sequence[EngineRun], *, check: Check | None = None
               ) -> tuple[list[Candidate], list[EngineReport]]:
    """The validated plans of every run and one report per run, in the order given."""
    candidates, reports = [], []
    for run in runs:
        valid, report = _judge(problems[run.engine], run, check)
        candidates.extend(valid)
        reports.append(report)
    return candidates, reports


def _judge(problem, run: EngineRun, check: Check | None) -> tuple[list[Candidate], EngineReport]:
    valid, validated = [], []
    notes = [run.message] if run.message else []
    for found_s, rows in run.found:
        try:
            plan = plan_of(problem, rows)
        except Exception as error:  # a plan naming what the problem lacks
            notes.append(f"plan not readable: {error}")
            continue
        plan, ok, why = _validated(problem, plan)
        accepted_by = why
        if ok and check is not None:
            ok, why = check(run.engine, plan)
        if ok:
            valid.append(Candidate(run.engine, plan_makespan(plan), plan, found_s))
            if accepted_by not in validated:
                validated.append(accepted_by)
        else:
            notes.append(f"plan rejected: {why}")
    status = run.status
    if run.found and not valid:
        status = EngineStatus.INVALID
    elif valid and status in _WITHOUT_PLAN:
        status = EngineStatus.SOLVED
    best = min(valid, key=lambda c: c.makespan) if valid else None
    notes += [f"valid by {v}" for v in validated if v]
    return valid, EngineReport(engine=run.engine, status=status, time_s=round(run.time_s, 3),
                               makespan=best.makespan if best else None, plans_found=len(run.found),
                               plans_valid=len(valid), first_plan_s=run.found[0][0] if run.found else None,
                               best_plan_s=best.found_s if best else None, message=" | ".join(notes)[:500])


def _validated(problem, plan):
    """(the plan, whether UP's validator accepts it, which validator or why not), the plan's times snapped to
    exact fractions when only that makes it valid."""
    ok, why = validate_plan(problem, plan)
    if ok or not isinstance(plan, TimeTriggeredPlan):
        return plan, ok, why
    for tolerance in _SNAP_TOLERANCES:
        exact = exact_plan(problem, plan, tolerance=tolerance)
        if plan_changed(plan, exact):
            exact_ok, exact_why = validate_plan(problem, exact)
            if exact_ok:
                return exact, True, f"{exact_why} after snapping times to exact fractions"
    return plan, ok, why


def best_activity_plan(candidates: Sequence[Candidate], reports: Sequence[EngineReport],
                       schedule_of: Callable[[Candidate], tuple[ScheduledAction, ...]], *, solve_time_s: float,
                       replay_of: Callable[[tuple[ScheduledAction, ...]], Replay] | None = None,
                       rank: Callable[[Candidate], float] | None = None) -> ActivityPlan:
    """The activity plan of the best candidate: lowest ``rank`` (default: makespan), the first found on a tie;
    'infeasible' without candidates when an engine proved it, else 'unsolved'. A lower bound one engine proved
    holds for every engine's plan, so the plan's gap is taken against the highest."""
    if not candidates:
        unsolvable = any(r.status is EngineStatus.UNSOLVABLE for r in reports)
        return ActivityPlan(status=ActivityStatus.INFEASIBLE if unsolvable else ActivityStatus.UNSOLVED, schedule=(),
                            makespan=math.inf, engine="", reports=tuple(reports), solve_time_s=solve_time_s)
    best = min(candidates, key=lambda c: (rank(c) if rank else c.makespan, c.found_s))
    schedule = schedule_of(best)
    bounds = [r.lower_bound for r in reports if r.lower_bound is not None]
    bound = max(bounds) if bounds else None
    return ActivityPlan(status=ActivityStatus.SOLVED, schedule=schedule, makespan=best.makespan, engine=best.engine,
                        reports=tuple(reports), replay=replay_of(schedule) if replay_of else None,
                        solve_time_s=solve_time_s, objective_value=best.makespan, lower_bound=bound,
                        gap=gap(best.makespan, bound))


def gap(makespan: float | None, bound: float | None) -> float | None:
    """(makespan - lower bound) / makespan, never below 0; None without a bound or a positive makespan."""
    if bound is None or not makespan or makespan <= 0:
        return None
    return max(0.0, (makespan - bound) / makespan)


def proven_gap(reports: Iterable[EngineReport]) -> float | None:
    """The least gap over the engines' validated plans with a proven bound."""
    gaps = [gap(r.makespan, r.lower_bound) for r in reports if r.status.ok]
    return min((g for g in gaps if g is not None), default=None)
