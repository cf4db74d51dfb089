"""The planning environment: UP's Environment with its engine factory built on first use.

A model is written, exported and turned into plans without importing any engine and without building the factory
(checked in a fresh process, where nothing else imported them first); the factory, when asked for, is UP's full one;
the environment has every attribute UP's own has (so a UP release that adds one is noticed here).
"""

from __future__ import annotations

import json
import sys

from unified_planning.environment import Environment

from drake_mapp.activity.model.up_environment import LazyFactoryEnvironment, planning_environment
from drake_mapp.testing.processes import run_fresh

ENGINE_MODULES = ("unified_planning.engines", "ConfigSpace", "scipy.stats", "up_kairos", "up_tamer", "up_aries",
                  "up_lpg")
"""What UP's engine factory imports (ConfigSpace and scipy.stats through ``unified_planning.engines``)."""

_FRESH_PROCESS = """
import json, sys, tempfile
from drake_mapp.activity.exact.search import optimal_single_vehicle_plan
from drake_mapp.activity.model.problem import MissionModelOptions, build_mission_model
from drake_mapp.activity.model.up_environment import planning_environment
from drake_mapp.scenario import load_scenario
from drake_mapp.scenario.examples import example_path
from drake_mapp.testing.builders import PAPER_LENGTHS

paper = load_scenario(example_path("paper_delivery"))
for options in (MissionModelOptions(), MissionModelOptions(recharge="fixed", stations="fluent", metric=False)):
    model = build_mission_model(paper, PAPER_LENGTHS, options=options)
    kind = model.problem.kind
    plan = model.plan_from_schedule(optimal_single_vehicle_plan(paper, PAPER_LENGTHS, epsilon=0.001).schedule)
    model.write_pddl(tempfile.mkdtemp(), plan)
loaded = [name for name in json.loads(sys.argv[1]) if name in sys.modules]
lazy = type(planning_environment()).__name__
print(json.dumps({"loaded": loaded, "environment": lazy, "built": planning_environment().factory_built}))
"""


def test_a_model_is_written_and_exported_without_importing_an_engine():
    found = run_fresh(_FRESH_PROCESS, json.dumps(ENGINE_MODULES))
    assert found["loaded"] == [], f"building and exporting a model imported {found['loaded']}"
    assert found["environment"] == "LazyFactoryEnvironment" and not found["built"]


def test_asked_for_the_factory_is_ups_own_with_every_installed_engine():
    """(Here, not in the fresh process above: building the factory imports every engine package, about 3 s.)"""
    from unified_planning.engines.factory import Factory

    factory = LazyFactoryEnvironment().factory
    assert type(factory) is Factory
    assert {"up_time_triggered_validator", "sequential_plan_validator"} <= set(factory.engines)
    assert "unified_planning.engines" in sys.modules


def test_the_environment_has_every_attribute_of_ups_own():
    assert set(vars(LazyFactoryEnvironment())) == set(vars(Environment()))


def test_the_factory_is_built_once_on_first_use_and_then_kept():
    environment = LazyFactoryEnvironment()
    assert not environment.factory_built
    factory = environment.factory
    assert environment.factory_built and environment.factory is factory
    assert factory.environment is environment


def test_an_environment_made_before_is_kept_as_the_planning_environment():
    import unified_planning.environment as up_environment

    saved = up_environment.GLOBAL_ENVIRONMENT
    try:
        up_environment.GLOBAL_ENVIRONMENT = None
        made = planning_environment()
        assert isinstance(made, LazyFactoryEnvironment) and planning_environment() is made
        own = Environment()
        up_environment.GLOBAL_ENVIRONMENT = own
        assert planning_environment() is own
    finally:
        up_environment.GLOBAL_ENVIRONMENT = saved
