"""The figure helper: figures given at its start and sent after drawn in another process, every file written once
in the order given; a helper that cannot start, fails, dies or is sent what does not pickle costing only time
(its figures drawn here), a figure that cannot be drawn raising its error here; figures by name pickle."""

from __future__ import annotations

import multiprocessing
import os
import pickle
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from PIL import Image  # noqa: E402

import drake_mapp.environment as environment  # noqa: E402
import drake_mapp.report.drawing as drawing  # noqa: E402
from drake_mapp.report.drawing import Drawing, FigureHelper  # noqa: E402

PARENT = os.getpid()

forks = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="no forked helper on this platform")


def marked_figure(marker, colour: str = "tab:red"):
    """A square in ``colour``; the id of the process that made it written to ``marker``."""
    with open(marker, "a", encoding="utf-8") as handle:
        handle.write(f"{os.getpid()}\n")
    figure, ax = plt.subplots(figsize=(3.0, 2.0))
    ax.fill([0, 1, 1, 0], [0, 0, 1, 1], color=colour)
    ax.set_axis_off()
    ax.set_position((0, 0, 1, 1))
    return figure


def _drawn_by(marker) -> list[int]:
    return [int(line) for line in marker.read_text().split()]


def _centre(path) -> np.ndarray:
    with Image.open(path) as image:
        return np.asarray(image)[image.height // 2, image.width // 2]


def _is(colour: str, pixel) -> bool:
    return np.abs(pixel[:3] - np.array(matplotlib.colors.to_rgb(colour)) * 255).max() <= 1


@forks
def test_figures_started_with_and_sent_after_are_drawn_by_the_helper_in_the_order_given(tmp_path):
    marker = tmp_path / "drawn_by"
    colours = ["tab:red", "tab:green", "tab:blue", "tab:orange"]
    with FigureHelper() as helper:
        assert helper.start([(tmp_path / "a0.png", lambda: marked_figure(marker, colours[0])),  # inherited
                             (tmp_path / "a1.png", lambda: marked_figure(marker, colours[1]))])
        helper.send([(tmp_path / f"a{k}.png", Drawing(__name__, "marked_figure", (marker, colours[k])))
                     for k in (2, 3)])  # pickled: the function by name
        written = helper.finish()
        assert not helper.running
    assert [path.name for path, _ in written] == ["a0.png", "a1.png", "a2.png", "a3.png"]
    assert all(seconds > 0 for _, seconds in written)
    pids = _drawn_by(marker)
    assert len(pids) == 4 and PARENT not in pids  # each figure drawn once, none here
    for k, colour in enumerate(colours):
        assert _is(colour, _centre(tmp_path / f"a{k}.png"))


def test_without_a_helper_the_figures_are_drawn_here(tmp_path):
    marker = tmp_path / "drawn_by"
    with FigureHelper() as helper:
        helper.send([(tmp_path / "h.png", Drawing(__name__, "marked_figure", (marker, "tab:green")))])
        written = helper.finish()
    assert [path.name for path, _ in written] == ["h.png"]
    assert _drawn_by(marker) == [PARENT]
    assert _is("tab:green", _centre(tmp_path / "h.png"))


def test_a_helper_that_cannot_fork_leaves_its_figures_to_this_process(tmp_path, monkeypatch):
    def no_fork(*_):
        raise OSError("no fork here")

    monkeypatch.setattr(multiprocessing, "get_context", no_fork)  # what fork_helper forks with
    marker = tmp_path / "drawn_by"
    with FigureHelper() as helper:
        assert not helper.start([(tmp_path / "n.png", lambda: marked_figure(marker))])
        written = helper.finish()
    assert [path.name for path, _ in written] == ["n.png"] and _drawn_by(marker) == [PARENT]


def _fails_in_a_helper(marker):
    if os.getpid() != PARENT:
        raise RuntimeError("only in the helper")
    return marked_figure(marker, "tab:purple")


def _dies_in_a_helper(marker):
    if os.getpid() != PARENT:
        os._exit(3)
    return marked_figure(marker, "tab:purple")


@forks
@pytest.mark.parametrize("trouble", [_fails_in_a_helper, _dies_in_a_helper])
def test_the_figures_of_a_helper_that_fails_or_dies_are_drawn_here(tmp_path, trouble):
    marker = tmp_path / "drawn_by"
    with FigureHelper() as helper:
        helper.start([(tmp_path / "f0.png", lambda: trouble(marker))])
        helper.send([(tmp_path / "f1.png", Drawing(__name__, "marked_figure", (marker, "tab:green")))])
        written = helper.finish()
    assert [path.name for path, _ in written] == ["f0.png", "f1.png"]
    assert _is("tab:purple", _centre(tmp_path / "f0.png")) and _is("tab:green", _centre(tmp_path / "f1.png"))
    assert _drawn_by(marker).count(PARENT) == 2  # both drawn here, whatever the helper did before it stopped


@forks
def test_a_figure_that_does_not_pickle_is_drawn_here_with_the_rest(tmp_path):
    marker = tmp_path / "drawn_by"
    with FigureHelper() as helper:
        helper.start()
        helper.send([(tmp_path / "p.png", lambda: marked_figure(marker, "tab:blue"))])  # a lambda: no pickle
        written = helper.finish()
    assert [path.name for path, _ in written] == ["p.png"]
    assert _drawn_by(marker) == [PARENT] and _is("tab:blue", _centre(tmp_path / "p.png"))


def _always_fails():
    raise ValueError("a figure that cannot be drawn")


@pytest.mark.parametrize("helper_starts", [False, True])
def test_a_figure_that_cannot_be_drawn_raises_its_error_here(tmp_path, helper_starts):
    if helper_starts and not sys.platform.startswith("linux"):
        pytest.skip("no forked helper on this platform")
    with FigureHelper() as helper:
        if helper_starts:
            helper.start([(tmp_path / "x.png", _always_fails)])
        else:
            helper.send([(tmp_path / "x.png", Drawing(__name__, "_always_fails"))])
        with pytest.raises(ValueError, match="cannot be drawn"):
            helper.finish()
    assert not (tmp_path / "x.png").exists()


@forks
def test_leaving_the_block_stops_a_helper_nobody_finished(tmp_path):
    with FigureHelper() as helper:
        helper.start()
        process = helper._process
        assert process.is_alive()
    process.join(timeout=5.0)
    assert not process.is_alive()


def test_a_drawing_pickles_and_makes_the_figure_it_names():
    figure = pickle.loads(pickle.dumps(Drawing("matplotlib.pyplot", "figure", (), {"figsize": (2.0, 1.5)})))()
    try:
        assert tuple(figure.get_size_inches()) == (2.0, 1.5)
    finally:
        plt.close(figure)


@pytest.mark.parametrize(("cores", "running", "wanted"), [(2, 1, True), (2, 2, False), (4, 3, True), (4, 5, False),
                                                          (1, 1, False)])
def test_a_helper_is_wanted_only_with_a_second_core_to_spare(monkeypatch, cores, running, wanted):
    monkeypatch.setattr(environment.os, "cpu_count", lambda: cores)
    monkeypatch.setattr(environment, "running_tasks", lambda: running)  # this process among them
    monkeypatch.setattr(environment.sys, "platform", "linux")
    assert drawing.helper_wanted() is wanted
