"""The portfolio's planning models: built only for the engines that run, once per model variant."""

from __future__ import annotations

from pathlib import Path

import pytest

from drake_mapp.activity.engines.registry import EngineStatus
from drake_mapp.activity.exact.search import optimal_single_vehicle_plan
from drake_mapp.activity.model import problem
from drake_mapp.activity.portfolio import supervisor
from drake_mapp.activity.portfolio.options import PortfolioOptions
from drake_mapp.exceptions import InfeasibleMission
from drake_mapp.scenario import load_scenario
from drake_mapp.scenario.examples import example_path
from drake_mapp.status import ActivityStatus
from drake_mapp.testing.builders import PAPER_LENGTHS
from drake_mapp.testing.oracles import schedule_faults


@pytest.fixture(scope="module")
def paper():
    return load_scenario(example_path("paper_delivery"))


@pytest.fixture
def builds(monkeypatch):
    """The model variants the portfolio builds, in order."""
    seen = []

    def counted(*args, options=None, **kwargs):
        seen.append(options)
        return problem.build_mission_model(*args, options=options, **kwargs)

    monkeypatch.setattr(supervisor, "build_mission_model", counted)
    return seen


def test_an_exact_proof_builds_one_model_and_no_model_for_the_engines_left_unrun(paper, builds):
    # the default portfolio: the exact search proves the paper mission's optimum, so Kairos and Tamer never run
    plan = supervisor.plan_activities(paper, PAPER_LENGTHS, options=PortfolioOptions(time_budget_s=5.0))
    assert plan.status.ok
    assert not (faults := schedule_faults(paper, plan.schedule, PAPER_LENGTHS)), faults
    optimum = optimal_single_vehicle_plan(paper, PAPER_LENGTHS).makespan
    # the portfolio's exact search keeps 0.001 s between actions
    assert optimum - 1e-6 <= plan.makespan <= optimum + 0.001 * len(plan.schedule)
    assert [r.status for r in plan.reports if r.engine in ("kairos", "tamer")] == ["not-run", "not-run"]
    assert len(builds) == 1


def test_engines_reading_the_same_variant_share_one_model(paper, builds):
    # the exact search and Kairos read the same variant: one build serves both when Kairos must run too
    options = PortfolioOptions(engines=("reference", "kairos"), time_budget_s=1.0, stop_when_optimal=False)
    plan = supervisor.plan_activities(paper, PAPER_LENGTHS, options=options)
    assert plan.status.ok and not schedule_faults(paper, plan.schedule, PAPER_LENGTHS)
    assert {r.engine for r in plan.reports} == {"reference", "kairos"}
    assert len(builds) == 1


def test_an_infeasible_mission_is_refused_before_any_model_is_built(paper, builds):
    cut = {pair: length for pair, length in PAPER_LENGTHS.items() if "e" not in pair}  # no route to e's package
    with pytest.raises(InfeasibleMission):
        supervisor.plan_activities(paper, cut, options=PortfolioOptions(time_budget_s=2.0))
    assert builds == []


def test_solve_pddl_says_the_in_process_engines_need_a_scenario_and_calls_no_plan_found():
    """The exact search and the fleet optimiser plan scenarios, not PDDL: each gets its own report, in the order
    the catalogue lists them, and with no engine left the result is unsolved, never infeasible."""
    data = Path(__file__).resolve().parents[2] / "data" / "pddl"
    plan = supervisor.solve_pddl(data / "either_domain.pddl", data / "either_problem.pddl",
                                 options=PortfolioOptions(engines=("fleet", "reference"), time_budget_s=5))
    assert [(r.engine, r.status) for r in plan.reports] == [
        ("reference", EngineStatus.UNSUPPORTED), ("fleet", EngineStatus.UNSUPPORTED)]
    assert all("needs a scenario" in r.message for r in plan.reports)
    assert plan.status is ActivityStatus.UNSOLVED and plan.schedule == ()
