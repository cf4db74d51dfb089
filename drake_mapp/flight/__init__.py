"""Flight: what happens once a smooth path is chosen.

Reads the smooth paths and the schedule and returns flown results: vehicle models and the flatness map
(inputs from the flat outputs), limits and re-timing, separation between vehicles, the Drake simulation,
setpoints for an autopilot and the Meshcat animation. The mission loop decides what to replan.
"""

from drake_mapp.flight.flatness import (
    DubinsInputs,
    QuadrotorInputs,
    QuadrotorParams,
    dubins_inputs,
    flat_outputs,
    quadrotor_inputs,
    segment_sample_times,
)
from drake_mapp.flight.limits import (
    FleetRetiming,
    LimitCheck,
    LimitMeasure,
    LimitOptions,
    Retiming,
    check_limits,
    retime_for_fleet,
    retime_to_limits,
)
from drake_mapp.flight.setpoints import (
    SetpointOptions,
    SetpointStream,
    mission_setpoints,
    read_setpoints_csv,
    write_setpoints_csv,
)

__all__ = [
    "DubinsInputs",
    "QuadrotorInputs",
    "QuadrotorParams",
    "dubins_inputs",
    "flat_outputs",
    "quadrotor_inputs",
    "segment_sample_times",
    "FleetRetiming",
    "LimitCheck",
    "LimitMeasure",
    "LimitOptions",
    "Retiming",
    "check_limits",
    "retime_for_fleet",
    "retime_to_limits",
    "SetpointOptions",
    "SetpointStream",
    "mission_setpoints",
    "read_setpoints_csv",
    "write_setpoints_csv",
]
