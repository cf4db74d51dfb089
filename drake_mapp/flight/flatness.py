"""The flatness map: the inputs a vehicle needs to fly a planned trajectory exactly.

Takes a Drake trajectory of the flat outputs (a ``CompositeTrajectory`` of ``BezierCurve`` pieces, or any
``pydrake.trajectories.Trajectory`` of 2 or 3 rows: position in map metres against time in seconds; a 2D path
is flown at a fixed ``altitude``), the sample times and the vehicle's parameters; gives typed, frozen arrays:

- :func:`quadrotor_inputs` -> :class:`QuadrotorInputs`: thrust, rotor thrusts and the
  ``pydrake.examples.QuadrotorPlant`` input, attitude (rotation, quaternion, roll/pitch/yaw, tilt), body
  rates, angular acceleration and body torques, and the plant's 12-dimensional state at every sample;
- :func:`dubins_inputs` -> :class:`DubinsInputs`: speed, heading, turn rate and curvature (the paper's
  equations 1-4).

The quadrotor map is that of Mellinger and Kumar (2011), with the yaw frame of Faessler et al. (2018), which
makes the attitude's ZYX yaw equal the commanded yaw (so it matches Drake's ``RollPitchYaw`` and PX4), and
whose body rates and angular accelerations are exact (no small-angle step). The world frame is the map's ENU
(z up, gravity ``-g z``); the body z axis is the thrust axis. With mass-normalised thrust ``c`` and body axes
``x_B, y_B, z_B``::

    c z_B = a + g e_3                                 (thrust and z_B from the acceleration)
    x_B = y_C x z_B / |y_C x z_B|, y_C = (-sin psi, cos psi, 0),  y_B = z_B x x_B
    w_x = -y_B . j / c,   w_y = x_B . j / c,   w_z = (psi' x_B . x_C + w_y z_B . y_C) / (y_B . y_C)
    torque = I w' + w x I w                            (w' from the snap and the yaw acceleration)

The rotor thrusts solve Drake's ``QuadrotorPlant`` mixer: with input ``u`` (4,), rotor i's thrust is
``kF u_i``, the moments are ``Mx = L kF (u_1 - u_3)``, ``My = L kF (u_2 - u_0)``,
``Mz = kM (u_0 - u_1 + u_2 - u_3)``. The plant's state is ``[x, y, z, roll, pitch, yaw, v, rpy']``.

The map is evaluated piece by piece on Drake's own trajectory objects (``EvalDerivative`` of each
segment, up to the snap), never on an optimiser's matrices. At a joint of a C2 path the jerk and snap may
jump: :func:`segment_sample_times` samples both sides of every joint, so a limit check sees both.

Yaw: a constant (radians) or ``"velocity"`` (along the horizontal velocity; where the vehicle is slower than
``min_speed_for_yaw`` the last yaw is held, starting from ``initial_yaw``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.trajectories import Trajectory

from drake_mapp.scenario.vehicles import GRAVITY, QuadrotorParams

__all__ = ["GRAVITY", "DubinsInputs", "QuadrotorInputs", "QuadrotorParams", "dubins_inputs", "flat_outputs",
           "quadrotor_inputs", "segment_sample_times"]


@dataclass(frozen=True)
class QuadrotorInputs:
    """The flatness map of a quadrotor at ``N`` sample times (every array's first axis is time).

    Units: metres, seconds, radians, newtons, newton-metres. Frames: positions and velocities in the map's
    ENU world frame; ``body_rates``, ``angular_acceleration`` and ``torques`` in the body frame.
    """

    times: np.ndarray
    """(N,) seconds."""
    position: np.ndarray
    """(N, 3); a 2D path at its altitude."""
    velocity: np.ndarray
    acceleration: np.ndarray
    jerk: np.ndarray
    snap: np.ndarray
    yaw: np.ndarray
    """(N,) the commanded yaw (unwrapped), equal to the attitude's ZYX yaw."""
    yaw_rate: np.ndarray
    yaw_acceleration: np.ndarray
    thrust: np.ndarray
    """(N,) collective thrust, N."""
    rotor_thrusts: np.ndarray
    """(N, 4) each rotor's thrust, N (negative: the rotor would have to push down)."""
    plant_input: np.ndarray
    """(N, 4) ``QuadrotorPlant``'s input ``u`` (rotor thrust / kF)."""
    rotation: np.ndarray
    """(N, 3, 3) body-to-world rotation matrices, columns x_B, y_B, z_B."""
    quaternion: np.ndarray
    """(N, 4) the attitude as a unit quaternion ``(w, x, y, z)`` with ``w >= 0`` (Drake's and PX4's order)."""
    roll: np.ndarray
    pitch: np.ndarray
    tilt: np.ndarray
    """(N,) angle between the thrust axis and the vertical, radians."""
    body_rates: np.ndarray
    """(N, 3) angular velocity in the body frame, rad/s."""
    angular_acceleration: np.ndarray
    """(N, 3) body-frame angular acceleration, rad/s^2."""
    torques: np.ndarray
    """(N, 3) body torques, N m."""

    @property
    def rpy(self) -> np.ndarray:
        """(N, 3) roll, pitch, yaw (Drake's ``RollPitchYaw``: R = Rz(yaw) Ry(pitch) Rx(roll))."""
        return np.column_stack([self.roll, self.pitch, self.yaw])

    @property
    def rpy_rates(self) -> np.ndarray:
        """(N, 3) time derivatives of roll, pitch, yaw (from the body rates)."""
        roll, pitch = self.roll, self.pitch
        p, q, r = self.body_rates.T
        lateral = q * np.sin(roll) + r * np.cos(roll)
        return np.column_stack([p + lateral * np.tan(pitch), q * np.cos(roll) - r * np.sin(roll),
                                lateral / np.cos(pitch)])

    @property
    def plant_state(self) -> np.ndarray:
        """(N, 12) ``QuadrotorPlant``'s state ``[position, rpy, velocity, rpy rates]`` along the trajectory."""
        return np.hstack([self.position, self.rpy, self.velocity, self.rpy_rates])


@dataclass(frozen=True)
class DubinsInputs:
    """The flatness map of a Dubins (unicycle) vehicle at ``N`` sample times."""

    times: np.ndarray
    position: np.ndarray
    """(N, 2)."""
    speed: np.ndarray
    """(N,) m/s (the paper's v)."""
    heading: np.ndarray
    """(N,) radians, unwrapped (the paper's theta)."""
    turn_rate: np.ndarray
    """(N,) rad/s (the paper's u = theta')."""
    curvature: np.ndarray
    """(N,) |turn rate| / speed, 1/m (the paper's limit: curvature <= 1 / a)."""
    acceleration: np.ndarray
    """(N,) tangential acceleration, m/s^2."""


def segment_sample_times(trajectory: Trajectory, samples_per_segment: int = 40) -> list[np.ndarray]:
    """Times spaced evenly over each segment, both ends included (so both sides of every joint are seen)."""
    if samples_per_segment < 2:
        raise ValueError(f"samples_per_segment must be at least 2, got {samples_per_segment}")
    return [np.linspace(piece.start_time(), piece.end_time(), samples_per_segment) for piece in _pieces(trajectory)]


def flat_outputs(trajectory: Trajectory, times: np.ndarray | list[np.ndarray], *, altitude: float = 1.0,
                 order: int = 4) -> tuple[np.ndarray, list[np.ndarray]]:
    """The position and its derivatives up to ``order`` at ``times``, each (N, 3), from Drake's trajectory.

    ``times`` is one array (each time evaluated on the segment that holds it, the later one at a joint) or a
    list of arrays, one per segment (as :func:`segment_sample_times` gives), each evaluated on its own
    segment. A 2D trajectory is lifted to z = ``altitude`` (its z derivatives are zero).
    """
    pieces = _pieces(trajectory)
    rows = trajectory.rows()
    if rows not in (2, 3) or trajectory.cols() != 1:
        raise ValueError(f"the trajectory must be a column of 2 or 3 positions, not {rows} x {trajectory.cols()}")
    if isinstance(times, list):
        if len(times) != len(pieces):
            raise ValueError(f"{len(times)} arrays of times for {len(pieces)} segments")
        groups = [(piece, np.asarray(t, dtype=float)) for piece, t in zip(pieces, times, strict=True)]
    else:
        times = np.atleast_1d(np.asarray(times, dtype=float))
        ends = np.array([p.end_time() for p in pieces])
        index = np.minimum(np.searchsorted(ends, times, side="right"), len(pieces) - 1)
        groups = [(pieces[i], times[index == i]) for i in range(len(pieces))]
        order_back = np.argsort(np.concatenate([np.flatnonzero(index == i) for i in range(len(pieces))]),
                                kind="stable")
    stacked_times = np.concatenate([t for _, t in groups]) if groups else np.zeros(0)
    derivatives = []
    for k in range(order + 1):
        parts = []
        for piece, t in groups:
            if len(t) == 0:
                continue
            curve = piece if k == 0 else piece.MakeDerivative(k)
            start, end = piece.start_time(), piece.end_time()
            parts.append(np.asarray(curve.vector_values(np.clip(t, start, end).tolist())).T)
        value = np.vstack(parts) if parts else np.zeros((0, rows))
        if rows == 2:
            z = np.full((len(value), 1), float(altitude) if k == 0 else 0.0)
            value = np.hstack([value, z])
        derivatives.append(value)
    if not isinstance(times, list):
        derivatives = [d[order_back] for d in derivatives]
        stacked_times = stacked_times[order_back]
    return stacked_times, derivatives


def quadrotor_inputs(trajectory: Trajectory, times: np.ndarray | list[np.ndarray] | None = None,
                     params: QuadrotorParams | None = None, *, yaw: float | str = 0.0, altitude: float = 1.0,
                     initial_yaw: float = 0.0, min_speed_for_yaw: float = 1e-3) -> QuadrotorInputs:
    """The quadrotor's inputs to fly ``trajectory`` exactly, at ``times`` (default: 40 per segment).

    Args:
        trajectory: the flat outputs' position (2 or 3 rows), e.g. ``SmoothPath.trajectory``.
        times: see :func:`flat_outputs`.
        params: the vehicle (default: Drake's ``QuadrotorPlant``).
        yaw: a constant yaw in radians, or ``"velocity"`` (face along the horizontal velocity).
        altitude: the flight altitude of a 2D trajectory, metres.
        initial_yaw, min_speed_for_yaw: ``"velocity"`` yaw below this speed holds the last yaw (from this one).

    Raises:
        ValueError: an unknown yaw mode, or a trajectory that is not 2 or 3 positions.
    """
    params = params or QuadrotorParams()
    if times is None:
        times = segment_sample_times(trajectory)
    times, (position, velocity, acceleration, jerk, snap) = flat_outputs(trajectory, times, altitude=altitude)
    psi, psi_rate, psi_acceleration = _yaw(yaw, velocity, acceleration, jerk, initial_yaw, min_speed_for_yaw)
    g = params.gravity
    thrust_vector = acceleration + np.array([0.0, 0.0, g])
    c = np.linalg.norm(thrust_vector, axis=1)
    if np.any(c < 1e-9):
        raise ValueError("the trajectory falls freely (acceleration = -g) at some time: the thrust axis is undefined")
    z_b = thrust_vector / c[:, None]
    x_c = np.column_stack([np.cos(psi), np.sin(psi), np.zeros_like(psi)])
    y_c = np.column_stack([-np.sin(psi), np.cos(psi), np.zeros_like(psi)])
    x_b = np.cross(y_c, z_b)
    x_b /= np.linalg.norm(x_b, axis=1)[:, None]
    y_b = np.cross(z_b, x_b)
    rotation = np.stack([x_b, y_b, z_b], axis=2)

    def dot(u, v):
        return np.einsum("ij,ij->i", u, v)

    c_rate = dot(z_b, jerk)
    w_x = -dot(y_b, jerk) / c
    w_y = dot(x_b, jerk) / c
    yb_yc = dot(y_b, y_c)
    w_z = (psi_rate * dot(x_b, x_c) + w_y * dot(z_b, y_c)) / yb_yc
    # Angular acceleration: differentiate j = c' z_B + c (w_y x_B - w_x y_B) and the yaw-frame condition.
    wdot_x = (-dot(y_b, snap) - 2 * c_rate * w_x + c * w_y * w_z) / c
    wdot_y = (dot(x_b, snap) - 2 * c_rate * w_y - c * w_x * w_z) / c
    xb_rate = w_z[:, None] * y_b - w_y[:, None] * z_b
    yb_rate = -w_z[:, None] * x_b + w_x[:, None] * z_b
    zb_rate = w_y[:, None] * x_b - w_x[:, None] * y_b
    xc_rate = psi_rate[:, None] * y_c
    yc_rate = -psi_rate[:, None] * x_c
    right = (psi_acceleration * dot(x_b, x_c) + psi_rate * (dot(xb_rate, x_c) + dot(x_b, xc_rate))
             + wdot_y * dot(z_b, y_c) + w_y * (dot(zb_rate, y_c) + dot(z_b, yc_rate)))
    wdot_z = (right - w_z * (dot(yb_rate, y_c) + dot(y_b, yc_rate))) / yb_yc
    rates = np.column_stack([w_x, w_y, w_z])
    angular_acceleration = np.column_stack([wdot_x, wdot_y, wdot_z])
    inertia = params.inertia
    torques = angular_acceleration @ inertia.T + np.cross(rates, rates @ inertia.T)
    thrust = params.mass_kg * c
    plant_input = np.linalg.solve(params.mixer(), np.column_stack([thrust, torques]).T).T
    from scipy.spatial.transform import Rotation  # here: scipy.spatial costs ~0.5 s to import, quadrotors only

    quaternion_xyzw = Rotation.from_matrix(rotation).as_quat()
    quaternion = np.column_stack([quaternion_xyzw[:, 3], quaternion_xyzw[:, :3]])
    quaternion *= np.where(quaternion[:, :1] < 0, -1.0, 1.0)
    roll = np.arctan2(rotation[:, 2, 1], rotation[:, 2, 2])
    pitch = -np.arcsin(np.clip(rotation[:, 2, 0], -1.0, 1.0))
    tilt = np.arccos(np.clip(z_b[:, 2], -1.0, 1.0))
    return QuadrotorInputs(times=times, position=position, velocity=velocity, acceleration=acceleration, jerk=jerk,
                           snap=snap, yaw=psi, yaw_rate=psi_rate, yaw_acceleration=psi_acceleration, thrust=thrust,
                           rotor_thrusts=plant_input * params.force_constant, plant_input=plant_input,
                           rotation=rotation, quaternion=quaternion, roll=roll, pitch=pitch, tilt=tilt,
                           body_rates=rates, angular_acceleration=angular_acceleration, torques=torques)


def dubins_inputs(trajectory: Trajectory, times: np.ndarray | list[np.ndarray] | None = None, *,
                  initial_heading: float = 0.0, min_speed: float = 1e-6) -> DubinsInputs:
    """Speed, heading, turn rate and curvature of a planar trajectory (the paper's equations 1-4).

    Below ``min_speed`` the heading is held (from ``initial_heading``) and the curvature is 0.
    """
    if trajectory.rows() != 2:
        raise ValueError(f"a Dubins vehicle flies a 2D path, not one of {trajectory.rows()} rows")
    if times is None:
        times = segment_sample_times(trajectory)
    times, (position, velocity, acceleration) = flat_outputs(trajectory, times, order=2)
    heading, turn_rate, _ = _yaw("velocity", velocity, acceleration, np.zeros_like(acceleration), initial_heading,
                                 min_speed)
    speed = np.linalg.norm(velocity[:, :2], axis=1)
    moving = speed > min_speed
    curvature = np.where(moving, np.abs(turn_rate) / np.where(moving, speed, 1.0), 0.0)
    tangential = np.where(moving, np.einsum("ij,ij->i", velocity[:, :2], acceleration[:, :2])
                          / np.where(moving, speed, 1.0), 0.0)
    return DubinsInputs(times=times, position=position[:, :2], speed=speed, heading=heading, turn_rate=turn_rate,
                        curvature=curvature, acceleration=tangential)


def _yaw(mode, velocity, acceleration, jerk, initial, min_speed):
    count = len(velocity)
    if not isinstance(mode, str):
        value = float(mode)
        if not np.isfinite(value):
            raise ValueError(f"a constant yaw must be finite, got {mode!r}")
        return np.full(count, value), np.zeros(count), np.zeros(count)
    if mode != "velocity":
        raise ValueError(f"yaw must be a number (radians) or 'velocity', not {mode!r}")
    vx, vy = velocity[:, 0], velocity[:, 1]
    ax, ay = acceleration[:, 0], acceleration[:, 1]
    jx, jy = jerk[:, 0], jerk[:, 1]
    speed_squared = vx**2 + vy**2
    moving = speed_squared > min_speed**2
    safe = np.where(moving, speed_squared, 1.0)
    cross = vx * ay - vy * ax
    rate = np.where(moving, cross / safe, 0.0)
    cross_rate = vx * jy - vy * jx
    speed_squared_rate = 2 * (vx * ax + vy * ay)
    acceleration_of_yaw = np.where(moving, (cross_rate * safe - cross * speed_squared_rate) / safe**2, 0.0)
    raw = np.arctan2(vy, vx)
    held = np.empty(count)
    last = float(initial)
    for i in range(count):  # hold the last heading where the vehicle is (nearly) still
        if moving[i]:
            last = raw[i]
        held[i] = last
    return np.unwrap(held), rate, acceleration_of_yaw


def _pieces(trajectory: Trajectory) -> list[Trajectory]:
    if hasattr(trajectory, "segment") and hasattr(trajectory, "get_number_of_segments"):  # CompositeTrajectory
        return [trajectory.segment(i) for i in range(trajectory.get_number_of_segments())]
    return [trajectory]
