"""drake_mapp: mixed activity and path planning for differentially flat vehicles, on Drake and unified-planning.

The pipeline, one module per stage, each taking the previous stage's typed result::

    Scenario -> RegionCover -> RegionGraph -> DistanceTable -> ActivityPlan -> SmoothPath -> MissionPlan
    (YAML)      (IRIS)         (overlaps)     (linear paths)   (UP planners)   (Bezier QP,    (consistency
                                                                               MISOCP, GCS)   loop)

``plan_mission`` runs them all; each stage stays callable alone (``drake_mapp.geometry``,
``drake_mapp.activity``, ``drake_mapp.trajectory``).
"""

from drake_mapp.activity import (
    ActivityPlan,
    EngineReport,
    MissionModelOptions,
    PortfolioOptions,
    Replay,
    ScheduledAction,
    build_mission_model,
    plan_activities,
    replay,
    solve_pddl,
)
from drake_mapp.examples import EXAMPLES, example_path, load_example
from drake_mapp.exceptions import (
    DrakeMappError,
    GeometryError,
    InfeasibleMission,
    ScenarioError,
    ScenarioProblem,
    SolverFailure,
)
from drake_mapp.flight import DubinsInputs, QuadrotorInputs, QuadrotorParams, dubins_inputs, quadrotor_inputs
from drake_mapp.geometry import (
    DistanceTable,
    LinearPath,
    LinearPathOptions,
    RegionCover,
    RegionCoverOptions,
    RegionGraph,
    build_distance_table,
    build_region_cover,
    build_region_graph,
    load_region_cover,
    save_region_cover,
)
from drake_mapp.mission import FlownPath, Iteration, MissionOptions, MissionPlan, plan_mission, solve_smooth_path
from drake_mapp.scenario import (
    ActionDurations,
    FreeSpaceOptions,
    Obstacle,
    Package,
    RegionOfInterest,
    Scenario,
    Vehicle,
    dump_scenario,
    load_scenario,
    scenario_from_dict,
    scenario_to_dict,
)
from drake_mapp.trajectory import (
    BezierOptions,
    BezierSegment,
    GcsOptions,
    MisocpOptions,
    PathQuality,
    SmoothPath,
    evaluate_path,
    solve_bezier_path,
    solve_gcs_restriction,
    solve_misocp_path,
)

__all__ = [
    "EXAMPLES",
    "ActionDurations",
    "ActivityPlan",
    "BezierOptions",
    "BezierSegment",
    "DistanceTable",
    "DrakeMappError",
    "EngineReport",
    "FlownPath",
    "FreeSpaceOptions",
    "GcsOptions",
    "GeometryError",
    "InfeasibleMission",
    "Iteration",
    "LinearPath",
    "LinearPathOptions",
    "MisocpOptions",
    "MissionModelOptions",
    "MissionOptions",
    "MissionPlan",
    "Obstacle",
    "Package",
    "PathQuality",
    "PortfolioOptions",
    "RegionCover",
    "RegionCoverOptions",
    "RegionGraph",
    "RegionOfInterest",
    "Replay",
    "Scenario",
    "ScenarioError",
    "ScenarioProblem",
    "ScheduledAction",
    "SmoothPath",
    "SolverFailure",
    "Vehicle",
    "build_distance_table",
    "build_mission_model",
    "build_region_cover",
    "build_region_graph",
    "dump_scenario",
    "evaluate_path",
    "example_path",
    "load_example",
    "load_region_cover",
    "load_scenario",
    "plan_activities",
    "plan_mission",
    "replay",
    "save_region_cover",
    "scenario_from_dict",
    "scenario_to_dict",
    "solve_bezier_path",
    "solve_gcs_restriction",
    "solve_misocp_path",
    "solve_pddl",
    "solve_smooth_path",
    "DubinsInputs",
    "QuadrotorInputs",
    "QuadrotorParams",
    "dubins_inputs",
    "quadrotor_inputs",
]
