"""The activity schedule as a figure: a Gantt chart per vehicle, with each battery's level below it.

Takes an :class:`~drake_mapp.activity.schedule.ActivityPlan` (or a schedule plus a
:class:`~drake_mapp.activity.schedule.Replay`; :func:`plot_mission_schedule`: a mission's, as its files show it)
and gives back a matplotlib ``Figure``. It computes
nothing itself: the energy trace is the replay's. Vehicles keep the colours of the mission map (their row
names and battery lines), and the battery legend is outside the plot.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from matplotlib.figure import Figure
from matplotlib.patches import Patch
from matplotlib.ticker import MaxNLocator

from drake_mapp.activity.schedule import ActivityPlan, Replay, ScheduledAction
from drake_mapp.plotting.style import legend_outside, new_figure, vehicle_colours
from drake_mapp.scenario import Scenario

__all__ = ["ACTION_COLOURS", "plot_schedule", "plot_mission_schedule"]

ACTION_COLOURS = {"navigate": "#4C72B0", "pickup": "#55A868", "deliver": "#C44E52", "recharge": "#DD8452"}
LABEL_CHAR_IN = 0.62 * 7 / 72
"""The width of a character of a bar's label (7 pt; 0.62 em, above DejaVu Sans' letters and digits), inches."""


def plot_schedule(
    plan: ActivityPlan | Sequence[ScheduledAction],
    replay: Replay | None = None,
    *,
    capacities: Mapping[str, float] | None = None,
    title: str | None = None,
    colours: Mapping[str, object] | None = None,
) -> Figure:
    """Gantt bars (one row per vehicle, coloured by activity, labelled with the place) and battery levels.

    Args:
        plan: an ActivityPlan (its replay is used) or a bare schedule.
        replay: the replay whose energy trace is drawn (default: ``plan.replay``).
        capacities: battery capacity per vehicle, drawn as a dashed line.
        title: the figure's title (default: engine and makespan).
        colours: a colour per vehicle (default: :func:`~drake_mapp.plotting.style.vehicle_colours` of the
            names in order); give the mission map's to match it.
    """
    schedule = plan.schedule if isinstance(plan, ActivityPlan) else tuple(plan)
    if replay is None and isinstance(plan, ActivityPlan):
        replay = plan.replay
    vehicles = sorted({a.vehicle for a in schedule}) or ["-"]
    colours = {**vehicle_colours(vehicles), **(colours or {})}
    height = 2.2 + 0.6 * len(vehicles) + 2.4
    figure, axes = new_figure((10, height), rows=2, margins=(0.9, 1.3, 0.55, 0.75), space=(0.0, 0.25),
                              sharex=True, height_ratios=[0.6 * len(vehicles) + 0.6, 2.4])
    gantt, battery = axes[:, 0]
    horizon = max((a.end for a in schedule), default=1.0)
    inches_per_s = gantt.get_position().width * figure.get_figwidth() / (1.1 * horizon)  # the x margins: 5 % a side
    for row, vehicle in enumerate(vehicles):
        items = [a for a in schedule if a.vehicle == vehicle]
        gantt.barh([row] * len(items), [max(a.duration, 1e-9) for a in items], left=[a.start for a in items],
                   height=0.6, color=[ACTION_COLOURS.get(a.action, "grey") for a in items], edgecolor="black",
                   linewidth=0.4)
        for item in items:
            label = item.parameters[-1] if item.action != "navigate" else f"{item.parameters[1]}>{item.parameters[2]}"
            if len(label) * LABEL_CHAR_IN <= item.duration * inches_per_s:  # only a label its bar holds
                gantt.text(item.start + item.duration / 2, row, label, ha="center", va="center", fontsize=7,
                           color="white")
    gantt.set_yticks(range(len(vehicles)), vehicles)
    for label, vehicle in zip(gantt.get_yticklabels(), vehicles, strict=True):
        label.set_color(colours[vehicle])
    gantt.invert_yaxis()
    gantt.legend(
        handles=[Patch(color=c, label=a) for a, c in ACTION_COLOURS.items()],
        loc="lower center",
        bbox_to_anchor=(0.5, 1.0),
        ncol=4,
        fontsize=8,
        frameon=False,
    )
    if title is None and isinstance(plan, ActivityPlan) and plan.schedule:
        title = f"{plan.engine}: makespan {plan.makespan:.1f} s"
    if title:
        figure.suptitle(title)
    if replay is not None:
        for vehicle in vehicles:
            trace = replay.energy.get(vehicle, ())
            if trace:
                battery.plot([t for t, _ in trace], [e for _, e in trace], label=vehicle, color=colours[vehicle])
            if capacities and vehicle in capacities:
                battery.axhline(capacities[vehicle], linestyle="--", linewidth=0.8, color="grey")
        battery.axhline(0.0, color="black", linewidth=0.8)
        handles, labels = battery.get_legend_handles_labels()
        if handles:
            legend_outside(battery, handles, labels, fontsize=8)
    battery.set_ylabel("energy")
    battery.set_xlabel("time (s)")
    battery.xaxis.set_major_locator(MaxNLocator(6, steps=[1, 2, 2.5, 5, 10]))  # both rows: each tick costs a Tick
    battery.grid(alpha=0.3)
    return figure


def plot_mission_schedule(scenario: Scenario, schedule: Sequence[ScheduledAction], replay: Replay) -> Figure:
    """The schedule of a mission as flown with its replay: each battery's capacity dashed, the vehicles in the
    colours of the mission map (the scenario's order)."""
    return plot_schedule(schedule, replay, capacities={v.name: v.energy_capacity for v in scenario.vehicles},
                         title=f"{scenario.name}: schedule as flown (smooth paths), battery below",
                         colours=vehicle_colours(v.name for v in scenario.vehicles))
