"""Reading IPC-style PDDL: each rewrite on its own, then read, solved and validated end to end.

The PDDL files in tests/data/pddl were written for these tests; each uses one construct UP 1.3's reader
refuses (an `either` type; `?duration` in the effect of a recharge-to-full action). Plans are judged
by UP's validator on the rewritten problem and, apart from it, by a replay written here from the
original domain's text (energy, links, docks), which shares no code with the rewrite.
"""

from __future__ import annotations

import warnings
from fractions import Fraction
from pathlib import Path

import pytest
import unified_planning.shortcuts as up_shortcuts
from unified_planning.plans import ActionInstance, TimeTriggeredPlan

from drake_mapp.activity.engines.checks import overlapping_instances
from drake_mapp.activity.engines.registry import engine_available, validate_plan  # noqa: F401 - in a skipif string
from drake_mapp.activity.pddl.reader import PddlInputError, format_sexpr, parse_sexpr, read_pddl, rewrite_pddl
from drake_mapp.activity.portfolio.options import PortfolioOptions
from drake_mapp.activity.portfolio.supervisor import solve_pddl

DATA = Path(__file__).resolve().parents[2] / "data" / "pddl"
# A condition written as a string is evaluated when the test is set up: engine_available builds UP's engine
# factory, which imports every engine package (ConfigSpace and scipy.stats with them), and evaluated while the
# modules were collected it cost every test process 2.4 s of CPU.
KAIROS = pytest.mark.skipif("not engine_available('kairos')[0]", reason="up-kairos is not installed")


def _plan(problem, rows):
    """A TimeTriggeredPlan from (start, action, args, duration) rows, in exact fractions."""
    return TimeTriggeredPlan(
        [
            (Fraction(start), ActionInstance(problem.action(name), [problem.object(a) for a in args]), Fraction(d))
            for start, name, args, d in rows
        ]
    )


def _valid(problem, plan) -> bool:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return validate_plan(problem, plan)[0]


# --- the S-expressions and each rewrite on its own -------------------------------------------


def test_sexpr_round_trip_keeps_the_structure_and_drops_comments():
    text = "(define (domain d) ; a comment\n (:types a b - object) (:predicates (p ?x - a)))"
    tree = parse_sexpr(text)
    assert tree == [
        "define", ["domain", "d"], [":types", "a", "b", "-", "object"], [":predicates", ["p", "?x", "-", "a"]]
    ]
    assert parse_sexpr(format_sexpr(tree)) == tree
    with pytest.raises(PddlInputError, match="never closed"):
        parse_sexpr("(define (domain d)")


def test_either_in_a_predicate_is_widened_to_the_common_supertype_and_nothing_else_changes():
    domain, problem, notes, captured = rewrite_pddl(
        (DATA / "either_domain.pddl").read_text(), (DATA / "either_problem.pddl").read_text()
    )
    tree = parse_sexpr(domain)
    predicates = next(s for s in tree if isinstance(s, list) and s[0] == ":predicates")
    at = next(p for p in predicates[1:] if p[0] == "at")
    assert at == ["at", "?x", "-", "object", "?c", "-", "city"]  # person, aircraft, crate meet only at object
    checked = next(p for p in predicates[1:] if p[0] == "checked")
    assert checked[1:] == ["?x", "-", "object"]
    assert not captured and any("predicate at" in n for n in notes)
    # the action with an either parameter gets a static type test, true of exactly the right objects
    init = next(s for s in parse_sexpr(problem) if isinstance(s, list) and s[0] == ":init")
    facts = {tuple(f) for f in init[1:] if f[0].startswith("is-a-")}
    assert facts == {("is-a-person", "ann"), ("is-a-crate", "box")}


def test_either_parameter_admits_exactly_its_types():
    """`check` may take a person or a crate; the rewritten problem must still refuse the aircraft."""
    read = read_pddl(DATA / "either_domain.pddl", DATA / "either_problem.pddl")
    assert read.route == "rewritten"
    problem = read.problem
    assert _valid(problem, _plan(problem, [(0, "check", ["box", "south"], 1), (0, "check", ["ann", "north"], 1),
                                            (2, "board", ["ann", "plane", "north"], 1),
                                            (3, "fly", ["plane", "north", "south"], Fraction(7, 3)),
                                            (Fraction(16, 3), "debark", ["ann", "plane", "south"], 1)]))
    # the same plan that also checks the aircraft: a type error in the original, refused here too
    assert not _valid(problem, _plan(problem, [(0, "check", ["box", "south"], 1), (0, "check", ["ann", "north"], 1),
                                                (0, "check", ["plane", "north"], 1),
                                                (2, "board", ["ann", "plane", "north"], 1),
                                                (3, "fly", ["plane", "north", "south"], Fraction(7, 3)),
                                                (Fraction(16, 3), "debark", ["ann", "plane", "south"], 1)]))


