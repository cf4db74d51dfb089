"""The shortcut phase on two cores: every region it takes is the region of the run it chose, whoever grew it; a
helper that stops costs nothing but time; the cover is the same with one worker or two."""

from __future__ import annotations

import os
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


def test_the_cover_is_the_same_grown_by_one_worker_or_two(rounds, monkeypatch):
    scenario, free_space, _, _, _ = rounds
    helpers = []
    real = RunRegions.__init__

    def recorded(self, grow, *, helper):
        helpers.append(helper)
        real(self, grow, helper=helper)

    monkeypatch.setattr(RunRegions, "__init__", recorded)
    options = RegionCoverOptions.from_scenario(scenario)
    one = CoverBuilder(scenario, replace(options, workers=1), free_space.guides).build()
    two = CoverBuilder(scenario, replace(options, workers=2), free_space.guides).build()
    assert helpers == [False, True]
    assert one.seed_kinds == two.seed_kinds and len(one.regions) == len(two.regions)
    for a, b in zip(one.regions, two.regions, strict=True):
        assert np.array_equal(a.A(), b.A()) and np.array_equal(a.b(), b.b())
