"""Path quality and independent checks, the same for every smooth-path method.

Takes a :class:`~drake_mapp.trajectory.common.SmoothPath` and the scenario; gives numbers (length, ratio to
the linear length, maximum curvature by the paper's equation 13, integral of squared snap, minimum
clearance) and checks (obstacle free, inside the bounds, C2 at the joints in time, endpoints in the right
regions of interest, turning radius) as a frozen :class:`PathQuality`.

The checks are independent of the optimisers: every number is evaluated through the path's Drake
trajectory (``SmoothPath.trajectory``, a ``CompositeTrajectory`` of ``BezierCurve`` pieces: ``vector_values``
of the piece and of its ``MakeDerivative(k)``), never through the Bernstein and derivative matrices of
:mod:`drake_mapp.trajectory.common` that the optimisers build their programs from, so a wrong matrix cannot
fool both the optimiser and its check. The samples are measured against the scenario's ORIGINAL obstacle
polygons and region-of-interest polygons, never the IRIS regions the optimiser was given: in 2D, with
footprints (a map's buildings, non-convex obstacles), the footprints as given with their holes
(:func:`~drake_mapp.scenario.footprints.original_polygons`, by Shapely, :func:`signed_clearance`), never the
convex pieces the planner used.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import shapely

from drake_mapp.scenario import Scenario
from drake_mapp.scenario.footprints import original_polygons
from drake_mapp.trajectory.common import SmoothPath

_COARSE_STEP = 64
"""Every this many samples are measured first by :func:`scenario_clearance` (the rest only where needed)."""
_RUN = 256
""":func:`minimum_clearance` measures the samples of a path in runs of this many."""
DEFAULT_SPACING = 0.01
"""Dense sampling: at most this distance (map units) between consecutive samples of the curve."""


@dataclass(frozen=True, kw_only=True)
class PathCheckOptions:
    """How densely and how strictly :func:`evaluate_path` checks a path."""

    spacing: float = DEFAULT_SPACING
    """At most this distance (map units) between consecutive samples of the curve."""
    tolerance: float = 1e-6
    """Distance (map units) by which a sample may miss the clearance or the bounds."""
    continuity_tolerance: float = 1e-4
    """Largest relative jump of position, velocity or acceleration at a joint that still counts as C2."""


@dataclass(frozen=True)
class PathQuality:
    """Numbers and checks of one smooth path (see :func:`evaluate_path`)."""

    length: float
    length_ratio: float
    """length / the linear path's length (NaN if no linear length given)."""
    max_curvature: float
    snap: float
    """Integral over time of |d^4 x / dt^4|^2, in the path's own timing."""
    clearance: float
    """Minimum signed distance from the samples to the obstacle polygons (negative: inside one)."""
    solve_time_s: float
    obstacle_free: bool
    inside_bounds: bool
    c2_continuous: bool
    max_joint_jump: tuple[float, float, float]
    """Largest relative jump of position, velocity, acceleration (in time) across the joints."""
    starts_in_roi: bool
    ends_in_roi: bool
    turning_radius_ok: bool | None
    """max_curvature <= 1 / min_turning_radius, or None when no radius is given."""
    required_clearance: float = 0.0
    """The vehicle body (radius + the scenario's clearance): obstacle_free means clearance >= this."""

    @property
    def valid(self) -> bool:
        return (self.obstacle_free and self.inside_bounds and self.c2_continuous and self.starts_in_roi
                and self.ends_in_roi and self.turning_radius_ok is not False)


def _pieces(path: SmoothPath) -> list:
    """The Drake ``BezierCurve`` pieces of the path's trajectory, in time order."""
    trajectory = path.trajectory
    return [trajectory.segment(i) for i in range(trajectory.get_number_of_segments())]


