"""The rewrites for names PDDL keeps apart and UP does not, and for types UP's tree cannot hold.

Each small pair in tests/data/pddl has one quirk of an IPC domain: an action and a predicate of one name
(floor-tile), an action and an object of one name, a type of two parents on no chain (storage's `area`
has two), an object declared with two types (temporal-machine-shop's kiln0). Equivalence is checked on
plans written here with their expected verdict worked out by hand from the original text: each plan gets
the same verdict from UP's validator on the rewritten pair as VAL gives on the ORIGINAL files (VAL when on
PATH). Every valid plan uses the renamed or retyped element.
"""

from __future__ import annotations

import shutil
import warnings
from fractions import Fraction
from pathlib import Path

import pytest
from unified_planning.plans import ActionInstance, SequentialPlan, TimeTriggeredPlan

from drake_mapp.activity.engines.checks import val_verdict
from drake_mapp.activity.engines.registry import engine_available, validate_plan  # noqa: F401 - in a skipif string
from drake_mapp.activity.pddl.reader import read_pddl
from drake_mapp.activity.pddl.sexpr import parse_sexpr
from drake_mapp.activity.pddl.types import TypeHierarchy
from drake_mapp.activity.portfolio.options import PortfolioOptions
from drake_mapp.activity.portfolio.supervisor import solve_pddl
from drake_mapp.activity.schedule import ScheduledAction

DATA = Path(__file__).resolve().parents[2] / "data" / "pddl"
VAL = shutil.which("Validate")

# (domain, problem, [(plan rows in the ORIGINAL names, valid?)]); a row: (start, action, args, duration)
CASES = {
    "action and predicate": ("clash_domain", "clash_problem", [
        ([(0, "up", ["r", "c1", "c2"], 2), ("2.01", "up", ["r", "c2", "c3"], 2), ("4.02", "paint", ["r", "c3"], 1)],
         True),
        ([(0, "up", ["r", "c1", "c3"], 2), ("2.01", "paint", ["r", "c3"], 1)], False),  # no (up c3 c1)
        ([(0, "paint", ["r", "c3"], 1)], False),
    ]),
    "action and object": ("clash_domain", "clash_object_problem", [
        ([(0, "up", ["r", "c1", "paint"], 2), ("2.01", "paint", ["r", "paint"], 1)], True),
        ([(0, "paint", ["r", "paint"], 1)], False),
    ]),
    "type of two parents": ("two_parents_domain", "two_parents_problem", [
        ([(0, "sweep", ["a1"], 1), (0, "sweep", ["box"], 1), (0, "light", ["a1"], 2)], True),
        ([(0, "sweep", ["box"], 1), (0, "light", ["a1"], 2)], False),  # a1 never swept (as a surface)
        ([(0, "sweep", ["a1"], 1), (0, "sweep", ["box"], 1), (0, "light", ["hall"], 2)], False),  # a1 not lit
    ]),
    "object of two types": ("two_types_domain", "two_types_problem", [
        ([(0, "fire-big", ["k0"], 10), ("0.01", "bake", ["p", "k0"], 6)], True),
        ([(0, "fire-small", ["k0"], 4), ("0.01", "bake", ["p", "k0"], 6)], False),  # a small firing is too short
        ([(0, "fire-small", ["k0"], 4), ("4.01", "fire-big", ["k0"], 10), ("4.02", "bake", ["p", "k0"], 6)], True),
    ]),
}


def _files(case):
    domain, problem, _ = CASES[case]
    return DATA / f"{domain}.pddl", DATA / f"{problem}.pddl"


def _rewritten_plan(pddl, rows):
    """The plan of ``rows`` (original names) on the rewritten problem."""
    back = {original: new for new, original in pddl.renamed_actions}
    problem = pddl.problem
    return TimeTriggeredPlan([
        (Fraction(str(start)),
         ActionInstance(problem.action(back.get(name, name)), [problem.object(a) for a in args]),
         Fraction(str(duration)))
        for start, name, args, duration in rows
    ])


