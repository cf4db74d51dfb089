"""What the figures share: colours (by kind of place, by vehicle), the legend outside the map, a figure laid out
once, and the outlines of a cover's regions computed once.

Takes names and stage results; gives colours, axes and vertex arrays. It computes nothing a stage should have
computed: outlines are the vertices of the regions (``VPolytope``).
"""

from __future__ import annotations

import weakref
from collections.abc import Iterable, Sequence

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.legend import Legend
from pydrake.geometry.optimization import HPolyhedron, VPolytope

ROI_COLORS = {"depot": "tab:green", "customer": "tab:blue", "recharge": "tab:orange"}
OBSTACLE_COLOR = "0.15"
LOW_BUILDING_COLOR = "0.78"
"""A footprint no obstacle comes from (a building lower than the flight, flown over)."""
OTHER_FLIGHTS = "0.55"
"""The grey of the other vehicles' flights in one vehicle's panel."""
VEHICLE_PALETTE = ("tab:red", "tab:purple", "tab:brown", "tab:pink", "tab:olive", "navy", "darkgoldenrod", "teal",
                   "magenta", "black")
"""Vehicle colours apart from the places' (blue, green, orange), the regions' (cyan) and the grey of the others."""


def vehicle_colours(names: Iterable[str]) -> dict[str, object]:
    """One colour per vehicle, in the order given (:data:`VEHICLE_PALETTE`; tab20 beyond ten vehicles). The
    mission map, the schedule's battery lines and the inputs figure colour a vehicle alike when given the same
    order."""
    names = list(dict.fromkeys(names))
    if len(names) <= len(VEHICLE_PALETTE):
        return dict(zip(names, VEHICLE_PALETTE, strict=False))
    palette = plt.get_cmap("tab20")
    return {name: palette(index % 20) for index, name in enumerate(names)}


def new_figure(figsize: tuple[float, float], *, rows: int = 1, columns: int = 1, margins=(0.7, 2.0, 0.55, 0.45),
               space: tuple[float, float] = (0.35, 0.55), **options) -> tuple[Figure, np.ndarray]:
    """A figure of ``rows`` x ``columns`` axes (an array, ``squeeze=False``) with fixed margins in inches,
    ``margins`` = (left, right, bottom, top), the right one holding the legend; ``space`` = (between columns,
    between rows), inches. A fixed layout is drawn once when saved; matplotlib's layout engines and tight bounding
    boxes draw every figure a second time to measure it (a third of the time of a figure)."""
    width, height = figsize
    left, right, bottom, top = margins
    axes_width = (width - left - right - (columns - 1) * space[0]) / columns
    axes_height = (height - bottom - top - (rows - 1) * space[1]) / rows
    grid = {"left": left / width, "right": 1.0 - right / width, "bottom": bottom / height, "top": 1.0 - top / height,
            "wspace": space[0] / axes_width, "hspace": space[1] / axes_height}
    figure, axes = plt.subplots(rows, columns, figsize=figsize, squeeze=False, gridspec_kw=grid, **options)
    return figure, axes


def new_axes(ax: Axes | None, figsize=(8.2, 6.5)) -> tuple[Figure, Axes]:
    """``ax`` and its figure, or a new map figure (:func:`new_figure`: room for the legend on the right; the map
    keeps its aspect, top left)."""
    if ax is not None:
        return ax.figure, ax
    figure, axes = new_figure(figsize)
    axes[0, 0].set_anchor("NW")
    return figure, axes[0, 0]


def set_title(ax: Axes, text: str, **style) -> None:
    """The axes' title at a fixed height above it (matplotlib otherwise measures every tick label at each
    drawing to place it)."""
    ax.set_title(text, y=1.0, pad=6.0, **style)


def legend_outside(ax: Axes, handles: Sequence, labels: Sequence[str], **style) -> Legend:
    """A legend to the right of ``ax``, outside the map, so it hides nothing drawn on it."""
    options = {"loc": "upper left", "bbox_to_anchor": (1.02, 1.0), "borderaxespad": 0.0, "fontsize": 7,
               "frameon": False, **style}
    return ax.legend(handles, labels, **options)


def polygon_vertices(region: HPolyhedron) -> np.ndarray:
    """The vertices of a 2D polyhedron in counter-clockwise order, shape (count, 2)."""
    vertices = VPolytope(region).vertices().T
    centre = vertices.mean(axis=0)
    order = np.argsort(np.arctan2(vertices[:, 1] - centre[1], vertices[:, 0] - centre[0]))
    return vertices[order]


_OUTLINES: dict[int, tuple[weakref.ref, list[np.ndarray]]] = {}


def region_outlines(cover) -> list[np.ndarray]:
    """:func:`polygon_vertices` of every region of ``cover``, computed once per cover (the figures of one run
    all draw the same regions)."""
    cached = _OUTLINES.get(id(cover))
    if cached is not None and cached[0]() is cover:
        return cached[1]
    for stale in [key for key, (ref, _) in _OUTLINES.items() if ref() is None]:
        del _OUTLINES[stale]
    outlines = [polygon_vertices(region) for region in cover.regions]
    _OUTLINES[id(cover)] = (weakref.ref(cover), outlines)
    return outlines


def nice_length(span: float) -> float:
    """A round length (1, 2 or 5 times a power of ten) near a fifth of ``span``, for a scale bar."""
    target = max(span, 1e-12) / 5.0
    power = 10.0 ** np.floor(np.log10(target))
    return float(max(step * power for step in (1.0, 2.0, 5.0) if step * power <= target))
