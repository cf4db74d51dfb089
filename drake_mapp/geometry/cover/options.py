"""How the free space is covered: :class:`RegionCoverOptions`, checked by :func:`check_options`, and the
``IrisOptions`` they give (:func:`iris_options_of`).

Takes nothing (or a scenario, :meth:`RegionCoverOptions.from_scenario`); gives the frozen options of
:mod:`drake_mapp.geometry.cover.builder`.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from pydrake.geometry.optimization import IrisOptions

from drake_mapp.exceptions import OptionsError
from drake_mapp.scenario import Scenario

__all__ = ["RegionCoverOptions", "check_options", "iris_options_of"]


@dataclass(frozen=True, kw_only=True)
class RegionCoverOptions:
    """How the free space is covered. Build from a scenario with :meth:`from_scenario`."""

    coverage_target: float = 0.95
    """Stop adding regions once this fraction of the free area (measured) is covered."""
    max_regions: int | None = None
    """A cap: never grow more regions than this, even if a goal is not reached (None: no cap)."""
    random_seed: int = 0
    """Seeds the coverage samples and Drake's IRIS; the cover is a function of it."""
    extra_seeds: tuple[tuple[float, ...], ...] = ()
    """Seeds grown after the regions of interest and before the automatic ones."""
    coverage_samples: int = 40_000
    """About this many samples over the bounds measure coverage and place automatic seeds."""
    roi_samples: int = 2_500
    """About this many grid points per region of interest to find its free point."""
    iteration_limit: int = 100
    """IrisOptions.iteration_limit."""
    termination_threshold: float = 0.02
    """IrisOptions.termination_threshold (absolute growth of the ellipsoid volume)."""
    relative_termination_threshold: float = 1e-3
    """IrisOptions.relative_termination_threshold."""
    seed_candidates: int = 1
    """Automatic seeding grows IRIS from this many candidates (the uncovered samples farthest from obstacles
    and regions, ``seed_separation`` apart) and keeps the region adding most coverage. 1 is fastest; without
    shortcuts, 5 needs 22 instead of 26 regions on the paper map for about twice the cover time."""
    seed_separation: float = 2.0
    """Minimum distance between the candidates of one automatic seeding step (map units)."""
    shortcuts: bool = True
    """Before the coverage phase, seed along the shortest free paths between the regions of interest
    (2D only; see :func:`~drake_mapp.geometry.cover.shortcuts.seed_for_shortcuts`) so the linear paths can
    follow them."""
    shortcut_clearance: float = 0.2
    """The shortest paths round obstacle corners this far out (map units)."""
    shortcut_iteration_limit: int = 4
    """IrisOptions.iteration_limit for the regions grown along shortest paths (from a thin ellipse IRIS
    needs many iterations to converge; 4 keeps most of the growth at a fraction of the time)."""
    shortcut_spacing: float = 0.1
    """The shortest paths are checked at points this far apart (map units; farther on large maps, at most
    about 50 000 points)."""
    min_coverage_gain: float | None = None
    """The coverage phase stops once a new region adds less than this fraction of the free area. None: 0 when
    ``max_regions`` is set (the cap bounds the work), 0.005 without a cap."""
    cull_above: int = 30
    """IRIS sees every obstacle on maps of at most this many obstacles, else only those near the seed."""
    cull_neighbours: int = 6
    cull_reach: float = 2.0
    """The box around a seed reaches this many times the distance to the ``cull_neighbours``-th nearest
    obstacle."""
    workers: int = field(default=2, repr=False, compare=False)
    """Processes growing the shortcut regions: with 2 a forked helper grows the region the phase will most likely
    take next while this process grows the one it takes (Linux, two cores; the 200-obstacle world's shortcut phase
    in about 0.55 of the time); the cover is the same with 1 (so it is not part of the cover's cache key)."""
    safety_margin: float = 1e-5
    """Every face of a region is pulled in by this distance (never past its seed): IRIS places its
    hyperplanes through obstacle points only to solver tolerance (about 1e-6), this leaves none inside."""

    @classmethod
    def from_scenario(cls, scenario: Scenario, **overrides) -> RegionCoverOptions:
        """The options of ``scenario.free_space``, with any field overridden by keyword."""
        free_space = scenario.free_space
        options = cls(
            coverage_target=free_space.coverage_target,
            max_regions=free_space.max_regions,
            random_seed=free_space.random_seed,
            extra_seeds=tuple(tuple(float(v) for v in seed) for seed in free_space.seeds),
        )
        return replace(options, **overrides)


def iris_options_of(options: RegionCoverOptions) -> IrisOptions:
    """Drake's ``IrisOptions`` of the cover's options (a fresh object each call: callers modify it)."""
    iris_options = IrisOptions()
    iris_options.require_sample_point_is_contained = True
    iris_options.iteration_limit = options.iteration_limit
    iris_options.termination_threshold = options.termination_threshold
    iris_options.relative_termination_threshold = options.relative_termination_threshold
    iris_options.random_seed = options.random_seed
    return iris_options


def check_options(options: RegionCoverOptions, dimension: int) -> None:
    """Raise OptionsError naming the first option out of its range (or an extra seed of the wrong dimension)."""
    if not 0 < options.coverage_target <= 1:
        raise OptionsError(f"coverage_target = {options.coverage_target}: must be a fraction in (0, 1]")
    if options.seed_candidates < 1:
        raise OptionsError(f"seed_candidates = {options.seed_candidates}: must be at least 1")
    if options.workers < 1:
        raise OptionsError(f"workers = {options.workers}: must be at least 1")
    if options.max_regions is not None and options.max_regions < 1:
        raise OptionsError(f"max_regions = {options.max_regions}: must be at least 1")
    for seed in options.extra_seeds:
        if len(seed) != dimension:
            raise OptionsError(f"extra seed {list(seed)} must have {dimension} coordinates")
