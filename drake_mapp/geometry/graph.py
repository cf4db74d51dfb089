"""Region graph: which IRIS regions overlap, and where.

Takes a :class:`~drake_mapp.scenario.Scenario` and its :class:`~drake_mapp.geometry.cover.builder.RegionCover`
and gives back a frozen :class:`RegionGraph`: the symmetric adjacency of the regions (by
``HPolyhedron.IntersectsWith``), the Chebyshev centre of every overlap, the all-pairs hop counts of the
paper's Floyd-Warshall, and which regions each region of interest may use:

* ``roi_region[name]``: the region whose intersection with the region of interest has the largest area
  (the paper's rule);
* ``roi_regions[name]``: every region that intersects it;
* ``roi_point_regions[name]``: every region that contains its free point ``cover.roi_points[name]``.

Region paths through it (the paper's fewest-regions path, the candidates by estimated length, the regions along
a polyline) are in :mod:`drake_mapp.geometry.region_paths`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from pydrake.geometry.optimization import HPolyhedron, VPolytope

from drake_mapp.exceptions import GeometryError
from drake_mapp.geometry.cover.builder import RegionCover, roi_polyhedron
from drake_mapp.geometry.free_space import FreeSpace
from drake_mapp.scenario import Scenario
from drake_mapp.status import GraphStatus

_CONTAINS_TOLERANCE = 1e-7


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
