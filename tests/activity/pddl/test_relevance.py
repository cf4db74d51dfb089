"""Relevance pruning (drake_mapp.activity.pddl.relevance) on a small domain shaped like IPC temporal-machine-shop.

tests/data/pddl/kiln_pairs_*.pddl: a 10 s firing gives (ready k0) over its interval only, so bakes and the
firing of a pair happen during it (required concurrency); join and fire-pair exist for all 16 pairs of 4
pieces while the goal names 2; glaze needs glazer-on, which only an unreachable switch-on makes; crack makes
false what join needs, mend undoes it (p3 starts cracked). The kept actions are compared with an independent
analysis written here from the PDDL text, and the equivalence is checked on plans: a valid plan full of
irrelevant actions stays valid (on the original and on the pruned problem) once they are dropped, and the
pruned problem's own plan, mapped back, is valid on the original (VAL too when on PATH).
"""

from __future__ import annotations

import shutil
from fractions import Fraction
from pathlib import Path

import pytest
from unified_planning.plans import ActionInstance, TimeTriggeredPlan

from drake_mapp.activity.engines.checks import val_verdict
from drake_mapp.activity.engines.registry import engine_available, validate_plan  # noqa: F401 - in a skipif string
from drake_mapp.activity.pddl.reader import read_pddl
from drake_mapp.activity.pddl.relevance import prune_problem
from drake_mapp.activity.portfolio.options import PortfolioOptions
from drake_mapp.activity.portfolio.supervisor import solve_pddl
from drake_mapp.activity.schedule import ScheduledAction

DATA = Path(__file__).resolve().parents[2] / "data" / "pddl"
DOMAIN, PROBLEM = DATA / "kiln_pairs_domain.pddl", DATA / "kiln_pairs_problem.pddl"
VAL = shutil.which("Validate")
PIECES, KILN = ("p0", "p1", "p2", "p3"), "k0"


def _ground_table() -> dict:
    """Every ground action of kiln_pairs as (what it needs, what it makes), literals (atom, value), from the text."""
    ready = ("ready", KILN)
    table = {("fire", (KILN,)): ({(("energy",), True)}, {(ready, True), (ready, False)}),
             ("switch-on", ()): ({(("plugged",), True)}, {(("glazer-on",), True)})}
    for p in PIECES:
        table["bake", (p, KILN)] = ({(ready, True)}, {(("baked", p), True)})
        table["glaze", (p,)] = ({(("glazer-on",), True)}, {(("baked", p), True)})
        table["crack", (p,)] = ({(("energy",), True)}, {(("cracked", p), True)})
        table["mend", (p,)] = ({(("energy",), True)}, {(("cracked", p), False)})
        for q in PIECES:
            table["join", (p, q)] = ({(("baked", p), True), (("baked", q), True), (("cracked", p), False),
                                      (("cracked", q), False)}, {(("joined", p, q), True)})
            table["fire-pair", (p, q, KILN)] = ({(ready, True), (("joined", p, q), True)}, {(("fired", p, q), True)})
    return table


def _expected_kept(goal: set) -> set:
    """Reachable (delete-relaxed, closed world) and relevant to ``goal``: a plain fixpoint over the table."""
    table = _ground_table()
    initial = {("energy",), ("cracked", "p3")}
    atoms = {atom for needs, makes in table.values() for atom, _ in needs | makes}
    known = {(a, True) for a in initial} | {(a, False) for a in atoms - initial}
    reachable: set = set()
    while True:
        new = {name for name, (needs, _) in table.items() if name not in reachable and needs <= known}
        if not new:
            break
        reachable |= new
        known |= set().union(*(table[n][1] for n in new))
    relevant_literals, relevant = set(goal), set()
    while True:
        new = {name for name, (_, makes) in table.items() if name not in relevant and makes & relevant_literals}
        if not new:
            break
        relevant |= new
        relevant_literals |= set().union(*(table[n][0] for n in new))
    return reachable & relevant


def _plan(problem, rows) -> TimeTriggeredPlan:
    def instance(action, args):
        return ActionInstance(problem.action(action), [problem.object(x) for x in args])

    return TimeTriggeredPlan([(Fraction(str(s)), instance(a, args), Fraction(str(d))) for s, a, args, d in rows])


# a valid plan of the original with irrelevant actions: crack p1 after its join began, join and fire (p1 p0)
FULL_PLAN = [
    (0, "fire", [KILN], 10),
    *[("0.01", "bake", [p, KILN], 4) for p in PIECES],
    ("0.01", "mend", ["p3"], 1),
    ("4.02", "join", ["p0", "p1"], 1), ("4.02", "join", ["p2", "p3"], 1), ("4.02", "join", ["p1", "p0"], 1),
    ("4.5", "crack", ["p1"], 1),
    ("5.03", "fire-pair", ["p0", "p1", KILN], 2), ("5.03", "fire-pair", ["p2", "p3", KILN], 2),
    ("5.03", "fire-pair", ["p1", "p0", KILN], 2),
]


