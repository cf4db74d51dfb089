"""Free space: a cover of the obstacle-free map by convex IRIS regions (Drake's ``Iris``).

Takes a :class:`~drake_mapp.scenario.Scenario` (and :class:`~drake_mapp.geometry.cover.options.RegionCoverOptions`)
and gives back a frozen :class:`RegionCover`: obstacle-free
convex regions (``HPolyhedron``), the seed each was grown from, a free point inside every region of
interest, and the measured fraction of the free area the regions cover.

Seeding follows the paper, with its gaps closed:

1. one region per region of interest, grown from a *free* point inside it (the point of the region of
   interest farthest from its boundary and from every obstacle; region ``a`` of the paper overlaps an
   obstacle, so its centre is not good enough in general);
2. one region per extra seed of the scenario (``free_space.seeds``);
3. shortcuts (2D, ``shortcuts=True``): the shortest free paths between every two regions of interest (an
   exact visibility graph among the obstacles, corners rounded ``shortcut_clearance`` out, see
   :mod:`drake_mapp.geometry.visibility`) are checked at points ``shortcut_spacing`` apart; while two
   consecutive points share no region (and ``max_regions`` allows), a region is grown along the longest
   such run from a thin starting ellipse on it, so the linear paths can follow the true shortest paths;
4. then, until the measured coverage reaches ``coverage_target``, a region grown from the uncovered free
   sample farthest from the obstacles and the regions so far, while each new region still adds at least
   ``min_coverage_gain`` of the free area (without a cap: so a cluttered map is not covered region by tiny
   region);
5. then, while two regions of interest lie in parts of the cover that do not overlap, a region grown from
   the uncovered free sample nearest to both parts (a narrow passage).

``max_regions`` is a cap, None (no cap) by default: the cover adapts to the map. When the cap stops a phase
before its goal, the cover says so (``status='max_regions'``, ``cap_reached``), and the region graph's and
the mission's errors name it. The adaptive loop of :mod:`drake_mapp.geometry.stage` grows more regions
(:meth:`CoverBuilder.seed_along`) where a linear path is longer than the exact shortest path allows.

IRIS sees only the obstacles that can matter: on maps of more than ``cull_above`` obstacles each region is
grown in the map bounds cut to a box around its seed (``cull_reach`` times the distance to the
``cull_neighbours``-th nearest obstacle), with the obstacles that meet the box; a region grown along a segment
(2D) gets a rectangle along it instead (that many times the distance from the segment to its
``cull_neighbours``-th nearest obstacle to either side, and beyond its ends), so a street-long region in a city
sees the buildings on the street, not all those within its length. The region lies in its domain, so it is
free of every obstacle (Drake's ``Iris`` time grows with the obstacle count; this keeps it flat).

Coverage is measured on a jittered grid (one uniform random point per cell, seeded by ``random_seed``)
over the map bounds: the fraction of the obstacle-free samples that lie in at least one region. Everything
is deterministic for a given ``random_seed``. The code never assumes two dimensions.

The phases are functions over one :class:`~drake_mapp.geometry.cover.state.CoverState` (the samples, regions,
cap and IRIS call): :func:`seed_rois` and :func:`seed_extra` here, the shortcut phase in
:mod:`~drake_mapp.geometry.cover.shortcuts`, coverage and connection in :mod:`~drake_mapp.geometry.cover.coverage`;
:class:`CoverBuilder` runs them in order.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from pydrake.geometry.optimization import HPolyhedron

from drake_mapp.exceptions import GeometryError
from drake_mapp.geometry.cover.coverage import connected, seed_for_connection, seed_for_coverage
from drake_mapp.geometry.cover.options import RegionCoverOptions, check_options
from drake_mapp.geometry.cover.shortcuts import seed_along, seed_for_shortcuts
from drake_mapp.geometry.cover.speculation import run_regions
from drake_mapp.geometry.cover.state import CoverState
from drake_mapp.geometry.polytopes import (
    bounds_polyhedron,
    free_point_in_roi,
    obstacle_polyhedra,
    points_in,
    roi_polyhedron,
)
from drake_mapp.scenario import Scenario
from drake_mapp.status import CoverStatus

_LOG = logging.getLogger(__name__)
"""Progress of a long cover (a line per phase); the CLI shows it on stderr."""

__all__ = ["CoverBuilder", "RegionCover", "RegionCoverOptions", "bounds_polyhedron", "build_region_cover",
           "free_point_in_roi", "obstacle_polyhedra", "points_in", "roi_polyhedron", "seed_rois", "seed_extra"]


@dataclass(frozen=True)
class RegionCover:
    """Obstacle-free convex regions covering (most of) the free space of a scenario."""

    regions: tuple[HPolyhedron, ...]
    seeds: np.ndarray
    """Shape (len(regions), d): the point each region was grown from (each region contains its seed)."""
    roi_points: dict[str, np.ndarray]
    """A free point inside each region of interest (the seed of its region)."""
    coverage: float
    """Measured fraction of the free area inside at least one region."""
    free_area: float
    """Measured obstacle-free area (volume in 3D) inside the bounds."""
    build_time_s: float
    status: CoverStatus = CoverStatus.COVERED
    """'covered' (every phase reached its goal), 'max_regions' (the cap stopped a phase short) or
    'disconnected' (some regions of interest could not be joined, with the cap not reached)."""
    seed_kinds: tuple[str, ...] = ()
    """Per region: 'roi:<name>', 'extra', 'shortcut' (along a shortest path), 'auto' (for coverage) or
    'connect' (to join parts)."""
    max_regions: int | None = None
    """The cap the cover was built with (None: none)."""
    cap_reached: bool = False
    """Whether the cap stopped a phase before its goal."""
    overlaps: tuple[frozenset[int], ...] = ()
    """Per region, the regions it overlaps (``HPolyhedron.IntersectsWith``), as found while the cover grew (empty:
    not known, e.g. a cover read from a file; the region graph then finds them)."""
    box_low: np.ndarray | None = None
    box_high: np.ndarray | None = None
    """Shape (regions, d): each region's axis-aligned bounding box, as found while the cover grew (None: not
    known)."""

    def __post_init__(self):
        object.__setattr__(self, "status", CoverStatus(self.status))

    @property
    def dimension(self) -> int:
        return int(self.seeds.shape[1])

    def __len__(self) -> int:
        return len(self.regions)


def seed_rois(state: CoverState) -> None:
    """One region per region of interest, grown from its free point (the region's anchor). The regions do not depend
    on each other: with ``workers >= 2`` a forked helper grows some of them (:mod:`~drake_mapp.geometry.cover.
    speculation`), and they are added in the same order, so the cover is the same. The first region of interest
    without a free point, or whose region IRIS cannot grow, raises GeometryError, as when grown one by one."""
    rois, points, missing = state.scenario.regions_of_interest, [], None
    for roi in rois:
        point = state.known_points.get(roi.name)
        if point is None:
            try:
                point = free_point_in_roi(roi, state.obstacles, samples=state.options.roi_samples)
            except GeometryError as error:  # raised once the regions of interest before it have their regions
                missing = error
                break
        points.append(point)

    def grow(key: tuple[int, int]) -> HPolyhedron:  # a function of the key alone (see speculation.py)
        return state.call.grow(points[key[0]], f"region of interest {rois[key[0]].name!r}")

    keys = [(index, index) for index in range(len(points))]
    with run_regions(grow, len(keys), state.options.workers) as regions:
        for index, (key, point) in enumerate(zip(keys, points, strict=True)):
            region = regions.region(key, keys[index:])
            if region is None:
                raise GeometryError(regions.errors[key])
            name = rois[index].name
            state.roi_points[name] = point
            state.roi_anchor[name] = len(state.regions)
            state.add(region, point, f"roi:{name}", box=regions.boxes.get(key))
    if missing is not None:
        raise missing


def seed_extra(state: CoverState) -> None:
    """One region per extra seed (GeometryError if a seed is outside the bounds or in an obstacle)."""
    scenario = state.scenario
    for seed in state.options.extra_seeds:
        seed = np.asarray(seed, dtype=float)
        if np.any(seed < scenario.bounds_min) or np.any(seed > scenario.bounds_max):
            raise GeometryError(f"extra seed {seed.tolist()} lies outside the map bounds")
        hit = [scenario.obstacles[i].name for i, o in enumerate(state.obstacles) if o.PointInSet(seed, 0.0)]
        if hit:
            raise GeometryError(f"extra seed {seed.tolist()} lies inside obstacle {hit[0]!r}; seeds must be free")
        state.add(state.call.grow(seed, "an extra seed"), seed, "extra")


_PHASES = (("regions of interest", seed_rois), ("extra seeds", seed_extra), ("shortest paths", seed_for_shortcuts),
           ("coverage", seed_for_coverage), ("connection", seed_for_connection))


class CoverBuilder:
    """One cover under construction: :meth:`build` runs the phases over its :class:`CoverState`, and
    :meth:`seed_along` grows more regions later (the adaptive geometry stage).

    ``guides`` (per pair of regions of interest, a free polyline between their free points, e.g. from
    :mod:`drake_mapp.geometry.free_space`) replaces the shortcut phase's own visibility graph; ``points`` (per region
    of interest, its free point found the cover's way, e.g. the free space's) saves finding them again."""

    def __init__(self, scenario: Scenario, options: RegionCoverOptions,
                 guides: Mapping[tuple[str, str], np.ndarray] | None = None,
                 points: Mapping[str, np.ndarray] | None = None):
        self.state = CoverState.start(scenario, options, guides, points)

    @property
    def cap_reached(self) -> bool:
        return self.state.cap_reached

    def room(self) -> bool:
        """Whether the cap allows another region (and if not, remember that it bit)."""
        return self.state.room()

    def seed_along(self, polylines: Sequence[np.ndarray]) -> int:
        """Grow regions along free ``polylines`` (:func:`~drake_mapp.geometry.cover.shortcuts.seed_along`)."""
        return seed_along(self.state, polylines)

    def build(self) -> RegionCover:
        """Every phase of the module docstring, in order, each logged as it ends (``drake_mapp`` logger)."""
        started = time.perf_counter()
        for name, phase in _PHASES:
            phase(self.state)
            _LOG.info("IRIS cover: %s phase done, %d regions, %.1f %% covered, %.1f s", name,
                      len(self.state.regions), 100 * self.state.coverage, time.perf_counter() - started)
        return self.result()

    def result(self) -> RegionCover:
        """The cover as it stands."""
        state = self.state
        status = (CoverStatus.MAX_REGIONS if state.cap_reached else CoverStatus.DISCONNECTED if not connected(state)
                  else CoverStatus.COVERED)
        return RegionCover(
            regions=tuple(state.regions),
            seeds=np.array(state.seeds).reshape(len(state.seeds), state.scenario.dimension),
            roi_points=state.roi_points,
            coverage=state.coverage,
            free_area=state.free_area,
            build_time_s=time.perf_counter() - state.began,
            status=status,
            seed_kinds=tuple(state.kinds),
            max_regions=state.options.max_regions,
            cap_reached=state.cap_reached,
            overlaps=tuple(frozenset(touching) for touching in state.neighbours),
            box_low=None if state.box_low is None else state.box_low.copy(),
            box_high=None if state.box_high is None else state.box_high.copy(),
        )


def build_region_cover(scenario: Scenario, *, options: RegionCoverOptions | None = None,
                       guides: Mapping[tuple[str, str], np.ndarray] | None = None) -> RegionCover:
    """Cover the free space of ``scenario`` with IRIS regions (see the module docstring).

    ``max_regions`` caps the automatic seeds only: every region of interest and extra seed gets its
    region. The status says how it ended: 'covered', 'max_regions' (the cap stopped a phase short) or
    'disconnected' (some regions of interest could not be joined; the region graph will refuse it).
    ``guides``: the shortest free paths between the regions of interest, if already known.

    Raises:
        OptionsError: an option out of its range, or an extra seed of the wrong dimension.
        GeometryError: a region of interest has no free point, an extra seed lies in an obstacle or
            outside the bounds, or IRIS fails on a region of interest or extra seed.
    """
    options = options or RegionCoverOptions.from_scenario(scenario)
    check_options(options, scenario.dimension)
    return CoverBuilder(scenario, options, guides).build()
