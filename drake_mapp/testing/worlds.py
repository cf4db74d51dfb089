"""Random and degenerate worlds: seeded scenarios whose outcome is known by construction (the public face).

Takes a seed and :class:`WorldOptions`, or a degenerate world's name, and gives a :class:`World`: a validated
:class:`~drake_mapp.scenario.Scenario` plus what any correct planner must conclude about it. The random
worlds, and the proof that each is solvable (or not, for its ``reason_code``), are
:mod:`drake_mapp.testing.random_worlds`; the degenerate maps (:data:`DEGENERATE_WORLDS`, solvable but perhaps
too thin for a region cover) are :mod:`drake_mapp.testing.degenerate_worlds`. Their names are importable
from here.
"""

from __future__ import annotations

from drake_mapp.testing.degenerate_worlds import (
    DEGENERATE_WORLDS,
    degenerate_world,
    gap_narrower_than_regions,
    narrow_passage,
    obstacles_touching_border,
    roi_partly_in_obstacle,
    roi_touching_obstacle,
)
from drake_mapp.testing.random_worlds import (
    UNSOLVABLE_REASONS,
    World,
    WorldOptions,
    random_scenario,
    random_world,
    world_to_dict,
)

__all__ = [
    "UNSOLVABLE_REASONS",
    "WorldOptions",
    "World",
    "random_scenario",
    "random_world",
    "DEGENERATE_WORLDS",
    "degenerate_world",
    "roi_touching_obstacle",
    "roi_partly_in_obstacle",
    "narrow_passage",
    "obstacles_touching_border",
    "gap_narrower_than_regions",
    "world_to_dict",
]
