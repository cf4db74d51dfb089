"""Benchmark of the simulated flight: a mission planned, then every vehicle's whole mission flown in Drake
(``QuadrotorPlant`` + the geometric controller with flatness feed-forward), with per flight the tracking error
and the simulated clearance to the original obstacles, and which flights a vehicle of a given radius would fail.

    python benchmarks/bench_simulation.py [SCENARIO] [--control-rate 200] [--radius 0.15] [--out DIR]

``--out`` also writes the simulation's files there (``simulation.json``, ``figures/simulation_<vehicle>.png``
and, with ``--animate``, ``mission.html``).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from drake_mapp.environment import machine_description
from drake_mapp.flight.animation import animate_mission
from drake_mapp.flight.simulation import SimulationOptions, simulate_mission
from drake_mapp.flight.timeline import mission_flights
from drake_mapp.mission import MissionOptions, plan_mission
from drake_mapp.report import write_simulation_files
from drake_mapp.scenario import load_scenario

REPO = Path(__file__).resolve().parents[1]
TRANSITION_S = 3.0
"""Seconds after a departure and before an arrival left out of the 'cruise' error (the hover-to-flight steps)."""


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario", nargs="?", default=str(REPO / "scenarios" / "paper_delivery.yaml"))
    parser.add_argument("--control-rate", type=float, default=200.0)
    parser.add_argument("--radius", type=float, default=0.15,
                        help="a vehicle radius to judge the simulated clearances against (default: Drake's "
                             "QuadrotorPlant arm length, 0.15 m)")
    parser.add_argument("--out", type=Path)
    parser.add_argument("--animate", action="store_true")
    args = parser.parse_args(argv)
    scenario = load_scenario(args.scenario)
    started = time.perf_counter()
    plan = plan_mission(scenario, options=MissionOptions())
    plan_s = time.perf_counter() - started
    flights = mission_flights(plan)
    options = SimulationOptions(control_rate_hz=args.control_rate)
    started = time.perf_counter()
    simulation = simulate_mission(scenario, flights, options=options)
    simulate_s = time.perf_counter() - started
    strict = [f.clearance_m >= args.radius for f in simulation.flights]

    print(f"# simulated flight of {scenario.name} ({Path(args.scenario).name})")
    print(f"machine: {machine_description()}")
    speeds = ", ".join(f"{v.name} {v.speed:g} m/s ({getattr(v, 'model', 'point')})" for v in scenario.vehicles)
    print(f"vehicles: {speeds}; plan {plan.status}, makespan {plan.makespan:.2f} s, planned in {plan_s:.1f} s")
    mission_s = max(f.end_s for f in flights) + options.settle_s
    print(f"simulation: {simulate_s:.1f} s wall for {mission_s:.0f} s of mission ({mission_s / simulate_s:.1f}x "
          f"real time), controller at {args.control_rate:g} Hz, status {simulation.status.value}")
    print(f"\n| flight | from -> to | duration (s) | max error (cm) | RMS (cm) | cruise max (cm) | "
          f"clearance sim. (m) | planned (m) | max tilt (deg) | max body rate (deg/s) | "
          f"rotor thrust (N) | r = {args.radius:g} m |")
    print("| ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- | --- |")
    for flight, holds in zip(simulation.flights, strict, strict=True):
        track = simulation.vehicles[flight.vehicle]
        times = track.track.times
        cruise = (times > flight.start_s + TRANSITION_S) & (times < flight.end_s - TRANSITION_S)
        cruise_error = np.linalg.norm(track.track.positions[cruise] - track.planned[cruise], axis=1)
        cruise_text = f"{100 * cruise_error.max():.3f}" if cruise.any() else "-"
        print(f"| {flight.schedule_index} | {flight.origin} -> {flight.destination} | "
              f"{flight.end_s - flight.start_s:.1f} | {100 * flight.max_error_m:.2f} | "
              f"{100 * flight.rms_error_m:.3f} | {cruise_text} | {flight.clearance_m:.4f} | "
              f"{flight.planned_clearance_m:.4f} | {flight.max_tilt_deg:.1f} | {flight.max_body_rate_deg:.0f} | "
              f"{flight.min_rotor_thrust_n:.2f}-{flight.max_rotor_thrust_n:.2f} | "
              f"{'clear' if holds else 'TOO CLOSE'} |")
    errors = [f.max_error_m for f in simulation.flights]
    print(f"\nworst tracking error {100 * max(errors):.2f} cm; smallest simulated clearance "
          f"{min(f.clearance_m for f in simulation.flights):.4f} m; "
          f"{sum(not s for s in strict)} of {len(strict)} flights come closer than {args.radius:g} m")
    if args.out:
        written = write_simulation_files(simulation, scenario, args.out)
        if args.animate:
            tracks = {name: v.track for name, v in simulation.vehicles.items()}
            written.append(animate_mission(scenario, flights, tracks=tracks).save(args.out / "mission.html"))
        print("wrote " + ", ".join(str(p) for p in written))
    return 0


if __name__ == "__main__":
    sys.exit(main())
