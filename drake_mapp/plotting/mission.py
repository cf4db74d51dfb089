"""Figure of a planned mission (the paper's Fig. 1a with the smooth paths flown).

Takes a :class:`~drake_mapp.mission.MissionPlan` (:func:`plot_mission`), or the scenario and the flights already
sampled (:func:`plot_flights`: plain arrays, what a helper process is sent), and draws the map, the regions
faintly and every navigate action's smooth path (sampled from its own trajectory), numbered in schedule order and
coloured by vehicle. With several vehicles flying, each gets a panel of its own: its flights in its colour, the
others' in grey. The legend (places, obstacles, vehicles) is outside the maps.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.collections import LineCollection, PolyCollection
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from drake_mapp.plotting.geometry import draw_map, map_legend
from drake_mapp.plotting.style import (
    OTHER_FLIGHTS,
    legend_outside,
    new_axes,
    new_figure,
    region_outlines,
    set_title,
    vehicle_colours,
)
from drake_mapp.scenario import Scenario
from drake_mapp.trajectory.common import evenly_sampled

__all__ = ["plot_mission", "plot_flights", "PANEL_COLUMNS"]

PANEL_COLUMNS = 3
"""Vehicle panels per row."""

Flights = Sequence[tuple[str, np.ndarray]]
"""The flights of a mission in schedule order: (vehicle, points of its path, shape (count, 2 or more))."""


def plot_mission(plan, *, ax: Axes | None = None, regions: bool = True) -> Figure:
    """The scenario with the smooth path of every navigate action, numbered in schedule order, one colour
    per vehicle; a panel per flying vehicle when there are several (one map, all of them, into ``ax``)."""
    flights = [(flown.vehicle, evenly_sampled(flown.smooth.trajectory)) for flown in plan.paths]
    return plot_flights(plan.scenario, flights, makespan=plan.makespan, cover=plan.cover if regions else None,
                        ax=ax)


def plot_flights(scenario: Scenario, flights: Flights, *, makespan: float, cover=None,
                 ax: Axes | None = None) -> Figure:
    """:func:`plot_mission` of flights already sampled, over the regions of ``cover`` (none: no regions)."""
    colours = vehicle_colours(v.name for v in scenario.vehicles)
    flying = [name for name in colours if any(vehicle == name for vehicle, _ in flights)]
    outlines = region_outlines(cover) if cover is not None else []
    if ax is not None or len(flying) <= 1:
        figure, ax = new_axes(ax)
        _panel(ax, scenario, flights, outlines, colours, shown=None)
        _legend(ax, scenario, flights, colours, flying, panels=False)
        set_title(ax, f"{scenario.name}: {len(flights)} smooth paths, makespan {makespan:.1f} s")
        return figure
    columns = min(PANEL_COLUMNS, len(flying))
    rows = math.ceil(len(flying) / columns)
    figure, axes = new_figure((4.4 * columns + 2.6, 4.5 * rows + 0.5), rows=rows, columns=columns,
                              margins=(0.7, 2.3, 0.5, 0.8), sharex=True, sharey=True)
    for panel, name in zip(axes.ravel(), flying, strict=False):
        _panel(panel, scenario, flights, outlines, colours, shown=name)
        count = sum(vehicle == name for vehicle, _ in flights)
        set_title(panel, f"{name}: {count} flight(s)", color=colours[name], fontsize=9)
    for panel in axes.ravel()[len(flying):]:
        panel.set_visible(False)
    _legend(axes[0, -1], scenario, flights, colours, flying, panels=True)
    figure.suptitle(f"{scenario.name}: {len(flights)} smooth paths, {len(flying)} vehicles, makespan "
                    f"{makespan:.1f} s")
    return figure


def _panel(ax: Axes, scenario: Scenario, flights: Flights, outlines, colours, *, shown: str | None) -> None:
    """The map with the flights: all in their vehicle's colour (``shown`` None), or ``shown``'s in its colour
    and the other vehicles' thin and grey beneath."""
    draw_map(ax, scenario)
    if outlines:
        faint = 0.5 if len(outlines) <= 60 else 0.25  # many regions: fainter, the flights stay readable
        ax.add_collection(PolyCollection(outlines, facecolors="none", edgecolors="tab:cyan", linewidths=0.5,
                                         alpha=faint, zorder=2))
    mine = [k for k, (vehicle, _) in enumerate(flights) if shown is None or vehicle == shown]
    others = [k for k, (vehicle, _) in enumerate(flights) if shown is not None and vehicle != shown]
    if others:
        ax.add_collection(LineCollection([flights[k][1][:, :2] for k in others], colors=OTHER_FLIGHTS,
                                         linewidths=1.0, zorder=4.5))
    if mine:
        ax.add_collection(LineCollection([flights[k][1][:, :2] for k in mine], linewidths=1.8, zorder=5,
                                         colors=[colours[flights[k][0]] for k in mine]))
    for k in mine:
        vehicle, points = flights[k]
        colour = colours[vehicle]
        ax.text(*points[len(points) // 2, :2], str(k + 1), color=colour, fontsize=7, weight="bold",
                ha="center", va="center", zorder=7,
                bbox={"boxstyle": "circle,pad=0.15", "facecolor": "white", "edgecolor": colour})


def _legend(ax: Axes, scenario: Scenario, flights: Flights, colours, flying, *, panels: bool) -> None:
    handles, labels = map_legend(scenario)
    for name in flying:
        handles.append(Line2D([], [], color=colours[name], linewidth=1.8))
        labels.append(f"{name} ({sum(vehicle == name for vehicle, _ in flights)} flights)")
    if panels:
        handles.append(Line2D([], [], color=OTHER_FLIGHTS, linewidth=1.0))
        labels.append("the other vehicles")
    legend_outside(ax, handles, labels, title="numbers: schedule order", title_fontsize=7)
