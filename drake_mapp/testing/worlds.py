"""Random and degenerate worlds: seeded scenarios whose outcome is known by construction (the public face).

Takes a seed and :class:`WorldOptions` (map size, obstacle count, clutter, customers, vehicles, battery
tightness, and optionally a way to make the mission impossible) and gives back a :class:`World`: a validated
:class:`~drake_mapp.scenario.Scenario` plus what any correct planner must conclude about it.

Solvable worlds are solvable in the true geometry, provably: every obstacle is a convex polygon inscribed in a
disc, the discs keep ``clearance`` from each other, from the map border and from every region of interest, so
between any point of region i and any point of region j there is a free path no longer than
``length_bound[(i, j)]`` = the farthest distance between the two boxes plus half the circumference of every
(slightly grown) disc that could lie across the way. The battery is sized from these bounds so that a plan
"go to a station, recharge, then for each package: station -> origin -> destination -> station" fits with
room to spare (``battery_tightness`` is the share of a full battery the worst such leg may need).

Unsolvable worlds carry ``reason_code`` (one of :data:`UNSOLVABLE_REASONS`) and a human ``reason``, each
proved from straight-line lower bounds (no path between two boxes is shorter than their distance):

- ``leg_exceeds_battery``: a package's origin is farther from every other region than a full battery can fly,
  so the package can be neither reached nor carried away;
- ``sealed_customer``: a customer lies inside a closed ring of obstacles (no free path reaches it);
- ``stranded_at_start``: every vehicle starts with less energy than the flight to the nearest other region
  needs, and the depot is no recharge station.

Degenerate geometry (:data:`DEGENERATE_WORLDS`, built by :func:`degenerate_world`) is solvable in the true
geometry but may defeat a region cover (``hard=True``): a planner may report failure there, never a path
through an obstacle.

The random worlds are :mod:`drake_mapp.testing.random_worlds`, the degenerate ones
:mod:`drake_mapp.testing.degenerate_worlds`; their names are importable from here.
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
