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
    dump_scenario,
    load_scenario,
    scenario_from_dict,
    scenario_to_dict,
)
from drake_mapp.examples import EXAMPLES, example_path, load_example

__all__ = [
    "EXAMPLES",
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
    "dump_scenario",
    "example_path",
    "load_example",
    "load_scenario",
    "scenario_from_dict",
    "scenario_to_dict",
]
