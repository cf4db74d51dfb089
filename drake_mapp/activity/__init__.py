"""The activity stage: scenario + path lengths -> a validated, time-stamped activity plan.

- :mod:`~drake_mapp.activity.model.problem`: the unified-planning temporal, numeric problem (and PDDL export);
- :mod:`~drake_mapp.activity.engines.registry`: engines by name, each run in its own process, their plans validated;
- :mod:`~drake_mapp.activity.portfolio.supervisor`: the portfolio (``plan_activities``, ``solve_pddl``) within
one budget;
- :mod:`~drake_mapp.activity.pddl.reader`: IPC PDDL 2.1 read with UP, after equivalent rewrites (``read_pddl``);
- :mod:`~drake_mapp.activity.engines.checks`: exact times, overlaps and VAL's verdict on engines' plans;
- :mod:`~drake_mapp.activity.schedule`: the typed schedule, its independent replay and text forms;
- :mod:`~drake_mapp.activity.exact.search`: the exact single-vehicle optimum, to measure engines
against;
- :mod:`~drake_mapp.activity.fleet.optimiser`: the fleet optimiser (assignments by branch and bound, proven
bound and gap),
  with :mod:`~drake_mapp.activity.fleet.oracle` (each vehicle's plan per set of packages) and
  :mod:`~drake_mapp.activity.fleet.bound` (its lower bound: Benders over assignments, a pooled routing relaxation);
- :mod:`~drake_mapp.activity.capacity`: vehicles take turns at places that take fewer than want them, and wait
  out the flight exclusions of :mod:`~drake_mapp.activity.airspace`;
- :mod:`~drake_mapp.activity.model.domain`, :mod:`~drake_mapp.activity.diagnosis`, :mod:`~drake_mapp.activity.tables`:
  the planning domain's actions, the infeasibility found in the data, the flight tables.
"""

from drake_mapp.lazy import lazy_exports

_EXPORTS = {
    "drake_mapp.activity.airspace": ("Airspace", "FlightExclusion"),
    "drake_mapp.activity.capacity": ("Serialised", "serialise_places"),
    "drake_mapp.activity.engines.checks": ("exact_plan", "overlapping_instances", "val_verdict"),
    "drake_mapp.activity.engines.registry": (
        "DEFAULT_ENGINES", "ENGINES", "PDDL_ENGINES", "EngineReport", "EngineSpec", "engine_available",
        "reports_table",
    ),
    "drake_mapp.activity.engines.validation": ("validate_plan",),
    "drake_mapp.activity.exact.search": ("OBJECTIVES", "optimal_plan", "optimal_single_vehicle_plan"),
    "drake_mapp.activity.fleet.bound": ("FleetBound", "fleet_lower_bound"),
    "drake_mapp.activity.fleet.optimiser": ("FleetOptions", "FleetStats", "optimise_fleet"),
    "drake_mapp.activity.model.options": ("MissionModelOptions",),
    "drake_mapp.activity.model.problem": ("MissionModel", "build_mission_model", "diagnose_mission"),
    "drake_mapp.activity.pddl.reader": ("PddlInput", "PddlInputError", "read_pddl", "rewrite_pddl"),
    "drake_mapp.activity.portfolio.options": ("PortfolioOptions", "portfolio_options"),
    "drake_mapp.activity.portfolio.supervisor": ("plan_activities", "solve_pddl"),
    "drake_mapp.activity.schedule": (
        "ActivityPlan", "Replay", "ScheduledAction", "markdown_table", "plan_text", "replay",
    ),
}

__all__ = [
    "Airspace",
    "FlightExclusion",
    "DEFAULT_ENGINES",
    "ENGINES",
    "OBJECTIVES",
    "PDDL_ENGINES",
    "ActivityPlan",
    "EngineReport",
    "FleetBound",
    "FleetOptions",
    "FleetStats",
    "Serialised",
    "EngineSpec",
    "MissionModel",
    "MissionModelOptions",
    "PddlInput",
    "PddlInputError",
    "PortfolioOptions",
    "Replay",
    "ScheduledAction",
    "build_mission_model",
    "diagnose_mission",
    "engine_available",
    "exact_plan",
    "fleet_lower_bound",
    "markdown_table",
    "optimal_plan",
    "optimal_single_vehicle_plan",
    "optimise_fleet",
    "portfolio_options",
    "overlapping_instances",
    "plan_activities",
    "plan_text",
    "read_pddl",
    "replay",
    "reports_table",
    "serialise_places",
    "rewrite_pddl",
    "solve_pddl",
    "val_verdict",
    "validate_plan",
]

__getattr__, __dir__ = lazy_exports(__name__, globals(), _EXPORTS)
