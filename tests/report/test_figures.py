"""The figures of a mission's files, by name: they pickle, and the figure drawn from a pickled one is the plan's
(a panel per flying vehicle, each flight in its vehicle's colour and along its own trajectory, the legend off the
maps). Drawn ahead by a helper while the mission is planned, every file is written as without it, pixel for pixel,
with no figure drawn in this process, also after a failure; a helper of another geometry is not taken."""

from __future__ import annotations

import os
import pickle
import sys
from dataclasses import replace

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.colors import to_rgba  # noqa: E402
from PIL import Image  # noqa: E402

import drake_mapp.report.drawing as drawing  # noqa: E402
import drake_mapp.report.figures as figures_module  # noqa: E402
import drake_mapp.report.files as files  # noqa: E402
from drake_mapp.plotting.style import OTHER_FLIGHTS, vehicle_colours  # noqa: E402
from drake_mapp.report.figures import FiguresAhead, geometry_figures, mission_figures  # noqa: E402
from drake_mapp.report.png import PngWriter  # noqa: E402

PARENT = os.getpid()

forks = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="no forked helper on this platform")


def _geometry(plan) -> dict:
    return {"scenario": plan.scenario, "cover": plan.cover, "graph": plan.graph, "distances": plan.distances}


def _overlaps(first, second) -> bool:
    return first.x0 < second.x1 and second.x0 < first.x1 and first.y0 < second.y1 and second.y0 < first.y1


def test_every_figure_pickles_and_names_its_file(l_block_plan, tmp_path):
    jobs = geometry_figures(tmp_path, _geometry(l_block_plan)) + mission_figures(l_block_plan, tmp_path)
    assert [path.relative_to(tmp_path).as_posix() for path, _ in jobs] == [
        f"figures/{name}.png" for name in ("scenario", "regions", "region_graph", "linear_paths", "mission",
                                           "schedule")]
    for _, make in jobs:
        restored = pickle.loads(pickle.dumps(make))
        assert (restored.module, restored.function, len(restored.args)) == (make.module, make.function,
                                                                            len(make.args))


def test_the_mission_figure_drawn_from_its_pickled_form_shows_each_vehicles_flights_in_its_panel(l_block_plan,
                                                                                                tmp_path):
    plan = l_block_plan
    (_, mission), _ = mission_figures(plan, tmp_path)
    flying = sorted({f.vehicle for f in plan.paths})
    assert len(flying) == 2  # the l_block mission flies both vehicles
    figure = pickle.loads(pickle.dumps(mission))()
    try:
        panels = [ax for ax in figure.axes if ax.get_visible()]
        assert [ax.get_title().split(":")[0] for ax in panels] == flying
        colours = vehicle_colours(v.name for v in plan.scenario.vehicles)
        for panel in panels:
            vehicle = panel.get_title().split(":")[0]
            grey, own = [c for c in panel.collections if isinstance(c, LineCollection)]
            mine = [f for f in plan.paths if f.vehicle == vehicle]
            assert {tuple(c) for c in own.get_colors()} == {to_rgba(colours[vehicle])}
            assert {tuple(c) for c in grey.get_colors()} == {to_rgba(OTHER_FLIGHTS)}
            assert len(own.get_segments()) == len(mine) and len(grey.get_segments()) == len(plan.paths) - len(mine)
            for flown, line in zip(mine, own.get_segments(), strict=True):  # each flight along its own trajectory
                trajectory = flown.smooth.trajectory
                times = np.linspace(trajectory.start_time(), trajectory.end_time(), len(line))
                expected = np.array([trajectory.value(t).ravel()[:2] for t in times])
                assert np.allclose(line, expected, atol=1e-9)
        figure.canvas.draw()
        (legend,) = [ax.get_legend() for ax in figure.axes if ax.get_legend() is not None]
        box = legend.get_window_extent()
        assert not any(_overlaps(box, ax.get_window_extent()) for ax in panels)
        assert box.x1 <= figure.bbox.width
    finally:
        plt.close(figure)


def _record_drawing_processes(monkeypatch, marker):
    """Every figure PngWriter draws, in any process, leaves the id of that process in ``marker``."""
    write = PngWriter.write

    def recorded(self, path, make):
        with open(marker, "a", encoding="utf-8") as handle:
            handle.write(f"{os.getpid()}\n")
        return write(self, path, make)

    monkeypatch.setattr(PngWriter, "write", recorded)


def _wanted(monkeypatch, wanted: bool) -> None:
    for module in (drawing, figures_module, files):
        monkeypatch.setattr(module, "helper_wanted", lambda: wanted)


def _pixels(path) -> np.ndarray:
    with Image.open(path) as image:
        return np.asarray(image)


@forks
def test_figures_drawn_ahead_are_the_files_written_without_a_helper_pixel_for_pixel(l_block_plan, tmp_path,
                                                                                 monkeypatch):
    plan, marker = l_block_plan, tmp_path / "drawn_by"
    _record_drawing_processes(monkeypatch, marker)
    _wanted(monkeypatch, False)
    alone = files.write_mission_files(plan, tmp_path / "alone")
    assert set(map(int, marker.read_text().split())) == {PARENT}
    marker.unlink()
    _wanted(monkeypatch, True)
    with FiguresAhead(tmp_path / "ahead", plan.scenario) as ahead:  # the helper starts: matplotlib, the map
        ahead.geometry_known(_geometry(plan))  # as plan_mission(on_geometry=...) calls it: the other three
        written = files.write_mission_files(plan, tmp_path / "ahead", ahead=ahead)
    pids = [int(line) for line in marker.read_text().split()]
    assert len(pids) == 6 and PARENT not in pids  # every figure drawn once, by the helper: none here
    names = [p.relative_to(tmp_path / "alone").as_posix() for p in alone]
    assert [p.relative_to(tmp_path / "ahead").as_posix() for p in written] == names
    for name in names:
        if name.endswith(".png"):
            assert np.array_equal(_pixels(tmp_path / "ahead" / name), _pixels(tmp_path / "alone" / name)), name


