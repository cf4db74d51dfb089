"""Issue 9: the adaptive geometry. A capped cover is never called "not connected" when the free space is
connected (and the error names the cap); linear paths on a random 50-obstacle world are within the tolerance
of the exact shortest free path (checked by an independent visibility graph of this file); every flown path
keeps clearance >= the body radius from the ORIGINAL obstacles, in 2D and 3D (checked by code of this file);
the inflation and the scenario's body checks."""

from __future__ import annotations

import itertools
from dataclasses import replace

import numpy as np
import pytest

from drake_mapp.exceptions import GeometryError, InfeasibleMission, ScenarioError
from drake_mapp.geometry.cover.builder import RegionCoverOptions
from drake_mapp.geometry.free_space import free_space_oracle
from drake_mapp.geometry.stage import GeometryOptions, build_geometry
from drake_mapp.mission import plan_mission
from drake_mapp.scenario import load_scenario, scenario_from_dict, scenario_to_dict
from drake_mapp.scenario.examples import example_path
from drake_mapp.testing.builders import two_rooms
from drake_mapp.testing.oracles import shortest_free_lengths, strictly_inside_polygon
from drake_mapp.testing.worlds import WorldOptions, random_world


def _with(scenario, *, radius=None, max_regions="keep"):
    data = scenario_to_dict(scenario)
    if radius is not None:
        for vehicle in data["vehicles"]:
            vehicle["radius"] = radius
    if max_regions != "keep":
        data["free_space"]["max_regions"] = max_regions
    return scenario_from_dict(data)


def test_a_capped_cover_is_blamed_with_its_cap_never_called_not_connected():
    scenario = _with(two_rooms(), max_regions=2)  # one region per room: the door needs a third
    points = {name: scenario.region_of_interest(name).center for name in scenario.roi_names}
    assert np.isfinite(shortest_free_lengths(scenario, points)[("depot", "shop")])  # connected, independently
    for run in (lambda: build_geometry(scenario), lambda: plan_mission(scenario)):
        with pytest.raises(GeometryError) as error:
            run()
        text = str(error.value)
        assert "not connected" not in text
        assert "max_regions = 2" in text and "free space connects" in text
    # without the cap the same map plans
    assert plan_mission(_with(scenario, max_regions=None)).ok


def test_a_disconnected_free_space_is_called_so():
    scenario = two_rooms(door=False)
    with pytest.raises(GeometryError, match="not connected to 'depot' in the free space itself"):
        build_geometry(scenario)


def test_unreachable_customer_is_infeasible_not_a_cover_failure():
    scenario = load_scenario(example_path("unreachable_customer"))
    oracle = free_space_oracle(scenario)
    assert not oracle.connected("depot", "c2")
    with pytest.raises((GeometryError, InfeasibleMission), match="free space itself|no free path"):
        plan_mission(scenario)


def exact_lengths_by_shapely(scenario, points: dict) -> dict:
    """Independent of drake_mapp's visibility graph (no tangent filter, no raster, no pushed corners): Dijkstra
    over every pair of nodes (the points, and every obstacle corner moved 1e-7 out from its polygon's centroid),
    a segment blocked when its interior meets an obstacle's interior (a DE-9IM pattern in GEOS)."""
    import shapely
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    polygons = np.array([shapely.Polygon(o.vertices).convex_hull for o in scenario.obstacles])
    names = list(points)
    nodes = [np.asarray(points[n], dtype=float) for n in names]
    for obstacle in scenario.obstacles:
        centre = obstacle.vertices.mean(axis=0)
        for vertex in obstacle.vertices:
            out = vertex + 1e-7 * (vertex - centre) / np.linalg.norm(vertex - centre)
            if np.all(out >= scenario.bounds_min) and np.all(out <= scenario.bounds_max):
                nodes.append(out)
    nodes = np.array(nodes)
    i, j = np.triu_indices(len(nodes), k=1)
    segments = shapely.linestrings(np.stack([nodes[i], nodes[j]], axis=1))
    # the interiors meet ("T********") on the (segment, obstacle) pairs that meet at all (an STRtree query): half
    # the time of testing every segment against the union of the obstacles, and the same answer. Of two shapes
    # that meet, the interiors meet unless they only touch (DE-9IM), and touches takes a third of the time of
    # relate_pattern
    pair_segment, pair_obstacle = shapely.STRtree(polygons).query(segments, predicate="intersects")
    met = ~shapely.touches(segments[pair_segment], polygons[pair_obstacle])
    free = np.ones(len(segments), dtype=bool)
    free[pair_segment[met]] = False
    weights = np.linalg.norm(nodes[j[free]] - nodes[i[free]], axis=1)
    graph = coo_matrix((weights, (i[free], j[free])), shape=(len(nodes), len(nodes))).tocsr()
    distance = dijkstra(graph, directed=False, indices=np.arange(len(names)))
    return {(a, b): float(distance[x, y]) for (x, a), (y, b) in itertools.permutations(enumerate(names), 2)}


