"""The shortcut phase of the region cover: IRIS regions grown along free polylines (the shortest free paths
between the regions of interest, or the refinement's) until each runs through a chain of overlapping regions.

Functions over a :class:`~drake_mapp.geometry.cover.state.CoverState` (its regions, obstacles, cap and IRIS call);
they take polylines and add regions to the state.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence

import numpy as np
from pydrake.geometry.optimization import HPolyhedron, Hyperellipsoid

from drake_mapp.exceptions import GeometryError
from drake_mapp.geometry.cover.speculation import run_regions
from drake_mapp.geometry.cover.state import CoverState
from drake_mapp.geometry.polytopes import SortedPoints, points_in, signed_distance_bound
from drake_mapp.geometry.visibility import visibility_paths

_ELLIPSE_ASPECT = 100.0
_SHORTCUT_POINTS = 50_000  # at most about this many check points along the shortest paths (large maps)

__all__ = ["seed_for_shortcuts", "seed_along", "guide_polylines"]


def guide_polylines(state: CoverState) -> list[np.ndarray]:
    """The shortest free paths between every two regions of interest (corners rounded
    ``shortcut_clearance`` out): the given guides, else from a visibility graph."""
    names = list(state.roi_points)
    if state.guides is not None:
        return [np.asarray(state.guides[(a, b)]) for a, b in itertools.combinations(names, 2)
                if (a, b) in state.guides and len(state.guides[(a, b)]) >= 2]
    visibility = visibility_paths([o.vertices for o in state.scenario.obstacles],
                                  np.array([state.roi_points[n] for n in names]),
                                  state.scenario.bounds_min, state.scenario.bounds_max,
                                  clearance=state.options.shortcut_clearance)
    return [visibility.path(i, j) for i, j in itertools.combinations(range(len(names)), 2)
            if np.isfinite(visibility.length(i, j))]


def check_points(state: CoverState, polylines: Sequence[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Points along the distinct pieces of ``polylines`` and per point whether the next point belongs to
    the same piece."""
    pieces: set[tuple[tuple[float, ...], tuple[float, ...]]] = set()
    for polyline in polylines:
        for u, v in itertools.pairwise(np.asarray(polyline, dtype=float)):
            pieces.add(tuple(sorted((tuple(u.tolist()), tuple(v.tolist())))))
    total = sum(float(np.linalg.norm(np.subtract(v, u))) for u, v in pieces)
    spacing = max(state.options.shortcut_spacing, total / _SHORTCUT_POINTS)
    points, joined = [], []
    for u, v in sorted(pieces):
        start, end = np.array(u), np.array(v)
        steps = max(1, int(np.ceil(np.linalg.norm(end - start) / spacing)))
        t = np.linspace(0.0, 1.0, steps + 1)[:, None]
        points.append((1 - t) * start + t * end)
        joined.append(np.arange(steps + 1) < steps)
    if not points:
        return np.zeros((0, state.scenario.dimension)), np.zeros(0, dtype=bool)
    return np.vstack(points), np.concatenate(joined)


def grow_along(state: CoverState, start: np.ndarray, end: np.ndarray, room: float) -> HPolyhedron:
    """An IRIS region grown from the midpoint of the free segment start -> end, starting from a thin
    ellipse along it (``room``: its half width); if the region does not hold the whole segment, the
    region of IRIS's first iteration (which holds the ellipse)."""
    centre, axis = 0.5 * (start + end), end - start
    half = max(0.5 * float(np.linalg.norm(axis)), room)
    direction = axis if float(np.linalg.norm(axis)) > 0 else None
    room = max(room, half / _ELLIPSE_ASPECT)  # thinner ellipses make IRIS's hyperplanes inexact
    basis = np.linalg.svd(axis.reshape(1, -1) if half > room else np.eye(len(axis)))[2]
    scale = np.full(len(axis), 1.0 / room)
    scale[0] = 1.0 / half
    ellipse = Hyperellipsoid(basis * scale[:, None], centre)
    region = None
    for limit in (state.options.shortcut_iteration_limit, 1):
        iris_options = state.call.fresh_iris_options()
        iris_options.starting_ellipse = ellipse
        iris_options.iteration_limit = limit
        try:
            region = state.call.iris(centre, iris_options, reach=half, direction=direction)
        except RuntimeError as error:
            raise GeometryError(f"IRIS failed to grow a region along {start.tolist()} -> {end.tolist()}: "
                                f"{error}") from None
        if points_in(region, np.vstack([start, end])).all():
            break
    return region


