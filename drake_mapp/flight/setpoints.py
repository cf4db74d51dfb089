"""Setpoints for an autopilot: each vehicle's whole mission as a stream of PX4-style trajectory setpoints.

Takes a mission plan (its scenario, final schedule and flown smooth paths) and :class:`SetpointOptions`; gives
per vehicle a :class:`SetpointStream` (:func:`mission_setpoints`) and writes it as ``setpoints_<vehicle>.csv``
(:func:`write_setpoints_csv`).

The stream is sampled at ``rate_hz`` from t = 0 to the end of the mission. During a navigate action it is the
flight's smooth path as scheduled (position, velocity, acceleration, jerk from Drake's trajectory, and for a
quadrotor the flatness map: thrust, attitude quaternion, body rates); at every other time (before the first
flight, pickups, deliveries, recharges, waiting, after the last action) the vehicle hovers where it is, so the
stream covers the whole mission in time.

The columns follow PX4's ``TrajectorySetpoint`` (``position``, ``velocity``, ``acceleration``, ``jerk``,
``yaw``, ``yawspeed``), ``VehicleAttitudeSetpoint`` (``q_d``: here ``q_w, q_x, q_y, q_z``, and the collective
thrust in newtons) and ``VehicleRatesSetpoint`` (``roll``, ``pitch``, ``yaw`` body rates). Frames: ``enu``
(the map's frame: x east, y north, z up; body x forward, y left, z up; yaw from east, counter-clockwise) or
``ned`` (PX4's: x north, y east, z down; body FRD; yaw from north, clockwise). A 2D mission flies at the
scenario's altitude.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pydrake.trajectories import PiecewisePolynomial

from drake_mapp.exceptions import OptionsError
from drake_mapp.flight.flatness import flat_outputs, quadrotor_inputs

FRAMES = ("enu", "ned")
BASE_COLUMNS = ("time_s", "phase", "x", "y", "z", "vx", "vy", "vz", "ax", "ay", "az", "jx", "jy", "jz", "yaw",
                "yawspeed")
QUADROTOR_COLUMNS = ("thrust_n", "q_w", "q_x", "q_y", "q_z", "roll_rate", "pitch_rate", "yaw_rate")
_ENU_TO_NED = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
_FLU_TO_FRD = np.diag([1.0, -1.0, -1.0])


@dataclass(frozen=True, kw_only=True)
class SetpointOptions:
    """Options of :func:`mission_setpoints`."""

    rate_hz: float = 50.0
    """Samples per second."""
    frame: str = "enu"
    """``enu`` (the map's frame) or ``ned`` (PX4's)."""
    yaw: float | str = 0.0
    """A quadrotor's yaw: a constant in radians (ENU) or ``"velocity"`` (along the velocity; held while hovering,
    from the first flight's heading; at a flight's start it steps from the last heading to the new one).
    Keep it the same as ``LimitOptions.yaw`` (both default to 0) so that the body rates streamed are those checked."""

    def __post_init__(self):
        if self.frame not in FRAMES:
            raise OptionsError(f"frame must be one of {', '.join(FRAMES)}, not {self.frame!r}")
        if not self.rate_hz > 0:
            raise OptionsError(f"rate_hz must be > 0, not {self.rate_hz!r}")


@dataclass(frozen=True)
class SetpointStream:
    """One vehicle's setpoints over the whole mission: ``phases`` (N,) and ``values`` (N, len(columns) - 2)."""

    vehicle: str
    model: str
    frame: str
    rate_hz: float
    times: np.ndarray
    phases: tuple[str, ...]
    """What the vehicle does at each sample: ``navigate <from>-><to>``, ``pickup``, ``deliver``, ``recharge``,
    ``hover`` (waiting)."""
    columns: tuple[str, ...]
    values: np.ndarray
    """The numeric columns after ``time_s`` and ``phase``."""

    def column(self, name: str) -> np.ndarray:
        return self.values[:, self.columns.index(name) - 2]


def mission_setpoints(plan, options: SetpointOptions | None = None) -> dict[str, SetpointStream]:
    """Every vehicle's setpoint stream, from t = 0 to the mission's makespan."""
    options = options or SetpointOptions()
    end = max(plan.makespan, 0.0)
    return {vehicle.name: vehicle_setpoints(plan, vehicle.name, options=options, end_s=end)
            for vehicle in plan.scenario.vehicles}