def test_random_world_of_50_obstacles_linear_paths_within_tolerance():
    # 50 obstacles on a 40 m map, about as dense as 100 on 56 m: the oracle's segments grow with the square of
    # the corners (100 obstacles took 9 s of CPU, 5 of them the oracle's). This world needs the refinement round.
    # Larger worlds, against the package's own visibility graph: benchmarks/bench_scaling.py (50 to 1000).
    world = random_world(5, options=WorldOptions(map_size=40.0, obstacle_count=50, clutter=0.3, customers=5,
                                                 recharge_stations=2, max_regions=None))
    scenario = world.scenario
    assert len(scenario.obstacles) >= 40
    geometry = build_geometry(scenario, options=GeometryOptions(path_tolerance=0.01))
    assert "refinement (visibility)" in geometry.stage_times_s
    independent = exact_lengths_by_shapely(scenario, geometry.cover.roi_points)
    for (a, b), path in geometry.distances.paths.items():
        exact = independent[(a, b)]
        assert geometry.free_space.lengths[(a, b)] == pytest.approx(exact, rel=1e-6, abs=1e-6)
        assert exact - 1e-6 <= path.length <= 1.01 * exact + 1e-9, (a, b, path.length, exact)
    assert geometry.status == "within_tolerance" and not geometry.cover.cap_reached


def _samples(flown, count=2000):
    trajectory = flown.smooth.trajectory
    times = np.linspace(trajectory.start_time(), trajectory.end_time(), count)
    return np.array([trajectory.value(t).ravel() for t in times])


def test_body_radius_clearance_on_every_flown_path_2d():
    radius = 0.2
    scenario = _with(two_rooms(), radius=radius)
    plan = plan_mission(scenario)
    assert plan.ok and plan.paths
    for flown in plan.paths:
        assert flown.quality.clearance >= radius - 1e-6 and flown.quality.required_clearance == radius
        points = _samples(flown)
        for obstacle in scenario.obstacles:  # not within (radius - 1e-6) of any face of the original polygon
            assert not strictly_inside_polygon(obstacle.vertices, points, margin=-(radius - 1e-6)).any()


def test_body_radius_clearance_on_every_flown_path_3d_city_block():
    scenario = load_scenario(example_path("city_block"))
    radius = scenario.body_radius
    assert scenario.dimension == 3 and radius == 0.25
    plan = plan_mission(scenario)
    assert plan.ok and plan.paths
    for flown in plan.paths:
        points = _samples(flown)
        for obstacle in scenario.obstacles:  # boxes: exact distance by coordinates
            low, high = obstacle.vertices.min(axis=0), obstacle.vertices.max(axis=0)
            distance = np.linalg.norm(np.maximum(np.maximum(low - points, points - high), 0.0), axis=1)
            assert distance.min() >= radius - 1e-6, (flown.origin, flown.destination, obstacle.name)
        assert flown.quality.clearance >= radius - 1e-6


def test_the_paper_file_stays_a_point_vehicle():
    scenario = load_scenario(example_path("paper_delivery"))
    assert scenario.body_radius == 0.0


def test_a_region_of_interest_too_small_for_the_body_is_a_scenario_error():
    with pytest.raises(ScenarioError, match="too small to hold the vehicle body"):
        _with(two_rooms(), radius=0.6)  # its boxes are 1 x 1: inscribed radius 0.5


def test_cover_options_keep_the_paper_cover_size():
    scenario = load_scenario(example_path("paper_delivery"))
    options = RegionCoverOptions.from_scenario(scenario)
    assert options.max_regions == 40  # the paper's file keeps its cap; the default is none
    assert RegionCoverOptions().max_regions is None
    unbounded = replace(scenario.free_space, max_regions=None)
    assert RegionCoverOptions.from_scenario(replace(scenario, free_space=unbounded)).max_regions is None


def test_cli_plan_radius_overrides_every_vehicle_and_reports_the_clearance(tmp_path, capsys):
    from drake_mapp.cli import main

    code = main(["plan", str(example_path("two_rooms")), "--radius", "0.2", "--out", str(tmp_path)])
    out = capsys.readouterr().out
    assert code == 0 and "consistent plan" in out
    line = next(text for text in out.splitlines() if text.startswith("clearance of the flown paths"))
    assert float(line.split(":")[1].split()[0]) >= 0.2 - 1e-3  # printed to 3 decimals
    with pytest.raises(SystemExit) as exit_:
        main(["plan", str(example_path("two_rooms")), "--radius", "-1"])
    assert exit_.value.code == 2


def test_minimum_clearance_skips_far_polygons_without_changing_the_answer():
    from drake_mapp.trajectory.metrics import minimum_clearance, signed_distance_to_polygons

    world = random_world(3, options=WorldOptions(map_size=40.0, obstacle_count=60, clutter=0.3))
    polygons = [o.vertices for o in world.scenario.obstacles]
    rng = np.random.default_rng(0)
    for _ in range(5):
        start = rng.uniform(-20, 20, 2)
        points = start + np.cumsum(rng.normal(scale=0.3, size=(400, 2)), axis=0)
        assert minimum_clearance(points, polygons) == signed_distance_to_polygons(points, polygons).min()
