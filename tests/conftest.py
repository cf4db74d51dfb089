"""Fixtures shared by the tests: the paper scenario and its geometry, computed once per session (per xdist
worker). Shared builders and independent oracles are in drake_mapp.testing (builders, oracles, brute_force).

And the order the modules are handed to the xdist workers in (``--dist loadfile``): the modules that hold a test
marked slow (the notebooks' among them) first, and xdist's own reordering (most tests first, as
``--loadscope-reorder``) turned off. That order left the notebooks and the one-test end-to-end modules for last,
so one worker ran them while the other had finished; started first, the short modules fill in behind them on
whichever worker is free."""

from __future__ import annotations

import pytest

from drake_mapp.geometry.cover.builder import RegionCover, build_region_cover
from drake_mapp.geometry.graph import RegionGraph, build_region_graph
from drake_mapp.scenario import Scenario, load_scenario
from drake_mapp.scenario.examples import example_path

PAPER = example_path("paper_delivery")


def pytest_configure(config):
    """Hand out the modules in the order below (an option of pytest-xdist, when it is there)."""
    if hasattr(config.option, "loadscopereorder"):
        config.option.loadscopereorder = False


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