def _derivative_values(piece, order: int, times: np.ndarray) -> np.ndarray:
    """``d^order x / dt^order`` of one Drake piece at ``times``, as ``(len(times), d)``."""
    if order == 0:
        return np.asarray(piece.vector_values(times)).T
    if order > piece.order():
        return np.zeros((len(times), piece.rows()))
    return np.asarray(piece.MakeDerivative(order).vector_values(times)).T


def _chord(piece) -> float:
    """Length of the control polygon of a Drake piece (an upper bound on its arc length)."""
    return float(np.linalg.norm(np.diff(np.asarray(piece.control_points()), axis=1), axis=0).sum())


def sample_path(path: SmoothPath, *, spacing: float = DEFAULT_SPACING, minimum_per_segment: int = 200,
                derivatives: int = 2) -> tuple[np.ndarray, list[np.ndarray]]:
    """Dense samples of the path's Drake trajectory: times and ``[x, dx/dt, d2x/dt2, ...]`` (each
    ``(samples, d)``), with at least ``minimum_per_segment`` samples per piece."""
    times, values = [], [[] for _ in range(derivatives + 1)]
    for piece in _pieces(path):
        count = max(minimum_per_segment, int(np.ceil(_chord(piece) / spacing)) + 1)
        t = np.linspace(piece.start_time(), piece.end_time(), count)
        times.append(t)
        for k in range(derivatives + 1):
            values[k].append(_derivative_values(piece, k, t))
    return np.concatenate(times), [np.vstack(v) for v in values]


def curvature(velocity: np.ndarray, acceleration: np.ndarray) -> np.ndarray:
    """Equation 13 of the paper, |x'y'' - y'x''| / |v|^3 (in any dimension |v x a| / |v|^3).

    Where the speed vanishes (a stop) the curvature is undefined and returned as NaN.
    """
    speed = np.linalg.norm(velocity, axis=1)
    if velocity.shape[1] == 2:
        cross = np.abs(velocity[:, 0] * acceleration[:, 1] - velocity[:, 1] * acceleration[:, 0])
    else:
        cross = np.sqrt(np.maximum(speed**2 * np.sum(acceleration**2, axis=1)
                                   - np.sum(velocity * acceleration, axis=1) ** 2, 0.0))
    scale = max(float(speed.max()), 1e-300)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(speed > 1e-6 * scale, cross / speed**3, np.nan)


def max_curvature(path: SmoothPath, *, spacing: float = DEFAULT_SPACING) -> float:
    """Maximum curvature over dense samples (stops, where it is undefined, are skipped)."""
    _, (_, velocity, acceleration) = sample_path(path, spacing=spacing)
    values = curvature(velocity, acceleration)
    return float(np.nanmax(values)) if np.any(np.isfinite(values)) else float("nan")


def path_length(path: SmoothPath, *, nodes: int = 32) -> float:
    """Arc length, by Gauss-Legendre quadrature of the speed on each segment (2 halves, 32 nodes each)."""
    return float(segment_lengths(path, nodes=nodes).sum())


def segment_lengths(path: SmoothPath, *, nodes: int = 32) -> np.ndarray:
    """Arc length of each piece of the Drake trajectory (Gauss-Legendre of the speed on each half), measured once
    per path (the planner, the flight limits and the checks all ask)."""
    key = ("segment_lengths", nodes)
    if key not in path._measured:
        path._measured[key] = _segment_lengths(path, nodes)
    return path._measured[key].copy()


def _segment_lengths(path: SmoothPath, nodes: int) -> np.ndarray:
    x, w = np.polynomial.legendre.leggauss(nodes)
    pieces = _pieces(path)
    lengths = np.zeros(len(pieces))
    for i, piece in enumerate(pieces):
        t0, duration = piece.start_time(), piece.end_time() - piece.start_time()
        halves = [t0 + (low + (x + 1) / 4) * duration for low in (0.0, 0.5)]
        velocity = _derivative_values(piece, 1, np.concatenate(halves))  # one derivative, both halves
        for half in (velocity[:nodes], velocity[nodes:]):
            lengths[i] += float(np.sum(w / 4 * duration * np.linalg.norm(half, axis=1)))
    return lengths


