"""Figure of a planned mission (the paper's Fig. 1a with the smooth paths flown).

Takes a :class:`~drake_mapp.mission.MissionPlan` and draws the map, the regions faintly and every
navigate action's smooth path (sampled from its Bezier segments), numbered in schedule order.
"""

from __future__ import annotations

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.patches import Polygon

from drake_mapp.plotting.geometry import plot_scenario, polygon_vertices


def plot_mission(plan, *, ax: Axes | None = None, regions: bool = True) -> Figure:
    """The scenario with the smooth path of every navigate action, numbered in schedule order."""
    figure = plot_scenario(plan.scenario, ax=ax)
    ax = figure.axes[0] if ax is None else ax
    if regions:
        for region in plan.cover.regions:
            ax.add_patch(Polygon(polygon_vertices(region), closed=True, fill=False, edgecolor="tab:cyan",
                                 linewidth=0.5, alpha=0.5, zorder=2))
    colors = [f"C{i % 10}" for i in range(len(plan.paths))]
    for number, (flown, color) in enumerate(zip(plan.paths, colors, strict=True), start=1):
        trajectory = flown.smooth.trajectory
        times = np.linspace(trajectory.start_time(), trajectory.end_time(), 400)
        points = np.array([trajectory.value(t).ravel() for t in times])
        ax.plot(points[:, 0], points[:, 1], color=color, linewidth=1.8, zorder=5,
                label=f"{number}: {flown.origin}->{flown.destination}")
        middle = points[len(points) // 2]
        ax.annotate(str(number), middle, color=color, fontsize=8, weight="bold", zorder=7,
                    bbox={"boxstyle": "circle,pad=0.15", "facecolor": "white", "edgecolor": color})
    if plan.paths:
        ax.legend(loc="lower right", fontsize=6, framealpha=0.85, ncol=2)
    ax.set_title(f"{plan.scenario.name}: {len(plan.paths)} smooth paths, makespan {plan.makespan:.1f} s")
    return figure
