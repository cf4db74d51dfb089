"""Region graph: which IRIS regions overlap, and region paths between regions of interest.

Takes a :class:`~drake_mapp.scenario.Scenario` and its :class:`~drake_mapp.geometry.cover.builder.RegionCover`
and gives back a frozen :class:`RegionGraph`: the symmetric adjacency of the regions (by
``HPolyhedron.IntersectsWith``), the Chebyshev centre of every overlap, the all-pairs hop counts of the
paper's Floyd-Warshall, and which regions each region of interest may use:

* ``roi_region[name]``: the region whose intersection with the region of interest has the largest area
  (the paper's rule);
* ``roi_regions[name]``: every region that intersects it;
* ``roi_point_regions[name]``: every region that contains its free point ``cover.roi_points[name]``.

Region paths (tuples of region indices) come from two functions: :func:`hop_count_region_path`, the
paper's path through the fewest regions, and :func:`candidate_region_paths`, the few paths whose
estimated length (through the overlaps' centres) is shortest, to be judged by their real linear-path
length in :mod:`drake_mapp.geometry.linear`.
"""

from __future__ import annotations

import heapq
import itertools
import math
import time
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
from pydrake.geometry.optimization import HPolyhedron, VPolytope

from drake_mapp.exceptions import GeometryError
from drake_mapp.geometry.cover.builder import RegionCover, roi_polyhedron
from drake_mapp.geometry.free_space import FreeSpace
from drake_mapp.geometry.polytopes import StackedFaces
from drake_mapp.scenario import Scenario
from drake_mapp.status import GraphStatus

ENDPOINT_MODES = ("fixed", "free")
_CONTAINS_TOLERANCE = 1e-7


_ALONG_POINTS = 1_000
"""At most about this many check points along a polyline in :func:`region_path_along`."""

@dataclass(frozen=True)
class RegionGraph:
    """Overlaps of the regions of a cover, with the regions each region of interest may use."""

    adjacency: np.ndarray
    """(n, n) bool, symmetric, False on the diagonal: regions i and j intersect."""
    edges: tuple[tuple[int, int], ...]
    """Every (i, j) with i < j and adjacency[i, j]."""
    roi_region: dict[str, int]
    """Per region of interest: the region with the largest intersection area (the paper's rule)."""
    roi_regions: dict[str, tuple[int, ...]]
    """Per region of interest: every region intersecting it."""
    roi_point_regions: dict[str, tuple[int, ...]]
    """Per region of interest: every region containing its free point."""
    roi_points: dict[str, np.ndarray]
    """The free point of each region of interest (from the cover)."""
    transition_points: dict[tuple[int, int], np.ndarray]
    """For every edge, both orders: the Chebyshev centre of the two regions' intersection."""
    hops: np.ndarray
    """(n, n) float: fewest region-to-region steps from i to j (Floyd-Warshall); inf if unreachable."""
    next_region: np.ndarray
    """(n, n) int: the region after i on a fewest-steps path from i to j; -1 if unreachable."""
    centers: np.ndarray
    """(n, d): the Chebyshev centre of each region (where a drawing puts its node)."""
    build_time_s: float
    status: GraphStatus = GraphStatus.CONNECTED

    def __post_init__(self):
        object.__setattr__(self, "status", GraphStatus(self.status))

    @property
    def region_count(self) -> int:
        return int(self.adjacency.shape[0])

    def neighbours(self, region: int) -> tuple[int, ...]:
        return tuple(int(j) for j in np.flatnonzero(self.adjacency[region]))


def _intersection_area(a: HPolyhedron, b: HPolyhedron) -> float:
    """Area (volume) of a ∩ b, 0 if it is empty or flat."""
    intersection = a.Intersection(b)
    if intersection.IsEmpty():
        return 0.0
    try:
        return float(VPolytope(intersection).CalcVolume())
    except RuntimeError:  # flat intersection: qhull cannot build a full-dimensional hull
        return 0.0


