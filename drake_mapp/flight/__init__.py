"""Flight: what happens once a smooth path is chosen.

Reads the smooth paths and the schedule and returns flown results: vehicle models and the flatness map
(inputs from the flat outputs), limits and re-timing, separation between vehicles, the Drake simulation,
setpoints for an autopilot and the Meshcat animation. The mission loop decides what to replan.
"""

from drake_mapp.flight.conflicts import Approach, Flight, closest_approach, flight_of
from drake_mapp.flight.separation import (
    SeparationOptions,
    SeparationResult,
    SeparationStatus,
    Wait,
    required_separation,
    separate_flights,
)
from drake_mapp.flight.separation_check import SampledSeparation, sampled_separation

__all__ = [
    "Approach",
    "Flight",
    "SampledSeparation",
    "SeparationOptions",
    "SeparationResult",
    "SeparationStatus",
    "Wait",
    "closest_approach",
    "flight_of",
    "required_separation",
    "sampled_separation",
    "separate_flights",
]
