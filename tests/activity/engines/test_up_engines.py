"""UP's engines imported without ConfigSpace: the validators work, ConfigSpace (and scipy.stats) stay out until
something asks for them, and then they are the real ones.

Each check runs in a fresh process (what is imported is the point), from this checkout.
"""

from __future__ import annotations

from drake_mapp.testing.processes import run_fresh

_VALIDATED = """
import json, sys
from drake_mapp.activity.engines.validation import validate_plan, validation_helper
from drake_mapp.activity.exact.search import optimal_single_vehicle_plan
from drake_mapp.activity.model.problem import MissionModelOptions, build_mission_model
from drake_mapp.scenario import load_scenario
from drake_mapp.scenario.examples import example_path
from drake_mapp.testing.builders import PAPER_LENGTHS, with_vehicle

paper = load_scenario(example_path("paper_delivery"))
answers = []
with validation_helper(helper=False):  # validated in this process
    for scenario, options in ((paper, MissionModelOptions()), (
            with_vehicle(paper, energy_capacity=1000.0, initial_energy=1000.0),
            MissionModelOptions(recharge="fixed", stations="fluent", metric=False))):
        model = build_mission_model(scenario, PAPER_LENGTHS, options=options)
        schedule = optimal_single_vehicle_plan(scenario, PAPER_LENGTHS, epsilon=0.001).schedule
        answers.append(validate_plan(model.problem, model.plan_from_schedule(schedule)))
        answers.append(validate_plan(model.problem, model.plan_from_schedule(schedule[:-1]))[0])
imported = [n for n in ("ConfigSpace", "scipy.stats", "up_tamer", "up_lpg", "up_aries") if n in sys.modules]

import unified_planning.engines.engine as engine
from drake_mapp.activity.engines.up_engines import DeferredConfigurationSpace
deferred = engine.ConfigurationSpace is DeferredConfigurationSpace
space = engine.Engine.get_configuration_space()  # UP's default: now the real ConfigSpace is imported
import ConfigSpace
real = type(space) is ConfigSpace.ConfigurationSpace and hasattr(ConfigSpace, "__file__")
from up_tamer.engine import EngineImpl
tamer = sorted(EngineImpl.get_configuration_space().keys())  # up-tamer's own ConfigSpace import: the real one
print(json.dumps({"answers": answers, "imported": imported, "deferred": deferred, "real": real, "tamer": tamer}))
"""


def test_plans_are_validated_without_configspace_which_comes_real_when_asked_for():
    found = run_fresh(_VALIDATED)
    assert found["answers"] == [[True, "kairos-val"], False, [True, "up_time_triggered_validator"], False]
    assert found["imported"] == [], f"validating imported {found['imported']}"
    assert found["deferred"] and found["real"]
    assert found["tamer"] == ["heuristic", "weight"]


_OTHER_NAME_THEN_ENGINES = """
import json, sys
from drake_mapp.activity.engines import up_engines
stand_in = up_engines._StandIn("ConfigSpace")
sys.modules["ConfigSpace"] = stand_in
from ConfigSpace import Float  # a name the stand-in does not defer: the real package is imported for it
import ConfigSpace
other = {"real": ConfigSpace is not stand_in and Float is ConfigSpace.Float,
         "no stand-in": not isinstance(sys.modules["ConfigSpace"], up_engines._StandIn)}
up_engines.import_up_engines()  # the real ConfigSpace is imported now, as when a program imported it first
import unified_planning.engines.engine as engine
print(json.dumps({**other, "same": engine.ConfigurationSpace is ConfigSpace.ConfigurationSpace}))
"""


def test_any_other_name_asked_of_the_stand_in_comes_from_the_real_package_which_ups_engines_then_hold():
    """One process (each fresh one imports ConfigSpace, with scipy.stats: about 2.5 s): the stand-in, asked for
    a name it does not defer, imports the real package and leaves ``sys.modules``; UP's engines imported after
    that (ConfigSpace imported first, the stand-in's other branch) hold the real ``ConfigurationSpace``."""
    assert run_fresh(_OTHER_NAME_THEN_ENGINES) == {"real": True, "no stand-in": True, "same": True}
