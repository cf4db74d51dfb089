"""Figures of the geometric stages (2D), like the paper's Figs. 1a, 3, 4 and 5.

Each function takes the stage results it draws, an optional matplotlib ``Axes`` to draw into, and returns
the ``Figure``. They compute nothing the stages should have computed: polygons are drawn from the
vertices of the regions (``VPolytope``), graph nodes at the graph's region centres. Every set of shapes is
one matplotlib collection (obstacles, places, regions, edges, paths), not an artist per shape, and the
legend sits outside the map. A scenario with footprints (non-convex obstacles as given, with holes) is drawn
with them rather than with their convex pieces; a real map (``scenario.frame``: metres east and north of an
origin) gets axes in metres and a scale bar. Safe with the Agg backend (no window is opened).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.collections import LineCollection, PolyCollection
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import PathPatch, Rectangle
from matplotlib.path import Path
from matplotlib.ticker import MaxNLocator

from drake_mapp.geometry.cover.builder import RegionCover
from drake_mapp.geometry.graph import RegionGraph
from drake_mapp.geometry.linear import DistanceTable, LinearPath
from drake_mapp.plotting.style import (
    LOW_BUILDING_COLOR,
    OBSTACLE_COLOR,
    ROI_COLORS,
    legend_outside,
    new_axes,
    nice_length,
    polygon_vertices,
    region_outlines,
    set_title,
)
from drake_mapp.scenario import Scenario

__all__ = ["ROI_COLORS", "OBSTACLE_COLOR", "polygon_vertices", "plot_scenario", "plot_regions",
           "plot_region_graph", "plot_linear_paths", "map_legend", "draw_map"]

LABEL_LIMIT = 60
"""Regions and graph nodes are numbered on the map only up to this many (beyond, the numbers hide the map)."""


def _require_2d(scenario: Scenario) -> None:
    if scenario.dimension != 2:
        raise ValueError(f"these figures are 2D; the scenario has dimension {scenario.dimension}")


def _frame(ax: Axes, scenario: Scenario) -> None:
    lo, hi = scenario.bounds_min, scenario.bounds_max
    ax.add_patch(Rectangle(lo, *(hi - lo), fill=False, edgecolor="0.4", linewidth=1.0, linestyle="--"))
    margin = 0.03 * float(np.max(hi - lo))
    ax.set_xlim(lo[0] - margin, hi[0] + margin)
    ax.set_ylim(lo[1] - margin, hi[1] + margin)
    ax.set_aspect("equal")
    for axis in (ax.xaxis, ax.yaxis):  # fewer ticks: each costs matplotlib a tick object and a text to draw
        axis.set_major_locator(MaxNLocator(6, steps=[1, 2, 2.5, 5, 10]))
    if scenario.frame is None:
        ax.set_xlabel("x")
        ax.set_ylabel("y")
        return
    from matplotlib.font_manager import FontProperties
    from mpl_toolkits.axes_grid1.anchored_artists import AnchoredSizeBar

    lon, lat = scenario.frame.origin
    ax.set_xlabel(f"east (m) of {lon:.5f}, {lat:.5f}")
    ax.set_ylabel("north (m)")
    length = nice_length(float(hi[0] - lo[0]))
    ax.add_artist(AnchoredSizeBar(ax.transData, length, f"{length:g} m", "lower left", pad=0.4, sep=3,
                                  frameon=True, size_vertical=0.008 * float(hi[1] - lo[1]),
                                  fontproperties=FontProperties(size=7)))


def _footprint_path(footprints) -> Path:
    """One compound path of every footprint: the exterior counter-clockwise, each hole clockwise, so that
    matplotlib's non-zero fill leaves the holes (courtyards) open."""
    vertices, codes = [], []
    for footprint in footprints:
        for ring, clockwise in ((footprint.exterior, False), *((hole, True) for hole in footprint.holes)):
            ring = np.asarray(ring, dtype=float)
            x, y = ring[:, 0], ring[:, 1]
            area = 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))
            if (area < 0) != clockwise:
                ring = ring[::-1]
            vertices.extend([*ring, ring[0]])
            codes.extend([Path.MOVETO, *[Path.LINETO] * (len(ring) - 1), Path.CLOSEPOLY])
    return Path(np.asarray(vertices, dtype=float).reshape(-1, 2), codes)


