"""Real maps end to end: a clip of the bundled district (GeoJSON footprints in lon/lat) and non-convex YAML
obstacles give consistent plans whose flights keep the body from the ORIGINAL footprints, measured here with
Shapely on the GeoJSON itself (projected with pyproj, merged and measured apart from the planner and its pieces)."""

from __future__ import annotations

import json

import numpy as np
import shapely
import yaml
from pyproj import Transformer

from drake_mapp.activity.portfolio.options import PortfolioOptions
from drake_mapp.activity.schedule import replay
from drake_mapp.mission import MissionOptions, plan_mission
from drake_mapp.scenario import scenario_from_dict
from drake_mapp.scenario.examples import example_path

FAST_PLANNER = PortfolioOptions(time_budget_s=5.0)


def flown_polyline(flown, spacing: float) -> np.ndarray:
    """The flown Bezier chain sampled at most ``spacing`` apart along it (x, y)."""
    trajectory = flown.smooth.trajectory
    coarse = trajectory.vector_values(np.linspace(trajectory.start_time(), trajectory.end_time(), 2001)).T
    length = float(np.linalg.norm(np.diff(coarse, axis=0), axis=1).sum())
    times = np.linspace(trajectory.start_time(), trajectory.end_time(), max(2001, int(length / spacing) + 1))
    return trajectory.vector_values(times).T[:, :2]


def least_distance(polyline: np.ndarray, obstacles) -> float:
    """The least distance from the polyline (every chord, not just the samples) to the obstacles; 0 if it
    enters one."""
    line = shapely.LineString(polyline)
    shapely.prepare(line)
    tree = shapely.STRtree(obstacles)
    near = tree.query(line, predicate="dwithin", distance=50.0)
    if not len(near):
        return float("inf")
    return float(shapely.distance(line, obstacles[near]).min())


def original_buildings(scenario) -> np.ndarray:
    """The district's buildings straight from the GeoJSON, in the scenario's metres (pyproj), those in the clip."""
    data = json.loads((example_path("district").parent / "district_buildings.geojson").read_text())
    lon0, lat0 = scenario.map.origin
    local = Transformer.from_crs("EPSG:4326", f"+proj=tmerc +lat_0={lat0} +lon_0={lon0} +k=1 +x_0=0 +y_0=0 "
                                 "+ellps=WGS84 +units=m", always_xy=True)
    clip = shapely.box(*scenario.map.clip)
    shapes = [shapely.geometry.shape(feature["geometry"]) for feature in data["features"]]
    shapes = [s for s in shapes if s.intersects(clip)]
    return np.array([shapely.transform(s, lambda xy: np.column_stack(local.transform(xy[:, 0], xy[:, 1])))
                     for s in shapes], dtype=object)


def district_clip() -> dict:
    """The bundled district (its GeoJSON, places and drones) cut to a 340 m x 560 m clip around the depot, the
    east recharge station and customer c5: 94 buildings, two drones carrying a parcel there and one back. The
    whole district (416 buildings, three drones, nine parcels) is planned by CI's wheel smoke
    (``drake-mapp plan district``) and timed by ``benchmarks/bench_real_map.py --part district``, which also
    measures its written flights against these buildings."""
    data = yaml.safe_load(example_path("district").read_text(encoding="utf-8"))
    data["map"].update(clip=[5.1235, 52.1035, 5.1285, 52.1085], origin=[5.1260, 52.1060])
    data["regions_of_interest"] = {name: place for name, place in data["regions_of_interest"].items()
                                   if name in ("depot", "station_e", "c5")}
    data["vehicles"] = data["vehicles"][:2]
    data["packages"] = [{"name": "out", "from": "depot", "to": "c5"}, {"name": "back", "from": "c5", "to": "depot"}]
    return data


def test_a_clip_of_the_bundled_district_plans_consistently_and_every_flight_keeps_the_body_from_the_buildings():
    scenario = scenario_from_dict(district_clip(), source=str(example_path("district")))
    assert scenario.map.buildings >= 80 and len(scenario.vehicles) == 2 and len(scenario.packages) == 2
    assert len(scenario.obstacles) > len(scenario.footprints), "some footprint is cut into convex pieces"
    plan = plan_mission(scenario)
    assert plan.ok, plan.iterations[-1].violations
    check = replay(plan.scenario, plan.schedule, dict(plan.lengths))
    assert check.ok and check.goals_met, check.violations
    buildings = original_buildings(scenario)
    assert len(buildings) == scenario.map.buildings
    assert plan.paths
    for flown in plan.paths:
        body = scenario.vehicle(flown.vehicle).radius + scenario.clearance
        polyline = flown_polyline(flown, spacing=0.02)
        assert np.all(polyline >= scenario.bounds_min - 1e-6) and np.all(polyline <= scenario.bounds_max + 1e-6)
        distance = least_distance(polyline, buildings)
        assert distance >= body - 1e-6, f"{flown.origin}->{flown.destination} comes {distance:.3f} m from a building"


YARD = {
    "name": "yard", "bounds": {"min": [0, 0], "max": [30, 20]},
    "obstacles": [
        # a U open to the north: the customer waits inside it, within its convex hull
        {"name": "u", "vertices": [[8, 2], [22, 2], [22, 14], [18, 14], [18, 6], [12, 6], [12, 14], [8, 14]]},
        # a walled courtyard with a hole (nothing may fly over the wall; the hole is not a way through)
        {"name": "court", "vertices": [[24, 4], [29, 4], [29, 18], [24, 18]], "holes": [[[25, 5], [25, 17],
                                                                                         [28, 17], [28, 5]]]},
        {"name": "post", "box": {"min": [2, 8], "max": [4, 10]}}],
    "regions_of_interest": {"depot": {"kind": "depot", "box": {"min": [1, 1], "max": [3, 3]}},
                            "pocket": {"kind": "customer", "box": {"min": [14, 8], "max": [16, 10]}}},
    "vehicles": [{"name": "q", "start": "depot", "finish": "depot", "speed": 1.0, "energy_capacity": 200,
                  "initial_energy": 200, "energy_per_length": 1.0, "recharge_rate": 1.0, "radius": 0.3}],
    "packages": [{"name": "parcel", "from": "depot", "to": "pocket"}]}


def test_non_convex_yaml_obstacles_plan_end_to_end_around_the_polygons_not_their_hulls():
    scenario = scenario_from_dict(YARD)
    assert {f.name for f in scenario.footprints} == {"u", "court"}
    plan = plan_mission(scenario, options=MissionOptions(planner=FAST_PLANNER))
    assert plan.ok, plan.iterations[-1].violations
    obstacles = np.array([shapely.Polygon(o["vertices"], o.get("holes", [])) for o in YARD["obstacles"][:2]]
                         + [shapely.box(2, 8, 4, 10)], dtype=object)
    hull = obstacles[0].convex_hull
    for flown in plan.paths:
        polyline = flown_polyline(flown, spacing=0.005)
        assert least_distance(polyline, obstacles) >= 0.3 - 1e-6
        # the flight to the pocket enters the U's hull from the north: a hull would have blocked it
        assert shapely.LineString(polyline).intersects(hull)
    assert any(flown.destination == "pocket" for flown in plan.paths)
