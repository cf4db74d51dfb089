"""The status vocabulary: every vocabulary's words are distinct, round-trip through JSON and call some but not
all outcomes ok; a result is ok exactly when its status is; the enums still compare, print and serialise as
their words, and a word outside a vocabulary fails where the result is built."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from drake_mapp import status
from drake_mapp.activity.engines.registry import EngineReport
from drake_mapp.activity.fleet.bound import FleetBound
from drake_mapp.activity.schedule import ActivityPlan
from drake_mapp.flight.limits import LimitCheck, Retiming
from drake_mapp.status import (
    ActivityStatus,
    BoundStatus,
    EngineStatus,
    MissionStatus,
    PathStatus,
    RetimingStatus,
    SeparationStatus,
    SimulationStatus,
)
from drake_mapp.trajectory.common import BezierSegment, SmoothPath

VOCABULARIES = [getattr(status, name) for name in status.__all__ if name != "Status"]


@pytest.mark.parametrize("vocabulary", VOCABULARIES, ids=lambda vocabulary: vocabulary.__name__)
def test_every_vocabulary_has_words_that_round_trip_and_says_ok_of_some_but_not_all(vocabulary):
    assert issubclass(vocabulary, status.Status)
    words = [member.value for member in vocabulary]
    assert len(set(words)) == len(words) and all(re.fullmatch(r"[a-z][a-z_-]*", word) for word in words), words
    for member in vocabulary:
        assert vocabulary(member.value) is member and json.loads(json.dumps(member)) == member.value
        assert isinstance(member.ok, bool)  # each vocabulary says what ok means (the base class raises)
    oks = {member.ok for member in vocabulary}
    if len(vocabulary) == 1:  # a stage that ends with this status or raises (GraphStatus): its one word is ok
        assert oks == {True}, f"{vocabulary.__name__}: its only word is not ok"
    else:
        assert oks == {True, False}, f"{vocabulary.__name__}: ok of all or none"


def test_a_result_is_ok_exactly_when_its_status_is():
    for word in ActivityStatus:
        assert ActivityPlan(status=word, schedule=(), makespan=1.0, engine="x").ok is word.ok
    segment = BezierSegment(1.0, np.zeros((2, 2)))
    for word in PathStatus:
        assert SmoothPath("hand", word.value, (segment,), "-", 0.0).ok is word.ok
    # a path with no segment is not ok, whatever its word
    assert not SmoothPath("hand", "optimal", (), "-", 0.0).ok
    check = LimitCheck(vehicle="quad0", model="point", duration_s=1.0, samples=2, measures=())
    for word in RetimingStatus:
        assert Retiming(word.value, "quad0", 1.0, 1.0, 1.0, check, "", "").ok is word.ok


def test_statuses_compare_print_and_serialise_as_their_words():
    word = ActivityStatus("optimal")
    assert word == "optimal" and word in ("optimal", "solved") and f"{word:>8}" == " optimal"
    assert str(word) == "optimal" and json.dumps({"status": word}) == '{"status": "optimal"}'
    assert {MissionStatus.CONSISTENT: 1}["consistent"] == 1


def test_a_word_outside_the_vocabulary_fails_where_it_is_written():
    with pytest.raises(ValueError, match="optimum"):
        ActivityPlan(status="optimum", schedule=(), makespan=1.0, engine="x")
    with pytest.raises(ValueError):
        SmoothPath("hand", "done", (), "-", 0.0)
    report = EngineReport("up-x", "memout", 1.0, message="ran out")
    assert report.status is EngineStatus.ERROR and "memout" in report.message and "ran out" in report.message


def test_the_flight_stages_refuse_words_outside_their_vocabulary():
    check = LimitCheck(vehicle="quad0", model="point", duration_s=1.0, samples=2, measures=())
    with pytest.raises(ValueError, match="slow"):
        Retiming("slow", "quad0", 1.0, 1.0, 1.0, check, "", "")
    assert json.dumps([SeparationStatus.CONFLICTS, SimulationStatus.TOO_CLOSE]) == '["conflicts", "too_close"]'


def test_a_fleet_bound_holds_its_status_in_the_vocabulary():
    proven = FleetBound("proven", 12.0, (0, 1), 2, True, 0.1)
    assert proven.status is BoundStatus.PROVEN and proven.status.ok and proven.status == "proven"
    assert not FleetBound("unsolved", 0.0, None, 0, False, 0.1).status.ok
    assert json.dumps({"status": proven.status}) == '{"status": "proven"}'
    with pytest.raises(ValueError, match="holds"):
        FleetBound("holds", 1.0, None, 0, False, 0.0)


def _string_status_comparisons(source: str) -> list[int]:
    """Lines where a ``.status`` (or ``status``) is compared with a string literal (or a tuple/set of them)."""
    import ast

    def is_status(node) -> bool:
        return (isinstance(node, ast.Attribute) and node.attr == "status") or (
            isinstance(node, ast.Name) and node.id == "status")

    def is_words(node) -> bool:
        if isinstance(node, ast.Constant):
            return isinstance(node.value, str)
        return isinstance(node, (ast.Tuple, ast.Set, ast.List)) and any(is_words(e) for e in node.elts)

    found = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Compare):
            sides = [node.left, *node.comparators]
            if any(is_status(s) for s in sides) and any(is_words(s) for s in sides):
                found.append(node.lineno)
    return found


def test_the_package_compares_statuses_as_members_not_words():
    from pathlib import Path

    import drake_mapp

    assert _string_status_comparisons("if plan.status == 'optimal': pass") == [1]  # the check sees one
    assert _string_status_comparisons("if plan.status in ('a', 'b'): pass") == [1]
    assert _string_status_comparisons("if plan.status == ActivityStatus.OPTIMAL: pass") == []
    root = Path(drake_mapp.__file__).parent
    offenders = {str(path.relative_to(root)): lines for path in sorted(root.rglob("*.py"))
                 if (lines := _string_status_comparisons(path.read_text(encoding="utf-8")))}
    assert not offenders, f"status compared with a word (use the vocabulary's member): {offenders}"