def _draw_obstacles(ax: Axes, scenario: Scenario, *, labels: bool = False) -> None:
    """The obstacles as one collection; the footprints (as given, holes open) instead of their convex
    pieces, those no obstacle comes from (flown over) in light grey."""
    convex = [o for o in scenario.obstacles if o.footprint is None]
    if convex:
        ax.add_collection(PolyCollection([o.vertices for o in convex], facecolors=OBSTACLE_COLOR,
                                         edgecolors="black", linewidths=0.6, zorder=3))
    pieced = {o.footprint for o in scenario.obstacles}
    for colour, footprints in ((OBSTACLE_COLOR, [f for f in scenario.footprints if f.name in pieced]),
                               (LOW_BUILDING_COLOR, [f for f in scenario.footprints if f.name not in pieced])):
        if footprints:
            ax.add_patch(PathPatch(_footprint_path(footprints), facecolor=colour, edgecolor="black",
                                   linewidth=0.4, zorder=3))
    if labels:
        for obstacle in convex:
            ax.text(*obstacle.vertices.mean(axis=0), obstacle.name.removeprefix("obstacle"), color="white",
                    fontsize=6, ha="center", va="center", zorder=4)


def _draw_rois(ax: Axes, scenario: Scenario, *, labels: bool = True, alpha: float = 0.55) -> None:
    rois = scenario.regions_of_interest
    colours = [ROI_COLORS.get(roi.kind, "tab:purple") for roi in rois]
    ax.add_collection(PolyCollection([roi.vertices for roi in rois], facecolors=colours, edgecolors=colours,
                                     alpha=alpha, zorder=4))
    if labels:
        for roi, colour in zip(rois, colours, strict=True):
            ax.text(roi.center[0], roi.vertices[:, 1].max(), roi.name, ha="center", va="bottom", fontsize=8,
                    color=colour, weight="bold", zorder=6)


def map_legend(scenario: Scenario) -> tuple[list, list[str]]:
    """The handles and labels of the map's legend: the kinds of places, the obstacles (buildings)."""
    kinds = sorted({roi.kind for roi in scenario.regions_of_interest})
    handles = [Rectangle((0, 0), 1, 1, facecolor=ROI_COLORS.get(k, "tab:purple"), alpha=0.55) for k in kinds]
    labels = list(kinds)
    building = "building" if scenario.frame is not None else "obstacle"
    if scenario.obstacles:
        handles.append(Rectangle((0, 0), 1, 1, facecolor=OBSTACLE_COLOR))
        labels.append(building)
    drawn = {o.footprint for o in scenario.obstacles}
    if any(f.name not in drawn for f in scenario.footprints):
        handles.append(Rectangle((0, 0), 1, 1, facecolor=LOW_BUILDING_COLOR, edgecolor="black", linewidth=0.4))
        labels.append(f"low {building} (flown over)")
    return handles, labels


def draw_map(ax: Axes, scenario: Scenario, *, obstacle_labels: bool = False, roi_labels: bool = True) -> None:
    """Bounds, obstacles (or footprints) and regions of interest on ``ax``, without legend or title."""
    _require_2d(scenario)
    _frame(ax, scenario)
    _draw_obstacles(ax, scenario, labels=obstacle_labels)
    _draw_rois(ax, scenario, labels=roi_labels)


def plot_scenario(scenario: Scenario, *, ax: Axes | None = None, obstacle_labels: bool = False) -> Figure:
    """Fig. 1a without paths: bounds, obstacles, and the regions of interest labelled and coloured by kind."""
    _require_2d(scenario)
    figure, ax = new_axes(ax)
    draw_map(ax, scenario, obstacle_labels=obstacle_labels)
    legend_outside(ax, *map_legend(scenario))
    count = len(scenario.footprints) + sum(o.footprint is None for o in scenario.obstacles)  # as given, not pieces
    what = "buildings" if scenario.frame is not None else "obstacles"
    set_title(ax, f"{scenario.name}: {count} {what}, {len(scenario.regions_of_interest)} regions of interest")
    return figure


def _regions(ax: Axes, cover: RegionCover, indices: Iterable[int], **style) -> None:
    outlines = region_outlines(cover)
    ax.add_collection(PolyCollection([outlines[i] for i in indices], zorder=2, **style))


