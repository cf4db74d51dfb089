"""Region paths through a :class:`~drake_mapp.geometry.graph.RegionGraph`: tuples of region indices, each region
overlapping the next, from a region of interest to another.

Takes a region graph (and for :func:`region_path_along` the cover's regions and a polyline); gives
:func:`hop_count_region_path`, the paper's path through the fewest regions; :func:`candidate_region_paths`, the
few paths whose estimated length (through the overlaps' centres) is shortest, to be judged by their real
linear-path length in :mod:`drake_mapp.geometry.linear`; and :func:`region_path_along`, the fewest regions a
free polyline (a shortest free path) can be split into.
"""

from __future__ import annotations

import heapq
import itertools
import math
from collections.abc import Iterator
from typing import TYPE_CHECKING

import numpy as np

from drake_mapp.exceptions import GeometryError, OptionsError
from drake_mapp.geometry.polytopes import StackedFaces

if TYPE_CHECKING:
    from drake_mapp.geometry.graph import RegionGraph

__all__ = ["ENDPOINT_MODES", "candidate_region_paths", "endpoint_regions", "hop_count_region_path",
           "region_path_along", "region_path_between"]

ENDPOINT_MODES = ("fixed", "free")
_ALONG_POINTS = 1_000
"""At most about this many check points along a polyline in :func:`region_path_along`."""


def region_path_between(graph: RegionGraph, start: int, goal: int) -> tuple[int, ...]:
    """The fewest-steps region path from region ``start`` to region ``goal`` (Floyd-Warshall)."""
    if not np.isfinite(graph.hops[start, goal]):
        raise GeometryError(f"region {goal} cannot be reached from region {start}")
    path = [start]
    while path[-1] != goal:
        path.append(int(graph.next_region[path[-1], goal]))
    return tuple(path)


def endpoint_regions(graph: RegionGraph, roi: str, endpoints: str) -> tuple[int, ...]:
    """The regions a path may start or end in at ``roi``: those holding its free point ('fixed'),
    or every region meeting it ('free')."""
    if endpoints not in ENDPOINT_MODES:
        raise OptionsError(f"endpoints = {endpoints!r}: must be one of {ENDPOINT_MODES}")
    return graph.roi_point_regions[roi] if endpoints == "fixed" else graph.roi_regions[roi]


def hop_count_region_path(graph: RegionGraph, origin: str, destination: str, *,
                          endpoints: str = "free") -> tuple[int, ...]:
    """The paper's region path: fewest regions from ``roi_region[origin]`` to ``roi_region[destination]``.

    With ``endpoints='fixed'`` the path must start and end in regions holding the free points; the
    paper's region is used where it holds the point, otherwise the holding region with fewest steps.
    """
    if endpoints == "free":
        return region_path_between(graph, graph.roi_region[origin], graph.roi_region[destination])
    starts = endpoint_regions(graph, origin, endpoints)
    goals = endpoint_regions(graph, destination, endpoints)

    def rank(pair):
        s, g = pair
        return (graph.hops[s, g], s != graph.roi_region[origin], g != graph.roi_region[destination], s, g)

    start, goal = min(itertools.product(starts, goals), key=rank)
    return region_path_between(graph, start, goal)


_TABLES: list = []
"""The last region graph :class:`_SearchTables` were made for, and the tables (one entry)."""


