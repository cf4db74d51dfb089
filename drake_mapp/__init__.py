"""drake_mapp: mixed activity and path planning for differentially flat vehicles.

The pipeline, one module per stage::

    Scenario -> RegionCover -> RegionGraph -> DistanceTable -> ActivityPlan -> SmoothPath -> MissionPlan
"""

from drake_mapp.exceptions import (
    DrakeMappError,
    GeometryError,
    InfeasibleMission,
    ScenarioError,
    ScenarioProblem,
    SolverFailure,
)
from drake_mapp.scenario import (
    ActionDurations,
    FreeSpaceOptions,
    Obstacle,
    Package,
    RegionOfInterest,
    Scenario,
    Vehicle,
    load_scenario,
    scenario_from_dict,
)

__all__ = [
    "ActionDurations",
    "DrakeMappError",
    "FreeSpaceOptions",
    "GeometryError",
    "InfeasibleMission",
    "Obstacle",
    "Package",
    "RegionOfInterest",
    "Scenario",
    "ScenarioError",
    "ScenarioProblem",
    "SolverFailure",
    "Vehicle",
    "load_scenario",
    "scenario_from_dict",
]
