"""The in-process engines of the portfolio: the exact search and the fleet optimiser, each as one member.

Takes an engine name (``"reference"``: :func:`~drake_mapp.activity.exact.search.optimal_plan`; ``"fleet"``:
:func:`~drake_mapp.activity.fleet.optimiser.optimise_fleet`), the :class:`Mission` (scenario, path lengths,
optionally the energy table and an airspace of flight exclusions), its planning model, a time limit and the
portfolio's replay check; gives a :class:`~drake_mapp.activity.engines.registry.Candidate` (its schedule written as
a plan of the model, validated by UP and replayed) or None, with an
:class:`~drake_mapp.activity.engines.registry.EngineReport` carrying the proven lower bound. :data:`FLEET_FIRST`
says why a fleet skips the exact search when the fleet optimiser runs.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass

from drake_mapp.activity.airspace import Airspace, FlightExclusion
from drake_mapp.activity.engines.registry import Candidate, EngineReport
from drake_mapp.activity.engines.validation import validate_plan
from drake_mapp.activity.model.problem import MissionModel
from drake_mapp.activity.portfolio.judge import Check
from drake_mapp.activity.tables import Lengths
from drake_mapp.exceptions import DrakeMappError
from drake_mapp.scenario import Scenario
from drake_mapp.status import ActivityStatus, EngineStatus

FLEET_FIRST = ("a fleet goes to the fleet optimiser, which decides the same capacity-free optimum without "
               "trying every assignment")
"""The exact search's report when a mission with several vehicles skips it for the fleet optimiser."""


@dataclass(frozen=True)
class Mission:
    """The mission as the in-process engines take it (they plan on the scenario, not on a UP problem)."""

    scenario: Scenario
    lengths: Lengths
    energies: Lengths | None = None
    airspace: Airspace | Sequence[FlightExclusion] | None = None
    """Flights two vehicles may not fly at some relative times (both engines schedule around them)."""


def run_in_process(name: str, mission: Mission, model: MissionModel, *, time_limit_s: float,
                   check: Check) -> tuple[Candidate | None, EngineReport]:
    """The exact search or the fleet optimiser as a portfolio member: (candidate or None, report).

    ``model`` is the engine's planning model (its schedule is written as a plan of it and validated by UP);
    ``check(name, plan)`` is the portfolio's independent replay of a UP plan: (ok, why)."""
    scenario, lengths, energies, airspace = mission.scenario, mission.lengths, mission.energies, mission.airspace
    started = time.monotonic()
    limit = max(0.1, time_limit_s)
    try:
        if name == "fleet":
            # imported only here: the fleet optimiser brings scipy.optimize (0.2 s), which one vehicle never needs
            from drake_mapp.activity.fleet.optimiser import FleetOptions, optimise_fleet

            result = optimise_fleet(scenario, lengths, energies=energies, options=FleetOptions(time_limit_s=limit),
                                    airspace=airspace)
        else:
            from drake_mapp.activity.exact.search import optimal_plan

            result = optimal_plan(scenario, lengths, energies=energies, epsilon=0.001, time_limit_s=limit,
                                  airspace=airspace)
    except DrakeMappError as error:
        return None, EngineReport(name, EngineStatus.TIMEOUT, time.monotonic() - started, message=str(error))
    spent = time.monotonic() - started
    bound = "" if result.lower_bound is None else f"; lower bound {result.lower_bound:.6g}, gap {result.gap:.2%}"
    if result.status is ActivityStatus.INFEASIBLE:
        return None, EngineReport(name, EngineStatus.UNSOLVABLE, spent, message="exhaustive search found no plan")
    if not result.status.ok:
        why = result.reports[0].stopped_because if result.reports else result.status
        return None, EngineReport(name, EngineStatus.TIMEOUT, spent, message=f"no plan: {why}")
    plan = model.plan_from_schedule(result.schedule)
    ok, why = validate_plan(model.problem, plan)
    if ok:
        ok, why = check(name, plan)
    if not ok:
        return None, EngineReport(name, EngineStatus.INVALID, spent, plans_found=1, message=f"plan rejected: {why}")
    optimal = result.status is ActivityStatus.OPTIMAL
    note = "optimal up to the 0.001 s separation between actions" if optimal else "not proved"
    if not optimal and result.reports:  # the fleet optimiser's FleetStats (the exact search has none)
        note = result.reports[0].stopped_because
    return Candidate(name, result.makespan, plan, spent), EngineReport(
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
