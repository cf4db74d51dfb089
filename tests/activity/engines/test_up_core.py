"""UP's model, plans and io imported without networkx: models are built, plans validated and PDDL written with
networkx not imported, and UP's graph methods still work, with the real networkx then in UP's modules.

Each check runs in a fresh process (what is imported is the point), from this checkout.
"""

from __future__ import annotations

from drake_mapp.testing.processes import run_fresh

_DEFERRED = """
import json, sys, tempfile
from drake_mapp.activity.engines.validation import validate_plan, validation_helper  # UP's first import
from drake_mapp.activity.engines.up_core import DeferredNetworkx, import_up_io
from drake_mapp.activity.exact.search import optimal_single_vehicle_plan
from drake_mapp.activity.model.problem import build_mission_model
from drake_mapp.scenario import load_scenario
from drake_mapp.scenario.examples import example_path
from drake_mapp.testing.builders import PAPER_LENGTHS

paper = load_scenario(example_path("paper_delivery"))
model = build_mission_model(paper, PAPER_LENGTHS)
schedule = optimal_single_vehicle_plan(paper, PAPER_LENGTHS, epsilon=0.001).schedule
with validation_helper(helper=False):  # validated in this process: UP's engines and their io package imported
    answers = [validate_plan(model.problem, model.plan_from_schedule(schedule)),
               validate_plan(model.problem, model.plan_from_schedule(schedule[:-1]))[0]]
import_up_io()
with tempfile.TemporaryDirectory() as out:
    domain = model.write_pddl(out)["domain"].read_text()
before = "networkx" in sys.modules
import unified_planning.model.problem as problem
import unified_planning.plans.sequential_plan as sequential
held = [isinstance(module.nx, DeferredNetworkx) for module in (problem, sequential)]

made = sequential.nx.DiGraph()  # as sequential_plan.py makes its graph: through the stand-in's DiGraph
from unified_planning.plans import PartialOrderPlan
first, second = [action for _, action, _ in model.plan_from_schedule(schedule).timed_actions][:2]
ordered = PartialOrderPlan({first: [second]})  # UP's networkx calls, on the real package now
import networkx
print(json.dumps({"answers": answers, "domain": domain.startswith("(define"), "before": before, "held": held,
                  "graph": type(made) is networkx.DiGraph and type(ordered._graph) is networkx.DiGraph
                  and [str(a) for a in ordered.get_adjacency_list[first]] == [str(second)],
                  "real": hasattr(networkx, "__file__") and problem.nx is networkx and sequential.nx is networkx}))
"""


def test_plans_are_built_validated_and_written_without_networkx_which_comes_real_when_used():
    found = run_fresh(_DEFERRED)
    assert found["answers"] == [[True, "kairos-val"], False]
    assert found["domain"]
    assert found["before"] is False, "building, validating or writing a plan imported networkx"
    assert found["held"] == [True, True]
    assert found["graph"] and found["real"]  # the stand-in's DiGraph made a real graph, and UP's modules hold networkx


_IMPORTED_FIRST = """
import json
import networkx
from drake_mapp.activity.engines.up_core import import_up_core
import_up_core()
import unified_planning.model.problem as problem
print(json.dumps({"same": problem.nx is networkx}))
"""


def test_with_networkx_imported_first_ups_modules_hold_the_real_package():
    assert run_fresh(_IMPORTED_FIRST) == {"same": True}


_OTHER_NAME = """
import json, sys
from drake_mapp.activity.engines.up_core import import_up_core
import_up_core()
import unified_planning.plans.partial_order_plan as partial_order
sort = partial_order.nx.topological_sort  # a name the stand-in does not defer: the real package is imported for it
import networkx
print(json.dumps({"real": sort is networkx.topological_sort and partial_order.nx is networkx,
                  "module": sys.modules["networkx"] is networkx and hasattr(networkx, "__file__")}))
"""


def test_any_other_name_asked_of_the_stand_in_comes_from_the_real_package():
    assert run_fresh(_OTHER_NAME) == {"real": True, "module": True}