@pytest.mark.parametrize("case", sorted(CASES))
def test_each_plan_has_the_same_verdict_on_the_rewrite_as_by_hand_and_by_val_on_the_original(case):
    domain, problem = _files(case)
    pddl = read_pddl(domain, problem)
    assert pddl.route == "rewritten" and pddl.rewrites
    for rows, expected in CASES[case][2]:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            valid, why = validate_plan(pddl.problem, _rewritten_plan(pddl, rows))
        assert valid == expected, f"{case}: UP's verdict on the rewrite {valid} ({why}) for {rows}"
        if VAL:
            schedule = [ScheduledAction(float(Fraction(str(s))), float(d), a, tuple(args)) for s, a, args, d in rows]
            val_valid, said = val_verdict(domain, problem, schedule)
            assert val_valid == expected, f"{case}: VAL on the original says {said} for {rows}"


def test_the_clashing_predicate_is_renamed_and_the_action_keeps_its_name():
    pddl = read_pddl(*_files("action and predicate"))
    assert pddl.problem.has_action("up") and pddl.problem.has_fluent("up-fluent")
    assert not pddl.problem.has_fluent("up") and pddl.renamed_actions == ()
    assert any("fluent up renamed up-fluent" in note for note in pddl.rewrites)


def test_an_action_that_shares_an_objects_name_is_renamed_and_mapped_back():
    pddl = read_pddl(*_files("action and object"))
    assert pddl.problem.has_object("paint") and not pddl.problem.has_action("paint")
    assert dict(pddl.renamed_actions) == {"paint-action": "paint"}
    assert pddl.original_action("paint-action") == "paint" and pddl.original_action("up") == "up"


def test_the_type_tree_keeps_every_membership():
    """Apart from the rewrite: the true members of each type, from the declarations read by hand."""
    types = TypeHierarchy(parse_sexpr(_files("type of two parents")[0].read_text()),
                          parse_sexpr(_files("type of two parents")[1].read_text()))
    assert types.members("place") == {"a1", "hall"} and types.members("surface") == {"a1", "box"}
    assert types.tree_parent["area"] == "surface" and types.widened() == {"place": "object"}
    types = TypeHierarchy(parse_sexpr(_files("object of two types")[0].read_text()),
                          parse_sexpr(_files("object of two types")[1].read_text()))
    assert types.objects["k0"] == ["small", "big"] and types.tree_type("k0") == "kiln"
    assert types.widened() == {"small": "kiln", "big": "kiln"}


def test_a_type_under_two_parents_on_one_chain_needs_no_facts():
    """IPC-2006 storage: `area - object` and `area - surface` (surface - object): the deeper parent says it all."""
    domain = parse_sexpr("(define (domain d) (:types surface place area - object area crate - surface))")
    types = TypeHierarchy(domain)
    assert types.redeclared and types.tree_parent["area"] == "surface" and types.widened() == {}


@pytest.mark.skipif("not engine_available('kairos')[0]", reason="up-kairos is not installed")
@pytest.mark.parametrize("case", sorted(CASES))
def test_solved_on_the_rewrite_and_written_back_in_the_original_names(case):
    domain, problem = _files(case)
    plan = solve_pddl(domain, problem, options=PortfolioOptions(engines=("kairos",), time_budget_s=20))
    assert plan.status.ok, plan
    declared = {"clash_domain": {"up", "paint"}, "two_parents_domain": {"sweep", "light"},
                "two_types_domain": {"fire-small", "fire-big", "bake"}}[CASES[case][0]]
    assert {row.action for row in plan.schedule} <= declared
    if VAL:
        valid, said = val_verdict(domain, problem, plan.schedule)
        assert valid, said


def test_an_object_that_is_also_a_domain_constant_is_declared_once(tmp_path):
    """IPC-2004's compiled domains declare satellite0 among the domain's constants and the problem's objects."""
    domain = tmp_path / "domain.pddl"
    problem = tmp_path / "problem.pddl"
    domain.write_text("(define (domain d) (:requirements :typing) (:types kiln) (:constants k - kiln)"
                      " (:predicates (hot ?k - kiln)) (:action heat :parameters (?k - kiln) :effect (hot ?k)))")
    problem.write_text("(define (problem p) (:domain d) (:objects k - kiln) (:init) (:goal (hot k)))")
    pddl = read_pddl(domain, problem)
    assert pddl.route == "rewritten" and any("also the domain's constants: k" in note for note in pddl.rewrites)
    assert [o.name for o in pddl.problem.all_objects] == ["k"]
    plan = SequentialPlan([ActionInstance(pddl.problem.action("heat"), [pddl.problem.object("k")])])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert validate_plan(pddl.problem, plan)[0]