def seed_for_shortcuts(state: CoverState) -> None:
    """The shortcut phase: :func:`seed_along` the shortest free paths between the regions of interest
    (2D only, ``shortcuts=True``)."""
    if not state.options.shortcuts or state.scenario.dimension != 2 or len(state.roi_points) < 2:
        return
    seed_along(state, guide_polylines(state))


def seed_along(state: CoverState, polylines: Sequence[np.ndarray]) -> int:
    """Seed IRIS along free ``polylines`` until each runs through a chain of regions (every two
    consecutive check points share a region), or the cap. Returns how many regions were added.

    Each new region is grown along the longest run of consecutive breaks in the chain (from a thin
    ellipse on it, see :func:`grow_along`), so it usually closes the whole run. With ``workers >= 2`` a forked
    helper grows the next runs' regions ahead of time (:mod:`~drake_mapp.geometry.cover.speculation`): the same
    regions, on two cores.
    """
    points, joined = check_points(state, polylines)
    added = 0
    if len(points) == 0:
        return added
    # whether check points k and k + 1 share a region, kept up to date region by region
    shared = np.zeros(len(points), dtype=bool)
    sorted_points = SortedPoints(points)

    def share(index: int) -> None:
        """Mark the pairs of check points that region ``index`` holds both of (only those near its box can)."""
        near = sorted_points.in_box(state.box_low[index], state.box_high[index], 1e-6)
        inside = np.zeros(len(points), dtype=bool)
        inside[near] = points_in(state.regions[index], points[near])
        shared[:-1] |= inside[:-1] & inside[1:]

    for index in range(len(state.regions)):
        share(index)
    clearance = signed_distance_bound(state.obstacles, points) if state.obstacles else np.ones(len(points))

    def grow(run: tuple[int, int]) -> HPolyhedron:  # a function of the run alone (see speculation.py)
        first, last = run
        room = float(np.clip(0.5 * clearance[first:last + 1].min(), 1e-4, 0.05))
        return grow_along(state, points[first], points[last], room)

    tried: set[tuple[int, int]] = set()
    with run_regions(grow, len(_open_runs(joined, shared, tried)), state.options.workers) as regions:
        while True:
            runs = _open_runs(joined, shared, tried)
            if not runs or not state.room():
                return added
            first, last = runs[0]  # pairs first..last-1
            tried.add((first, last))
            region = regions.region((first, last), runs)
            if region is None:  # IRIS failed along it
                continue
            state.add(region, 0.5 * (points[first] + points[last]), "shortcut", box=regions.boxes.get((first, last)))
            added += 1
            share(len(state.regions) - 1)


def _open_runs(joined: np.ndarray, shared: np.ndarray, tried: set[tuple[int, int]]) -> list[tuple[int, int]]:
    """The runs of consecutive breaks in the chain (pairs of check points sharing no region) not tried yet, the
    longest first (the earliest on a tie)."""
    broken = np.concatenate([[False], joined & ~shared, [False]]).astype(np.int8)
    steps = np.diff(broken)
    runs = [(int(a), int(b)) for a, b in zip(np.flatnonzero(steps == 1), np.flatnonzero(steps == -1), strict=True)
            if (a, b) not in tried]
    return sorted(runs, key=lambda run: (-(run[1] - run[0]), run[0]))