def snap_integral(path: SmoothPath) -> float:
    """Integral over time of the squared snap, exactly (a degree < 4 piece contributes 0)."""
    return squared_derivative_integral(path, 4)


def squared_derivative_integral(path: SmoothPath, order: int) -> float:
    """Integral over time of |d^k x / dt^k|^2 (order 3: jerk, 4: snap), exact up to round-off: on each
    piece of degree n the integrand is a polynomial of degree 2(n - k), which Gauss-Legendre with n - k + 1
    nodes integrates exactly."""
    total = 0.0
    for piece in _pieces(path):
        if order > piece.order():
            continue
        x, w = np.polynomial.legendre.leggauss(piece.order() - order + 1)
        t0, duration = piece.start_time(), piece.end_time() - piece.start_time()
        values = _derivative_values(piece, order, t0 + (x + 1) / 2 * duration)
        total += float(np.sum(w * duration / 2 * np.sum(values**2, axis=1)))
    return total


def signed_distance_to_polygons(points: np.ndarray, polygons: Sequence[np.ndarray]) -> np.ndarray:
    """Per point, the minimum signed distance to the convex polygons (2D, vertices in order; < 0 inside)."""
    best = np.full(points.shape[0], np.inf)
    for vertices in polygons:
        vertices = np.asarray(vertices, dtype=float)
        starts, ends = vertices, np.roll(vertices, -1, axis=0)
        edges = ends - starts
        normals = np.stack([edges[:, 1], -edges[:, 0]], axis=1)
        normals /= np.linalg.norm(normals, axis=1, keepdims=True)
        centroid = vertices.mean(axis=0)
        flip = np.sum(normals * (centroid - starts), axis=1) > 0  # make the normals point outwards
        normals[flip] *= -1
        # Distance from each point to each edge segment.
        rel = points[:, None, :] - starts[None, :, :]
        along = np.clip(np.sum(rel * edges[None], axis=2) / np.sum(edges**2, axis=1)[None], 0.0, 1.0)
        nearest = starts[None] + along[..., None] * edges[None]
        distance = np.linalg.norm(points[:, None, :] - nearest, axis=2).min(axis=1)
        inside = np.all(np.sum(rel * normals[None], axis=2) <= 0.0, axis=1)
        best = np.minimum(best, np.where(inside, -distance, distance))
    return best


def signed_clearance(points: np.ndarray, polygons: Sequence[shapely.Polygon]) -> np.ndarray:
    """Per 2D point, the signed distance to the nearest of the Shapely ``polygons`` (any simple polygons,
    holes kept; < 0 inside one: minus the distance to its boundary), by Shapely (GEOS) alone."""
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    if not len(polygons):
        return np.full(len(points), np.inf)
    shapes = np.array(polygons, dtype=object)
    tree = shapely.STRtree(shapes)
    samples = shapely.points(points)
    (_, nearest), distance = tree.query_nearest(samples, return_distance=True, all_matches=False)
    inside = distance == 0.0
    if inside.any():
        hits = nearest[inside]
        distance = distance.copy()
        distance[inside] = -shapely.distance(shapely.boundary(shapes[hits]), samples[inside])
    return distance


def scenario_clearance(points: np.ndarray, scenario: Scenario) -> float:
    """The least signed distance from the 2D ``points`` (consecutive samples of a path) to the scenario's
    obstacles as given (footprints with their holes, convex obstacles:
    :func:`~drake_mapp.scenario.footprints.original_polygons`); inf: none.

    Exact, without measuring every sample: the signed distance changes by at most the distance moved, so a
    stretch of samples between two measured ones, of polyline length L, is no nearer than the smaller of
    their values less L / 2; only the stretches whose bound could beat the least value found are measured
    sample by sample."""
    if not scenario.footprints:
        polygons = [o.vertices for o in scenario.obstacles]
        return minimum_clearance(points, polygons) if polygons else float("inf")
    polygons = original_polygons(scenario)
    points = np.asarray(points, dtype=float)
    marks = np.unique(np.append(np.arange(0, len(points), _COARSE_STEP), len(points) - 1))
    measured = signed_clearance(points[marks], polygons)
    best = float(measured.min())
    steps = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))])
    bound = np.minimum(measured[:-1], measured[1:]) - 0.5 * np.diff(steps[marks])
    for k in np.flatnonzero(bound < best):
        best = min(best, float(signed_clearance(points[marks[k]:marks[k + 1] + 1], polygons).min()))
    return best