@forks
@pytest.mark.parametrize("known", [True, False])
def test_a_failed_mission_has_the_helper_draw_the_figures_of_what_was_computed(l_block_plan, tmp_path, monkeypatch,
                                                                              known):
    marker = tmp_path / "drawn_by"
    _record_drawing_processes(monkeypatch, marker)
    _wanted(monkeypatch, True)
    # after the geometry (the activities failed), or before (a geometric stage failed: only the scenario is known)
    partial = _geometry(l_block_plan) if known else {"scenario": l_block_plan.scenario}
    with FiguresAhead(tmp_path, l_block_plan.scenario) as ahead:  # the scenario's map sent at once
        if known:
            ahead.geometry_known(partial)
        written = files.write_geometry_files(tmp_path, partial, ahead=ahead)
    figures = ["scenario.png", "regions.png", "region_graph.png", "linear_paths.png"] if known else ["scenario.png"]
    data = ["regions.npz", "linear_paths.json"] if known else []
    assert sorted(p.name for p in written) == sorted(data + figures)
    pids = [int(line) for line in marker.read_text().split()]
    assert len(pids) == len(figures) and PARENT not in pids  # each drawn once, by the helper


@forks
def test_without_the_scenario_ahead_the_map_is_sent_with_the_geometry(l_block_plan, tmp_path, monkeypatch):
    marker = tmp_path / "drawn_by"
    _record_drawing_processes(monkeypatch, marker)
    _wanted(monkeypatch, True)
    with FiguresAhead(tmp_path) as ahead:
        ahead.geometry_known(_geometry(l_block_plan))
        written = files.write_geometry_files(tmp_path, _geometry(l_block_plan), ahead=ahead)
    assert sorted(p.name for p in written if p.suffix == ".png") == sorted(
        ["scenario.png", "regions.png", "region_graph.png", "linear_paths.png"])
    pids = [int(line) for line in marker.read_text().split()]
    assert len(pids) == 4 and PARENT not in pids


@forks
def test_a_helper_drawing_another_geometry_or_directory_is_stopped_not_taken(l_block_plan, tmp_path, monkeypatch):
    _wanted(monkeypatch, True)
    geometry = _geometry(l_block_plan)
    for out, other in ((tmp_path, {**geometry, "cover": None}), (tmp_path / "elsewhere", geometry),
                       (tmp_path, {**geometry, "scenario": replace(geometry["scenario"])})):  # not these
        with FiguresAhead(tmp_path) as ahead:
            ahead.geometry_known(geometry)
            helper = ahead._helper
            assert helper is not None and helper.running
            assert ahead.take(out, other) is None
            assert not helper.running
    with FiguresAhead(tmp_path) as ahead:
        ahead.geometry_known(geometry)
        helper = ahead.take(tmp_path, dict(geometry))
        assert helper is not None and ahead.take(tmp_path, geometry) is None  # taken once
        helper.stop()


def test_nothing_starts_ahead_when_no_helper_is_wanted(l_block_plan, tmp_path, monkeypatch):
    _wanted(monkeypatch, False)
    with FiguresAhead(tmp_path) as ahead:
        assert ahead._helper is None
        ahead.geometry_known(_geometry(l_block_plan))
        assert ahead.take(tmp_path, _geometry(l_block_plan)) is None
    assert not (tmp_path / "figures").exists()


@forks
def test_the_helper_ahead_validates_the_blocks_plans_in_its_own_process_as_they_are_validated_here(l_block_plan,
                                                                                                   tmp_path,
                                                                                                   monkeypatch):
    from drake_mapp.activity.engines import validation
    from drake_mapp.activity.model.problem import build_mission_model

    plan = l_block_plan
    model = build_mission_model(plan.scenario, plan.lengths)
    plans = {"the plan": model.plan_from_schedule(plan.schedule),
             "its last action left out": model.plan_from_schedule(plan.schedule[:-1])}
    here = {name: validation.validate_here(model.problem, p) for name, p in plans.items()}
    assert here["the plan"][0] and not here["its last action left out"][0]
    _wanted(monkeypatch, True)
    monkeypatch.setattr(validation, "helper_wanted", lambda: True)
    with FiguresAhead(tmp_path, plan.scenario) as ahead:
        helper = validation.ValidationHelper.current()
        assert helper is not None and helper is ahead._helper.validation
        assert helper.process is ahead._helper._process  # one process draws and validates
        with validation.validation_helper() as inner:  # as plan_mission opens its own block: it shares this one
            assert inner is helper
            answers = {name: validation.validate_plan(model.problem, p) for name, p in plans.items()}
        assert helper.running  # it answered both plans
    assert validation.ValidationHelper.current() is None and not helper.running
    assert answers == here
    with FiguresAhead(tmp_path, plan.scenario, validate=False) as ahead:
        assert ahead._helper is not None and ahead._helper.validation is None
        assert validation.ValidationHelper.current() is None