def test_duration_in_an_effect_is_stored_at_start_when_the_value_can_change():
    domain, _, notes, captured = rewrite_pddl(
        (DATA / "recharge_domain.pddl").read_text(), (DATA / "recharge_problem.pddl").read_text()
    )
    assert captured == ("recharge",)
    tree = parse_sexpr(domain)
    recharge = next(s for s in tree if isinstance(s, list) and s[:2] == [":durative-action", "recharge"])
    effect = recharge[recharge.index(":effect") + 1]
    assert "?duration" not in format_sexpr(effect, 1)
    assert ["at", "start", ["assign", ["duration-of-recharge", "?d", "?s"],
                            ["/", ["-", ["capacity", "?d"], ["energy", "?d"]], ["charge-rate", "?d"]]]] in effect
    functions = next(s for s in tree if isinstance(s, list) and s[0] == ":functions")
    assert ["duration-of-recharge", "?d", "-", "drone", "?s", "-", "site"] in functions


def test_duration_of_static_value_is_substituted_and_bounded_duration_is_refused():
    domain = """(define (domain d) (:requirements :durative-actions :fluents)
      (:predicates (done)) (:functions (t) (x))
      (:durative-action a :parameters () :duration (= ?duration (t))
        :condition (at end (>= (x) ?duration)) :effect (at end (increase (x) ?duration))))"""
    problem = "(define (problem p) (:domain d) (:init (= (t) 2) (= (x) 5)) (:goal (>= (x) 7)))"
    new_domain, _, notes, captured = rewrite_pddl(domain, problem)
    assert not captured  # (t) is changed by no action, so reading it at the end gives the start's value
    assert "(increase (x) (t))" in new_domain and "(>= (x) (t))" in new_domain
    bounded = domain.replace("(= ?duration (t))", "(and (>= ?duration 1) (<= ?duration 3))")
    with pytest.raises(PddlInputError, match="planner-chosen duration"):
        rewrite_pddl(bounded, problem)


def test_what_ups_reader_handles_goes_as_is(tmp_path):
    """Duration inequalities and :numeric-fluents without ?duration in the body need no rewrite."""
    domain = """(define (domain d) (:requirements :durative-actions :numeric-fluents :duration-inequalities)
      (:predicates (done)) (:functions (x))
      (:durative-action a :parameters () :duration (and (>= ?duration 1) (<= ?duration 3))
        :condition (at start (>= (x) 0)) :effect (at end (done))))"""
    problem = "(define (problem p) (:domain d) (:init (= (x) 1)) (:goal (done)) (:metric minimize (total-time)))"
    (tmp_path / "d.pddl").write_text(domain)
    (tmp_path / "p.pddl").write_text(problem)
    read = read_pddl(tmp_path / "d.pddl", tmp_path / "p.pddl")
    assert read.route == "as-is" and read.rewrites == ()


def test_a_metric_mixing_total_time_and_fluents_is_dropped_and_said():
    domain = (DATA / "either_domain.pddl").read_text()
    problem = (DATA / "either_problem.pddl").read_text().replace(
        "(:metric minimize (total-time))", "(:metric minimize (+ (* 4 (total-time)) (* 0.5 (speed plane))))"
    )
    _, new_problem, notes, _ = rewrite_pddl(domain, problem)
    assert ":metric" not in new_problem
    assert any("metric" in n and "dropped" in n for n in notes)


def test_stored_durations_come_with_a_planning_variant_that_reads_them_at_the_end():
    read = read_pddl(DATA / "recharge_domain.pddl", DATA / "recharge_problem.pddl")
    assert read.captured_actions == ("recharge",)
    assert "duration-of-recharge" in {f.name for f in read.problem.fluents}
    assert "duration-of-recharge" not in {f.name for f in read.planning_variant.fluents}
    exact = read_pddl(DATA / "either_domain.pddl", DATA / "either_problem.pddl")
    assert exact.planning_variant is None  # nothing stored: engines get the exact rewrite itself


def test_overlapping_equal_instances_of_a_stored_duration_are_found():
    read = read_pddl(DATA / "recharge_domain.pddl", DATA / "recharge_problem.pddl")
    plan = _plan(read.problem, [(0, "recharge", ["d1", "base"], Fraction(7, 3)), (1, "recharge", ["d1", "base"], 2)])
    assert overlapping_instances(plan, read.captured_actions) == ["recharge(d1, base)"]
    apart = _plan(read.problem, [(0, "recharge", ["d1", "base"], Fraction(7, 3)), (3, "recharge", ["d1", "base"], 2)])
    assert overlapping_instances(apart, read.captured_actions) == []


def test_an_unreadable_pair_names_the_reader_error(tmp_path):
    (tmp_path / "d.pddl").write_text("(define (domain d) (:predicates (p)) (:action a :parameters () :effect (q)))")
    (tmp_path / "p.pddl").write_text("(define (problem p) (:domain d) (:init) (:goal (p)))")
    with pytest.raises(PddlInputError, match="UP's PDDL reader cannot read it"):
        read_pddl(tmp_path / "d.pddl", tmp_path / "p.pddl")