def minimum_clearance(points: np.ndarray, polygons: Sequence[np.ndarray]) -> float:
    """The minimum over points and polygons of :func:`signed_distance_to_polygons`, exactly, measuring only
    the polygons that can hold the minimum. The points are taken in runs of :data:`_RUN` consecutive samples
    (a path's samples: each run spans a short stretch); the gap between a polygon's bounding box and a run's
    is a lower bound on its distance to every point of the run, so per run the polygons are measured nearest
    first by that gap, until the gap exceeds the least distance found (or, that being negative, is above 0: no
    point of the run lies in the polygon's box)."""
    points = np.asarray(points, dtype=float)
    shapes = [np.asarray(p, dtype=float) for p in polygons]
    if not shapes:
        return float("inf")
    lows = np.array([shape.min(axis=0) for shape in shapes])
    highs = np.array([shape.max(axis=0) for shape in shapes])
    best = float("inf")
    for first in range(0, len(points), _RUN):
        run = points[first:first + _RUN]
        low, high = run.min(axis=0), run.max(axis=0)
        gap = np.linalg.norm(np.maximum(np.maximum(lows - high, low - highs), 0.0), axis=1)
        for index in np.argsort(gap, kind="stable"):
            if gap[index] > max(best, 0.0):
                break
            best = min(best, float(signed_distance_to_polygons(run, [shapes[index]]).min()))
    return best


def _is_box(vertices: np.ndarray) -> bool:
    low, high = vertices.min(axis=0), vertices.max(axis=0)
    on_faces = np.isclose(vertices, low, atol=1e-12) | np.isclose(vertices, high, atol=1e-12)
    return len(vertices) >= 2 ** vertices.shape[1] and bool(on_faces.all())


def signed_distance_to_polyhedra(points: np.ndarray, polyhedra: Sequence[np.ndarray]) -> np.ndarray:
    """Per point (any dimension), the minimum signed distance to the convex hulls of ``polyhedra`` (< 0
    inside). Exact for axis-aligned boxes (the 3D obstacles of a city block); for another hull, outside it, a
    lower bound (the most violated face), so a clearance check built on it never passes a path that is too
    close."""
    from pydrake.geometry.optimization import HPolyhedron, VPolytope

    best = np.full(points.shape[0], np.inf)
    for vertices in polyhedra:
        vertices = np.asarray(vertices, dtype=float)
        if _is_box(vertices):
            low, high = vertices.min(axis=0), vertices.max(axis=0)
            outside = np.linalg.norm(np.maximum(np.maximum(low - points, points - high), 0.0), axis=1)
            depth = np.minimum(points - low, high - points).min(axis=1)
            distance = np.where(depth > 0, -depth, outside)
        else:
            hull = HPolyhedron(VPolytope(vertices.T))
            a, b = hull.A(), hull.b()
            distance = ((points @ a.T - b) / np.linalg.norm(a, axis=1)).max(axis=1)
        best = np.minimum(best, distance)
    return best


def _roi_distance(point: np.ndarray, vertices: np.ndarray) -> float:
    if point.shape[0] == 2:
        return float(signed_distance_to_polygons(point[None], [vertices])[0])
    from pydrake.geometry.optimization import HPolyhedron, VPolytope

    return 0.0 if HPolyhedron(VPolytope(vertices.T)).PointInSet(point, 1e-6) else 1.0


