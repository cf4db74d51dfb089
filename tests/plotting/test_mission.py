"""The mission figure at fleet size: one colour per vehicle, a panel per flying vehicle, the legend outside the
maps (it hides no place), and the schedule's battery lines in the same colours."""

from __future__ import annotations

from dataclasses import replace
from types import SimpleNamespace

import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.collections import LineCollection
from matplotlib.colors import to_rgba
from pydrake.trajectories import PiecewisePolynomial

from drake_mapp.activity.schedule import ScheduledAction
from drake_mapp.plotting.mission import plot_mission
from drake_mapp.plotting.schedule import plot_schedule
from drake_mapp.plotting.style import OTHER_FLIGHTS, vehicle_colours
from drake_mapp.scenario import load_scenario
from drake_mapp.scenario.examples import example_path

FLIGHTS = {"v0": [("opcenter", "a"), ("a", "c"), ("c", "opcenter")],
           "v1": [("opcenter", "e"), ("e", "opcenter")],
           "v2": [("opcenter", "b"), ("b", "d"), ("d", "recharge2"), ("recharge2", "opcenter")]}


def fleet_plan():
    """The paper map with three vehicles and straight flights between place centres: what the figure reads of a
    MissionPlan (scenario, paths with vehicle and trajectory, makespan), nothing planned."""
    scenario = load_scenario(example_path("paper_delivery"))
    base = scenario.vehicles[0]
    scenario = replace(scenario, vehicles=tuple(replace(base, name=name) for name in FLIGHTS))
    paths, clock = [], 0.0
    for vehicle, legs in FLIGHTS.items():
        for origin, destination in legs:
            a, b = (scenario.region_of_interest(n).center for n in (origin, destination))
            trajectory = PiecewisePolynomial.FirstOrderHold([clock, clock + 10.0], np.column_stack([a, b]))
            paths.append(SimpleNamespace(vehicle=vehicle, origin=origin, destination=destination,
                                         smooth=SimpleNamespace(trajectory=trajectory)))
            clock += 10.0
    return SimpleNamespace(scenario=scenario, paths=paths, cover=None, makespan=clock)


def _rgba(colours) -> list[tuple]:
    return [tuple(np.round(c, 6)) for c in colours]


def _bbox_overlaps(first, second) -> bool:
    return first.x0 < second.x1 and second.x0 < first.x1 and first.y0 < second.y1 and second.y0 < first.y1


def test_a_panel_per_flying_vehicle_each_its_flights_in_its_colour_the_others_grey():
    plan = fleet_plan()
    figure = plot_mission(plan, regions=False)
    panels = [ax for ax in figure.axes if ax.get_visible()]
    assert len(panels) == len(FLIGHTS)
    colours = vehicle_colours(FLIGHTS)
    assert len({to_rgba(c) for c in colours.values()}) == len(FLIGHTS)  # one colour per vehicle, all distinct
    for panel, (vehicle, legs) in zip(panels, FLIGHTS.items(), strict=True):
        assert panel.get_title().startswith(vehicle)
        lines = [c for c in panel.collections if isinstance(c, LineCollection)]
        grey, own = lines  # the other vehicles' flights beneath, then this vehicle's
        assert set(_rgba(own.get_colors())) == {tuple(np.round(to_rgba(colours[vehicle]), 6))}
        assert len(own.get_segments()) == len(legs)
        assert set(_rgba(grey.get_colors())) == {tuple(np.round(to_rgba(OTHER_FLIGHTS), 6))}
        assert len(grey.get_segments()) == len(plan.paths) - len(legs)
        numbers = sorted(int(t.get_text()) for t in panel.texts if t.get_text().isdigit())
        assert numbers == [k + 1 for k, f in enumerate(plan.paths) if f.vehicle == vehicle]  # schedule order
    plt.close(figure)


