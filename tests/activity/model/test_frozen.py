"""The frozen problem: the mission model's UP problem keeps the kind UP computes, and refuses every change."""

from __future__ import annotations

import pickle

import pytest
import unified_planning.model as upm
from unified_planning.model import Problem

from drake_mapp.activity.model.frozen import (
    CHANGING_PROPERTIES,
    FrozenProblem,
    FrozenProblemError,
    changing_methods,
)
from drake_mapp.activity.model.options import MissionModelOptions
from drake_mapp.activity.model.problem import build_mission_model
from drake_mapp.scenario import load_scenario
from drake_mapp.scenario.examples import example_path
from drake_mapp.testing.builders import PAPER_LENGTHS, tiny_mission

VARIANTS = [
    MissionModelOptions(),
    MissionModelOptions(integer_units=True, durations="table", recharge="fixed"),
    MissionModelOptions(durations="expression", stations="fluent", recharge="full"),
]


@pytest.fixture(scope="module")
def models():
    """The paper mission in three of the engines' variants, and two vehicles sharing a one-vehicle station."""
    paper = load_scenario(example_path("paper_delivery"))
    fleet, lengths = tiny_mission(3, vehicles=2, station_capacity=1)
    return [build_mission_model(paper, PAPER_LENGTHS, options=options) for options in VARIANTS] + [
        build_mission_model(fleet, lengths, diagnose=False)]


def test_the_kept_kind_is_the_kind_up_computes_on_a_clone(models):
    for model in models:
        problem = model.problem
        assert isinstance(problem, FrozenProblem) and problem.frozen
        clone = problem.clone()
        assert type(clone) is Problem  # UP's own, so UP's compilers may change it
        recomputed = Problem.kind.fget(problem)  # UP's computation, on the frozen problem itself
        assert problem.kind == recomputed == clone.kind
        assert problem.kind.features == recomputed.features  # equal kinds, and the same features exactly
    assert len({frozenset(m.problem.kind.features) for m in models}) > 1  # the variants' kinds differ


def test_a_caller_changing_its_kind_changes_nothing_kept(models):
    problem = models[0].problem
    kind = problem.kind
    before = set(kind.features)
    kind.set_time("DISCRETE_TIME")
    assert "DISCRETE_TIME" not in before and "DISCRETE_TIME" in kind.features
    assert set(problem.kind.features) == before


def test_every_change_is_refused_once_frozen_and_allowed_before(models):
    problem = models[0].problem
    fluent = next(iter(problem.fluents))
    names = changing_methods()
    # the methods UP 1.3 has; a UP release adding one is wrapped too, since the list is read from Problem
    assert {"add_action", "add_goal", "set_initial_value", "clear_goals", "add_quality_metric"} <= set(names)
    for name in names:
        with pytest.raises(FrozenProblemError, match="frozen"):
            getattr(problem, name)()  # refused before UP even reads the arguments
    for name in CHANGING_PROPERTIES:
        with pytest.raises(FrozenProblemError, match=name):
            setattr(problem, name, getattr(problem, name))
    assert fluent in problem.fluents and problem.frozen

    # not frozen yet, the same methods change the problem as UP's do
    open_problem = FrozenProblem("open", environment=problem.environment)
    open_problem.add_fluent(fluent, default_initial_value=False)
    open_problem.add_quality_metric(upm.metrics.MinimizeMakespan())
    open_problem.name = "renamed"
    assert open_problem.name == "renamed" and not open_problem.frozen
    assert open_problem.kind.has_quality_metrics()
    assert open_problem.freeze().kind == Problem.kind.fget(open_problem)


def test_a_frozen_problem_pickles_frozen_with_its_kind(models):
    problem = models[0].problem
    copy = pickle.loads(pickle.dumps(problem))
    assert copy.frozen and copy.kind == problem.kind
    with pytest.raises(FrozenProblemError):
        copy.clear_goals()
