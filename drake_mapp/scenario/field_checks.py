"""Field checks and small convex-geometry tests behind :mod:`drake_mapp.scenario`'s validation.

Takes raw values as read from YAML (or given in a dict) and gives back clean numbers, names, points and
vertex arrays, or records a :class:`~drake_mapp.exceptions.ScenarioProblem` (file, field, value, what is
valid) and raises :class:`Invalid` so the caller can skip what depends on the bad field and go on collecting.
The convex geometry they use (half-space form of a convex polygon, a free point of a region) is
:mod:`drake_mapp.convex`, re-exported here.
"""

from __future__ import annotations

import math
import numbers
import re
import reprlib
from collections.abc import Callable, Mapping
from typing import Any, TypeVar

import numpy as np

from drake_mapp.convex import (
    GEOMETRY_TOLERANCE,
    contains,
    convex_hull,
    free_point,
    halfspaces,
    next_vertices,
    signed_area,
    strictly_inside,
)
from drake_mapp.exceptions import ScenarioProblem

# the convex geometry the checks use, importable from here as before
__all__ = ["Checker", "Invalid", "child_field", "halfspaces", "convex_hull", "contains", "strictly_inside",
           "free_point", "GEOMETRY_TOLERANCE", "ROI_KINDS", "MAX_ABS_COORDINATE", "MAX_QUANTITY", "MAX_ITEMS",
           "MAX_VERTICES"]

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

    def shape(self, data: Mapping, name: str, dimension: int, *, convex: bool = True) -> np.ndarray:
        """A convex shape given as ``vertices`` or as ``box`` (``convex=False``: any 2D polygon's vertices, in
        order; whether they form a simple polygon is the caller's check)."""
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
        if convex:
            self.check_convex(array, f"{name}.vertices", dimension)
        elif len(array) < 3:
            raise self.fail(f"{name}.vertices", array, "a polygon needs at least 3 vertices")
        return array

    def check_convex(self, vertices: np.ndarray, name: str, dimension: int) -> None:
        if len(vertices) < dimension + 1:
            raise self.fail(name, vertices, f"needs at least {dimension + 1} vertices in {dimension}D")
        centered = vertices - vertices.mean(axis=0)
        scale = max(1.0, float(np.abs(centered).max()))
        # np.linalg.matrix_rank(centered / scale, tol=1e-9) without its checks: singular values above tol
        if np.count_nonzero(np.linalg.svd(centered / scale, compute_uv=False) > 1e-9) < dimension:
            raise self.fail(name, vertices, f"is degenerate: its vertices must span {dimension}D (non-zero area)")
        if dimension != 2:
            return  # in 3D and above the shape is the convex hull of its vertices
        following = next_vertices(vertices)
        edges = following - vertices
        if np.any(np.linalg.norm(edges, axis=1) <= GEOMETRY_TOLERANCE * scale):
            raise self.fail(name, vertices, "has repeated consecutive vertices")
        area = signed_area(vertices, following)
        nexts = next_vertices(edges)
        cross = edges[:, 0] * nexts[:, 1] - edges[:, 1] * nexts[:, 0]
        sign = 1.0 if area > 0 else -1.0
        if np.any(sign * cross < -1e-12 * scale**2):
            raise self.fail(name, vertices, "is not convex: list the vertices of a convex polygon in order")
        # A convex polygon's edges turn through exactly one full circle (no self-overlap).
        angles = np.arctan2(cross, np.sum(edges * nexts, axis=1))
        if abs(abs(float(np.sum(angles))) - 2 * math.pi) > 1e-6:
            raise self.fail(name, vertices, "is not convex (it winds more than once): list its vertices in order")
        if abs(area) <= 1e-9 * scale**2:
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