def plot_regions(scenario: Scenario, cover: RegionCover, *, ax: Axes | None = None,
                 indices: Sequence[int] | None = None, show_seeds: bool = True, labels: bool = True) -> Figure:
    """Fig. 3: the IRIS regions (all, or only ``indices``) over the obstacles, with their seeds (numbered
    when ``labels`` and at most :data:`LABEL_LIMIT` are drawn)."""
    _require_2d(scenario)
    figure, ax = new_axes(ax)
    _frame(ax, scenario)
    chosen = list(range(len(cover.regions)) if indices is None else indices)
    palette = plt.get_cmap("tab20")
    colours = [palette(i % 20) for i in chosen]
    _regions(ax, cover, chosen, facecolors=[(*c[:3], 0.25) for c in colours], edgecolors=colours, linewidths=1.2)
    if show_seeds and chosen:
        ax.scatter(*cover.seeds[chosen].T, marker="x", c=colours, s=20, linewidths=1.0, zorder=5)
    if labels and len(chosen) <= LABEL_LIMIT:
        for i in chosen:
            ax.text(*cover.seeds[i], f" {i}", ha="left", va="bottom", fontsize=7, zorder=6)
    _draw_obstacles(ax, scenario)
    _draw_rois(ax, scenario, labels=False, alpha=0.4)
    legend_outside(ax, *map_legend(scenario))
    set_title(ax, f"{len(chosen)} of {len(cover.regions)} IRIS regions "
                 f"(coverage of the free area {cover.coverage:.1%})")
    return figure


def plot_region_graph(scenario: Scenario, cover: RegionCover, graph: RegionGraph, *,
                      ax: Axes | None = None, show_regions: bool = True, labels: bool = True) -> Figure:
    """Fig. 4: the region graph, a node at each region's centre and an edge per overlapping pair (nodes
    numbered when ``labels`` and at most :data:`LABEL_LIMIT`)."""
    _require_2d(scenario)
    figure, ax = new_axes(ax)
    _frame(ax, scenario)
    if show_regions:
        _regions(ax, cover, range(len(cover.regions)), facecolors="none", edgecolors="tab:blue", linewidths=0.6,
                 alpha=0.5)
    _draw_obstacles(ax, scenario)
    centres = np.asarray(graph.centers)
    if len(graph.edges):
        ax.add_collection(LineCollection([centres[[i, j]] for i, j in graph.edges], colors="tab:red",
                                         linewidths=0.8, zorder=5))
    numbered = labels and len(centres) <= LABEL_LIMIT
    ax.scatter(*centres.T, s=60 if numbered else 20, color="white", edgecolors="tab:red", zorder=6)
    if numbered:  # a node big enough for its number
        for i, centre in enumerate(centres):
            ax.text(*centre, str(i), ha="center", va="center", fontsize=6, zorder=7)
    handles, names = map_legend(scenario)
    legend_outside(ax, [*handles, Line2D([], [], color="tab:red", marker="o", markerfacecolor="white")],
                   [*names, "overlap (edge)"])
    set_title(ax, f"region graph: {graph.region_count} regions, {len(graph.edges)} edges")
    return figure


def plot_linear_paths(scenario: Scenario, cover: RegionCover, paths: Iterable[LinearPath] | DistanceTable, *,
                      ax: Axes | None = None, show_regions: bool = True) -> Figure:
    """Fig. 5: linear paths (waypoints joined) and, optionally, the safe regions each one passes through;
    each path named in the legend when there are at most ten."""
    _require_2d(scenario)
    figure, ax = new_axes(ax)
    _frame(ax, scenario)
    if isinstance(paths, DistanceTable):
        paths = [path for (a, b), path in paths.paths.items() if a < b]
    paths = list(paths)
    if show_regions:
        used = sorted({i for path in paths for i in path.region_path})
        _regions(ax, cover, used, facecolors=(0.09, 0.75, 0.81, 0.12), edgecolors="tab:cyan", linestyles="--",
                 linewidths=0.8)
    _draw_obstacles(ax, scenario)
    _draw_rois(ax, scenario)
    palette = plt.get_cmap("tab10")
    colours = [palette(k % 10) for k in range(len(paths))]
    if paths:
        ax.add_collection(LineCollection([np.asarray(p.waypoints) for p in paths], colors=colours, linewidths=1.3,
                                         zorder=7))
        points = np.concatenate([np.asarray(p.waypoints) for p in paths])
        ax.scatter(*points.T, s=5, c=[c for c, p in zip(colours, paths, strict=True) for _ in p.waypoints],
                   zorder=8)
    handles, labels = map_legend(scenario)
    if len(paths) <= 10:
        handles += [Line2D([], [], color=c, marker="o", markersize=2.5) for c in colours]
        labels += [f"{p.origin}->{p.destination} ({p.length:.1f})" for p in paths]
    legend_outside(ax, handles, labels)
    set_title(ax, f"{len(paths)} linear path(s)")
    return figure