def vehicle_setpoints(plan, vehicle_name: str, *, options: SetpointOptions | None = None,
                      end_s: float | None = None) -> SetpointStream:
    """One vehicle's stream: its flights as scheduled, hovering at every other time."""
    options = options or SetpointOptions()
    scenario = plan.scenario
    vehicle = scenario.vehicle(vehicle_name)
    end_s = plan.makespan if end_s is None else end_s
    count = int(np.floor(end_s * options.rate_hz + 1e-9)) + 1
    times = np.arange(count) / options.rate_hz
    if times[-1] < end_s - 1e-9:
        times = np.append(times, end_s)
    flights = sorted(((plan.schedule[p.schedule_index], p) for p in plan.paths if p.vehicle == vehicle_name),
                     key=lambda pair: pair[0].start)
    actions = sorted((a for a in plan.schedule if a.vehicle == vehicle_name), key=lambda a: a.start)
    phases = np.array(["hover"] * len(times), dtype=object)
    for action in actions:
        if action.action != "navigate":
            phases[(times >= action.start) & (times < action.end)] = action.action
    quadrotor = vehicle.model == "quadrotor"
    width = len(BASE_COLUMNS) - 2 + (len(QUADROTOR_COLUMNS) if quadrotor else 0)
    values = np.full((len(times), width), np.nan)
    position = _start_point(scenario, vehicle, flights)
    yaw = float(options.yaw) if not isinstance(options.yaw, str) else _start_heading(flights)
    cursor = 0.0
    for action, flight in flights + [(None, None)]:
        hover_end = action.start if action is not None else np.inf
        mask = (times >= cursor) & (times < hover_end) if action is not None else times >= cursor
        if np.any(mask):
            hold = PiecewisePolynomial(np.asarray(position, dtype=float).reshape(-1, 1))
            values[mask] = _rows(hold, times[mask] - cursor, scenario, vehicle, options, yaw)
        if action is None:
            break
        inside = (times >= action.start) & (times < action.end)
        trajectory = flight.smooth.trajectory
        if np.any(inside):
            values[inside] = _rows(trajectory, times[inside] - action.start, scenario, vehicle, options, yaw)
            phases[inside] = f"navigate {flight.origin}->{flight.destination}"
        position = trajectory.value(trajectory.end_time()).ravel()
        if isinstance(options.yaw, str):  # hold the heading the flight ended with
            velocity = trajectory.EvalDerivative(trajectory.end_time(), 1).ravel()
            if np.hypot(velocity[0], velocity[1]) > 1e-6:
                yaw = float(np.arctan2(velocity[1], velocity[0]))
        cursor = action.end
    columns = BASE_COLUMNS + (QUADROTOR_COLUMNS if quadrotor else ())
    values = _to_frame(values, columns, options.frame)
    return SetpointStream(vehicle=vehicle_name, model=vehicle.model, frame=options.frame, rate_hz=options.rate_hz,
                          times=times, phases=tuple(phases), columns=columns, values=values)


def write_setpoints_csv(stream: SetpointStream, path: str | Path, *, scenario_name: str = "", origin=None) -> Path:
    """Write the stream as CSV: ``#`` comment lines (vehicle, frame, origin, rate, units), a header row, one row a
    sample. ``origin``: the scenario's :class:`~drake_mapp.scenario.geo.LocalFrame` (a ``map`` block's), named in
    the header so that a reader can place the metres on the globe; None: map units, no origin line."""
    path = Path(path)
    frame_text = ("ENU (x east, y north, z up; body x forward, y left, z up; yaw from east, counter-clockwise)"
                  if stream.frame == "enu" else
                  "NED (x north, y east, z down; body forward-right-down; yaw from north, clockwise), PX4's")
    header = [
        f"# drake_mapp setpoints: vehicle {stream.vehicle} ({stream.model}) of mission {scenario_name or '?'}",
        f"# frame: {frame_text}",
        *([] if origin is None else [
            f"# origin: lon {origin.origin[0]!r}, lat {origin.origin[1]!r} (WGS84 degrees, EPSG:4326) is x = y = z = 0 "
            "on the map's ground; the horizontal axes are metres of a local transverse Mercator frame there "
            "(drake_mapp.scenario.geo.LocalFrame), oriented as the frame line says"]),
        f"# rate: {stream.rate_hz:g} Hz; {len(stream.times)} samples over {stream.times[-1]:.3f} s; hover between "
        "flights (phase)",
        "# units: s, m, m/s, m/s^2, m/s^3, rad, rad/s; thrust_n: collective thrust in N (along body -z in NED, "
        "+z in ENU); q_*: attitude quaternion body->world (w, x, y, z); *_rate: body rates, rad/s",
        "# fields follow PX4 TrajectorySetpoint (position, velocity, acceleration, jerk, yaw, yawspeed), "
        "VehicleAttitudeSetpoint (q_d) and VehicleRatesSetpoint (roll, pitch, yaw)",
    ]
    with path.open("w", newline="", encoding="utf-8") as handle:
        handle.write("\n".join(header) + "\n")
        csv.writer(handle).writerow(stream.columns)
        values = stream.values + 0.0  # + 0.0: no "-0"
        # a column of one value (a 2D mission's z, vz, az, jz) is written as text once, in the row's format
        fields = [f"{column[0]:.9g}" if len(column) and np.all(column == column[0]) else "%.9g" for column in values.T]
        varying = [j for j, field in enumerate(fields) if field == "%.9g"]
        line = "%.6f,%s," + ",".join(fields) + "\n"
        table = np.empty((len(stream.times), len(varying) + 2), dtype=object)
        table[:, 0], table[:, 1], table[:, 2:] = stream.times, stream.phases, values[:, varying]
        for first in range(0, len(table), _ROWS_PER_WRITE):  # one % per block, not per row: ~20 % less CPU
            block = table[first:first + _ROWS_PER_WRITE]
            handle.write((line * len(block)) % tuple(block.ravel().tolist()))
    return path


