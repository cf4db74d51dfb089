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

__all__ = [
    "DubinsInputs",
    "QuadrotorInputs",
    "QuadrotorParams",
    "dubins_inputs",
    "flat_outputs",
    "quadrotor_inputs",
    "segment_sample_times",
]
