"""Figures of the smooth-path stage (2D), like the paper's Figs. 7, 8 and 9, and curvature profiles.

Each function takes stage results (:class:`~drake_mapp.trajectory.common.SmoothPath`, the scenario,
optionally the safe regions), an optional matplotlib ``Axes``, and returns the ``Figure``. Curves are
drawn from dense samples of the Bezier segments (:func:`~drake_mapp.trajectory.metrics.sample_path`);
nothing is optimised here. Safe with the Agg backend.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.collections import PolyCollection
from matplotlib.figure import Figure
from pydrake.geometry.optimization import HPolyhedron

from drake_mapp.plotting.geometry import plot_scenario, polygon_vertices
from drake_mapp.scenario import Scenario
from drake_mapp.trajectory.common import SmoothPath
from drake_mapp.trajectory.metrics import curvature, sample_path

METHOD_COLORS = {"bezier_paper": "tab:red", "bezier_time_scaled": "tab:purple", "misocp_sos": "tab:blue",
                 "misocp_bezier": "tab:cyan", "gcs_restriction": "tab:green", "gcs_graph": "tab:olive"}


def _axes(ax: Axes | None, figsize=(6.5, 6.5)) -> tuple[Figure, Axes]:
    if ax is not None:
        return ax.figure, ax
    return plt.subplots(figsize=figsize)


def draw_path(ax: Axes, path: SmoothPath, *, color: str | None = None, label: str | None = None,
              control_points: bool = False, linewidth: float = 1.8) -> None:
    """Draw one path (and optionally its control points as crosses, like the paper's Fig. 7)."""
    if not path.ok:
        return
    _, (positions, *_) = sample_path(path, spacing=0.05, minimum_per_segment=50, derivatives=0)
    color = color or METHOD_COLORS.get(path.method, "tab:red")
    ax.plot(positions[:, 0], positions[:, 1], color=color, linewidth=linewidth, label=label, zorder=4)
    ax.plot(*positions[0], "o", color="tab:red", markersize=5, zorder=5)
    ax.plot(*positions[-1], "o", color="tab:green", markersize=5, zorder=5)
    if control_points:
        for segment in path.segments:
            points = segment.control_points
            ax.plot(points[:, 0], points[:, 1], "x", color=color, markersize=5, alpha=0.8, zorder=5)
            ax.plot(points[:, 0], points[:, 1], ":", color=color, linewidth=0.6, alpha=0.6, zorder=3)


def draw_regions(ax: Axes, regions: Sequence[HPolyhedron], *, color: str = "tab:blue") -> None:
    """The safe regions as dashed outlines (Fig. 7's dashed blue polytopes), one collection."""
    if regions:
        ax.add_collection(PolyCollection([polygon_vertices(region) for region in regions], facecolors="none",
                                         linestyles="--", edgecolors=color, linewidths=0.9, zorder=2))


def plot_paths(scenario: Scenario, paths: Mapping[str, SmoothPath] | Sequence[SmoothPath], *,
               regions: Sequence[HPolyhedron] = (), control_points: bool = False, ax: Axes | None = None,
               title: str | None = None) -> Figure:
    """Several paths on the scenario map (Figs. 8 and 9): a mapping labels them, a sequence uses methods."""
    figure, ax = _axes(ax)
    plot_scenario(scenario, ax=ax)
    draw_regions(ax, regions)
    items = paths.items() if isinstance(paths, Mapping) else [(None, p) for p in paths]
    for label, path in items:
        draw_path(ax, path, label=label, control_points=control_points)
    if isinstance(paths, Mapping) and paths:
        ax.legend(loc="upper right", fontsize=7)
    if title:
        ax.set_title(title)
    return figure


def plot_method_comparison(scenario: Scenario, paths_by_method: Mapping[str, Sequence[SmoothPath]], *,
                           columns: int = 3) -> Figure:
    """One map per method with all its paths: the paper's Fig. 8 (Bezier) beside Fig. 9 (MISOCP), and more."""
    count = len(paths_by_method)
    rows = int(np.ceil(count / columns))
    figure, axes = plt.subplots(rows, min(columns, count), figsize=(5.0 * min(columns, count), 5.0 * rows),
                                squeeze=False)
    for ax, (method, paths) in zip(axes.ravel(), paths_by_method.items(), strict=False):
        plot_scenario(scenario, ax=ax)
        for path in paths:
            draw_path(ax, path, color=METHOD_COLORS.get(method))
        failed = sum(not p.ok for p in paths)
        ax.set_title(method + (f" ({failed} failed)" if failed else ""))
    for ax in axes.ravel()[count:]:
        ax.set_visible(False)
    figure.tight_layout()
    return figure


def plot_curvature(paths: Mapping[str, SmoothPath], *, ax: Axes | None = None,
                   min_turning_radius: float | None = None, log_scale: bool = False) -> Figure:
    """Curvature (equation 13) against the fraction of the path's duration, one line per path."""
    figure, ax = _axes(ax, figsize=(7.0, 3.5))
    for label, path in paths.items():
        if not path.ok:
            continue
        times, (_, velocity, acceleration) = sample_path(path, spacing=0.02)
        ax.plot(times / times[-1], curvature(velocity, acceleration), label=label,
                color=METHOD_COLORS.get(path.method))
    if min_turning_radius:
        ax.axhline(1 / min_turning_radius, color="k", linestyle="--", linewidth=0.8, label="1 / turning radius")
    ax.set_xlabel("fraction of the path's duration")
    ax.set_ylabel("curvature (1 / map unit)")
    if log_scale:
        ax.set_yscale("log")
    ax.legend(fontsize=7)
    return figure