def floyd_warshall(adjacency: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """All-pairs fewest-steps distances and next-hop matrix of an unweighted graph.

    Returns (hops, next_region); hops[i, j] is inf and next_region[i, j] is -1 where j is unreachable.
    """
    count = adjacency.shape[0]
    hops = np.where(adjacency, 1.0, np.inf)
    np.fill_diagonal(hops, 0.0)
    next_region = np.where(np.isfinite(hops), np.arange(count)[None, :], -1)
    for k in range(count):
        through = hops[:, k, None] + hops[None, k, :]
        better = through < hops
        hops = np.where(better, through, hops)
        next_region = np.where(better, next_region[:, k, None], next_region)
    return hops, next_region


def cover_remedy(cover: RegionCover) -> str:
    """What would let the cover do better: the cap when it bit, else seeds."""
    if cover.cap_reached:
        return (f"the cover stopped at its cap of max_regions = {cover.max_regions} regions: raise "
                "free_space.max_regions (or remove it: the cover then grows until it connects them)")
    return ("the cover could not grow a region through the passage: add free_space.seeds there, or raise "
            "coverage_target")


def build_region_graph(scenario: Scenario, cover: RegionCover, *, free_space: FreeSpace | None = None,
                       previous: RegionGraph | None = None) -> RegionGraph:
    """Build the region graph of ``cover`` and check that it connects every region of interest.

    With ``free_space`` (the exact oracle, :mod:`drake_mapp.geometry.free_space`) the error says whether the
    free space itself is disconnected (then the mission is impossible) or only the cover is to blame. The
    overlaps and bounding boxes the cover found as it grew are used where it has them. ``previous`` (the graph
    of an earlier state of the same cover, e.g. the adaptive stage's last round) gives the overlap centres of
    the regions both share, recognised by their Chebyshev centres.

    Raises:
        GeometryError: a region of interest meets no region or has its free point in none, or two regions
            of interest are not connected through overlapping regions.
    """
    start = time.perf_counter()
    regions = cover.regions
    count = len(regions)
    centers = np.array([region.ChebyshevCenter() for region in regions]).reshape(count, scenario.dimension)
    low, high = _boxes(cover)
    adjacency = _overlaps(cover, low, high)
    edges = tuple((int(i), int(j)) for i, j in zip(*np.nonzero(np.triu(adjacency, k=1)), strict=True))
    known = {} if previous is None else _shared_transitions(previous, centers)
    transition_points: dict[tuple[int, int], np.ndarray] = {}
    for i, j in edges:
        centre = known.get((i, j))
        if centre is None:
            centre = regions[i].Intersection(regions[j]).ChebyshevCenter()
        transition_points[(i, j)] = transition_points[(j, i)] = centre

    roi_region: dict[str, int] = {}
    roi_regions: dict[str, tuple[int, ...]] = {}
    roi_point_regions: dict[str, tuple[int, ...]] = {}
    for roi in scenario.regions_of_interest:
        polyhedron = roi_polyhedron(roi)
        roi_low, roi_high = roi.vertices.min(axis=0), roi.vertices.max(axis=0)
        near = np.flatnonzero(np.all((low <= roi_high + 1e-9) & (roi_low <= high + 1e-9), axis=1))
        touching = tuple(int(i) for i in near if regions[i].IntersectsWith(polyhedron))
        point = cover.roi_points[roi.name]
        holding = tuple(i for i, region in enumerate(regions)
                        if region.PointInSet(point, _CONTAINS_TOLERANCE))
        if not touching or not holding:
            raise GeometryError(
                f"region of interest {roi.name!r} is not covered: no safe region "
                f"{'intersects it' if not touching else 'contains its free point ' + str(point.tolist())}; "
                + ("; " + cover_remedy(cover) if cover.cap_reached else "; add a seed there or raise max_regions")
            )
        areas = [_intersection_area(regions[i], polyhedron) for i in touching]
        roi_regions[roi.name] = touching
        roi_point_regions[roi.name] = holding
        roi_region[roi.name] = touching[int(np.argmax(areas))]

    hops, next_region = floyd_warshall(adjacency)
    _check_connected(scenario, cover, hops, roi_region, roi_point_regions, free_space)
    return RegionGraph(
        adjacency=adjacency,
        edges=edges,
        roi_region=roi_region,
        roi_regions=roi_regions,
        roi_point_regions=roi_point_regions,
        roi_points={name: np.asarray(point) for name, point in cover.roi_points.items()},
        transition_points=transition_points,
        hops=hops,
        next_region=next_region,
        centers=centers,
        build_time_s=time.perf_counter() - start,
    )


def _boxes(cover: RegionCover) -> tuple[np.ndarray, np.ndarray]:
    """Each region's axis-aligned bounding box: the cover's, else from the regions' vertices."""
    count = len(cover.regions)
    if cover.box_low is not None and len(cover.box_low) == count:
        return cover.box_low, cover.box_high
    boxes = [VPolytope(region).vertices() for region in cover.regions]
    dimension = cover.dimension
    return (np.array([b.min(axis=1) for b in boxes]).reshape(count, dimension),
            np.array([b.max(axis=1) for b in boxes]).reshape(count, dimension))


def _overlaps(cover: RegionCover, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """The (n, n) symmetric adjacency of the regions: the overlaps the cover found, else by Drake's
    ``IntersectsWith`` on the pairs whose bounding boxes meet (boxes apart: no overlap, without the LP)."""
    regions, count = cover.regions, len(cover.regions)
    adjacency = np.zeros((count, count), dtype=bool)
    if len(cover.overlaps) == count:
        for i, touching in enumerate(cover.overlaps):
            adjacency[i, list(touching)] = True
        return adjacency | adjacency.T
    boxes_meet = np.all((low[:, None, :] <= high[None, :, :] + 1e-9) & (low[None, :, :] <= high[:, None, :] + 1e-9),
                        axis=2)
    for i, j in zip(*np.nonzero(np.triu(boxes_meet, k=1)), strict=True):
        if regions[i].IntersectsWith(regions[j]):
            adjacency[i, j] = adjacency[j, i] = True
    return adjacency


def _shared_transitions(previous: RegionGraph, centers: np.ndarray) -> dict[tuple[int, int], np.ndarray]:
    """The overlap centres of ``previous`` between the regions it shares with this graph: the leading regions
    whose Chebyshev centres are the same (a cover grows by adding regions at the end)."""
    shared = 0
    for old, new in zip(previous.centers, centers, strict=False):
        if not np.array_equal(old, new):
            break
        shared += 1
    return {(i, j): point for (i, j), point in previous.transition_points.items() if i < shared and j < shared}


def _check_connected(scenario, cover, hops, roi_region, roi_point_regions, free_space) -> None:
    names = scenario.roi_names
    if not names:
        return
    first = names[0]
    anchor = roi_point_regions[first][0]
    cut = [name for name in names
           if not np.isfinite(hops[anchor, roi_point_regions[name][0]])
           or not np.isfinite(hops[anchor, roi_region[name]])]
    if not cut:
        return
    if free_space is None:
        raise GeometryError(
            f"regions of interest {', '.join(map(repr, cut))} are not connected to {first!r} through "
            f"overlapping safe regions; {cover_remedy(cover)}"
        )
    apart = [name for name in cut if not free_space.connected(first, name)]
    blamed = [name for name in cut if name not in apart]
    parts = []
    if apart:
        parts.append(f"regions of interest {', '.join(map(repr, apart))} are not connected to {first!r} in the "
                     f"free space itself: {free_space.describe(first, apart[0])}; no cover can join them")
    if blamed:
        parts.append(f"the free space connects {', '.join(map(repr, blamed))} to {first!r} "
                     f"({free_space.describe(first, blamed[0])}), but the cover of {len(cover)} regions does "
                     f"not: {cover_remedy(cover)}")
    raise GeometryError("; ".join(parts))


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
        raise ValueError(f"endpoints = {endpoints!r}: must be one of {ENDPOINT_MODES}")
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
