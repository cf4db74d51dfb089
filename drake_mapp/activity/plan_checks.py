"""Checks on the plans engines return, before they are trusted: exact times, overlaps, VAL.

Takes a UP ``TimeTriggeredPlan`` (or a schedule) and gives back: the same plan with each start and
duration replaced by the simplest fraction within a tolerance (``1e-6`` s relative by default)
(:func:`snapped_plan`); the equal action instances that overlap in time (:func:`overlapping_instances`,
the blind spot of :mod:`~drake_mapp.activity.pddl_input`'s ``?duration`` rewrite); and VAL's verdict on
the original PDDL files when VAL's ``Validate`` is on PATH (:func:`val_verdict`).

Why: Kairos prints times with 9 decimals, so a load of weight 11 by a hoist of power 9 lasts
``1.222222222`` s, not 11/9 s. UP's validator works in exact fractions and rejects it (the duration is not
the domain's value), and the next action, which the engine started when the load ended, now starts 2e-10 s
before the end and breaks the load's ``over all`` condition. Those plans are correct up to the printing;
the exact plan is what the engine meant. The snapped plan is validated like any other and, if valid, is
the one reported: a plan is never accepted because of the snapping alone.
"""

from __future__ import annotations

from collections.abc import Iterable
from fractions import Fraction
from pathlib import Path

from unified_planning.plans import TimeTriggeredPlan

MAX_DENOMINATOR = 10_000
"""Largest denominator tried: durations such as weight / power of the IPC domains have small ones."""


def simplest_fraction(value: Fraction, *, tolerance: float = 1e-6) -> Fraction:
    """The fraction of smallest denominator (at most MAX_DENOMINATOR) within ``tolerance * max(1, |value|)``."""
    bound = Fraction(tolerance) * max(1, abs(value))
    for denominator in (1, 2, 4, 5, 8, 10, 100, 1000):  # decimals first, as files write them
        candidate = Fraction(round(value * denominator), denominator)
        if abs(candidate - value) <= bound:
            return candidate
    candidate = value.limit_denominator(MAX_DENOMINATOR)
    return candidate if abs(candidate - value) <= bound else value


def snapped_plan(plan: TimeTriggeredPlan, *, tolerance: float = 1e-6) -> TimeTriggeredPlan:
    """The plan with every start and duration at its simplest nearby fraction (see the module docstring)."""
    timed = [
        (
            simplest_fraction(Fraction(start), tolerance=tolerance),
            instance,
            None if duration is None else simplest_fraction(Fraction(duration), tolerance=tolerance),
        )
        for start, instance, duration in plan.timed_actions
    ]
    return TimeTriggeredPlan(timed, plan.environment)


def plan_changed(before: TimeTriggeredPlan, after: TimeTriggeredPlan) -> bool:
    """Whether snapping moved any time."""
    return any(
        (s1, d1) != (s2, d2) for (s1, _, d1), (s2, _, d2) in zip(before.timed_actions, after.timed_actions, strict=True)
    )


def overlapping_instances(plan, captured_actions: Iterable[str]) -> list[str]:
    """Instances of a captured action with equal parameters that overlap in time (the rewrite's one blind spot)."""
    captured = {a.lower() for a in captured_actions}
    spans: dict[tuple, list[tuple[Fraction, Fraction]]] = {}
    for start, instance, duration in getattr(plan, "timed_actions", []):
        if instance.action.name.lower() in captured:
            key = (instance.action.name, tuple(str(p) for p in instance.actual_parameters))
            spans.setdefault(key, []).append((Fraction(start), Fraction(start) + Fraction(duration or 0)))
    found = []
    for (action, parameters), intervals in spans.items():
        intervals.sort()
        if any(later[0] < earlier[1] for earlier, later in zip(intervals, intervals[1:], strict=False)):
            found.append(f"{action}({', '.join(parameters)})")
    return found


def val_verdict(domain: str | Path, problem: str | Path, schedule, *, executable: str = "Validate"):
    """VAL's verdict on a schedule for the ORIGINAL files, when VAL's ``Validate`` is on PATH, else None.

    ``schedule``: ScheduledAction rows (start, duration, action, parameters). Returns (valid, VAL's last
    lines). VAL (https://github.com/KCL-Planning/VAL) is not shipped with this project.
    """
    import shutil
    import subprocess
    import tempfile

    path = shutil.which(executable)
    if path is None:
        return None
    lines = [
        f"{row.start:.9f}: ({' '.join([row.action, *row.parameters])}) [{row.duration:.9f}]" for row in schedule
    ]
    with tempfile.NamedTemporaryFile("w", suffix=".plan", delete=False) as handle:
        handle.write("\n".join(lines) + "\n")
    try:
        run = subprocess.run(
            [path, "-t", "0.001", str(domain), str(problem), handle.name],
            capture_output=True, text=True, timeout=120, check=False,
        )
    finally:
        Path(handle.name).unlink(missing_ok=True)
    output = (run.stdout + run.stderr).strip()
    valid = run.returncode == 0 and "Plan valid" in output
    return valid, " / ".join(output.splitlines()[-3:])