def _schedule(rows):
    return tuple(ScheduledAction(float(Fraction(str(s))), float(d), a, tuple(args)) for s, a, args, d in rows)


@pytest.fixture(scope="module")
def read():
    return read_pddl(DOMAIN, PROBLEM)


def test_kept_actions_are_the_reachable_relevant_ones(read):
    pruned, note = read.grounded
    assert pruned is not None, note
    expected = _expected_kept({(("fired", "p0", "p1"), True), (("fired", "p2", "p3"), True)})
    assert set(pruned.kept_actions) == expected
    assert ("mend", ("p3",)) in expected and not any(name in ("glaze", "crack") for name, _ in expected)
    assert (pruned.stats.choices, pruned.stats.kept) == (len(_ground_table()), len(expected))
    assert len(pruned.problem.actions) == len(expected) and all(not a.parameters for a in pruned.problem.actions)


def test_a_valid_plan_stays_valid_without_its_pruned_actions(read):
    pruned, _ = read.grounded
    kept = set(pruned.kept_actions)
    full = _plan(read.problem, FULL_PLAN)
    assert validate_plan(read.problem, full)[0]
    rows = [row for row in FULL_PLAN if (row[1], tuple(row[2])) in kept]
    assert len(rows) < len(FULL_PLAN)
    assert validate_plan(read.problem, _plan(read.problem, rows))[0]
    ground = {}  # the same rows as the pruned problem's ground actions
    for action in pruned.problem.actions:
        lifted = pruned.map_back(ActionInstance(action))
        ground[lifted.action.name, tuple(str(p) for p in lifted.actual_parameters)] = action
    on_pruned = TimeTriggeredPlan([(Fraction(str(s)), ActionInstance(ground[a, tuple(args)]), Fraction(str(d)))
                                   for s, a, args, d in rows])
    assert validate_plan(pruned.problem, on_pruned)[0]
    assert pruned.lifted_plan(on_pruned).timed_actions[0][1].action is read.problem.action("fire")
    # the kept deleter is needed: without mend p3, join p2 p3 starts on a cracked piece
    without_mend = [row for row in rows if row[1] != "mend"]
    assert not validate_plan(read.problem, _plan(read.problem, without_mend))[0]
    if VAL:
        assert val_verdict(DOMAIN, PROBLEM, _schedule(FULL_PLAN))[0]
        assert val_verdict(DOMAIN, PROBLEM, _schedule(rows))[0]
        assert not val_verdict(DOMAIN, PROBLEM, _schedule(without_mend))[0]


def test_not_grounded_when_most_actions_are_relevant(tmp_path):
    every_pair = " ".join(f"(fired {p} {q})" for p in PIECES for q in PIECES)
    problem = tmp_path / "all_pairs.pddl"
    problem.write_text(PROBLEM.read_text().replace("(and (fired p0 p1) (fired p2 p3))", f"(and {every_pair})"))
    pruned, note = prune_problem(read_pddl(DOMAIN, problem).problem)
    # kept: fire, 4 bakes, 4 mends, 16 joins, 16 fire-pairs
    assert pruned is None and note.startswith("not grounded: 41 of its 50 ground actions are relevant and reachable")


def test_quantified_effects_are_not_grounded(tmp_path):
    domain = tmp_path / "forall_domain.pddl"
    domain.write_text(DOMAIN.read_text().replace(
        ":effect (at end (cracked ?p)))", ":effect (at end (forall (?q - piece) (cracked ?q))))").replace(
        ":negative-preconditions", ":negative-preconditions :conditional-effects :universal-preconditions"))
    pruned, note = prune_problem(read_pddl(domain, PROBLEM).problem)
    assert pruned is None and "quantified effects" in note


@pytest.mark.skipif("not engine_available('aries')[0]", reason="up-aries is not installed")
def test_solved_on_the_pruned_problem_and_valid_on_the_original(read):
    result = solve_pddl(DOMAIN, PROBLEM, options=PortfolioOptions(engines=("aries",), time_budget_s=20), pddl=read)
    assert result.ok, result.reports
    kept = set(read.grounded[0].kept_actions)
    assert all((row.action, row.parameters) in kept for row in result.schedule)
    rows = [(Fraction(row.start).limit_denominator(10**6), row.action, list(row.parameters),
             Fraction(row.duration).limit_denominator(10**6)) for row in result.schedule]
    assert validate_plan(read.problem, _plan(read.problem, rows))[0]  # the original actions, not the ground ones
    assert result.makespan >= 10 - 1e-9  # everything happens within one firing of 10 s
    if VAL:
        assert val_verdict(DOMAIN, PROBLEM, result.schedule)[0]
