"""Random worlds: valid, deterministic, and their promised outcome holds by independent check.

The independent check is an exact visibility-graph shortest path among the obstacle polygons (no regions,
no solver): a solvable world's length bounds must hold, a sealed customer must be unreachable.
"""

from __future__ import annotations

import heapq
import math
from pathlib import Path

import numpy as np
import pytest

from drake_mapp.exceptions import GeometryError
from drake_mapp.scenario import scenario_from_dict, scenario_to_dict
from drake_mapp.testing.worlds import (
    UNSOLVABLE_REASONS,
    WorldOptions,
    degenerate_world,
    random_scenario,
    random_world,
    world_to_dict,
)

SEEDS = range(12)


def _halfspaces(polygon: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    edges = np.roll(polygon, -1, axis=0) - polygon
    area = np.sum(polygon[:, 0] * np.roll(polygon[:, 1], -1) - np.roll(polygon[:, 0], -1) * polygon[:, 1])
    normals = np.column_stack([edges[:, 1], -edges[:, 0]]) * (1 if area > 0 else -1)
    normals /= np.linalg.norm(normals, axis=1)[:, None]
    return normals, np.sum(normals * polygon, axis=1)


def _visible(p, nodes, faces, eps=1e-9) -> np.ndarray:
    """Per node q, whether segment pq keeps out of the open interior of every polygon {A x <= b} (Cyrus-Beck
    clipping against all their faces at once). ``faces`` is (A, b, starts): the polygons' rows stacked, and the
    row each polygon starts at."""
    a, b, starts = faces
    if not len(a):
        return np.ones(len(nodes), dtype=bool)
    num = b - eps - a @ p  # (faces,)
    den = (nodes - p) @ a.T  # (nodes, faces)
    parallel = np.abs(den) < 1e-15
    with np.errstate(divide="ignore", invalid="ignore"):
        t = num / den
    entering = np.where(~parallel & (den < 0), t, 0.0)  # the segment enters the polygon after all of these
    leaving = np.where(~parallel & (den > 0), t, 1.0)  # and leaves it before all of these
    t0 = np.maximum(np.maximum.reduceat(entering, starts, axis=1), 0.0)
    t1 = np.minimum(np.minimum.reduceat(leaving, starts, axis=1), 1.0)
    outside_a_face = np.logical_or.reduceat(parallel & (num < 0), starts, axis=1)  # parallel, beyond one face
    crosses = (t1 - t0 > 1e-12) & ~outside_a_face
    return ~crosses.any(axis=1)


def shortest_free_paths(scenario, start, goals) -> list[float]:
    """Exact shortest obstacle-avoiding path length from ``start`` to each of ``goals`` (visibility graph over
    slightly grown polygons; a path turns only at their corners, never at another goal): one Dijkstra for all."""
    polygons = []
    for obstacle in scenario.obstacles:
        centre = obstacle.vertices.mean(axis=0)
        grown = centre + (obstacle.vertices - centre) * (1 + 1e-7) + np.sign(obstacle.vertices - centre) * 1e-9
        polygons.append((grown, _halfspaces(obstacle.vertices)))
    faces = (np.vstack([a for _, (a, _) in polygons]).reshape(-1, 2),
             np.concatenate([b for _, (_, b) in polygons] + [np.zeros(0)]),
             np.cumsum([0] + [len(b) for _, (_, b) in polygons[:-1]]))
    nodes = [np.asarray(start, float), *(np.asarray(goal, float) for goal in goals)]
    ends = range(1, len(nodes))
    for grown, _ in polygons:
        inside = np.all(grown >= scenario.bounds_min) and np.all(grown <= scenario.bounds_max)
        nodes += [v for v in grown if inside or (np.all(v >= scenario.bounds_min) and np.all(v <= scenario.bounds_max))]
    count = len(nodes)
    points = np.array(nodes)
    best = [math.inf] * count
    best[0] = 0.0
    queue = [(0.0, 0)]
    left = set(ends)
    while queue and left:
        distance, i = heapq.heappop(queue)
        if distance > best[i]:
            continue
        if i in ends:
            left.discard(i)
            continue
        visible = _visible(nodes[i], points, faces)
        for j in np.flatnonzero(visible).tolist():
            if j == i:
                continue
            step = float(np.linalg.norm(nodes[j] - nodes[i]))
            if distance + step >= best[j]:
                continue
            best[j] = distance + step
            heapq.heappush(queue, (best[j], j))
    return [best[i] for i in ends]


def shortest_free_path(scenario, start, goal) -> float:
    """Exact shortest obstacle-avoiding path length from ``start`` to ``goal``."""
    return shortest_free_paths(scenario, start, [goal])[0]


def _box(roi):
    return roi.vertices.min(axis=0), roi.vertices.max(axis=0)


def _box_distance(a, b) -> float:
    return float(np.linalg.norm(np.maximum(0.0, np.maximum(b[0] - a[1], a[0] - b[1]))))


def _polygon_box_distance(polygon: np.ndarray, box) -> float:
    """Distance between a convex polygon and a box (>= the true distance is what we need: vertex-based)."""
    lo, hi = box
    corners = np.array([[lo[0], lo[1]], [hi[0], lo[1]], [hi[0], hi[1]], [lo[0], hi[1]]])

    def point_segment(p, a, b):
        t = np.clip(np.dot(p - a, b - a) / np.dot(b - a, b - a), 0, 1)
        return float(np.linalg.norm(p - a - t * (b - a)))

    distances = [point_segment(p, a, b) for p in polygon for a, b in zip(corners, np.roll(corners, -1, 0), strict=True)]
    distances += [
        point_segment(p, a, b) for p in corners for a, b in zip(polygon, np.roll(polygon, -1, 0), strict=True)
    ]
    a, b = _halfspaces(polygon)
    if any(np.all(a @ c <= b) for c in corners) or any(np.all((v >= lo) & (v <= hi)) for v in polygon):
        return 0.0
    return min(distances)


@pytest.mark.parametrize("reason", [None, *UNSOLVABLE_REASONS])
def test_worlds_are_valid_and_deterministic(reason):
    options = WorldOptions(unsolvable=reason, customers=3, obstacle_count=6)
    for seed in SEEDS:
        world = random_world(seed, options=options)
        data = scenario_to_dict(world.scenario)
        assert scenario_to_dict(scenario_from_dict(data)) == data  # passes validation again
        assert world_to_dict(random_world(seed, options=options)) == world_to_dict(world)
        assert scenario_to_dict(random_scenario(seed, options=options)) == data
    assert world_to_dict(random_world(0, options=options)) != world_to_dict(random_world(1, options=options))


@pytest.mark.parametrize("seed", SEEDS)
def test_solvable_world_geometry_is_clean_and_bounds_hold(seed):
    options = WorldOptions(obstacle_count=7, clutter=0.2, customers=3, recharge_stations=2)
    world = random_world(seed, options=options)
    scenario = world.scenario
    assert world.solvable and world.reason is None and not world.hard
    assert len(scenario.obstacles) >= 4 and len(scenario.packages) == 3
    # Rois keep their clearance from every obstacle (so each has free space), obstacles from each other.
    for roi in scenario.regions_of_interest:
        for obstacle in scenario.obstacles:
            assert _polygon_box_distance(obstacle.vertices, _box(roi)) >= options.clearance - 1e-9
    for i, first in enumerate(scenario.obstacles):
        for second in scenario.obstacles[i + 1 :]:
            assert np.linalg.norm(first.vertices.mean(0) - second.vertices.mean(0)) > options.clearance
            a, b = _halfspaces(first.vertices)
            assert not any(np.all(a @ v < b) for v in second.vertices)
    # Promised upper bounds hold for the true shortest path between region centres.
    names = scenario.roi_names
    for a in names[:3]:
        others = [b for b in names if b != a]
        exacts = shortest_free_paths(scenario, scenario.region_of_interest(a).center,
                                     [scenario.region_of_interest(b).center for b in others])
        for b, exact in zip(others, exacts, strict=True):
            assert exact <= world.length_bound[(a, b)] + 1e-9, (a, b)
            assert (
                exact
                >= _box_distance(_box(scenario.region_of_interest(a)), _box(scenario.region_of_interest(b))) - 1e-9
            )
    # The battery suits the reference plan (for any order of packages): fly to the nearest station, recharge,
    # then for each package: any station -> origin -> destination -> nearest station, recharge; then home.
    stations = [r.name for r in scenario.regions_of_interest if r.kind == "recharge"]
    bound = world.length_bound
    for vehicle in scenario.vehicles:
        reach = vehicle.energy_capacity / vehicle.energy_per_length
        assert 0 < vehicle.initial_energy <= vehicle.energy_capacity
        assert min(bound[("depot", s)] for s in stations) <= vehicle.initial_energy / vehicle.energy_per_length
        for package in scenario.packages:
            o, d = package.origin, package.destination
            leg = max(bound[(s, o)] for s in stations) + bound[(o, d)] + min(bound[(d, s)] for s in stations)
            assert leg <= options.battery_tightness * reach + 1e-9
        assert max(bound[(s, "depot")] for s in stations) <= reach
    assert world.makespan_bound is not None and 0 < world.makespan_bound < math.inf


@pytest.mark.parametrize("seed", SEEDS)
def test_leg_exceeds_battery_reason_holds(seed):
    world = random_world(seed, options=WorldOptions(unsolvable="leg_exceeds_battery"))
    scenario = world.scenario
    assert not world.solvable and world.reason_code == "leg_exceeds_battery" and world.reason
    package = scenario.packages[0]
    assert package.name in world.reason and package.origin in world.reason
    origin = _box(scenario.region_of_interest(package.origin))
    for vehicle in scenario.vehicles:
        for roi in scenario.regions_of_interest:
            if roi.name != package.origin:
                needed = vehicle.energy_per_length * _box_distance(origin, _box(roi))
                assert needed > vehicle.energy_capacity, roi.name
    assert world.reason in scenario.description


@pytest.mark.parametrize("seed", SEEDS)
def test_stranded_at_start_reason_holds(seed):
    world = random_world(seed, options=WorldOptions(unsolvable="stranded_at_start", vehicles=2))
    scenario = world.scenario
    assert world.reason_code == "stranded_at_start" and not world.solvable
    for vehicle in scenario.vehicles:
        start = scenario.region_of_interest(vehicle.start)
        assert start.kind != "recharge"
        for roi in scenario.regions_of_interest:
            if roi.name != start.name:
                assert vehicle.energy_per_length * _box_distance(_box(start), _box(roi)) > vehicle.initial_energy
    assert scenario.packages


@pytest.mark.parametrize("seed", range(4))
def test_sealed_customer_is_unreachable(seed):
    world = random_world(seed, options=WorldOptions(unsolvable="sealed_customer"))
    scenario = world.scenario
    assert world.reason_code == "sealed_customer" and "c1" in world.reason
    assert any("c1" in (p.origin, p.destination) for p in scenario.packages)
    sealed = scenario.region_of_interest("c1").center
    for name in ("depot", "station1"):
        assert shortest_free_path(scenario, sealed, scenario.region_of_interest(name).center) == math.inf
    assert (
        shortest_free_path(
            scenario,
            scenario.region_of_interest("depot").center,
            scenario.region_of_interest("station1").center,
        )
        < math.inf
    )


def test_shortest_free_path_goes_around_a_block():
    scenario = degenerate_world("roi_touching_obstacle").scenario  # block [4, 6] x [3, 7]
    around_corner = math.hypot(4.5, 1.5) + math.hypot(0.5, 1.5)  # (1.5, 1.5) -> corner (6, 3) -> (6.5, 4.5)
    assert math.isclose(shortest_free_path(scenario, (1.5, 1.5), (6.5, 4.5)), around_corner, rel_tol=1e-6)
    assert math.isclose(shortest_free_path(scenario, (1.5, 1.5), (1.5, 8.5)), 7.0)


def test_worlds_without_stations_and_with_many_vehicles():
    world = random_world(5, options=WorldOptions(recharge_stations=0, vehicles=3, customers=2, packages=4))
    assert world.solvable and len(world.scenario.vehicles) == 3 and len(world.scenario.packages) == 4
    assert all(v.initial_energy == v.energy_capacity for v in world.scenario.vehicles)


def test_impossible_options_are_refused():
    with pytest.raises(ValueError, match="unsolvable"):
        WorldOptions(unsolvable="bad weather")
    with pytest.raises(ValueError, match="battery_tightness"):
        WorldOptions(battery_tightness=0)
    with pytest.raises(GeometryError, match="could not place"):
        random_world(0, options=WorldOptions(map_size=4.0, customers=8))


def test_worlds_are_identical_across_processes():
    import json
    import os
    import subprocess
    import sys

    code = (
        "import json; from drake_mapp.testing.worlds import random_world, world_to_dict, WorldOptions; "
        "print(json.dumps(world_to_dict(random_world(5, options=WorldOptions(unsolvable='sealed_customer')))))"
    )
    here = json.dumps(world_to_dict(random_world(5, options=WorldOptions(unsolvable="sealed_customer"))))
    repo = str(Path(__file__).resolve().parents[2])
    hash_seed = "2" if os.environ.get("PYTHONHASHSEED") == "1" else "1"  # another hash seed than this process's
    env = {**os.environ, "PYTHONHASHSEED": hash_seed, "PYTHONPATH": repo}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
    assert out.stdout.strip() == here