# --- read, solved, validated -----------------------------------------------------------------


def _replay_courier(schedule) -> list[str]:
    """An independent replay of the courier domain as its PDDL text says (energy read at each start)."""
    energy, capacity, rate, hop = Fraction(3), Fraction(10), Fraction(3), Fraction(3)
    links = {("base", "a"), ("a", "base"), ("base", "b"), ("b", "base")}
    where, visited, problems, busy_until = "base", set(), [], Fraction(0)
    for row in sorted(schedule, key=lambda r: r.start):
        start, duration = Fraction(row.start).limit_denominator(10**6), Fraction(row.duration).limit_denominator(10**6)
        if start < busy_until - Fraction(1, 10**5):
            problems.append(f"{row.action} at {row.start} overlaps the previous action of the one drone")
        if row.action == "fly":
            _, origin, target = row.parameters
            if origin != where or (origin, target) not in links or energy < hop:
                problems.append(f"fly {origin}->{target} at {row.start}: at {where}, energy {energy}")
            energy -= hop
            where = target
            visited.add(target)
            if abs(duration - 4) > Fraction(1, 10**5):
                problems.append(f"fly lasts {row.duration}, not 4")
        elif row.action == "recharge":
            if where != "base" or energy >= capacity:
                problems.append(f"recharge at {where} with energy {energy}")
            expected = (capacity - energy) / rate
            if abs(duration - expected) > Fraction(1, 10**5):
                problems.append(f"recharge lasts {row.duration}, not {float(expected)}")
            energy += duration * rate  # the original effect: (* ?duration (charge-rate ?d))
        busy_until = start + duration
    if not {"a", "b"} <= visited:
        problems.append(f"goal not reached: visited {sorted(visited)}")
    return problems


@KAIROS
def test_recharge_to_full_with_duration_in_its_effect_is_read_solved_and_validated():
    plan = solve_pddl(
        DATA / "recharge_domain.pddl",
        DATA / "recharge_problem.pddl",
        options=PortfolioOptions(engines=("kairos",), time_budget_s=8),
    )
    assert plan.ok, [r.message for r in plan.reports]
    assert "up_time_triggered_validator" in plan.reports[0].message  # the validator that accepted it
    assert [r.action for r in plan.schedule].count("recharge") >= 1  # 3 energy cannot fly base-a-base-b
    assert _replay_courier(plan.schedule) == []


@KAIROS
def test_either_types_are_read_solved_and_validated():
    plan = solve_pddl(
        DATA / "either_domain.pddl",
        DATA / "either_problem.pddl",
        options=PortfolioOptions(engines=("kairos",), time_budget_s=8),
    )
    assert plan.ok, [r.message for r in plan.reports]
    done = {(r.action, r.parameters) for r in plan.schedule}
    assert ("check", ("box", "south")) in done and ("debark", ("ann", "plane", "south")) in done
    assert all(r.parameters[0] != "plane" for r in plan.schedule if r.action == "check")
    # judged again, apart from the portfolio, on a freshly read problem
    read = read_pddl(DATA / "either_domain.pddl", DATA / "either_problem.pddl")
    again = _plan(read.problem, [(Fraction(r.start).limit_denominator(10**6), r.action, list(r.parameters),
                                  Fraction(r.duration).limit_denominator(10**6)) for r in plan.schedule])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with up_shortcuts.PlanValidator(name="up_time_triggered_validator") as validator:
            assert validator.validate(read.problem, again).status.name == "VALID"


@KAIROS
def test_solve_pddl_command_prints_the_route_and_the_verdicts(capsys):
    from drake_mapp.cli import main

    code = main(["solve-pddl", str(DATA / "recharge_domain.pddl"), str(DATA / "recharge_problem.pddl"),
                 "--planner", "kairos", "--time", "8"])
    out = capsys.readouterr().out
    assert code == 0, out
    assert "read: rewritten" in out and "rewrite: action recharge" in out
    assert "valid by up_time_triggered_validator" in out
    assert "VAL:" in out  # its verdict, or where VAL comes from when it is not on PATH
    assert "(recharge d1 base)" in out


def test_solve_pddl_command_refuses_what_cannot_be_read(tmp_path, capsys):
    from drake_mapp.cli import main

    domain = (DATA / "recharge_domain.pddl").read_text().replace(
        "(= ?duration (/ (- (capacity ?d) (energy ?d)) (charge-rate ?d)))", "(<= ?duration 5)"
    )
    (tmp_path / "d.pddl").write_text(domain)
    code = main(["solve-pddl", str(tmp_path / "d.pddl"), str(DATA / "recharge_problem.pddl"), "--time", "2"])
    err = capsys.readouterr().err
    assert code == 2
    assert "action recharge" in err and "planner-chosen duration" in err and "Traceback" not in err
