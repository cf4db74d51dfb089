"""Plans validated in a forked helper get the answers UP's validators give here, and the helper falls back.

The answers compared are those of :func:`validate_here` in this process, on the same problem and plan: valid and
invalid plans of the paper mission, on the model with continuous recharges (Kairos' validator) and on the one with
fixed recharges (UP's own). Whatever keeps a helper from starting (a daemon process, no free second core, no fork) or
stops it, the plan is validated here with the same answer. In a fresh process, a mission's model and its validated
plan leave UP's engines (and ConfigSpace) out of the planning process: the helper imported them.
"""

from __future__ import annotations

import dataclasses
import logging
import multiprocessing
import sys

import pytest

from drake_mapp.activity.engines import validation
from drake_mapp.activity.engines.validation import validate_here, validate_plan, validation_helper
from drake_mapp.activity.exact.search import optimal_single_vehicle_plan
from drake_mapp.activity.model.problem import MissionModelOptions, build_mission_model
from drake_mapp.environment import fork_helper, second_core_for_a_fork
from drake_mapp.scenario import load_scenario
from drake_mapp.scenario.examples import example_path
from drake_mapp.testing.builders import PAPER_LENGTHS, with_vehicle
from drake_mapp.testing.processes import run_fresh

FIXED = MissionModelOptions(recharge="fixed", stations="fluent", metric=False)


@pytest.fixture(scope="module")
def cases():
    """(name, problem, plan, validated here) for the optimum and two broken plans of the paper mission, on the
    model with continuous recharges and (the battery large enough for no recharge) on the one with fixed ones."""
    paper = load_scenario(example_path("paper_delivery"))
    found = []
    for variant, scenario, options in (
        ("continuous recharges", paper, MissionModelOptions()),
        ("fixed recharges", with_vehicle(paper, energy_capacity=1000.0, initial_energy=1000.0), FIXED),
    ):
        model = build_mission_model(scenario, PAPER_LENGTHS, options=options)
        schedule = optimal_single_vehicle_plan(scenario, PAPER_LENGTHS, epsilon=0.001).schedule
        first_flight = next(i for i, row in enumerate(schedule) if row.action == "navigate")
        rushed = list(schedule)
        rushed[first_flight] = dataclasses.replace(schedule[first_flight],
                                                   duration=schedule[first_flight].duration / 2)
        for name, rows in (("optimum", schedule), ("last action left out", schedule[:-1]),
                           ("first flight in half its time", rushed)):
            problem, plan = model.problem, model.plan_from_schedule(rows)
            found.append((f"{variant}: {name}", problem, plan, validate_here(problem, plan)))
    return found


def test_validated_here_the_optimum_is_valid_and_the_broken_plans_are_not(cases):
    verdicts = {name: here for name, _, _, here in cases}
    validators = {"continuous recharges": "kairos-val", "fixed recharges": "up_time_triggered_validator"}
    for variant, validator in validators.items():
        assert verdicts[f"{variant}: optimum"] == (True, validator)
        for broken in ("last action left out", "first flight in half its time"):
            valid, why = verdicts[f"{variant}: {broken}"]
            assert not valid and why.startswith(f"{validator}: invalid"), (broken, why)


def test_the_helper_answers_as_the_validators_do_here(cases):
    with validation_helper(helper=True) as helper:
        assert helper is not None and helper.running
        answers = {name: validate_plan(problem, plan) for name, problem, plan, _ in cases}
        assert helper.running  # it answered every plan: none was left to this process
    assert not helper.running
    assert answers == {name: here for name, _, _, here in cases}


def test_nested_blocks_share_one_helper_and_helper_false_starts_none():
    with validation_helper(helper=True) as outer:
        with validation_helper(helper=True) as inner:
            assert inner is outer
        assert outer.running
    with validation_helper(helper=False) as none:
        assert none is None


def test_without_a_free_second_core_or_fork_no_helper_starts(monkeypatch, cases):
    monkeypatch.setattr(validation, "second_core_free", lambda: False)
    monkeypatch.setattr(validation.ValidationHelper, "started_before", False)
    monkeypatch.delitem(sys.modules, "unified_planning.engines", raising=False)
    assert not validation.helper_wanted()
    with validation_helper() as helper:
        assert helper is None
        name, problem, plan, here = cases[0]
        assert validate_plan(problem, plan) == here


def _in_a_daemon(problem, plan, connection):
    with validation_helper(helper=True) as helper:
        connection.send((helper is None, validate_plan(problem, plan)))


