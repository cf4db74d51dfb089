"""One flight's smooth path: solved by the chosen method, checked apart from its optimiser, and as flown.

Takes a linear path through the cover (its regions and waypoints) and
:class:`~drake_mapp.mission.options.MissionOptions`;
gives the :class:`~drake_mapp.trajectory.common.SmoothPath` of ``bezier``, ``misocp`` or ``gcs``
(:func:`solve_smooth_path`, re-solved where it strays from its linear path; :func:`flown_back`: the flight back's,
reversed, where that is the optimum), its independent check against the
scenario's obstacle polygons (:func:`check_path`, with the faults in words from :func:`path_faults`), the
:class:`~drake_mapp.mission.results.FlownPath` of a navigate action with its vehicle's limits checked on it, and
the exact shortest free path between each flight's end points that its flown length is judged against
(:func:`with_shortest_lengths`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace

import numpy as np

from drake_mapp.exceptions import OptionsError
from drake_mapp.flight.limits import LimitOptions, check_limits, has_limits
from drake_mapp.geometry.cover.builder import RegionCover
from drake_mapp.geometry.free_space import FreeSpace
from drake_mapp.geometry.linear import LinearPath
from drake_mapp.geometry.visibility import visibility_paths
from drake_mapp.mission.options import METHODS, MissionOptions
from drake_mapp.mission.results import FlownPath
from drake_mapp.scenario import Scenario
from drake_mapp.trajectory.bezier import solve_bezier_path
from drake_mapp.trajectory.common import SmoothPath
from drake_mapp.trajectory.gcs import solve_gcs_restriction
from drake_mapp.trajectory.metrics import PathQuality, evaluate_path, path_length
from drake_mapp.trajectory.misocp import solve_misocp_path
from drake_mapp.trajectory.turning import enforce_turning_radius

__all__ = ["solve_smooth_path", "flown_back", "flown_length_limit", "check_path", "path_faults", "flown_path",
           "with_limits", "with_shortest_lengths"]


def flown_length_limit(options: MissionOptions) -> float:
    """How many times its linear path a smooth path may be before it is re-solved: a linear path within
    ``path_tolerance`` of the shortest free path and a smooth one within this of the linear one is within
    ``flown_path_tolerance`` of the shortest."""
    return (1.0 + options.flown_path_tolerance) / (1.0 + options.path_tolerance)


def solve_smooth_path(linear: LinearPath, cover: RegionCover, *, method: str = "bezier",
                      options: MissionOptions | None = None, min_turning_radius: float | None = None) -> SmoothPath:
    """The smooth path of ``method`` through the regions of ``linear``, between its fixed end points.

    A path longer than :func:`flown_length_limit` times the linear path is re-solved with two Bezier segments in
    every region and with GCS on the same region path, and the shortest of the three is kept (its ``message``
    says so). With ``min_turning_radius`` the Bezier QP is tightened until curvature <= 1 / radius
    (:func:`~drake_mapp.trajectory.turning.enforce_turning_radius`) and not re-solved for length; whether the
    bound holds is for the caller to check (:func:`~drake_mapp.trajectory.metrics.evaluate_path`), as for the
    other methods.
    """
    options = options or MissionOptions(method=method)
    regions = [cover.regions[i] for i in linear.region_path]
    start, goal = linear.waypoints[0], linear.waypoints[-1]
    if method == "bezier" and min_turning_radius is not None:
        tightened = enforce_turning_radius(regions, start, goal, min_turning_radius, waypoints=linear.waypoints,
                                           options=options.bezier)
        return replace(tightened.path, region_path=tuple(linear.region_path))
    if method == "bezier":
        path = solve_bezier_path(regions, start, goal, waypoints=linear.waypoints, options=options.bezier,
                                 region_path=linear.region_path)
    elif method == "misocp":
        path = solve_misocp_path(regions, start, goal, options=options.misocp, region_path=linear.region_path)
    elif method == "gcs":
        path = solve_gcs_restriction(regions, start, goal, options=options.gcs, region_path=linear.region_path)
    else:
        raise OptionsError(f"method must be one of {', '.join(METHODS)}, not {method!r}")
    return _refined(path, linear, regions, options)


def flown_back(smooth: Mapping[tuple[str, str], SmoothPath], pair: tuple[str, str],
               options: MissionOptions) -> SmoothPath | None:
    """The smooth path of ``pair`` as the reversed path of the flight back, if that one is solved and reversing
    gives the optimum: the Bezier QP with durations from the linear path (or the paper's unit ones) is the same
    program on the reversed region path (the linear path back is the reversed one), strictly convex, so its one
    optimum is the reversed one (measured on the 200-obstacle world: lengths within 6e-10, control points within
    8e-5 of solving it). None otherwise: explicit durations, the mixed-integer baseline (its optimum within a gap
    need not be unique), GCS."""
    back = smooth.get((pair[1], pair[0]))
    if back is None or options.method != "bezier" or options.bezier.durations is not None:
        return None
    return back.reversed()


def _refined(path: SmoothPath, linear: LinearPath, regions, options: MissionOptions) -> SmoothPath:
    """``path``, or a shorter re-solve if it is longer than :func:`flown_length_limit` times ``linear``."""
    limit = flown_length_limit(options) * linear.length
    if not path.ok or path_length(path) <= limit * (1 + 1e-9):
        return path
    first = path_length(path)
    start, goal = linear.waypoints[0], linear.waypoints[-1]
    midpoints = (linear.waypoints[:-1] + linear.waypoints[1:]) / 2
    waypoints = np.insert(linear.waypoints, np.arange(1, len(linear.waypoints)), midpoints, axis=0)
    doubled = tuple(i for i in linear.region_path for _ in range(2))
    candidates = [
        solve_bezier_path([region for region in regions for _ in range(2)], start, goal, waypoints=waypoints,
                          options=options.bezier, region_path=doubled),
        solve_gcs_restriction(regions, start, goal, options=options.gcs, region_path=linear.region_path),
    ]
    best = min((c for c in candidates if c.ok), key=path_length, default=path)
    if path_length(best) >= first:
        return path
    return replace(best, message=f"re-solved ({best.method}): the {path.method} path was {first / linear.length:.4f} "
                                 f"times its linear path, above {flown_length_limit(options):.4f}")


def check_path(scenario: Scenario, linear: LinearPath, path: SmoothPath, radius: float | None) -> PathQuality:
    """Measure a path and check it independently of the optimiser (against the obstacle polygons)."""
    return evaluate_path(path, scenario, start_roi=linear.origin, goal_roi=linear.destination,
                         linear_length=linear.length, min_turning_radius=radius,
                         required_clearance=scenario.body_radius)


def path_faults(quality: PathQuality) -> str:
    faults = []
    if not quality.obstacle_free:
        faults.append(f"it comes too close to an obstacle (clearance {quality.clearance:.3g}, needs "
                      f"{quality.required_clearance:.3g})")
    if not quality.inside_bounds:
        faults.append("it leaves the map")
    if not quality.c2_continuous:
        faults.append(f"it is not C2 at a joint (jumps {', '.join(f'{j:.2g}' for j in quality.max_joint_jump)})")
    if not (quality.starts_in_roi and quality.ends_in_roi):
        faults.append("it does not start and end in its regions of interest")
    if quality.turning_radius_ok is False:
        faults.append(f"its curvature {quality.max_curvature:.3g} exceeds 1 / the turning radius")
    return "; ".join(faults)


def flown_path(index, action, distances, smooth, checked) -> FlownPath:
    vehicle, origin, destination = action.parameters
    pair = (origin, destination)
    return FlownPath(schedule_index=index, vehicle=vehicle, origin=origin, destination=destination,
                     linear=distances.paths[pair], smooth=smooth[pair].retimed(action.duration),
                     quality=checked[pair])


def with_limits(scenario: Scenario, path: FlownPath, options: LimitOptions) -> FlownPath:
    """The flight with its vehicle's limits checked on it as flown (its own duration)."""
    vehicle = scenario.vehicle(path.vehicle)
    if not has_limits(vehicle):
        return path
    return replace(path, limits=check_limits(path.smooth, vehicle, altitude=scenario.altitude, options=options))


def with_shortest_lengths(scenario: Scenario, paths: tuple[FlownPath, ...],
                          free_space: FreeSpace | None) -> tuple[FlownPath, ...]:
    """The flights with ``shortest_length`` set: the exact shortest free path between each one's end points
    among ``scenario``'s obstacles (the body-inflated ones the geometry planned in). The oracle's length where
    the ends are its points, else a visibility graph between the ends. 2D only: 3D flights are left as they are.
    """
    if scenario.dimension != 2 or not paths:
        return paths
    known = {}
    if free_space is not None and free_space.exact:
        for (a, b), length in free_space.lengths.items():
            known[(tuple(np.round(free_space.points[a], 9)), tuple(np.round(free_space.points[b], 9)))] = length
    ends = [tuple(tuple(np.round(p.linear.waypoints[k], 9)) for k in (0, -1)) for p in paths]
    missing = sorted({point for pair in ends if pair not in known for point in pair})
    if missing:
        graph = visibility_paths([o.vertices for o in scenario.obstacles], np.array(missing), scenario.bounds_min,
                                 scenario.bounds_max).lengths()
        for i, a in enumerate(missing):
            for j, b in enumerate(missing):
                known.setdefault((a, b), float(graph[i, j]))
    return tuple(replace(p, shortest_length=known[pair]) for p, pair in zip(paths, ends, strict=True))
