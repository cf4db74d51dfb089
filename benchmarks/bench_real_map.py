"""Benchmark of real maps: the bundled district end to end, and a 2 km x 2 km window of real buildings through
decomposition, cover and distance table; median of several runs, the machine named, pieces per building.

    python benchmarks/bench_real_map.py [--repeats 3] [--part district|window|both]

* ``district``: ``drake-mapp plan district`` in a fresh process each time (imports, planning and files); then
  the flights of the last run's ``plan.geojson`` measured against the buildings of ``district_buildings.geojson``
  itself (pyproj and Shapely, apart from the planner): each must keep the body and the clearance from every
  building, less the 0.5 m the file's polyline may be from the flown curve (``MapExportOptions.chord_tolerance``;
  ``tests/mission/test_real_map.py`` checks the curve itself on a clip of the district).
* ``window``: ``benchmarks/data/utrecht_2km_buildings.geojson`` (1068 footprints of Utrecht, OpenStreetMap and
  Microsoft via Overture Maps, ODbL 1.0) with eight places: load (GeoJSON, merge, convex decomposition),
  body inflation, the exact free space, the cover and the distance table (``build_geometry``), in process.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from drake_mapp.environment import machine_description

DATA = Path(__file__).resolve().parent / "data"
WINDOW = DATA / "utrecht_2km_buildings.geojson"
# eight street-level places spread over the window (free of buildings by at least 10 m), lon/lat
WINDOW_PLACES = {"depot": (5.11464, 52.10902), "station_w": (5.1015, 52.10902), "station_e": (5.12777, 52.10093),
                 "c1": (5.10151, 52.10093), "c2": (5.1015, 52.11711), "c3": (5.12778, 52.11711),
                 "c4": (5.11464, 52.10093), "c5": (5.11464, 52.11711)}


def window_scenario() -> dict:
    """The 2 km window as a scenario (a dict: the map names the GeoJSON by its absolute path)."""
    return {"name": "utrecht_2km", "map": {"geojson": str(WINDOW)}, "altitude": 15.0, "clearance": 1.0,
            "regions_of_interest": {name: {"kind": "depot" if name == "depot" else
                                           "recharge" if name.startswith("station") else "customer",
                                           "lonlat": list(lonlat), "size": 8}
                                    for name, lonlat in WINDOW_PLACES.items()},
            "vehicles": [{"name": "drone1", "start": "depot", "finish": "depot", "speed": 10.0, "radius": 0.5,
                          "energy_capacity": 5000, "initial_energy": 5000, "energy_per_length": 1.0,
                          "recharge_rate": 50}],
            "packages": [{"name": f"p{k}", "from": "depot", "to": f"c{k}"} for k in range(1, 6)]}


def run_window() -> dict[str, float]:
    from drake_mapp.geometry.inflation import inflate_scenario
    from drake_mapp.geometry.stage import build_geometry
    from drake_mapp.scenario import scenario_from_dict

    times: dict[str, float] = {}
    began = time.perf_counter()
    scenario = scenario_from_dict(window_scenario(), source=str(DATA / "utrecht_2km.yaml"))
    times["load + decomposition"] = time.perf_counter() - began
    began = time.perf_counter()
    body = inflate_scenario(scenario)
    times["body inflation"] = time.perf_counter() - began
    began = time.perf_counter()
    geometry = build_geometry(body)
    times["geometry (exact, cover, table)"] = time.perf_counter() - began
    times.update({f"  {name}": seconds for name, seconds in geometry.stage_times_s.items()})
    pieces: dict[str, int] = {}
    for obstacle in scenario.obstacles:
        pieces[obstacle.footprint] = pieces.get(obstacle.footprint, 0) + 1
    counts = np.array(list(pieces.values()))
    times["_buildings"] = scenario.map.buildings
    times["_footprints"] = len(scenario.footprints)
    times["_pieces"] = len(scenario.obstacles)
    times["_pieces_mean"] = float(counts.mean())
    times["_pieces_max"] = int(counts.max())
    times["_regions"] = len(geometry.cover)
    times["_worst_ratio"] = geometry.worst_ratio
    times["_status"] = geometry.status
    stages = geometry.stage_times_s
    cells = [f"{len(scenario.obstacles)} pieces of {len(scenario.footprints)} footprints", len(geometry.cover),
             f"{geometry.cover.coverage:.1%}", f"{geometry.worst_ratio:.4f}", f"{geometry.median_ratio:.4f}"]
    cells += [f"{stages.get(name, 0.0):.2f}" for name in ("exact free space", "free space (IRIS)", "region graph",
                                                         "linear paths", "refinement (visibility)")]
    cells += [f"{sum(stages.values()):.2f}", geometry.status]
    times["_row"] = "| Utrecht 2 km (real) | " + " | ".join(str(cell) for cell in cells) + " |"
    return times


def run_district() -> tuple[float, dict]:
    """The wall time of one ``drake-mapp plan district`` and its ``plan.geojson``."""
    with tempfile.TemporaryDirectory() as out:
        began = time.perf_counter()
        result = subprocess.run([sys.executable, "-m", "drake_mapp.cli", "plan", "district", "--out", out],
                                capture_output=True, text=True)
        wall = time.perf_counter() - began
        if result.returncode != 0:
            raise SystemExit(f"drake-mapp plan district failed ({result.returncode}):\n{result.stdout}{result.stderr}")
        return wall, json.loads((Path(out) / "plan.geojson").read_text(encoding="utf-8"))


def district_flight_clearances(written: dict) -> list[tuple[str, float, float]]:
    """Per flight of a district ``plan.geojson``: its name, its least distance to a building of the GeoJSON (in
    the clip; metres, a local transverse Mercator at the map's origin) and the least it must keep."""
    import shapely
    import yaml
    from pyproj import Transformer

    from drake_mapp.report.georef import MapExportOptions
    from drake_mapp.scenario.examples import example_path

    district = yaml.safe_load(example_path("district").read_text(encoding="utf-8"))
    lon0, lat0 = district["map"]["origin"]
    local = Transformer.from_crs("EPSG:4326", f"+proj=tmerc +lat_0={lat0} +lon_0={lon0} +k=1 +x_0=0 +y_0=0 "
                                 "+ellps=WGS84 +units=m", always_xy=True)
    data = json.loads((example_path("district").parent / district["map"]["geojson"]).read_text(encoding="utf-8"))
    clip = shapely.box(*district["map"]["clip"])
    buildings = [shapely.geometry.shape(feature["geometry"]) for feature in data["features"]]
    buildings = [shapely.transform(b, lambda xy: np.column_stack(local.transform(xy[:, 0], xy[:, 1])))
                 for b in buildings if b.intersects(clip)]
    tree = shapely.STRtree(buildings)
    keep = {v["name"]: v["radius"] + district["clearance"] for v in district["vehicles"]}
    found = []
    for feature in written["features"]:
        if feature["geometry"]["type"] != "LineString":
            continue
        lonlat = np.array(feature["geometry"]["coordinates"])[:, :2]
        line = shapely.LineString(np.column_stack(local.transform(lonlat[:, 0], lonlat[:, 1])))
        near = tree.query(line, predicate="dwithin", distance=50.0)
        least = float(shapely.distance(line, np.array(buildings, dtype=object)[near]).min()) if len(near) else np.inf
        properties = feature["properties"]
        found.append((f"{properties['vehicle']} {properties['from']}->{properties['to']}", least,
                      keep[properties["vehicle"]] - MapExportOptions().chord_tolerance))
    return found


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--part", choices=("district", "window", "both"), default="both")
    args = parser.parse_args(argv)
    print(f"machine: {machine_description()}")
    if args.part in ("district", "both"):
        runs = [run_district() for _ in range(args.repeats)]
        walls = [wall for wall, _ in runs]
        print(f"\n## drake-mapp plan district (end to end, fresh process, {args.repeats} runs)\n")
        print(f"median {statistics.median(walls):.2f} s (min {min(walls):.2f}, max {max(walls):.2f}); goal <= 30 s")
        clearances = district_flight_clearances(runs[-1][1])
        name, least, needed = min(clearances, key=lambda found: found[1] - found[2])
        print(f"{len(clearances)} flights of plan.geojson against the GeoJSON's buildings: the closest, {name}, "
              f"{least:.3f} m (it must keep {needed:.3f} m)")
        if not clearances or least < needed:
            raise SystemExit("a written flight comes nearer a building than its body and clearance allow")
    if args.part in ("window", "both"):
        runs = [run_window() for _ in range(args.repeats)]
        last = runs[-1]
        print(f"\n## 2 km x 2 km window: {last['_buildings']} buildings, {last['_footprints']} footprints after "
              f"merging touching ones, {last['_pieces']} convex pieces ({last['_pieces_mean']:.2f} per footprint, "
              f"at most {last['_pieces_max']}); cover {last['_regions']} regions, worst ratio "
              f"{last['_worst_ratio']:.4f}, {last['_status']}\n")
        print("| stage | median (s) | min | max |\n| --- | ---: | ---: | ---: |")
        for name in (k for k in last if not k.startswith("_")):
            values = [run.get(name, 0.0) for run in runs]
            print(f"| {name} | {statistics.median(values):.2f} | {min(values):.2f} | {max(values):.2f} |")
        total = [run["load + decomposition"] + run["body inflation"] + run["geometry (exact, cover, table)"]
                 for run in runs]
        print(f"\ndecomposition + cover + distance table: median {statistics.median(total):.2f} s; goal <= 60 s")
        print("\nscaling-table row (the last run):\n" + last["_row"])
    print(f"\nafter: {machine_description()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