def joint_jumps(path: SmoothPath) -> tuple[float, float, float]:
    """Largest jump of x, dx/dt, d2x/dt2 across the joints, from Drake's trajectory, relative to the larger
    of the derivative's magnitude there and the path's own scale (length / duration^k), so that a nearly
    straight path (acceleration ~ 0) is not failed for solver round-off."""
    trajectory = path.trajectory
    extent = max(sum(_chord(piece) for piece in _pieces(path)), 1e-12)
    jumps = [0.0, 0.0, 0.0]
    for i in range(trajectory.get_number_of_segments() - 1):
        left, right = trajectory.segment(i), trajectory.segment(i + 1)
        t_left, t_right = left.end_time(), right.start_time()
        for order in range(3):
            a = left.value(t_left).ravel() if order == 0 else left.EvalDerivative(t_left, order).ravel()
            b = right.value(t_right).ravel() if order == 0 else right.EvalDerivative(t_right, order).ravel()
            duration = trajectory.end_time() - trajectory.start_time()
            scale = max(np.linalg.norm(a), np.linalg.norm(b), extent / duration**order)
            jumps[order] = max(jumps[order], float(np.linalg.norm(a - b) / scale))
    return tuple(jumps)


def evaluate_path(path: SmoothPath, scenario: Scenario, *, start_roi: str | None = None,
                  goal_roi: str | None = None, linear_length: float | None = None,
                  min_turning_radius: float | None = None, required_clearance: float = 0.0,
                  options: PathCheckOptions | None = None) -> PathQuality:
    """Measure and independently check ``path`` against ``scenario`` (its obstacle and roi polygons).

    ``required_clearance`` (the vehicle's radius plus the scenario's clearance): the path must keep at least
    this distance from every ORIGINAL obstacle polygon (``obstacle_free``). ``options``: how densely and how
    strictly (:class:`PathCheckOptions`).

    Raises:
        ValueError: the path has no segments (a failed solve); check ``path.ok`` first.
    """
    if not path.ok:
        raise ValueError(f"cannot evaluate a {path.status} path ({path.method}: {path.message})")
    options = options or PathCheckOptions()
    tolerance = options.tolerance
    _, (positions, velocity, acceleration) = sample_path(path, spacing=options.spacing)
    polygons = [o.vertices for o in scenario.obstacles]
    if positions.shape[1] == 2:
        clearance = scenario_clearance(positions, scenario)
    elif polygons:
        clearance = float(signed_distance_to_polyhedra(positions, polygons).min())
    else:
        clearance = float("inf")
    kappa = curvature(velocity, acceleration)
    peak = float(np.nanmax(kappa)) if np.any(np.isfinite(kappa)) else float("nan")
    jumps = joint_jumps(path)
    start_point, end_point = positions[0], positions[-1]
    starts = start_roi is None or _roi_distance(start_point, scenario.region_of_interest(start_roi).vertices) <= 1e-6
    ends = goal_roi is None or _roi_distance(end_point, scenario.region_of_interest(goal_roi).vertices) <= 1e-6
    length = path_length(path)
    return PathQuality(
        length=length,
        length_ratio=length / linear_length if linear_length else float("nan"),
        max_curvature=peak,
        snap=snap_integral(path),
        clearance=clearance,
        solve_time_s=path.solve_time_s,
        obstacle_free=clearance >= required_clearance - tolerance,
        inside_bounds=bool(np.all(positions >= scenario.bounds_min - tolerance)
                           and np.all(positions <= scenario.bounds_max + tolerance)),
        c2_continuous=max(jumps) <= options.continuity_tolerance,
        max_joint_jump=jumps,
        starts_in_roi=bool(starts),
        ends_in_roi=bool(ends),
        turning_radius_ok=None if min_turning_radius is None else bool(peak <= 1.0 / min_turning_radius),
        required_clearance=float(required_clearance),
    )
