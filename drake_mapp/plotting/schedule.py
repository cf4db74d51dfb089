"""The activity schedule as a figure: a Gantt chart per vehicle, with each battery's level below it.

Takes an :class:`~drake_mapp.activity.schedule.ActivityPlan` (or a schedule plus a
:class:`~drake_mapp.activity.schedule.Replay`) and gives back a matplotlib ``Figure``. It computes
nothing itself: the energy trace is the replay's.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import matplotlib

matplotlib.use("Agg", force=False)
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

from drake_mapp.activity.schedule import ActivityPlan, Replay, ScheduledAction  # noqa: E402

ACTION_COLOURS = {"navigate": "#4C72B0", "pickup": "#55A868", "deliver": "#C44E52", "recharge": "#DD8452"}


def plot_schedule(
    plan: ActivityPlan | Sequence[ScheduledAction],
    replay: Replay | None = None,
    *,
    capacities: Mapping[str, float] | None = None,
    title: str | None = None,
) -> Figure:
    """Gantt bars (one row per vehicle, coloured by activity, labelled with the place) and battery levels.

    Args:
        plan: an ActivityPlan (its replay is used) or a bare schedule.
        replay: the replay whose energy trace is drawn (default: ``plan.replay``).
        capacities: battery capacity per vehicle, drawn as a dashed line.
        title: the figure's title (default: engine and makespan).
    """
    schedule = plan.schedule if isinstance(plan, ActivityPlan) else tuple(plan)
    if replay is None and isinstance(plan, ActivityPlan):
        replay = plan.replay
    vehicles = sorted({a.vehicle for a in schedule}) or ["-"]
    figure, (gantt, battery) = plt.subplots(
        2,
        1,
        sharex=True,
        figsize=(10, 2.2 + 0.6 * len(vehicles) + 2.4),
        gridspec_kw={"height_ratios": [0.6 * len(vehicles) + 0.6, 2.4]},
    )
    for row, vehicle in enumerate(vehicles):
        for item in (a for a in schedule if a.vehicle == vehicle):
            gantt.barh(
                row,
                max(item.duration, 1e-9),
                left=item.start,
                height=0.6,
                color=ACTION_COLOURS.get(item.action, "grey"),
                edgecolor="black",
                linewidth=0.4,
            )
            label = item.parameters[-1] if item.action != "navigate" else f"{item.parameters[1]}>{item.parameters[2]}"
            if item.duration > 0.04 * max((a.end for a in schedule), default=1.0):
                gantt.text(
                    item.start + item.duration / 2, row, label, ha="center", va="center", fontsize=7, color="white"
                )
    gantt.set_yticks(range(len(vehicles)), vehicles)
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
                battery.plot([t for t, _ in trace], [e for _, e in trace], label=vehicle)
            if capacities and vehicle in capacities:
                battery.axhline(capacities[vehicle], linestyle="--", linewidth=0.8, color="grey")
        battery.axhline(0.0, color="black", linewidth=0.8)
        if battery.get_legend_handles_labels()[0]:
            battery.legend(fontsize=8, loc="upper right")
    battery.set_ylabel("energy")
    battery.set_xlabel("time (s)")
    battery.grid(alpha=0.3)
    figure.tight_layout()
    return figure
