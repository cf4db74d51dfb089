"""The UP mission model: names, variants, PDDL export round trip, and the diagnosis before any engine."""

from __future__ import annotations

import re

import pytest
from unified_planning.io import PDDLReader

from drake_mapp.activity.engines.registry import validate_plan
from drake_mapp.activity.exact.search import optimal_single_vehicle_plan
from drake_mapp.activity.model.problem import MissionModelOptions, build_mission_model
from drake_mapp.exceptions import InfeasibleMission
from drake_mapp.scenario import load_scenario
from drake_mapp.scenario.examples import example_path
from drake_mapp.testing.builders import PAPER_LENGTHS, with_vehicle
from drake_mapp.testing.processes import run_fresh


@pytest.fixture(scope="module")
def paper():
    return load_scenario(example_path("paper_delivery"))


def test_objects_carry_the_scenario_names_and_stations_are_a_kind_of_location(paper):
    model = build_mission_model(paper, PAPER_LENGTHS)
    objects = {o.name: o.type.name for o in model.problem.all_objects}
    expected = {"quad0", "packet-ae", "packet-bc", "packet-da", *paper.roi_names}
    assert set(objects) == expected
    assert objects["recharge1"] == objects["recharge2"] == "recharge_station"
    assert objects["a"] == "location"
    assert {a.name for a in model.problem.actions} == {"navigate", "pickup", "deliver", "recharge"}
    # the model's flight table is length / speed and energy_per_length x length
    assert model.flight_time["quad0", "b", "c"] == pytest.approx(34.659 / 0.25)
    assert model.flight_energy["quad0", "b", "c"] == pytest.approx(0.6 * 34.659)


def test_recharge_variants_differ_in_what_the_engine_must_support(paper):
    choose = build_mission_model(paper, PAPER_LENGTHS).problem.kind
    full = build_mission_model(
        paper, PAPER_LENGTHS, options=MissionModelOptions(recharge="full")
    ).problem.kind
    fixed = build_mission_model(
        paper, PAPER_LENGTHS, options=MissionModelOptions(recharge="fixed")
    ).problem.kind
    assert choose.has_increase_continuous_effects() and not full.has_increase_continuous_effects()
    assert full.has_fluents_in_durations() and not fixed.has_fluents_in_durations()
    with pytest.raises(ValueError):
        MissionModelOptions(recharge="sometimes")


def test_exported_domain_problem_and_plan_round_trip_through_pddl_reader(paper, tmp_path):
    model = build_mission_model(paper, PAPER_LENGTHS)
    reference = optimal_single_vehicle_plan(paper, PAPER_LENGTHS, epsilon=0.001)
    plan = model.plan_from_schedule(reference.schedule)
    paths = model.write_pddl(tmp_path, plan)
    text = paths["plan"].read_text()
    line = re.compile(r"^[0-9.]+: \((navigate|pickup|deliver|recharge)( [a-z0-9_-]+)+\) ?\[[0-9.]+\]$")
    assert all(line.match(row) for row in text.strip().splitlines()), text
    reread = PDDLReader().parse_problem(str(paths["domain"]), str(paths["problem"]))
    assert {o.name for o in reread.all_objects} == {o.name for o in model.problem.all_objects}
    assert {a.name for a in reread.actions} == {a.name for a in model.problem.actions}
    goals = {str(g) for goal in reread.goals for g in (goal.args if goal.is_and() else [goal])}
    assert goals == {str(g) for g in model.problem.goals}
    reread_plan = PDDLReader().parse_plan_string(reread, text)
    assert len(reread_plan.timed_actions) == len(reference.schedule)
    ok, why = validate_plan(reread, reread_plan)
    assert ok, why
    ok, why = validate_plan(model.problem, plan)
    assert ok, why


def test_a_battery_that_cannot_reach_any_recharge_station_is_diagnosed(paper):
    weak = with_vehicle(paper, initial_energy=5.0)  # the nearest station is 28.6 x 0.6 = 17.2 away
    with pytest.raises(InfeasibleMission) as error:
        build_mission_model(weak, PAPER_LENGTHS)
    assert "quad0" in error.value.reason and "reaches no recharge station" in error.value.reason


_FRESH_PROCESS = """
import json, sys, tempfile
import drake_mapp.activity.portfolio.supervisor
from drake_mapp.activity.exact.search import optimal_single_vehicle_plan
from drake_mapp.activity.model.problem import build_mission_model
from drake_mapp.scenario import load_scenario
from drake_mapp.scenario.examples import example_path
from drake_mapp.testing.builders import PAPER_LENGTHS

paper = load_scenario(example_path("paper_delivery"))
model = build_mission_model(paper, PAPER_LENGTHS)
plan = model.plan_from_schedule(optimal_single_vehicle_plan(paper, PAPER_LENGTHS, epsilon=0.001).schedule)
before = [n for n in ("unified_planning.io", "pyparsing", "drake_mapp.activity.pddl.reader") if n in sys.modules]
with tempfile.TemporaryDirectory() as out:
    domain = model.write_pddl(out)["domain"].read_text()
print(json.dumps({"actions": len(plan.timed_actions), "before": before, "domain": domain.startswith("(define")}))
"""


def test_a_model_and_its_plan_import_no_pddl_reader_nor_writer_until_the_pddl_is_written():
    found = run_fresh(_FRESH_PROCESS)
    assert found["actions"] > 0 and found["before"] == [] and found["domain"]
