"""Footprints: obstacles as given (any simple polygon, holes kept), read from YAML, cut into convex pieces, and as
Shapely polygons for the independent checks.

* Reading: :func:`written_as_polygon` tells a YAML obstacle that is a footprint (2D ``vertices`` not in convex
  order, or with ``holes``) from a convex one, and :func:`obstacle_footprint` checks it into a
  :class:`~drake_mapp.scenario.schema.Footprint` (a simple polygon whose holes lie inside it), recording the
  fault on a :class:`~drake_mapp.scenario.field_checks.Checker` when not.
* Planning: :func:`footprint_obstacles` gives a footprint's convex pieces
  (:func:`~drake_mapp.scenario.decompose.convex_pieces`) as the obstacles the planner uses, named
  ``<footprint>_p<j>``, in 3D as prisms from the ground to a given top.
* Checking: :func:`original_polygons` takes a 2D :class:`~drake_mapp.scenario.schema.Scenario` and gives back
  every footprint (a map's building blocks and the non-convex YAML obstacles) and every obstacle written convex
  (those with no ``footprint``), never the convex pieces; the exact free-space oracle and the path checks work on
  these.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import shapely
from shapely.geometry import Polygon

from drake_mapp.scenario.decompose import convex_pieces, is_convex
from drake_mapp.scenario.field_checks import Checker
from drake_mapp.scenario.schema import Footprint, Obstacle, Scenario

__all__ = ["footprint_obstacles", "footprint_polygon", "obstacle_footprint", "original_polygons",
           "written_as_polygon"]


def footprint_polygon(footprint: Footprint) -> Polygon:
    """A footprint as a Shapely polygon (holes kept)."""
    return Polygon(np.asarray(footprint.exterior)[:, :2], [np.asarray(hole)[:, :2] for hole in footprint.holes])


def written_as_polygon(data: Mapping, dimension: int) -> bool:
    """Whether a YAML obstacle (its raw mapping) is a footprint: 2D, given by ``vertices``, with ``holes`` or with
    vertices (that read as 2D points) not in convex order. Else it is read as a convex obstacle."""
    if dimension != 2 or "vertices" not in data:
        return False
    if "holes" in data:
        return True
    try:
        array = np.array(data["vertices"], dtype=float)
    except (TypeError, ValueError, OverflowError):  # OverflowError: an integer beyond a float's range
        return False  # let the shape check report it
    return array.ndim == 2 and array.shape[1] == 2 and len(array) >= 3 and not is_convex(array)


def obstacle_footprint(checker: Checker, name: str, vertices: np.ndarray, holes: Any, where: str) -> Footprint:
    """A non-convex 2D YAML obstacle (or one with ``holes``): a simple polygon whose holes lie inside it; else
    raises the fault recorded on ``checker`` (``where``: the obstacle's field, e.g. ``obstacles[2]``)."""
    rings = []
    for k, hole in enumerate(checker.sequence(holes, f"{where}.holes") if holes is not None else []):
        rings.append(checker.shape({"vertices": hole}, f"{where}.holes[{k}]", 2, convex=False))
    polygon = Polygon(vertices, rings)
    if not polygon.is_valid or polygon.area <= 0:
        reason = shapely.is_valid_reason(polygon) if polygon.area > 0 else "no area"
        raise checker.fail(f"{where}.vertices", vertices.tolist(),
                           f"is not a simple polygon ({reason}): list its corners in order around it, without "
                           "crossing edges, and holes inside it")
    return Footprint(name, vertices, tuple(rings), source=where, kind="obstacle")


def footprint_obstacles(footprint: Footprint, top: float | None = None) -> list[Obstacle]:
    """A footprint's convex pieces as obstacles ``<name>_p<j>`` that name it: 2D polygons, or (``top`` given)
    3D prisms from the ground to ``top``. Raises ValueError when the footprint cannot be cut (not a valid polygon)."""
    obstacles = []
    for j, piece in enumerate(convex_pieces(footprint_polygon(footprint))):
        vertices = piece if top is None else np.vstack([np.column_stack([piece, np.zeros(len(piece))]),
                                                        np.column_stack([piece, np.full(len(piece), top)])])
        obstacles.append(Obstacle(f"{footprint.name}_p{j}", vertices, footprint=footprint.name))
    return obstacles


def original_polygons(scenario: Scenario) -> list[Polygon]:
    """The footprints and the convex obstacles written as such, as Shapely polygons (2D; see the module doc)."""
    names = {footprint.name for footprint in scenario.footprints}
    polygons = [footprint_polygon(footprint) for footprint in scenario.footprints]
    polygons += [shapely.MultiPoint(obstacle.vertices[:, :2]).convex_hull for obstacle in scenario.obstacles
                 if obstacle.footprint not in names]  # a piece without its footprint counts as convex
    return polygons
