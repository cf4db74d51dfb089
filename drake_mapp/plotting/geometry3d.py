"""Figures of 3D scenarios with matplotlib's 3D axes: the buildings and regions of interest, the IRIS regions,
and the linear or flown paths.

Each function takes the stage results it draws and an optional 3D ``Axes`` (``projection='3d'``), and returns
the ``Figure``. Convex sets are drawn as the triangles of their hull (``scipy.spatial.ConvexHull`` of the
vertices; regions through Drake's ``VPolytope``); nothing is computed that a stage should have computed. Safe
with the Agg backend.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure
from mpl_toolkits.mplot3d.art3d import Poly3DCollection
from pydrake.geometry.optimization import VPolytope
from scipy.spatial import ConvexHull

from drake_mapp.geometry.cover.builder import RegionCover
from drake_mapp.geometry.linear import DistanceTable, LinearPath
from drake_mapp.plotting.style import ROI_COLORS, legend_outside
from drake_mapp.scenario import Scenario
from drake_mapp.trajectory.common import evenly_sampled

__all__ = ["plot_lines_3d", "plot_paths_3d", "plot_regions_3d", "plot_scenario_3d"]


def _axes(ax, figsize=(9.0, 6.5)):
    if ax is not None:
        return ax.figure, ax
    figure = plt.figure(figsize=figsize)
    figure.subplots_adjust(left=0.0, right=0.78, bottom=0.02, top=0.94)  # fixed: drawn once; the legend right
    return figure, figure.add_subplot(projection="3d")


def _require_3d(scenario: Scenario) -> None:
    if scenario.dimension != 3:
        raise ValueError(f"these figures are 3D; the scenario has dimension {scenario.dimension}")


def _hull(ax, vertices: np.ndarray, **style) -> None:
    hull = ConvexHull(vertices)
    ax.add_collection3d(Poly3DCollection([vertices[simplex] for simplex in hull.simplices], **style))


def _frame(ax, scenario: Scenario) -> None:
    low, high = scenario.bounds_min, scenario.bounds_max
    ax.set_xlim(low[0], high[0])
    ax.set_ylim(low[1], high[1])
    ax.set_zlim(low[2], high[2])
    ax.set_box_aspect(tuple(high - low))
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_zlabel("z")


def plot_scenario_3d(scenario: Scenario, *, ax=None, alpha: float = 0.35) -> Figure:
    """The obstacles (grey) and the regions of interest (coloured by kind, labelled)."""
    _require_3d(scenario)
    figure, ax = _axes(ax)
    for obstacle in scenario.obstacles:
        _hull(ax, obstacle.vertices, facecolor="0.55", edgecolor="0.45", linewidth=0.15, alpha=alpha)
    for roi in scenario.regions_of_interest:
        color = ROI_COLORS.get(roi.kind, "tab:purple")
        _hull(ax, roi.vertices, facecolor=color, edgecolor=color, alpha=0.8)
        top = roi.vertices.max(axis=0)
        ax.text(roi.center[0], roi.center[1], top[2] + 0.6, roi.name, color=color, fontsize=8, weight="bold")
    _frame(ax, scenario)
    ax.set_title(f"{scenario.name}: {len(scenario.obstacles)} obstacles, {len(scenario.regions_of_interest)} "
                 "regions of interest")
    return figure


def plot_regions_3d(scenario: Scenario, cover: RegionCover, *, ax=None, alpha: float = 0.12) -> Figure:
    """The scenario and the IRIS regions of the cover (translucent), with the coverage in volume."""
    figure, ax = _axes(ax)
    plot_scenario_3d(scenario, ax=ax)
    colors = plt.get_cmap("tab20")
    for index, region in enumerate(cover.regions):
        vertices = VPolytope(region).vertices().T
        _hull(ax, vertices, facecolor=colors(index % 20), edgecolor="none", alpha=alpha)
    ax.set_title(f"{scenario.name}: {len(cover)} IRIS regions, {cover.coverage:.1%} of the free volume")
    return figure


def plot_paths_3d(scenario: Scenario, paths: Iterable[LinearPath] | DistanceTable | Iterable, *,
                  ax=None, samples: int = 200) -> Figure:
    """Paths over the scenario: linear paths (their waypoints), a distance table (every pair once) or flown
    paths (``MissionPlan.paths``: their smooth trajectories, sampled)."""
    if isinstance(paths, DistanceTable):
        paths = [p for (a, b), p in sorted(paths.paths.items()) if a < b]
    lines = []
    for path in paths:
        if hasattr(path, "smooth"):  # a flown path
            lines.append((f"{path.vehicle}: {path.origin}->{path.destination}",
                          evenly_sampled(path.smooth.trajectory, samples)))
        else:
            lines.append((f"{path.origin}->{path.destination}", np.asarray(path.waypoints)))
    return plot_lines_3d(scenario, lines, ax=ax)


def plot_lines_3d(scenario: Scenario, lines: Sequence[tuple[str, np.ndarray]], *, ax=None) -> Figure:
    """Labelled polylines (label, points of shape (count, 3)) over the scenario, each named in the legend:
    :func:`plot_paths_3d` of paths already sampled."""
    figure, ax = _axes(ax)
    plot_scenario_3d(scenario, ax=ax, alpha=0.2)
    colors = plt.get_cmap("tab10")
    for index, (label, points) in enumerate(lines):
        ax.plot(points[:, 0], points[:, 1], points[:, 2], color=colors(index % 10), linewidth=1.6, label=label)
    legend_outside(ax, *ax.get_legend_handles_labels(), fontsize=6)
    return figure