class _SearchTables:
    """Per region its neighbours, per edge its overlap centre as a tuple, and per destination every edge's
    straight-line distance to it: the same for every pair of regions of interest of one (frozen) graph."""

    def __init__(self, graph: RegionGraph):
        self.graph = graph
        self.neighbours = [graph.neighbours(i) for i in range(graph.region_count)]
        self.centres = {edge: tuple(point.tolist()) for edge, point in graph.transition_points.items()}
        self._to_target: dict[str, dict[tuple[int, int], float]] = {}
        self._steps: dict[tuple[int, int], list[tuple[int, float]]] = {}

    @classmethod
    def of(cls, graph: RegionGraph) -> _SearchTables:
        """The tables of ``graph``, kept for the last graph seen."""
        if not (_TABLES and _TABLES[0] is graph):
            _TABLES[:] = [graph, cls(graph)]
        return _TABLES[1]

    def to_target(self, destination: str) -> dict[tuple[int, int], float]:
        """Per edge, the distance from its overlap centre to the free point of ``destination``."""
        if destination not in self._to_target:
            target = tuple(self.graph.roi_points[destination].tolist())
            self._to_target[destination] = {edge: math.dist(point, target) for edge, point in self.centres.items()}
        return self._to_target[destination]

    def steps(self, edge: tuple[int, int]) -> list[tuple[int, float]]:
        """From the overlap centre of ``edge`` (i, j) on: per neighbour k of j, the straight line to the centre
        of (j, k)."""
        if edge not in self._steps:
            point, last = self.centres[edge], edge[1]
            self._steps[edge] = [(k, math.dist(point, self.centres[(last, k)])) for k in self.neighbours[last]]
        return self._steps[edge]


def _estimated_paths(graph: RegionGraph, origin: str, destination: str, endpoints: str,
                     expansion_limit: int, per_state_limit: int) -> Iterator[tuple[float, tuple[int, ...]]]:
    """Loop-free region paths in order of estimated length (straight lines through overlap centres).

    A* over partial paths: priority = length so far + straight line to the target (a lower bound), so
    complete paths come out in order of estimated length. The estimate ahead depends only on the last two
    regions of a partial path, so each such state is expanded at most ``per_state_limit`` times (a partial
    path into a state expanded that often already is not queued).
    """
    target = tuple(graph.roi_points[destination].tolist())
    source = tuple(graph.roi_points[origin].tolist())
    goals = set(endpoint_regions(graph, destination, endpoints))
    tables = _SearchTables.of(graph)
    neighbours, centres, to_target = tables.neighbours, tables.centres, tables.to_target(destination)
    tie = itertools.count()
    # entries: (priority, tie, cost so far, path, point, complete)
    queue = [(math.dist(source, target), next(tie), 0.0, (s,), source, False)
             for s in endpoint_regions(graph, origin, endpoints)]
    heapq.heapify(queue)
    expansions: dict[tuple[int, ...], int] = {}
    for _ in range(expansion_limit):
        if not queue:
            return
        _, _, cost, path, point, complete = heapq.heappop(queue)
        if complete:
            yield cost, path
            continue
        state = path[-2:]
        expanded = expansions.get(state, 0) + 1
        expansions[state] = expanded
        if expanded > per_state_limit:
            continue
        last = path[-1]
        if last in goals:
            total = cost + math.dist(point, target)
            heapq.heappush(queue, (total, next(tie), total, path, point, True))
        steps = (tables.steps(state) if len(state) == 2
                 else [(k, math.dist(point, centres[(last, k)])) for k in neighbours[last]])
        for neighbour, length in steps:
            edge = (last, neighbour)
            if neighbour in path or expansions.get(edge, 0) >= per_state_limit:
                continue
            step = cost + length
            heapq.heappush(queue, (step + to_target[edge], next(tie), step, path + (neighbour,), centres[edge],
                                   False))


def _faces_of(regions) -> StackedFaces:
    """The stacked faces of ``regions``, kept for the last tuple of regions (a cover's, the same for every pair)."""
    if not isinstance(regions, tuple):
        return StackedFaces(regions, regions[0].ambient_dimension())
    if not (_FACES and _FACES[0] is regions):
        _FACES[:] = [regions, StackedFaces(regions, regions[0].ambient_dimension())]
    return _FACES[1]


_FACES: list = []
"""The last tuple of regions :func:`_faces_of` saw, and its stacked faces (one entry)."""


