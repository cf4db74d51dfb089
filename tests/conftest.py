"""Fixtures shared by the tests: the paper scenario and its geometry, computed once per session (per xdist
worker). Shared builders and independent oracles are in drake_mapp.testing (builders, oracles, brute_force).

And the order the modules are handed to the xdist workers in (``--dist loadfile``): the modules that hold a test
marked slow (the notebooks' among them) first, and xdist's own reordering (most tests first, as
``--loadscope-reorder``) turned off. That order left the notebooks and the one-test end-to-end modules for last,
so one worker ran them while the other had finished; started first, the short modules fill in behind them on
whichever worker is free."""

from __future__ import annotations

import gc

import pytest

from drake_mapp.activity.engines.up_engines import import_up_engines
from drake_mapp.geometry.cover.builder import RegionCover, build_region_cover
from drake_mapp.geometry.graph import RegionGraph, build_region_graph
from drake_mapp.scenario import Scenario, load_scenario
from drake_mapp.scenario.examples import example_path

PAPER = example_path("paper_delivery")


def pytest_configure(config):
    """Hand out the modules in the order below (an option of pytest-xdist, when it is there); collect the youngest
    generation every 10,000 allocations, not 700, as a ``drake-mapp`` process does
    (:data:`drake_mapp.cli.main.YOUNG_COLLECTION_THRESHOLD`). A test process holds Drake, unified-planning, scipy
    and every module's fixtures, and its full collections traversed all of it: measured on tests/activity/pddl,
    tests/report and two engine modules (load 8-9), 7.0 s of their 36 s of CPU went to the collector, 4.2 s with
    this threshold, 3.8 s with the freeze below as well.

    And UP's engines imported as the project imports them (:func:`~drake_mapp.activity.engines.up_engines.
    import_up_engines`: ConfigSpace left out until an engine package such as up-tamer imports it) before any test
    module: three modules import ``unified_planning.engines`` at their top, and with it ConfigSpace and scipy.stats
    cost every test process 2.4 s of CPU while it collected the tests, where only the processes that build UP's
    engine factory need them."""
    if hasattr(config.option, "loadscopereorder"):
        config.option.loadscopereorder = False
    gc.set_threshold(10_000, *gc.get_threshold()[1:])
    import_up_engines()


@pytest.hookimpl(trylast=True)
def pytest_collection_finish(session):
    """Every object left after collecting (the imported modules, the test functions) moved to the collector's
    permanent generation: later collections do not traverse them again. Objects still go by reference counting."""
    gc.collect()
    gc.freeze()


def pytest_collection_modifyitems(config, items):
    """The modules with a long test (a slow mark) first, each module's tests in their own order."""
    long = {item.path for item in items if item.get_closest_marker("slow")}
    items.sort(key=lambda item: item.path not in long)


@pytest.fixture(scope="session")
def paper_cover() -> tuple[Scenario, RegionCover]:
    """The paper scenario and its IRIS cover, built once for the whole session."""
    scenario = load_scenario(PAPER)
    return scenario, build_region_cover(scenario)


@pytest.fixture(scope="session")
def paper(paper_cover) -> tuple[Scenario, RegionCover, RegionGraph]:
    """The paper scenario, its cover and its region graph."""
    scenario, cover = paper_cover
    return scenario, cover, build_region_graph(scenario, cover)


