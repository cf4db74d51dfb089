"""The activity stage: scenario + path lengths -> a validated, time-stamped activity plan.

- :mod:`~drake_mapp.activity.model`: the unified-planning temporal, numeric problem (and PDDL export);
- :mod:`~drake_mapp.activity.engines`: engines by name and the portfolio (``plan_activities``, ``solve_pddl``);
- :mod:`~drake_mapp.activity.schedule`: the typed schedule, its independent replay and text forms;
- :mod:`~drake_mapp.activity.reference`: the exact single-vehicle optimum, to measure engines against;
- :mod:`~drake_mapp.activity.fleet`: the fleet optimiser (assignments by branch and bound, proven bound and gap),
  with :mod:`~drake_mapp.activity.fleet_oracle` (each vehicle's plan per set of packages) and
  :mod:`~drake_mapp.activity.fleet_bound` (its lower bound: Benders over assignments, a pooled routing relaxation);
- :mod:`~drake_mapp.activity.capacity`: vehicles take turns at places that take fewer than want them;
- :mod:`~drake_mapp.activity.domain`, :mod:`~drake_mapp.activity.diagnosis`, :mod:`~drake_mapp.activity.tables`:
  the planning domain's actions, the infeasibility found in the data, the flight tables.
"""

from drake_mapp.activity.capacity import Serialised, serialise_places
from drake_mapp.activity.engines import (
    DEFAULT_ENGINES,
    ENGINES,
    EngineReport,
    EngineSpec,
    PortfolioOptions,
    engine_available,
    plan_activities,
    reports_table,
    solve_pddl,
    validate_plan,
)
from drake_mapp.activity.fleet import FleetOptions, FleetStats, optimise_fleet
from drake_mapp.activity.fleet_bound import FleetBound, fleet_lower_bound
from drake_mapp.activity.model import MissionModel, MissionModelOptions, build_mission_model, diagnose_mission
from drake_mapp.activity.reference import OBJECTIVES, optimal_plan, optimal_single_vehicle_plan
from drake_mapp.activity.schedule import ActivityPlan, Replay, ScheduledAction, markdown_table, plan_text, replay

__all__ = [
    "DEFAULT_ENGINES",
    "ENGINES",
    "OBJECTIVES",
    "ActivityPlan",
    "EngineReport",
    "FleetBound",
    "FleetOptions",
    "FleetStats",
    "Serialised",
    "EngineSpec",
    "MissionModel",
    "MissionModelOptions",
    "PortfolioOptions",
    "Replay",
    "ScheduledAction",
    "build_mission_model",
    "diagnose_mission",
    "engine_available",
    "fleet_lower_bound",
    "markdown_table",
    "optimal_plan",
    "optimal_single_vehicle_plan",
    "optimise_fleet",
    "plan_activities",
    "plan_text",
    "replay",
    "reports_table",
    "serialise_places",
    "solve_pddl",
    "validate_plan",
]
