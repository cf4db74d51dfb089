"""The plan on the globe: each flight as a polyline in [lon, lat, alt], for the files a GIS or a ground station opens.

Takes a :class:`~drake_mapp.mission.MissionPlan` whose scenario has a ``frame`` (a ``map`` block: metres in a
local east-north frame at a WGS84 origin) and :class:`MapExportOptions`; gives per flight a :class:`GeoFlight`:
the flown Bezier chain as a polyline within the chord tolerance of it (:mod:`drake_mapp.trajectory.sampling`), in
local metres and in lon/lat, with the altitude (a 2D mission's ``altitude``, or the path's z in 3D: metres above
the map's ground, z = 0). :mod:`~drake_mapp.report.geojson` and :mod:`~drake_mapp.report.qgc` write them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from drake_mapp.exceptions import OptionsError
from drake_mapp.flight.timeline import flight_altitude, lift
from drake_mapp.trajectory.sampling import chord_polyline

__all__ = ["GeoFlight", "MapExportOptions", "geo_flights", "place_position", "to_lonlat_alt"]

LONLAT_DIGITS = 9
"""Decimals of a written longitude or latitude: 1e-9 degrees is at most 0.11 mm on the ground."""
METRE_DIGITS = 4
"""Decimals of a written altitude or length, metres."""


@dataclass(frozen=True, kw_only=True)
class MapExportOptions:
    """Options of the lon/lat files (``plan.geojson``, ``mission_<vehicle>.plan``)."""

    chord_tolerance: float = 0.5
    """Metres: every written polyline is within this distance of the flown curve and the curve within it of the
    polyline."""
    firmware_type: int = 12
    """The QGroundControl plan's ``firmwareType``, a MAVLink ``MAV_AUTOPILOT`` value (12: PX4, 3: ArduPilot)."""
    land_to_recharge: bool = False
    """``mission_<vehicle>.plan``: land at a recharge station, wait on the ground and take off again (for an
    autopilot that goes on with a mission after a landing in its middle); False: hold over the station."""
    min_wait_s: float = 0.01
    """Idle time between two actions shorter than this is not written as a wait (the planner's separations of a
    millisecond between consecutive actions)."""

    def __post_init__(self):
        if not self.chord_tolerance > 0:
            raise OptionsError(f"chord_tolerance must be > 0 metres, not {self.chord_tolerance!r}")
        if not self.min_wait_s >= 0:
            raise OptionsError(f"min_wait_s must be >= 0 seconds, not {self.min_wait_s!r}")


@dataclass(frozen=True)
class GeoFlight:
    """One flight as written: ``local`` ``(count, 3)`` metres (x east, y north, z up), ``lonlat_alt`` the same
    points as [lon, lat, alt], ``times`` seconds from the mission's start."""

    schedule_index: int
    vehicle: str
    origin: str
    destination: str
    start_s: float
    end_s: float
    length_m: float
    local: np.ndarray
    lonlat_alt: np.ndarray
    times: np.ndarray


def to_lonlat_alt(frame, local: np.ndarray) -> np.ndarray:
    """``(count, 3)`` local metres to ``(count, 3)`` [lon, lat, alt], rounded as written."""
    local = np.atleast_2d(np.asarray(local, dtype=float))
    lonlat = frame.to_lonlat(local[:, :2])
    return np.column_stack([np.round(lonlat, LONLAT_DIGITS), np.round(local[:, 2], METRE_DIGITS)])


def place_position(scenario, name: str) -> np.ndarray:
    """A place's centre in 3D local metres (a 2D mission's at its flight altitude)."""
    return lift(scenario.region_of_interest(name).center, flight_altitude(scenario))[0]


def geo_flights(plan, options: MapExportOptions | None = None) -> tuple[GeoFlight, ...]:
    """Every flight of ``plan`` as a polyline in lon/lat, by vehicle and then in schedule order.

    Raises:
        ValueError: the scenario has no frame (no ``map`` block: its units are not metres on the globe).
    """
    options = options or MapExportOptions()
    scenario = plan.scenario
    if scenario.frame is None:
        raise ValueError(f"scenario {scenario.name!r} has no map frame (no 'map' block), so its flights have no "
                         "lon/lat: give the map as GeoJSON to write them")
    altitude = flight_altitude(scenario)
    flights = []
    for flown in plan.paths:
        action = plan.schedule[flown.schedule_index]
        polyline = chord_polyline(flown.smooth.segments, options.chord_tolerance)
        local = lift(polyline.points, altitude)
        curve_s = float(polyline.times[-1])  # the curve's own duration; the schedule's is the one flown
        times = action.start + polyline.times * (action.duration / curve_s if curve_s > 0 else 0.0)
        flights.append(GeoFlight(
            schedule_index=flown.schedule_index, vehicle=flown.vehicle, origin=flown.origin,
            destination=flown.destination, start_s=float(action.start), end_s=float(action.end),
            length_m=float(flown.quality.length), local=local, lonlat_alt=to_lonlat_alt(scenario.frame, local),
            times=times))
    return tuple(sorted(flights, key=lambda f: (f.vehicle, f.start_s)))