_ROWS_PER_WRITE = 4096
"""Rows of a setpoint CSV formatted and written at once (a block of 4096 rows is about 0.7 MB of text)."""


def read_setpoints_csv(path: str | Path) -> tuple[tuple[str, ...], list[list[str]]]:
    """The header row and the rows of a setpoints file (comment lines skipped), as text."""
    with Path(path).open(encoding="utf-8") as handle:
        rows = list(csv.reader(line for line in handle if not line.startswith("#")))
    return tuple(rows[0]), rows[1:]


def _rows(trajectory, times, scenario, vehicle, options, hover_yaw) -> np.ndarray:
    """The numeric columns (ENU) of one flight or hover at ``times`` (relative to its start)."""
    if vehicle.model == "quadrotor":
        yaw = options.yaw if not isinstance(options.yaw, str) else "velocity"
        inputs = quadrotor_inputs(trajectory, times, vehicle.quadrotor, yaw=yaw, altitude=scenario.altitude,
                                  initial_yaw=hover_yaw)
        return np.column_stack([inputs.position, inputs.velocity, inputs.acceleration, inputs.jerk, inputs.yaw,
                                inputs.yaw_rate, inputs.thrust, inputs.quaternion, inputs.body_rates])
    _, (position, velocity, acceleration, jerk) = flat_outputs(trajectory, times, altitude=scenario.altitude, order=3)
    speed = np.hypot(velocity[:, 0], velocity[:, 1])
    moving = speed > 1e-6
    yaw = np.where(moving, np.arctan2(velocity[:, 1], velocity[:, 0]), hover_yaw)
    cross = velocity[:, 0] * acceleration[:, 1] - velocity[:, 1] * acceleration[:, 0]
    yaw_rate = np.where(moving, cross / np.where(moving, speed**2, 1.0), 0.0)
    return np.column_stack([position, velocity, acceleration, jerk, np.unwrap(yaw), yaw_rate])


def _to_frame(values: np.ndarray, columns: tuple[str, ...], frame: str) -> np.ndarray:
    if frame == "enu":
        return values
    values = values.copy()
    index = {name: i - 2 for i, name in enumerate(columns)}
    for group in (("x", "y", "z"), ("vx", "vy", "vz"), ("ax", "ay", "az"), ("jx", "jy", "jz")):
        cols = [index[name] for name in group]
        values[:, cols] = values[:, cols] @ _ENU_TO_NED.T
    values[:, index["yaw"]] = np.pi / 2 - values[:, index["yaw"]]
    values[:, index["yawspeed"]] = -values[:, index["yawspeed"]]
    if "q_w" in index:
        from scipy.spatial.transform import Rotation  # here: ~0.5 s to import, for quadrotors in NED only

        quaternion = values[:, [index["q_x"], index["q_y"], index["q_z"], index["q_w"]]]  # scipy: x, y, z, w
        rotation = _ENU_TO_NED @ Rotation.from_quat(quaternion).as_matrix() @ _FLU_TO_FRD
        xyzw = Rotation.from_matrix(rotation).as_quat()
        xyzw *= np.where(xyzw[:, 3:] < 0, -1.0, 1.0)
        values[:, [index["q_x"], index["q_y"], index["q_z"], index["q_w"]]] = xyzw
        rates = [index["roll_rate"], index["pitch_rate"], index["yaw_rate"]]
        values[:, rates] = values[:, rates] @ _FLU_TO_FRD.T
    return values


def _start_heading(flights) -> float:
    """The direction the first flight leaves in (its tangent just after the start, defined even from rest)."""
    if not flights:
        return 0.0
    trajectory = flights[0][1].smooth.trajectory
    start, end = trajectory.start_time(), trajectory.end_time()
    step = trajectory.value(start + 1e-3 * (end - start)).ravel() - trajectory.value(start).ravel()
    return float(np.arctan2(step[1], step[0])) if np.hypot(step[0], step[1]) > 0 else 0.0


def _start_point(scenario, vehicle, flights) -> np.ndarray:
    """Where the vehicle waits before its first flight: that flight's start, else its start region's centre."""
    if flights:
        trajectory = flights[0][1].smooth.trajectory
        return trajectory.value(trajectory.start_time()).ravel()
    return scenario.region_of_interest(vehicle.start).center
