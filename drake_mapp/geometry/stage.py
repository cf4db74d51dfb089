"""The whole geometric stage, adapted to the map: exact free space, cover, region graph and linear paths, grown
until the linear paths are as short as the free space allows.

Takes a :class:`~drake_mapp.scenario.Scenario` and :class:`GeometryOptions`; gives a frozen :class:`Geometry`
holding the exact oracle (:class:`~drake_mapp.geometry.free_space.FreeSpace`), the cover, the region graph, the
distance table, per pair the ratio of the linear path to the exact shortest free path, the stage times and a
status:

1. the oracle decides, from the obstacles alone, which regions of interest are connected and how long the
   shortest free paths are (and, 2D, gives the paths the cover seeds IRIS along);
2. the cover (:class:`~drake_mapp.geometry.cover.builder.CoverBuilder`) grows its regions; the region graph checks it
   connects the regions of interest, naming the cover's cap when the free space connects them and the cover
   does not;
3. the linear paths are solved; every pair whose linear path is more than ``path_tolerance`` longer than the
   exact shortest path (2D) gets regions grown along its shortest path with its corners rounded less
   (``refine_clearances``, one per round), and the graph and table are rebuilt, until every pair is within
   the tolerance, the rounds run out or the cover's cap is reached.

Status: 'within_tolerance', 'tolerance_not_met' (``worst_ratio`` says by how much, ``note`` why) or
'bounded' (3D: the oracle gives lower bounds, so no ratio is promised).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from drake_mapp.exceptions import OptionsError
from drake_mapp.geometry.cover.builder import CoverBuilder, RegionCover, RegionCoverOptions
from drake_mapp.geometry.cover.options import check_options
from drake_mapp.geometry.free_space import FreeSpace, free_space_oracle, given_obstacles
from drake_mapp.geometry.graph import RegionGraph, build_region_graph
from drake_mapp.geometry.linear import DistanceTable, LinearPathOptions, SolvedPrograms, build_distance_table
from drake_mapp.geometry.visibility import visibility_paths
from drake_mapp.progress import Progress, StageTimer
from drake_mapp.scenario import Scenario
from drake_mapp.status import GeometryStatus

__all__ = ["Geometry", "GeometryOptions", "build_geometry"]


@dataclass(frozen=True, kw_only=True)
class GeometryOptions:
    """Options of :func:`build_geometry`."""

    cover: RegionCoverOptions | None = None
    """None: the scenario's free_space options."""
    linear: LinearPathOptions = field(default_factory=LinearPathOptions)
    path_tolerance: float = 0.01
    """A linear path may be at most this fraction longer than the exact shortest free path (2D)."""
    refine_clearances: tuple[float, ...] = (0.1, 0.05, 0.02)
    """The corner rounding of the shortest paths the refinement rounds grow regions along, one per round."""

    def __post_init__(self):
        if self.path_tolerance < 0:
            raise OptionsError(f"path_tolerance = {self.path_tolerance}: must be >= 0")


@dataclass(frozen=True)
class Geometry:
    """Everything :func:`build_geometry` computed."""

    free_space: FreeSpace
    cover: RegionCover
    graph: RegionGraph
    distances: DistanceTable
    ratios: Mapping[tuple[str, str], float]
    """Per ordered pair: linear length / exact shortest free length (2D), or / the lower bound (3D)."""
    status: GeometryStatus
    note: str
    rounds: int
    stage_times_s: Mapping[str, float]

    def __post_init__(self):
        object.__setattr__(self, "status", GeometryStatus(self.status))

    @property
    def ok(self) -> bool:
        return self.status.ok

    @property
    def worst_ratio(self) -> float:
        return max(self.ratios.values(), default=1.0)

    @property
    def median_ratio(self) -> float:
        return float(np.median(list(self.ratios.values()))) if self.ratios else 1.0


def _ratios(distances: DistanceTable, free_space: FreeSpace) -> dict[tuple[str, str], float]:
    ratios = {}
    for pair, path in distances.paths.items():
        exact = free_space.lengths.get(pair, float("nan"))
        ratios[pair] = path.length / exact if exact > 0 and np.isfinite(exact) else 1.0
    return ratios