def _inside_along(regions, polyline: np.ndarray, spacing: float) -> tuple[int, np.ndarray, np.ndarray]:
    """The check points along ``polyline`` (``spacing`` apart per piece, the corners included, the last point
    once) and whether each is in each region (``A x <= b + 1e-9``) that meets the polyline: (point count, those
    regions' indices in increasing order, inside per point and such region). Each piece is tested only against
    the regions that can meet it (:class:`StackedFaces`); the other regions hold no check point."""
    faces = _faces_of(regions)
    blocks = []
    for start, end in itertools.pairwise(polyline):
        steps = max(1, int(np.ceil(np.linalg.norm(end - start) / spacing)))
        t = np.linspace(0.0, 1.0, steps + 1)[:-1, None]
        blocks.append((start, end, (1 - t) * start + t * end))
    last_start, last_end, last_points = blocks[-1]
    blocks[-1] = (last_start, last_end, np.vstack([last_points, polyline[-1:]]))
    meeting = [faces.meeting_segment(start, end) for start, end, _ in blocks]
    columns = np.unique(np.concatenate(meeting)).astype(int)
    count = sum(len(points) for _, _, points in blocks)
    inside = np.zeros((count, len(columns)), dtype=bool)
    first = 0
    for (_, _, points), near in zip(blocks, meeting, strict=True):
        for r in near:
            region = regions[r]
            inside[first:first + len(points), np.searchsorted(columns, r)] = np.all(
                points @ region.A().T <= region.b() + 1e-9, axis=1)
        first += len(points)
    return count, columns, inside


def region_path_along(graph: RegionGraph, regions, polyline: np.ndarray, origin: str, destination: str, *,
                      endpoints: str = "free", spacing: float = 0.1) -> tuple[int, ...] | None:
    """The fewest regions a polyline (e.g. the shortest free path between two regions of interest) can be
    split into, one region per stretch, or None if some stretch lies in no region.

    The polyline is checked at points ``spacing`` apart, or at most :data:`_ALONG_POINTS` points on a long one
    (a map in metres; the corners included); consecutive stretches share a check point, so their regions
    overlap and the linear path through the result is no longer than the polyline. Greedy: each region is
    kept as far along as it reaches (optimal for this interval cover).
    """
    polyline = np.asarray(polyline, dtype=float)
    if len(polyline) < 2 or not regions:
        return None
    spacing = max(spacing, float(np.linalg.norm(np.diff(polyline, axis=0), axis=1).sum()) / _ALONG_POINTS)
    count, columns, inside = _inside_along(regions, polyline, spacing)
    if not len(columns):
        return None
    # reach[k, c]: the last check point of the run of points in region columns[c] that starts at point k (-1: k
    # not in it), that is the first point from k on outside it, less one
    outside_from = np.minimum.accumulate(np.where(inside, count, np.arange(count)[:, None])[::-1], axis=0)[::-1]
    reach = np.where(inside, outside_from - 1, -1)
    starts = np.asarray(endpoint_regions(graph, origin, endpoints), dtype=int)
    starts = np.searchsorted(columns, starts[np.isin(starts, columns)])  # the starts that meet the polyline
    goals = set(endpoint_regions(graph, destination, endpoints))
    path: list[int] = []
    position = 0
    while True:
        # the region reaching farthest from here (the lowest index on a tie): first among the starts, then any
        if path:
            best = int(np.argmax(reach[position]))
        elif len(starts):
            best = int(starts[np.lexsort((starts, -reach[position, starts]))[0]])
        else:
            return None
        if reach[position, best] <= position and position < count - 1:
            return None
        if path and not graph.adjacency[path[-1], columns[best]]:
            return None
        path.append(int(columns[best]))
        position = int(reach[position, best])
        if position >= count - 1:
            break
    if path[-1] not in goals:
        return None
    return tuple(path)


def candidate_region_paths(graph: RegionGraph, origin: str, destination: str, *, endpoints: str = "free",
                           count: int = 5, expansion_limit: int = 20_000) -> tuple[tuple[int, ...], ...]:
    """Up to ``count`` loop-free region paths with the shortest estimated lengths, plus the hop-count path.

    The estimate runs straight from the origin's free point through the Chebyshev centres of the overlaps
    to the destination's free point; the caller judges the candidates by their real linear-path length.
    The hop-count path is always included (first), so the best candidate is never longer than it.
    """
    candidates = [hop_count_region_path(graph, origin, destination, endpoints=endpoints)]
    for _, path in _estimated_paths(graph, origin, destination, endpoints, expansion_limit, count):
        if len(candidates) > count:
            break
        if path not in candidates:
            candidates.append(path)
    return tuple(candidates)
