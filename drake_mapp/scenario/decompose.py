"""Convex decomposition of a polygon with holes: few convex pieces whose union is exactly the polygon.

Takes a Shapely ``Polygon`` (any simple polygon, holes allowed, in metres or map units) and gives back its
convex pieces (:func:`convex_pieces`, vertex arrays in counter-clockwise order); :func:`merge_touching`
first fuses polygons that touch or overlap (Shapely ``unary_union``), so that no path slips through a
zero-width gap between two buildings drawn edge to edge.

The pieces are a constrained Delaunay triangulation (Shapely/GEOS ``constrained_delaunay_triangles``: every
edge of the polygon, holes included, is an edge of some triangle) merged by Hertel-Mehlhorn: a diagonal
between two pieces is removed whenever the merged piece stays convex, longest diagonals first, until no
diagonal can go. Every piece is convex and the pieces tile the polygon; Hertel-Mehlhorn leaves at most four
times the fewest convex pieces (with no added vertices), and in practice about one piece per reflex corner.
Repeated and collinear vertices are dropped first (they add nothing but slivers).
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
import shapely
from shapely.geometry import Polygon
from shapely.geometry.polygon import orient

from drake_mapp.convex import next_vertices

__all__ = ["clean_polygon", "convex_pieces", "merge_touching", "is_convex"]

_COLLINEAR = 1e-12
"""Relative to the squared size of the polygon: turns smaller than this count as straight."""


def clean_polygon(polygon: Polygon) -> Polygon:
    """``polygon`` with repeated and collinear vertices removed, exterior counter-clockwise, holes clockwise."""
    polygon = shapely.remove_repeated_points(polygon, tolerance=0.0)
    polygon = polygon.simplify(0.0, preserve_topology=True)
    return orient(polygon, sign=1.0)


def is_convex(vertices: np.ndarray, *, tolerance: float = _COLLINEAR) -> bool:
    """Whether the closed polygon ``vertices`` (in order, either orientation, not repeated) is convex."""
    vertices = np.asarray(vertices, dtype=float)
    edges = next_vertices(vertices) - vertices
    nexts = next_vertices(edges)
    cross = edges[:, 0] * nexts[:, 1] - edges[:, 1] * nexts[:, 0]
    scale = float(np.ptp(vertices, axis=0).max()) ** 2
    return bool(np.all(cross >= -tolerance * scale) or np.all(cross <= tolerance * scale))


def merge_touching(polygons: Iterable[Polygon]) -> list[tuple[Polygon, tuple[int, ...]]]:
    """The union of ``polygons`` as separate polygons, each with the indices of the inputs it fuses
    (touching or overlapping inputs become one polygon; a courtyard they enclose becomes a hole)."""
    polygons = list(polygons)
    if not polygons:
        return []
    union = shapely.unary_union(polygons)
    parts = list(union.geoms) if hasattr(union, "geoms") else [union]
    parts = [part for part in parts if isinstance(part, Polygon) and not part.is_empty]
    tree = shapely.STRtree(polygons)
    merged = []
    for part in parts:
        members = tree.query(part, predicate="intersects")
        members = [int(i) for i in members if polygons[i].intersection(part).area > 0.0 or part.covers(polygons[i])]
        merged.append((part, tuple(sorted(members))))
    return merged


def convex_pieces(polygon: Polygon) -> list[np.ndarray]:
    """The convex pieces of ``polygon`` (see the module docstring), each ``(count, 2)`` counter-clockwise.

    Raises:
        ValueError: the polygon is empty, invalid (self-intersecting) or has no area.
    """
    if polygon.is_empty or not polygon.is_valid or polygon.area <= 0.0:
        reason = shapely.is_valid_reason(polygon) if not polygon.is_empty else "empty"
        raise ValueError(f"cannot decompose an invalid or empty polygon ({reason})")
    polygon = clean_polygon(polygon)
    exterior = np.asarray(polygon.exterior.coords)[:-1]
    if not polygon.interiors and is_convex(exterior):
        return [exterior.copy()]
    triangles = shapely.constrained_delaunay_triangles(polygon)
    return _hertel_mehlhorn([np.asarray(t.exterior.coords)[:-1] for t in triangles.geoms],
                            float(np.ptp(exterior, axis=0).max()) ** 2)


def _hertel_mehlhorn(triangles: list[np.ndarray], scale: float) -> list[np.ndarray]:
    """Merge the triangles across their shared edges while the merged pieces stay convex."""
    index: dict[tuple[float, float], int] = {}
    points: list[tuple[float, float]] = []

    def vertex(point) -> int:
        key = (float(point[0]), float(point[1]))
        if key not in index:
            index[key] = len(points)
            points.append(key)
        return index[key]

    pieces: dict[int, list[int]] = {}
    for number, triangle in enumerate(triangles):
        ring = [vertex(p) for p in triangle]
        (ax, ay), (bx, by), (cx, cy) = (points[i] for i in ring)
        if (bx - ax) * (cy - ay) - (by - ay) * (cx - ax) < 0:
            ring.reverse()
        pieces[number] = ring
    xy = np.array(points)
    owner: dict[tuple[int, int], int] = {}
    for number, ring in pieces.items():
        for a, b in zip(ring, ring[1:] + ring[:1], strict=True):
            owner[(a, b)] = number
    def length(edge: tuple[int, int]) -> float:
        (ax, ay), (bx, by) = points[edge[0]], points[edge[1]]
        return (ax - bx) ** 2 + (ay - by) ** 2

    diagonals = sorted({(min(a, b), max(a, b)) for (a, b) in owner if (b, a) in owner}, key=length, reverse=True)
    for a, b in diagonals:
        left, right = owner.get((a, b)), owner.get((b, a))
        if left is None or right is None or left == right:
            continue
        merged = _joined(pieces[left], pieces[right], a, b)
        if merged is None or not _convex_at(points, merged, (a, b), scale):
            continue
        del pieces[right]
        pieces[left] = merged
        owner.pop((a, b), None)
        owner.pop((b, a), None)
        for p, q in zip(merged, merged[1:] + merged[:1], strict=True):
            owner[(p, q)] = left
    return [xy[_without_straight(points, ring, scale)] for ring in pieces.values()]


def _joined(first: list[int], second: list[int], a: int, b: int) -> list[int] | None:
    """The ring of two counter-clockwise rings joined along the edge a->b of ``first`` (b->a of ``second``)."""
    i = first.index(a)
    if first[(i + 1) % len(first)] != b:
        return None
    j = second.index(b)
    if second[(j + 1) % len(second)] != a:
        return None
    # first from b around to a, then second from a (exclusive) around to b (exclusive)
    path = first[(i + 1):] + first[:(i + 1)]          # b ... a
    other = second[(j + 1):] + second[:(j + 1)]       # a ... b
    return path + other[1:-1]


def _convex_at(points: list[tuple[float, float]], ring: list[int], corners: tuple[int, ...], scale: float) -> bool:
    count = len(ring)
    for corner in corners:
        k = ring.index(corner)
        (px, py), (qx, qy), (rx, ry) = points[ring[k - 1]], points[ring[k]], points[ring[(k + 1) % count]]
        if (qx - px) * (ry - qy) - (qy - py) * (rx - qx) < -_COLLINEAR * scale:
            return False
    return True


def _without_straight(points: list[tuple[float, float]], ring: list[int], scale: float) -> list[int]:
    """The ring without its vertices where the boundary runs straight on (left by merging)."""
    keep = []
    for k, corner in enumerate(ring):
        (px, py), (qx, qy), (rx, ry) = points[ring[k - 1]], points[corner], points[ring[(k + 1) % len(ring)]]
        if abs((qx - px) * (ry - qy) - (qy - py) * (rx - qx)) > _COLLINEAR * scale:
            keep.append(corner)
    return keep if len(keep) >= 3 else ring
