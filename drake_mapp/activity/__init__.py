"""The activity stage: scenario + path lengths -> a validated, time-stamped activity plan.

- :mod:`~drake_mapp.activity.model`: the unified-planning temporal, numeric problem (and PDDL export);
- :mod:`~drake_mapp.activity.engines`: engines by name and the portfolio (``plan_activities``, ``solve_pddl``);
- :mod:`~drake_mapp.activity.pddl_input`: IPC PDDL 2.1 read with UP, after equivalent rewrites (``read_pddl``);
- :mod:`~drake_mapp.activity.plan_checks`: exact times, overlaps and VAL's verdict on engines' plans;
- :mod:`~drake_mapp.activity.schedule`: the typed schedule, its independent replay and text forms;
- :mod:`~drake_mapp.activity.reference`: the exact single-vehicle optimum, to measure engines against.
"""

from drake_mapp.activity.engines import (
    DEFAULT_ENGINES,
    ENGINES,
    PDDL_ENGINES,
    EngineReport,
    EngineSpec,
    PortfolioOptions,
    engine_available,
    plan_activities,
    reports_table,
    solve_pddl,
    validate_plan,
)
from drake_mapp.activity.model import MissionModel, MissionModelOptions, build_mission_model, diagnose_mission
from drake_mapp.activity.pddl_input import PddlInput, PddlInputError, read_pddl, rewrite_pddl
from drake_mapp.activity.plan_checks import exact_plan, overlapping_instances, val_verdict
from drake_mapp.activity.reference import optimal_single_vehicle_plan
from drake_mapp.activity.schedule import ActivityPlan, Replay, ScheduledAction, markdown_table, plan_text, replay

__all__ = [
    "DEFAULT_ENGINES",
    "ENGINES",
    "PDDL_ENGINES",
    "ActivityPlan",
    "EngineReport",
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
    "markdown_table",
    "optimal_single_vehicle_plan",
    "overlapping_instances",
    "plan_activities",
    "plan_text",
    "read_pddl",
    "replay",
    "reports_table",
    "rewrite_pddl",
    "solve_pddl",
    "val_verdict",
    "validate_plan",
]
