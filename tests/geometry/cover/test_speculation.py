"""The shortcut phase on two cores: every region it takes is the region of the run it chose, whoever grew it; a
helper that stops costs nothing but time; the cover is the same with one worker or two."""

from __future__ import annotations

import os
import time
from dataclasses import replace

import numpy as np
import pytest
from pydrake.geometry.optimization import HPolyhedron

from drake_mapp.exceptions import GeometryError
from drake_mapp.geometry.cover import speculation
from drake_mapp.geometry.cover.builder import CoverBuilder, RegionCoverOptions
from drake_mapp.geometry.cover.speculation import RunRegions

pytestmark = pytest.mark.skipif(not speculation.helper_wanted(2, speculation.MIN_RUNS),
                                reason="needs Linux and two cores")


def box_of(run):
    """A region that names its run (and, in its last coordinate, the process that grew it); runs (k, 7) fail."""
    first, last = run
    if last == 7:
        raise GeometryError("IRIS failed")
    return HPolyhedron.MakeBox([first, last, 0.0], [first + 1.0, last + 1.0, float(os.getpid())])


def test_every_region_taken_is_its_runs_and_the_helper_grows_some_of_them():
    runs = [(k, k + 10) for k in range(30)] + [(3, 7)]
    growers = set()
    with RunRegions(box_of, helper=True) as regions:
        assert regions.process is not None
        for index, run in enumerate(runs):
            region = regions.region(run, runs[index:])
            if run[1] == 7:
                assert region is None
                continue
            assert region.PointInSet(np.array([run[0] + 0.5, run[1] + 0.5, 1.0]))
            assert not region.PointInSet(np.array([run[0] + 1.5, run[1] + 0.5, 1.0]))
            growers.add(int(round(region.b()[np.argmax(region.A()[:, 2])])))
    assert os.getpid() in growers and len(growers) == 2  # this process and the helper both grew regions
    assert regions.process is None  # stopped


def test_a_run_waiting_its_turn_in_the_helper_is_grown_here_not_waited_for(monkeypatch):
    monkeypatch.setattr(speculation, "QUEUED", 2)  # the helper is given two runs at a time
    parent = os.getpid()

    def slow_there(run):  # the helper takes a while over each region; this process none
        if os.getpid() != parent:
            time.sleep(0.5)
        return box_of(run)

    runs = [(k, k + 10) for k in range(6)]
    grower = {}
    with RunRegions(slow_there, helper=True) as regions:
        regions.region(runs[0], runs)  # grown here; the helper is given the next two
        assert regions.asked == [runs[1], runs[2]]
        started = time.perf_counter()
        third = regions.region(runs[2], [runs[2], runs[1], *runs[3:]])  # waiting behind runs[1] there
        assert time.perf_counter() - started < 0.4  # not waited for (the helper would take 0.5 s more)
        grower[runs[2]] = int(round(third.b()[np.argmax(third.A()[:, 2])]))
        second = regions.region(runs[1], [runs[1], *runs[3:]])  # the helper's, waited for
        grower[runs[1]] = int(round(second.b()[np.argmax(second.A()[:, 2])]))
        while regions.asked:  # the helper's answer for runs[2] too: it does not replace the region taken
            assert regions._receive(block=True)
        assert regions.found[runs[2]] is third
    assert grower[runs[2]] == parent and grower[runs[1]] != parent


def test_a_helper_that_stops_leaves_the_rest_to_this_process():
    runs = [(k, k + 10) for k in range(12)]
    with RunRegions(box_of, helper=True) as regions:
        regions.region(runs[0], runs)
        regions.process.kill()
        regions.process.join()
        for index, run in enumerate(runs[1:], start=1):
            region = regions.region(run, runs[index:])
            assert region.PointInSet(np.array([run[0] + 0.5, run[1] + 0.5, 1.0]))
        assert regions.process is None


@pytest.fixture
def helpers(monkeypatch):
    """Whether each RunRegions made in the test was given a helper, in order."""
    made = []
    real = RunRegions.__init__

    def recorded(self, grow, *, helper):
        made.append(helper)
        real(self, grow, helper=helper)

    monkeypatch.setattr(RunRegions, "__init__", recorded)
    return made


def test_the_cover_is_the_same_grown_by_one_worker_or_two(rounds, helpers):
    scenario, free_space, _, _, _ = rounds
    options = RegionCoverOptions.from_scenario(scenario)
    one = CoverBuilder(scenario, replace(options, workers=1), free_space.guides).build()
    two = CoverBuilder(scenario, replace(options, workers=2), free_space.guides).build()
    assert helpers == [False, False, False, True]  # per build, the phases of the regions of interest and shortcuts
    # (with two workers: too few regions of interest here for a helper of their own, enough runs for one)
    assert one.seed_kinds == two.seed_kinds and len(one.regions) == len(two.regions)
    for a, b in zip(one.regions, two.regions, strict=True):
        assert np.array_equal(a.A(), b.A()) and np.array_equal(a.b(), b.b())


@pytest.fixture(scope="module")
def paper_body():
    from drake_mapp.geometry.inflation import inflate_scenario
    from drake_mapp.scenario import load_scenario
    from drake_mapp.scenario.examples import example_path

    return inflate_scenario(load_scenario(example_path("paper_delivery")))


def _regions_of_interest_phase(scenario, workers: int):
    """The state after the first phase (eight regions of interest on the paper map: enough for a helper)."""
    from drake_mapp.geometry.cover.builder import seed_rois
    from drake_mapp.geometry.cover.state import CoverState

    state = CoverState.start(scenario, replace(RegionCoverOptions.from_scenario(scenario), workers=workers))
    seed_rois(state)
    return state


def test_the_regions_of_interest_are_grown_on_two_cores_into_the_same_regions(paper_body, helpers):
    one, two = (_regions_of_interest_phase(paper_body, workers) for workers in (1, 2))
    assert helpers == [False, True] and len(one.regions) == len(paper_body.regions_of_interest) == 8
    assert one.kinds == two.kinds and one.roi_anchor == two.roi_anchor and one.neighbours == two.neighbours
    for a, b in zip(one.regions, two.regions, strict=True):
        assert np.array_equal(a.A(), b.A()) and np.array_equal(a.b(), b.b())
    assert np.array_equal(one.box_low, two.box_low) and np.array_equal(one.covered, two.covered)


def test_a_region_of_interest_iris_fails_on_is_named_as_when_grown_one_by_one(paper_body, monkeypatch):
    from drake_mapp.geometry.cover.state import IrisCall

    failing = paper_body.regions_of_interest[5].name
    real = IrisCall.grow

    def grow(self, seed, what):  # inherited by the helper's fork
        if failing in what:
            raise GeometryError(f"IRIS failed to grow a region from {what}: on purpose")
        return real(self, seed, what)

    monkeypatch.setattr(IrisCall, "grow", grow)
    messages = []
    for workers in (1, 2):
        with pytest.raises(GeometryError) as raised:
            _regions_of_interest_phase(paper_body, workers)
        messages.append(str(raised.value))
    assert messages[0] == messages[1] and failing in messages[0]
