"""Field checks and small convex-geometry tests behind :mod:`drake_mapp.scenario`'s validation.

Takes raw values as read from YAML (or given in a dict) and gives back clean numbers, names, points and
vertex arrays, or records a :class:`~drake_mapp.exceptions.ScenarioProblem` (file, field, value, what is
valid) and raises :class:`Invalid` so the caller can skip what depends on the bad field and go on collecting.
The geometry helpers (half-space form of a convex polygon, a free point of a region) use numpy only in 2D
and Drake's ``VPolytope`` / ``HPolyhedron`` in higher dimensions.
"""

from __future__ import annotations

import math
import numbers
import re
import reprlib
from collections.abc import Callable, Mapping
from typing import Any, TypeVar

import numpy as np

from drake_mapp.exceptions import ScenarioProblem

ROI_KINDS = ("depot", "customer", "recharge")
MAX_ABS_COORDINATE = 1e6
"""Coordinates beyond this are refused as absurd (the optimisers lose precision long before)."""
MAX_QUANTITY = 1e9
"""Positive quantities (speed, capacity, rates) beyond this are refused as absurd."""
MAX_ITEMS = 10_000
"""Longest list (obstacles, vehicles, packages, seeds, regions of interest) accepted."""
MAX_VERTICES = 1_000
"""Most vertices accepted for one polygon."""
NAME_PATTERN = re.compile(r"[A-Za-z][A-Za-z0-9_-]{0,63}")
"""Names of regions of interest, vehicles, packages and obstacles (they become PDDL objects)."""
SCENARIO_NAME_PATTERN = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]{0,99}")
GEOMETRY_TOLERANCE = 1e-9
T = TypeVar("T")


def child_field(parent: str, key: Any) -> str:
    """``parent.key`` for a plain key, ``parent[repr(key)]`` for any other (empty, spaced, not a string)."""
    if isinstance(key, str) and NAME_PATTERN.fullmatch(key) is not None:
        return f"{parent}.{key}" if parent else key
    return f"{parent}[{key!r:.40}]"