def build_geometry(scenario: Scenario, *, options: GeometryOptions | None = None,
                   free_space: FreeSpace | None = None, progress: Progress | None = None) -> Geometry:
    """The geometric stage of the module docstring.

    Each step is timed and reported on the ``drake_mapp`` logger as it ends (:class:`~drake_mapp.progress.StageTimer`;
    ``progress``, if given, is called with the same (name, seconds)); ``stage_times_s`` sums them.

    Raises:
        GeometryError: a region of interest has no free point, or the cover does not connect the regions of
            interest (the message says whether the free space does).
        SolverFailure: a linear program fails.
    """
    options = options or GeometryOptions()
    cover_options = options.cover or RegionCoverOptions.from_scenario(scenario)
    check_options(cover_options, scenario.dimension)
    timed = StageTimer(progress)
    times = timed.times
    points = None
    if free_space is None:
        free_space = timed("exact free space", lambda: free_space_oracle(
            scenario, guide_clearance=cover_options.shortcut_clearance, roi_samples=cover_options.roi_samples))
        points = free_space.points  # found as the cover finds them (free_point_in_roi, the same samples, obstacles)
    builder = CoverBuilder(scenario, cover_options, free_space.guides if free_space.guides else None, points=points)
    cover = timed("free space (IRIS)", builder.build)
    graph = timed("region graph", lambda: build_region_graph(scenario, cover, free_space=free_space))
    guides: dict[tuple[str, str], list[np.ndarray]] = {pair: [path] for pair, path in free_space.guides.items()}
    solved = SolvedPrograms()  # the rounds only add regions: a program solved in one round is not solved again
    distances = timed("linear paths", lambda: build_distance_table(
        scenario, cover, graph, options=options.linear, guides=guides or None, solved=solved))
    ratios = _ratios(distances, free_space)
    rounds = 0
    limit = 1.0 + options.path_tolerance + 1e-9
    if not free_space.exact:
        return Geometry(free_space, cover, graph, distances, ratios, GeometryStatus.BOUNDED,
                        "3D: the oracle's lengths are lower bounds, so no ratio to the shortest path is promised",
                        rounds, times)
    for clearance in options.refine_clearances:
        over = sorted({tuple(sorted(pair)) for pair, ratio in ratios.items() if ratio > limit})
        if not over or not builder.room():
            break
        rounds += 1
        names = sorted({name for pair in over for name in pair})
        points = np.array([cover.roi_points[n] for n in names])
        paths = timed("refinement (visibility)", lambda c=clearance, p=points: visibility_paths(
            given_obstacles(scenario), p, scenario.bounds_min, scenario.bounds_max, clearance=c))
        polylines = [paths.path(names.index(a), names.index(b)) for a, b in over]
        added = timed("free space (IRIS)", lambda lines=polylines: builder.seed_along(lines))
        if not added:
            continue
        cover = builder.result()
        graph = timed("region graph", lambda c=cover, g=graph: build_region_graph(scenario, c, free_space=free_space,
                                                                                previous=g))
        for a, b in over:
            for pair in ((a, b), (b, a)):
                guides.setdefault(pair, []).append(paths.path(names.index(pair[0]), names.index(pair[1])))
        distances = timed("linear paths", lambda c=cover, g=graph: build_distance_table(
            scenario, c, g, options=options.linear, guides=guides, solved=solved))
        ratios = _ratios(distances, free_space)
    worst = max(ratios.values(), default=1.0)
    if worst <= limit:
        return Geometry(free_space, cover, graph, distances, ratios, GeometryStatus.WITHIN_TOLERANCE,
                        f"every linear path is within {options.path_tolerance:.1%} of the exact shortest free path",
                        rounds, times)
    pair = max(ratios, key=ratios.get)
    why = (f"the cover stopped at its cap of max_regions = {cover.max_regions}" if builder.cap_reached
           else f"{rounds} refinement round(s) did not close the gap")
    return Geometry(free_space, cover, graph, distances, ratios, GeometryStatus.TOLERANCE_NOT_MET,
                    f"the linear path {pair[0]}->{pair[1]} is {worst - 1:.1%} longer than the exact shortest free "
                    f"path (tolerance {options.path_tolerance:.1%}): {why}", rounds, times)
