"""Fixtures of the geometry tests: a cover grown in two rounds, as the adaptive stage grows it."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from drake_mapp.geometry.cover.builder import CoverBuilder, RegionCoverOptions
from drake_mapp.geometry.free_space import free_space_oracle, given_obstacles
from drake_mapp.geometry.visibility import visibility_paths
from drake_mapp.testing.worlds import WorldOptions, random_world


@pytest.fixture(scope="session")
def rounds():
    """A 34-obstacle world (IRIS culls its obstacles), its free space, its cover, the cover grown once more along
    the shortest paths with the corners rounded less (as a refinement round does), and the builder."""
    scenario = random_world(2, options=WorldOptions(map_size=30.0, obstacle_count=40, clutter=0.25, customers=3,
                                                    max_regions=None)).scenario
    free_space = free_space_oracle(scenario)
    builder = CoverBuilder(scenario, RegionCoverOptions.from_scenario(scenario), free_space.guides)
    first = builder.build()
    names = list(first.roi_points)
    paths = visibility_paths(given_obstacles(scenario), np.array([first.roi_points[n] for n in names]),
                             scenario.bounds_min, scenario.bounds_max, clearance=0.02)
    assert builder.seed_along([paths.path(i, j) for i, j in itertools.combinations(range(len(names)), 2)]) > 0
    return scenario, free_space, first, builder.result(), builder