def test_one_map_colours_every_flight_by_its_vehicle():
    plan = fleet_plan()
    figure, ax = plt.subplots()
    plot_mission(plan, ax=ax, regions=False)
    (flights,) = [c for c in ax.collections if isinstance(c, LineCollection)]
    by_vehicle: dict[str, set] = {}
    for flown, colour in zip(plan.paths, _rgba(flights.get_colors()), strict=True):
        by_vehicle.setdefault(flown.vehicle, set()).add(colour)
    assert all(len(c) == 1 for c in by_vehicle.values())  # every flight of a vehicle alike
    assert len({next(iter(c)) for c in by_vehicle.values()}) == len(FLIGHTS)  # vehicles apart
    plt.close(figure)


@pytest.mark.parametrize("panels", [True, False])
def test_the_legend_lies_outside_every_map_and_inside_the_figure(panels):
    plan = fleet_plan()
    if not panels:
        plan.paths = [f for f in plan.paths if f.vehicle == "v0"]
    figure = plot_mission(plan, regions=False)
    figure.canvas.draw()
    renderer = figure.canvas.get_renderer()
    (legend,) = [ax.get_legend() for ax in figure.axes if ax.get_legend() is not None]
    box = legend.get_window_extent(renderer)
    maps = [ax.get_window_extent(renderer) for ax in figure.axes if ax.get_visible()]
    assert len(maps) == (3 if panels else 1)
    assert not any(_bbox_overlaps(box, m) for m in maps)
    assert 0 <= box.x0 and box.x1 <= figure.bbox.width and 0 <= box.y0 and box.y1 <= figure.bbox.height
    labels = [t.get_text() for t in legend.get_texts()]
    assert all(any(label.startswith(v) for label in labels) for v in {f.vehicle for f in plan.paths})
    plt.close(figure)


def test_the_schedule_colours_each_battery_like_the_map():
    plan = fleet_plan()
    colours = vehicle_colours(FLIGHTS)
    schedule = tuple(ScheduledAction(10.0 * k, 10.0, "navigate", (f.vehicle, f.origin, f.destination))
                     for k, f in enumerate(plan.paths))
    energy = {v: ((0.0, 50.0), (plan.makespan, 20.0)) for v in FLIGHTS}
    figure = plot_schedule(schedule, SimpleNamespace(energy=energy), colours=colours)
    gantt, battery = figure.axes
    assert {line.get_label(): to_rgba(line.get_color()) for line in battery.get_lines() if line.get_label() in
            FLIGHTS} == {v: to_rgba(c) for v, c in colours.items()}
    figure.canvas.draw()
    box = battery.get_legend().get_window_extent()
    assert box.x0 >= battery.get_window_extent().x1  # the battery legend is right of the plot
    plt.close(figure)


def test_every_label_of_the_schedule_lies_inside_its_bar_and_long_enough_bars_have_one():
    names = [("opcenter", "recharge2"), ("a", "b"), ("recharge2", "opcenter")]  # long names on short bars too
    durations = [40.0, 300.0, 3.0, 25.0, 600.0, 60.0]
    schedule, clock = [], 0.0
    for k, duration in enumerate(durations):
        schedule.append(ScheduledAction(clock, duration, "navigate", ("v0", *names[k % len(names)])))
        clock += duration
    figure = plot_schedule(tuple(schedule), SimpleNamespace(energy={"v0": ((0.0, 50.0), (clock, 20.0))}))
    gantt = figure.axes[0]
    figure.canvas.draw()
    labelled = []
    for text in gantt.texts:
        middle = text.get_position()[0]
        (action,) = [a for a in schedule if abs(a.start + a.duration / 2 - middle) < 1e-6]
        assert text.get_text() == f"{action.parameters[1]}>{action.parameters[2]}"
        left, right = (gantt.transData.transform((t, 0.0))[0] for t in (action.start, action.end))
        box = text.get_window_extent()
        assert left <= box.x0 and box.x1 <= right, (text.get_text(), action.duration)  # inside its bar
        labelled.append(action)
    assert all(a in labelled for a in schedule if a.duration >= 300.0)  # the long bars are named
    assert schedule[2] not in labelled  # a 3 s bar has no room for "recharge2>opcenter"
    plt.close(figure)
