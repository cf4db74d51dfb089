"""Degenerate worlds: small hand-made maps whose geometry is at the edge of what a region cover can hold.

Takes nothing (or a gap width); gives :class:`~drake_mapp.testing.random_worlds.World` objects, by name from
:data:`DEGENERATE_WORLDS` through :func:`degenerate_world`. Each is solvable in the true geometry (one
vehicle with a battery to spare, one package from the depot to a customer) but may defeat a region cover
(``hard=True``): a planner may report failure there, never a path through an obstacle.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

from drake_mapp.scenario import scenario_from_dict
from drake_mapp.testing.random_worlds import World, box_obstacle, ring_of_boxes

__all__ = [
    "DEGENERATE_WORLDS",
    "degenerate_world",
    "roi_touching_obstacle",
    "roi_partly_in_obstacle",
    "narrow_passage",
    "obstacles_touching_border",
    "gap_narrower_than_regions",
]



def _small_world(
    name: str,
    size: tuple[float, float],
    obstacles: list[dict],
    customer: tuple,
    depot: tuple,
    *,
    hard: bool,
    notes: str,
    **kinds,
) -> World:
    data = {
        "name": name,
        "description": notes,
        "bounds": {"min": [0.0, 0.0], "max": list(size)},
        "obstacles": obstacles,
        "regions_of_interest": {
            "depot": {"kind": "depot", "box": {"min": list(depot[0]), "max": list(depot[1])}},
            "c1": {"kind": "customer", "box": {"min": list(customer[0]), "max": list(customer[1])}},
        },
        "vehicles": [
            {
                "name": "v1",
                "start": "depot",
                "finish": "depot",
                "speed": 1.0,
                "energy_capacity": 1000.0,
                "initial_energy": 1000.0,
                "energy_per_length": 1.0,
                "recharge_rate": 5.0,
            }
        ],
        "packages": [{"name": "p1", "from": "depot", "to": "c1"}],
        "free_space": {"coverage_target": 0.9, "max_regions": 20, "random_seed": 0},
    }
    return World(
        name,
        scenario_from_dict(data, source=f"<degenerate world {name}>"),
        solvable=True,
        hard=hard,
        notes=notes,
    )


def roi_touching_obstacle() -> World:
    """A customer box that shares an edge with an obstacle."""
    return _small_world(
        "roi_touching_obstacle",
        (10.0, 10.0),
        [box_obstacle("block", (4, 3), (6, 7))],
        customer=((6, 4), (7, 5)),
        depot=((1, 1), (2, 2)),
        hard=False,
        notes="customer c1 shares its left edge with obstacle block",
    )


def roi_partly_in_obstacle() -> World:
    """A customer box half covered by an obstacle (like the paper's region a)."""
    return _small_world(
        "roi_partly_in_obstacle",
        (10.0, 10.0),
        [box_obstacle("block", (4, 3), (6, 7))],
        customer=((5.5, 4), (6.5, 5)),
        depot=((1, 1), (2, 2)),
        hard=False,
        notes="half of customer c1 lies inside obstacle block; only its right half is free",
    )


def narrow_passage(width: float = 0.3) -> World:
    """Two rooms joined by one passage of ``width`` through a wall that spans the map."""
    half = width / 2
    walls = [box_obstacle("wall_low", (5.5, 0), (6.5, 3 - half)), box_obstacle("wall_high", (5.5, 3 + half), (6.5, 6))]
    return _small_world(
        "narrow_passage",
        (12.0, 6.0),
        walls,
        customer=((10, 2.5), (11, 3.5)),
        depot=((1, 2.5), (2, 3.5)),
        hard=True,
        notes=f"the only way from depot to c1 is a passage {width:g} wide",
    )


def obstacles_touching_border() -> World:
    """Obstacles with edges on the map border, one reaching beyond it."""
    obstacles = [
        box_obstacle("left_wall", (0, 4), (3, 6)),
        box_obstacle("bottom_wall", (4, 0), (6, 3)),
        {"name": "overhang", "vertices": [[7, 8], [9, 8], [10.5, 11], [6, 11]]},
    ]
    return _small_world(
        "obstacles_touching_border",
        (10.0, 10.0),
        obstacles,
        customer=((8, 1), (9, 2)),
        depot=((1, 1), (2, 2)),
        hard=False,
        notes="left_wall and bottom_wall touch the border; overhang reaches beyond it",
    )


def gap_narrower_than_regions(gap: float = 1e-4) -> World:
    """A customer inside a closed room whose only door is a slit ``gap`` wide."""
    ring = ring_of_boxes("room", (6, 4), (7, 5), 0.5, 0.5, opening=gap)
    return _small_world(
        "gap_narrower_than_regions",
        (12.0, 10.0),
        ring,
        customer=((6, 4), (7, 5)),
        depot=((1, 1), (2, 2)),
        hard=True,
        notes=f"customer c1 is reachable only through a slit {gap:g} wide, narrower than any "
        "region a cover would place",
    )


DEGENERATE_WORLDS: Mapping[str, Callable[[], World]] = {
    "roi_touching_obstacle": roi_touching_obstacle,
    "roi_partly_in_obstacle": roi_partly_in_obstacle,
    "narrow_passage": narrow_passage,
    "obstacles_touching_border": obstacles_touching_border,
    "gap_narrower_than_regions": gap_narrower_than_regions,
}


def degenerate_world(name: str) -> World:
    """One of :data:`DEGENERATE_WORLDS` by name."""
    if name not in DEGENERATE_WORLDS:
        raise KeyError(f"no degenerate world {name!r}; known: {', '.join(DEGENERATE_WORLDS)}")
    return DEGENERATE_WORLDS[name]()

