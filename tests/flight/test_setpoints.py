"""Setpoint streams: the whole mission in time, the flights as planned, hovers between, ENU and PX4's NED."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from drake_mapp.flight.setpoints import SetpointOptions, mission_setpoints, read_setpoints_csv, write_setpoints_csv
from drake_mapp.mission import MissionOptions, plan_mission
from drake_mapp.scenario.vehicles import VehicleLimits
from drake_mapp.testing.builders import FAST_PLANNER, one_flight_world

G = 9.81


@pytest.fixture(scope="module")
def plan():
    scenario = one_flight_world()
    vehicle = replace(scenario.vehicles[0], model="quadrotor", speed=2.0, limits=VehicleLimits(max_tilt_deg=20))
    scenario = replace(scenario, vehicles=(vehicle,), altitude=3.0)
    return plan_mission(scenario, options=MissionOptions(planner=FAST_PLANNER))


def test_the_stream_covers_the_mission_and_follows_the_flight(plan):
    stream = mission_setpoints(plan)["quad0"]
    assert stream.rate_hz == 50.0 and stream.frame == "enu"
    assert stream.times[0] == 0.0 and stream.times[-1] == pytest.approx(plan.makespan)
    assert np.allclose(np.diff(stream.times)[:-1], 1 / 50)
    assert {"pickup", "deliver", "navigate depot->customer"} <= set(stream.phases)
    (flight,) = plan.paths
    action = plan.schedule[flight.schedule_index]
    flying = np.array([p.startswith("navigate") for p in stream.phases])
    assert stream.times[flying].min() >= action.start and stream.times[flying].max() < action.end
    trajectory = flight.smooth.trajectory
    for i in np.flatnonzero(flying)[::25]:  # Drake's own evaluation of the flight at the scheduled time
        expected = trajectory.value(stream.times[i] - action.start).ravel()
        position = [stream.column(c)[i] for c in ("x", "y", "z")]
        np.testing.assert_allclose(position, [*expected, 3.0], atol=1e-9)
    hovering = ~flying
    assert np.all(stream.column("vx")[hovering] == 0) and np.all(stream.column("az")[hovering] == 0)
    np.testing.assert_allclose(stream.column("thrust_n")[hovering], 0.775 * G)
    start = trajectory.value(0).ravel()
    first = np.flatnonzero(hovering)[0]
    np.testing.assert_allclose([stream.column("x")[first], stream.column("y")[first]], start)


def test_ned_is_px4s_frame(plan):
    enu = mission_setpoints(plan)["quad0"]
    ned = mission_setpoints(plan, SetpointOptions(frame="ned"))["quad0"]
    np.testing.assert_allclose(ned.column("x"), enu.column("y"))
    np.testing.assert_allclose(ned.column("vy"), enu.column("vx"))
    np.testing.assert_allclose(ned.column("z"), -enu.column("z"))
    np.testing.assert_allclose(np.cos(ned.column("yaw")), np.sin(enu.column("yaw")), atol=1e-12)
    # Physics in NED: the thrust along body -z (FRD) balances m (a - g), gravity pointing down (+z).
    for i in range(0, len(ned.times), 40):
        w, x, y, z = (ned.column(c)[i] for c in ("q_w", "q_x", "q_y", "q_z"))
        body_down = np.array([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)])  # R e3
        acceleration = np.array([ned.column(c)[i] for c in ("ax", "ay", "az")])
        np.testing.assert_allclose(-ned.column("thrust_n")[i] * body_down, 0.775 * (acceleration - [0, 0, G]),
                                   atol=1e-9)
    with pytest.raises(ValueError, match="frame must be one of enu, ned"):
        SetpointOptions(frame="nwu")


def test_the_csv_says_its_frame_and_round_trips(plan, tmp_path):
    stream = mission_setpoints(plan, SetpointOptions(rate_hz=10, frame="ned"))["quad0"]
    path = write_setpoints_csv(stream, tmp_path / "setpoints_quad0.csv", scenario_name="corridor")
    text = path.read_text()
    assert "# frame: NED" in text and "PX4 TrajectorySetpoint" in text and "10 Hz" in text
    header, rows = read_setpoints_csv(path)
    assert header == stream.columns and len(rows) == len(stream.times)
    np.testing.assert_allclose([float(r[header.index("x")]) for r in rows], stream.column("x"), rtol=1e-8)
    assert rows[0][1] == "pickup"
    assert "# origin" not in text  # map units: no place on the globe to name


def test_every_row_of_the_csv_is_its_sample_to_nine_digits_across_the_writers_blocks(plan, tmp_path, monkeypatch):
    import drake_mapp.flight.setpoints as setpoints

    monkeypatch.setattr(setpoints, "_ROWS_PER_WRITE", 7)  # the writer formats blocks of rows: many blocks here
    stream = mission_setpoints(plan, SetpointOptions(rate_hz=10, frame="ned"))["quad0"]
    assert len(stream.times) % 7 and len(stream.times) > 3 * 7  # a last block shorter than the others
    path = write_setpoints_csv(stream, tmp_path / "setpoints_quad0.csv")
    header, rows = read_setpoints_csv(path)
    assert header == stream.columns and len(rows) == len(stream.times)
    for row, time, phase, values in zip(rows, stream.times, stream.phases, stream.values, strict=True):
        assert row == [f"{time:.6f}", phase, *(f"{value + 0.0:.9g}" for value in values)]  # + 0.0: no "-0"


def test_with_a_map_frame_the_csv_names_its_origin(plan, tmp_path):
    from drake_mapp.scenario.geo import LocalFrame

    stream = mission_setpoints(plan, SetpointOptions(rate_hz=10))["quad0"]
    path = write_setpoints_csv(stream, tmp_path / "setpoints_quad0.csv", origin=LocalFrame((13.4075, 52.5195)))
    (line,) = [line for line in path.read_text().splitlines() if line.startswith("# origin")]
    assert "lon 13.4075, lat 52.5195 (WGS84" in line and "transverse Mercator" in line
    header, rows = read_setpoints_csv(path)
    assert header == stream.columns and len(rows) == len(stream.times)


def test_plan_writes_setpoints_per_vehicle_and_a_failed_run_removes_them(tmp_path, capsys):
    from drake_mapp.cli import main

    out = tmp_path / "out"
    assert main(["plan", "two_rooms", "--out", str(out), "--frame", "ned", "--setpoint-rate", "5"]) == 0
    header, rows = read_setpoints_csv(out / "setpoints_quad0.csv")
    assert "# frame: NED" in (out / "setpoints_quad0.csv").read_text()
    assert header[:3] == ("time_s", "phase", "x") and "thrust_n" not in header  # a point vehicle: no attitude
    makespan = json_makespan(out / "plan.json")
    assert float(rows[-1][0]) == pytest.approx(makespan, abs=1e-6) and float(rows[1][0]) == pytest.approx(0.2)
    assert main(["plan", "unreachable_customer", "--out", str(out)]) == 1
    assert not list(out.glob("setpoints_*.csv"))
    with pytest.raises(SystemExit) as exit_:
        main(["plan", "two_rooms", "--setpoint-rate", "0"])
    assert exit_.value.code == 2 and "positive number of samples per second" in capsys.readouterr().err


def json_makespan(path) -> float:
    import json

    return json.loads(path.read_text())["makespan_s"]


def test_rest_to_rest_flights_join_the_hovers_without_a_jump():
    from drake_mapp.trajectory.bezier import BezierOptions

    scenario = one_flight_world()
    vehicle = replace(scenario.vehicles[0], model="quadrotor", speed=2.0)
    scenario = replace(scenario, vehicles=(vehicle,))
    free = plan_mission(scenario, options=MissionOptions(planner=FAST_PLANNER))
    rest = plan_mission(scenario, options=MissionOptions(
        planner=FAST_PLANNER, bezier=BezierOptions(variant="time_scaled", rest_at_ends=2, degree=5)))
    assert free.ok and rest.ok
    for plan, jumps in ((free, True), (rest, False)):
        trajectory = plan.paths[0].smooth.trajectory
        end_speeds = [np.linalg.norm(trajectory.EvalDerivative(t, 1)) for t in (0.0, trajectory.end_time())]
        end_accelerations = [np.linalg.norm(trajectory.EvalDerivative(t, 2)) for t in (0.0, trajectory.end_time())]
        stream = mission_setpoints(plan, SetpointOptions(rate_hz=200))["quad0"]
        speed = np.hypot(stream.column("vx"), stream.column("vy"))
        largest_step = np.abs(np.diff(speed)).max()
        if jumps:  # the paper's QP leaves the end velocities free: the stream jumps from a hover to cruise speed
            assert max(end_speeds) > 1.0 and largest_step > 1.0
        else:
            assert max(end_speeds) < 1e-6 and max(end_accelerations) < 1e-6
            assert largest_step < 0.05  # 200 Hz: a continuous speed changes little between samples


def test_plan_of_a_limited_quadrotor_prints_and_writes_its_limits(tmp_path, capsys):
    import json

    import yaml

    from drake_mapp.cli import main
    from drake_mapp.scenario import scenario_to_dict

    data = scenario_to_dict(one_flight_world())
    data["vehicles"][0].update(model="quadrotor", speed=6.0, limits={"max_tilt_deg": 3.0, "max_body_rate_deg": 90})
    path = tmp_path / "quad_rooms.yaml"
    path.write_text(yaml.safe_dump(data))
    out = tmp_path / "out"
    assert main(["plan", str(path), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "limits quad0 depot->customer" in printed and "held: max_tilt_deg" in printed
    assert "--rest-to-rest makes every flight start and stop at rest" in printed
    document = json.loads((out / "plan.json").read_text())
    flights = document["paths"]
    assert all(f["limits_held"] for f in flights) and max(f["slowdown"] for f in flights) > 1.0
    tilt = [m for f in flights for m in f["limits"] if m["name"] == "max_tilt_deg"]
    assert tilt and all(m["peak"] <= 3.0 + 1e-6 for m in tilt)
    assert (out / "figures" / "flight_inputs.png").stat().st_size > 0
    header, _ = read_setpoints_csv(out / "setpoints_quad0.csv")
    assert "thrust_n" in header and "q_w" in header


def test_yaw_along_the_velocity_is_held_through_the_hovers(plan):
    stream = mission_setpoints(plan, SetpointOptions(yaw="velocity", rate_hz=20))["quad0"]
    yaw, vx, vy = stream.column("yaw"), stream.column("vx"), stream.column("vy")
    flying = np.array([p.startswith("navigate") for p in stream.phases])
    np.testing.assert_allclose(np.cos(yaw[flying]), vx[flying] / np.hypot(vx[flying], vy[flying]), atol=1e-9)
    after = np.flatnonzero(~flying & (stream.times > stream.times[flying].max()))
    assert len(after) > 0 and np.allclose(yaw[after], yaw[np.flatnonzero(flying)[-1]], atol=0.05)
    # The attitude's heading is that yaw: the body x axis points along it.
    w, x, y, z = (stream.column(c) for c in ("q_w", "q_x", "q_y", "q_z"))
    body_x = np.column_stack([1 - 2 * (y**2 + z**2), 2 * (x * y + w * z)])
    np.testing.assert_allclose(np.arctan2(body_x[:, 1], body_x[:, 0]), np.angle(np.exp(1j * yaw)), atol=1e-9)
    before = np.flatnonzero(~flying & (stream.times < stream.times[flying].min()))
    assert np.allclose(yaw[before], yaw[np.flatnonzero(flying)[0]], atol=0.05)  # no turn at the first take-off