def _parses_as_float(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


class Invalid(Exception):
    """A field was wrong and has been recorded; skip what depends on it."""


class _Shown:
    """A bounded, never-failing stand-in for a value in an error message (lists may be huge or recursive)."""

    _repr = reprlib.Repr()
    _repr.maxlevel, _repr.maxlist, _repr.maxtuple, _repr.maxdict, _repr.maxstring = 3, 6, 6, 4, 40

    def __init__(self, value: Any):
        try:
            self.text = self._repr.repr(value.tolist() if isinstance(value, np.ndarray) else value)
        except Exception:  # a user object whose repr fails must not turn into another exception
            self.text = f"<{type(value).__name__}>"

    def __repr__(self) -> str:
        return self.text


def _displayable(value: Any) -> Any:
    if value is None or isinstance(value, (str, bool, int, float)):
        return value
    return _Shown(value)


class Checker:
    """Checks one field at a time, recording each problem with the source it came from."""

    def __init__(self, source: str, problems: list[ScenarioProblem]):
        self.source = source
        self.problems: list[ScenarioProblem] = list(problems)

    def fail(self, field_name: str, value: object, expected: str) -> Invalid:
        self.problems.append(ScenarioProblem(self.source, field_name, _displayable(value), expected))
        return Invalid()

    def optional(self, build: Callable[[], T]) -> T | None:
        try:
            return build()
        except Invalid:
            return None

    def get(self, data: Mapping, key: str, check: Callable[[Any], T]) -> T | None:
        """``check(data[key])``, or None when the key is absent or its value was invalid (and recorded)."""
        if key not in data:
            return None
        try:
            return check(data[key])
        except Invalid:
            return None

    # ---- scalars ---------------------------------------------------------------------------------
    def number(self, value: Any, name: str, *, positive=False, nonnegative=False, limit=MAX_QUANTITY) -> float:
        if isinstance(value, str) and _parses_as_float(value):
            raise self.fail(
                name, value, "must be a number, not text (YAML 1.1 reads 1e3 as text: write 1.0e+3 or 1000)"
            )
        if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
            raise self.fail(name, value, "must be a number")
        try:
            number = float(value)
        except (OverflowError, ValueError):
            raise self.fail(name, value, f"is absurdly large; must be at most {limit:g} in magnitude") from None
        if not math.isfinite(number):
            raise self.fail(name, number, "must be a finite number (not NaN or infinite)")
        if positive and number <= 0:
            raise self.fail(name, number, "must be greater than 0")
        if nonnegative and number < 0:
            raise self.fail(name, number, "must be 0 or more")
        if abs(number) > limit:
            raise self.fail(name, number, f"is absurdly large; must be at most {limit:g} in magnitude")
        return number

    def integer(self, value: Any, name: str, *, minimum: int, maximum: int) -> int:
        if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
            raise self.fail(name, value, f"must be a whole number between {minimum} and {maximum}")
        if not minimum <= value <= maximum:
            raise self.fail(name, value, f"must be between {minimum} and {maximum}")
        return int(value)

    def name(self, value: Any, name: str) -> str:
        if isinstance(value, bool):
            raise self.fail(
                name,
                value,
                "must be a name, not a boolean (YAML reads yes, no, on, off, y, n as true/false: quote the name)",
            )
        if not isinstance(value, str) or NAME_PATTERN.fullmatch(value) is None:
            raise self.fail(
                name,
                value,
                "must be a name of 1-64 characters: a letter, then letters, digits, "
                "'-' or '_' (it becomes a PDDL object name)",
            )
        return value

    def scenario_name(self, value: Any) -> str:
        if not isinstance(value, str) or SCENARIO_NAME_PATTERN.fullmatch(value) is None:
            raise self.fail(
                "name",
                value,
                "must be 1-100 characters: letters, digits, '.', '-' or '_', starting with a letter or digit",
            )
        return value

    def text(self, value: Any, name: str, *, longest: int = 10_000) -> str:
        if not isinstance(value, str) or len(value) > longest:
            raise self.fail(name, value, f"must be a string of at most {longest} characters")
        return value

    def mapping(self, value: Any, name: str) -> Mapping:
        if not isinstance(value, Mapping):
            raise self.fail(name, value, "must be a mapping of keys to values")
        return value

    def sequence(self, value: Any, name: str, *, longest: int = MAX_ITEMS) -> list:
        if isinstance(value, np.ndarray):
            value = value.tolist()
        if not isinstance(value, (list, tuple)):
            raise self.fail(name, value, "must be a list")
        if len(value) > longest:
            raise self.fail(name, f"{len(value)} items", f"is too long; at most {longest} items")
        return list(value)

    def unknown_keys(self, data: Mapping, allowed: tuple[str, ...], name: str) -> None:
        for key in data:
            if key not in allowed:
                self.fail(
                    child_field(name, key),
                    data[key],
                    f"unknown key; valid keys: {', '.join(allowed)}",
                )

    def point(self, value: Any, name: str, dimension: int) -> np.ndarray:
        items = self.sequence(value, name, longest=2**62)
        if len(items) != dimension:
            raise self.fail(name, value, f"must be a point of {dimension} numbers")
        coordinates = [
            self.optional(lambda i=i, v=v: self.number(v, f"{name}[{i}]", limit=MAX_ABS_COORDINATE))
            for i, v in enumerate(items)
        ]
        if any(c is None for c in coordinates):
            raise Invalid()
        return np.array(coordinates, dtype=float)

    # ---- shapes ----------------------------------------------------------------------------------
    def box(self, value: Any, name: str, dimension: int) -> np.ndarray:
        """The corners of an axis-aligned box ``{min: point, max: point}`` (2D: counter-clockwise)."""
        data = self.mapping(value, name)
        self.unknown_keys(data, ("min", "max"), name)
        if "min" not in data or "max" not in data:
            raise self.fail(name, dict(data), "a box needs both 'min' and 'max' points")
        lo = self.optional(lambda: self.point(data["min"], f"{name}.min", dimension))
        hi = self.optional(lambda: self.point(data["max"], f"{name}.max", dimension))
        if lo is None or hi is None:
            raise Invalid()
        if np.any(hi - lo <= GEOMETRY_TOLERANCE * max(1.0, float(np.abs([lo, hi]).max()))):
            raise self.fail(
                name,
                {"min": lo.tolist(), "max": hi.tolist()},
                "box 'max' must exceed 'min' in every coordinate",
            )
        corners = np.array(np.meshgrid(*[[lo[i], hi[i]] for i in range(dimension)], indexing="ij"))
        corners = corners.reshape(dimension, -1).T
        if dimension == 2:
            corners = corners[[0, 2, 3, 1]]
        return corners

    def shape(self, data: Mapping, name: str, dimension: int) -> np.ndarray:
        """A convex shape given as ``vertices`` or as ``box``."""
        if ("vertices" in data) == ("box" in data):
            raise self.fail(name, dict(data), "give exactly one of 'vertices' (a list of points) or 'box' (min, max)")
        if "box" in data:
            return self.box(data["box"], f"{name}.box", dimension)
        items = self.sequence(data["vertices"], f"{name}.vertices", longest=MAX_VERTICES)
        vertices = [
            self.optional(lambda i=i, v=v: self.point(v, f"{name}.vertices[{i}]", dimension))
            for i, v in enumerate(items)
        ]
        if any(v is None for v in vertices):
            raise Invalid()
        array = np.array(vertices, dtype=float).reshape(len(vertices), dimension)
        self.check_convex(array, f"{name}.vertices", dimension)
        return array

    def check_convex(self, vertices: np.ndarray, name: str, dimension: int) -> None:
        if len(vertices) < dimension + 1:
            raise self.fail(name, vertices, f"needs at least {dimension + 1} vertices in {dimension}D")
        centered = vertices - vertices.mean(axis=0)
        scale = max(1.0, float(np.abs(centered).max()))
        if np.linalg.matrix_rank(centered / scale, tol=1e-9) < dimension:
            raise self.fail(name, vertices, f"is degenerate: its vertices must span {dimension}D (non-zero area)")
        if dimension != 2:
            return  # in 3D and above the shape is the convex hull of its vertices
        edges = np.roll(vertices, -1, axis=0) - vertices
        if np.any(np.linalg.norm(edges, axis=1) <= GEOMETRY_TOLERANCE * scale):
            raise self.fail(name, vertices, "has repeated consecutive vertices")
        signed_area = 0.5 * float(
            np.sum(vertices[:, 0] * np.roll(vertices[:, 1], -1) - np.roll(vertices[:, 0], -1) * vertices[:, 1])
        )
        nexts = np.roll(edges, -1, axis=0)
        cross = edges[:, 0] * nexts[:, 1] - edges[:, 1] * nexts[:, 0]
        sign = 1.0 if signed_area > 0 else -1.0
        if np.any(sign * cross < -1e-12 * scale**2):
            raise self.fail(name, vertices, "is not convex: list the vertices of a convex polygon in order")
        # A convex polygon's edges turn through exactly one full circle (no self-overlap).
        angles = np.arctan2(cross, np.sum(edges * nexts, axis=1))
        if abs(abs(float(np.sum(angles))) - 2 * math.pi) > 1e-6:
            raise self.fail(name, vertices, "is not convex (it winds more than once): list its vertices in order")
        if abs(signed_area) <= 1e-9 * scale**2:
            raise self.fail(name, vertices, "is degenerate: its area is (nearly) zero")

    def object_name(self, value, field_name: str, pddl_names: dict[str, str], what: str) -> str:
        name = self.name(value, field_name)
        other = pddl_names.get(name.lower())
        if other is not None:
            raise self.fail(
                field_name,
                name,
                f"clashes with {other}: names of regions of interest, vehicles and "
                "packages must all differ, ignoring case (they become PDDL objects)",
            )
        pddl_names[name.lower()] = f"{what} {name!r}"
        return name

    def region_name(self, value, field_name, roi_names: set[str]) -> str:
        """A reference to a region of interest; not checked against an empty set (already reported)."""
        if not isinstance(value, str):
            raise self.fail(field_name, value, "must be the name of a region of interest (a string)")
        if roi_names and value not in roi_names:
            known = ", ".join(sorted(roi_names)) or "none"
            raise self.fail(field_name, value, f"names no region of interest; known: {known}")
        return value


# ---- convex geometry -----------------------------------------------------------------------------------


def halfspaces(vertices: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(A, b)`` with unit-norm rows such that the convex hull of ``vertices`` is ``{x : A x <= b}``.

    In 2D the vertices must be an ordered convex polygon (as validated); otherwise Drake computes the hull.
    """
    vertices = np.asarray(vertices, dtype=float)
    if vertices.shape[1] == 2:
        edges = np.roll(vertices, -1, axis=0) - vertices
        signed_area = float(
            np.sum(vertices[:, 0] * np.roll(vertices[:, 1], -1) - np.roll(vertices[:, 0], -1) * vertices[:, 1])
        )
        normals = np.column_stack([edges[:, 1], -edges[:, 0]]) * (1.0 if signed_area > 0 else -1.0)
    else:
        from pydrake.geometry.optimization import HPolyhedron, VPolytope

        hull = HPolyhedron(VPolytope(vertices.T))
        normals, offsets = hull.A(), hull.b()
        norms = np.linalg.norm(normals, axis=1)
        return normals / norms[:, None], offsets / norms
    norms = np.linalg.norm(normals, axis=1)
    keep = norms > 0
    normals = normals[keep] / norms[keep, None]
    return normals, np.sum(normals * vertices[keep], axis=1)


def strictly_inside(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Per point, whether it lies in the interior of ``{x : A x <= b}`` (by more than a relative 1e-9)."""
    tolerance = GEOMETRY_TOLERANCE * max(1.0, float(np.abs(b).max(initial=0.0)))
    return np.all(np.atleast_2d(points) @ a.T < b - tolerance, axis=1)


def free_point(
    vertices: np.ndarray,
    obstacle_halfspaces: list[tuple[np.ndarray, np.ndarray]],
    *,
    samples_per_axis: int | None = None,
) -> np.ndarray | None:
    """A point of the region's interior outside every obstacle's interior, or None if none was found.

    Tries the centroid, then a regular grid over the region's bounding box (cell centres inside the region).
    """
    vertices = np.asarray(vertices, dtype=float)
    dimension = vertices.shape[1]
    centroid = vertices.mean(axis=0, keepdims=True)
    if not obstacle_halfspaces:
        return centroid[0]
    a_all = np.vstack([a for a, _ in obstacle_halfspaces])
    b_all = np.concatenate(
        [b - GEOMETRY_TOLERANCE * max(1.0, float(np.abs(b).max(initial=0.0))) for _, b in obstacle_halfspaces]
    )
    starts = np.cumsum([0] + [len(b) for _, b in obstacle_halfspaces[:-1]])

    def free(points: np.ndarray) -> np.ndarray:
        inside_rows = points @ a_all.T < b_all  # (points, all half-spaces)
        blocked = np.logical_and.reduceat(inside_rows, starts, axis=1).any(axis=1)
        return points[~blocked]

    found = free(centroid)
    if len(found):
        return found[0]
    a, b = halfspaces(vertices)
    count = samples_per_axis or (32 if dimension == 2 else 10)
    lo, hi = vertices.min(axis=0), vertices.max(axis=0)
    axes = [lo[i] + (np.arange(count) + 0.5) * (hi[i] - lo[i]) / count for i in range(dimension)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, dimension)
    found = free(grid[strictly_inside(grid, a, b)])
    return found[0] if len(found) else None


def contains(hull: tuple[np.ndarray, np.ndarray], points: np.ndarray) -> bool:
    """Whether every point lies in the closed convex set ``{x : A x <= b}`` (within a relative 1e-9)."""
    a, b = hull
    tolerance = 1e-9 * max(1.0, float(np.abs(b).max(initial=0.0)))
    return bool(np.all(np.atleast_2d(points) @ a.T <= b + tolerance))


def convex_hull(points: np.ndarray) -> np.ndarray:
    """The counter-clockwise convex hull of 2D ``points`` (Andrew's monotone chain; collinear points dropped),
    from the lowest-leftmost vertex, shape (k, 2)."""
    pts = sorted(map(tuple, np.asarray(points, float).tolist()))

    def half(sequence):
        chain: list = []
        for p in sequence:
            while (
                len(chain) >= 2
                and (
                    (chain[-1][0] - chain[-2][0]) * (p[1] - chain[-2][1])
                    - (chain[-1][1] - chain[-2][1]) * (p[0] - chain[-2][0])
                )
                <= 0
            ):
                chain.pop()
            chain.append(p)
        return chain

    lower, upper = half(pts), half(reversed(pts))
    return np.array(lower[:-1] + upper[:-1])
