"""The cover's samples on a large map (IRIS culls the obstacles): a region added marks covered, and lowers the
clearance of, exactly the samples that testing every sample would."""

from __future__ import annotations

import numpy as np

from drake_mapp.geometry.cover.builder import RegionCoverOptions
from drake_mapp.geometry.polytopes import points_in, signed_distance_bound


def test_covered_and_clearance_are_those_of_every_sample_tested(rounds):
    scenario, _, _, _, builder = rounds  # every phase, then a refinement round's regions
    assert len(scenario.obstacles) > RegionCoverOptions.from_scenario(scenario).cull_above
    state = builder.state
    free = state.free
    covered = np.zeros(len(free), dtype=bool)
    clearance = signed_distance_bound(state.obstacles, free)
    for region, low, high in zip(state.regions, state.box_low, state.box_high, strict=True):
        covered |= points_in(region, free)
        box = np.linalg.norm(np.maximum(np.maximum(low - free, free - high), 0.0), axis=1)
        closer = box < clearance
        clearance[closer] = np.minimum(clearance[closer], np.maximum(signed_distance_bound([region], free[closer]),
                                                                     box[closer]))
    assert np.array_equal(state.covered, covered)
    assert np.array_equal(state.clearance, clearance)
    # near_box holds every sample within the margin of a box, in_box exactly those in the grown box
    low, high = state.box_low[5], state.box_high[5]
    for margin in (1e-6, 0.5, 3.0):
        near = set(state.samples.near_box(low, high, margin).tolist())
        gap = np.linalg.norm(np.maximum(np.maximum(low - free, free - high), 0.0), axis=1)
        assert set(np.flatnonzero(gap <= margin).tolist()) <= near
        grown = np.all((free >= low - margin) & (free <= high + margin), axis=1)
        assert sorted(state.samples.in_box(low, high, margin).tolist()) == np.flatnonzero(grown).tolist()