def test_in_a_daemon_process_no_helper_starts_and_the_answer_is_the_same(cases):
    context = multiprocessing.get_context("fork")
    receiver, sender = context.Pipe(duplex=False)
    for name, problem, plan, here in cases[:2]:
        daemon = context.Process(target=_in_a_daemon, args=(problem, plan, sender), daemon=True)
        daemon.start()
        assert receiver.poll(60), name
        no_helper, answer = receiver.recv()
        daemon.join(5)
        assert no_helper and answer == here, name


_FRESH_PROCESS = """
import json, sys
from drake_mapp.activity.engines.validation import validate_plan, validation_helper
from drake_mapp.activity.exact.search import optimal_single_vehicle_plan
from drake_mapp.environment import second_core_for_a_fork
from drake_mapp.activity.model.problem import build_mission_model
from drake_mapp.scenario import load_scenario
from drake_mapp.scenario.examples import example_path
from drake_mapp.testing.builders import PAPER_LENGTHS

paper = load_scenario(example_path("paper_delivery"))
with validation_helper(helper=True) as helper:  # as a mission opens it where a core is free
    model = build_mission_model(paper, PAPER_LENGTHS)
    plan = model.plan_from_schedule(optimal_single_vehicle_plan(paper, PAPER_LENGTHS, epsilon=0.001).schedule)
    answer = validate_plan(model.problem, plan)
    helped = helper is not None and helper.running
names = ("unified_planning.engines", "ConfigSpace", "scipy.stats", "up_kairos", "up_tamer", "up_aries", "up_lpg")
print(json.dumps({"answer": answer, "helped": helped, "here": [n for n in names if n in sys.modules]}))
"""


@pytest.mark.skipif(not second_core_for_a_fork(), reason="a helper needs fork (and a second core to gain)")
def test_a_missions_plan_is_validated_without_importing_ups_engines_in_the_planning_process():
    found = run_fresh(_FRESH_PROCESS)
    assert found["answer"] == [True, "kairos-val"] and found["helped"]
    assert found["here"] == [], f"the planning process imported {found['here']}"


def _hosting(requests, answers, validation_requests, validation_answers):
    """Another helper's process: validates on a thread of its own, and runs until its own channel says None."""
    validation.serve_in_thread(validation_requests, validation_answers)
    while requests.recv() is not None:
        pass
    answers.send("ended")


def _hosted():
    """Another helper's process with a second channel (as the figures' helper has), and a validation helper
    answering from it."""
    host = fork_helper(_hosting, log=logging.getLogger("drake_mapp.test"), fallback="here", channels=2)
    return host, validation.ValidationHelper.beside(host.process, *host.more[0])


@pytest.mark.skipif(not second_core_for_a_fork(), reason="a helper needs fork")
def test_a_helper_beside_another_helpers_process_answers_as_here_and_leaves_that_process_running(cases):
    host, helper = _hosted()
    assert not helper.owns_process
    with validation_helper(helper=helper) as given:
        assert given is helper and validation.ValidationHelper.current() is helper
        answers = {name: validate_plan(problem, plan) for name, problem, plan, _ in cases}
        assert helper.running  # every plan answered by the thread in the host process
    assert validation.ValidationHelper.current() is None and not helper.running
    assert answers == {name: here for name, _, _, here in cases}
    assert host.process.is_alive()  # the host's to end
    host.requests.send(None)
    assert host.answers.poll(30) and host.answers.recv() == "ended"
    host.process.join(30)
    assert host.process.exitcode == 0


@pytest.mark.parametrize("where", [
    "its own process",
    pytest.param("another helper's process",
                 marks=pytest.mark.skipif(not second_core_for_a_fork(), reason="a helper needs fork")),
])
def test_a_helper_whose_process_dies_leaves_the_plans_to_this_process(cases, where):
    name, problem, plan, here = cases[1]
    given = True if where == "its own process" else _hosted()[1]
    with validation_helper(helper=given) as helper:
        helper.process.kill()
        helper.process.join(5)
        assert validate_plan(problem, plan) == here
        assert not helper.running



def test_a_helper_given_to_an_inner_block_is_stopped_and_the_outer_one_kept():
    with validation_helper(helper=True) as outer:
        inner_helper = validation.ValidationHelper.start()
        with validation_helper(helper=inner_helper) as inner:
            assert inner is outer
        assert not inner_helper.running and outer.running
