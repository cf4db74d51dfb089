"""The engine portfolio: validated plans on the paper mission, several vehicles, unavailable and hung engines."""

from __future__ import annotations

import dataclasses
import os
import time
from pathlib import Path

import numpy as np
import pytest
from unified_planning.engines import Engine
from unified_planning.engines.mixins.oneshot_planner import OneshotPlannerMixin

from drake_mapp.activity.engines import registry as engines
from drake_mapp.activity.engines.registry import EngineSpec
from drake_mapp.activity.exact.search import optimal_single_vehicle_plan
from drake_mapp.activity.model.problem import MissionModelOptions, build_mission_model
from drake_mapp.activity.portfolio.options import PortfolioOptions
from drake_mapp.activity.portfolio.supervisor import plan_activities, solve_pddl
from drake_mapp.exceptions import InfeasibleMission
from drake_mapp.scenario import load_scenario, scenario_from_dict
from drake_mapp.scenario.examples import example_path
from drake_mapp.testing.brute_force import vehicle_optimum
from drake_mapp.testing.builders import PAPER_LENGTHS, with_vehicle
from drake_mapp.testing.oracles import schedule_faults

ROOT = Path(__file__).resolve().parents[3]
BUDGET = 3.0


@pytest.fixture(scope="module")
def paper():
    return load_scenario(example_path("paper_delivery"))


@pytest.fixture(scope="module")
def paper_plan(paper):
    """Kairos and Tamer on the paper mission, side by side within one budget (each engine's own run would take the
    whole budget too: Kairos is anytime, Tamer overruns it until its process is ended)."""
    return plan_activities(paper, PAPER_LENGTHS,
                           options=PortfolioOptions(engines=("kairos", "tamer"), time_budget_s=BUDGET))


def test_the_paper_mission_meets_every_goal_without_an_empty_battery(paper, paper_plan):
    assert paper_plan.status == "solved", paper_plan.reports
    # the ledger, written apart from the replay the portfolio judged the plan by: goals met, battery >= 0
    assert not (faults := schedule_faults(paper, paper_plan.schedule, PAPER_LENGTHS)), faults
    delivered = {(a.parameters[1], a.parameters[2]) for a in paper_plan.schedule if a.action == "deliver"}
    assert delivered == {("packet-ae", "e"), ("packet-bc", "c"), ("packet-da", "a")}
    assert any(a.action == "recharge" for a in paper_plan.schedule)  # 20 energy cannot do it
    # no engine can beat the exact optimum of the same model
    optimum = optimal_single_vehicle_plan(paper, PAPER_LENGTHS).makespan
    assert paper_plan.makespan >= optimum - 1e-6
    kairos = {r.engine: r for r in paper_plan.reports}["kairos"]  # Kairos solves it (Tamer may not, in time)
    assert kairos.plans_valid >= 1 and kairos.makespan >= paper_plan.makespan


def test_the_portfolio_keeps_the_shortest_valid_plan_across_engines(paper, paper_plan):
    plan = paper_plan
    assert plan.status == "solved" and not schedule_faults(paper, plan.schedule, PAPER_LENGTHS)
    solved = [r for r in plan.reports if r.makespan is not None]
    assert solved and plan.makespan == min(r.makespan for r in solved)
    assert {r.engine for r in plan.reports} == {"kairos", "tamer"}


def test_an_unreachable_station_is_reported_before_any_engine(paper):
    with pytest.raises(InfeasibleMission, match="reaches no recharge station"):
        plan_activities(
            with_vehicle(paper, initial_energy=5.0),
            PAPER_LENGTHS,
            options=PortfolioOptions(engines=("kairos",), time_budget_s=BUDGET),
        )


def _box(x, y):
    return {"min": [x, y], "max": [x + 1, y + 1]}


def test_two_vehicles_share_the_deliveries_concurrently():
    """Each vehicle's battery reaches only its own side of the map, so both must deliver."""
    vehicle = {
        "speed": 1.0,
        "energy_capacity": 10,
        "initial_energy": 10,
        "energy_per_length": 1.0,
        "recharge_rate": 1.0,
    }
    scenario = scenario_from_dict(
        {
            "bounds": {"min": [-20, -20], "max": [20, 20]},
            "regions_of_interest": {
                "west": {"kind": "depot", "box": _box(-15, 0)},
                "w1": {"kind": "customer", "box": _box(-15, 5)},
                "east": {"kind": "depot", "box": _box(15, 0)},
                "e1": {"kind": "customer", "box": _box(15, 5)},
            },
            "vehicles": [
                {"name": "uav_w", "start": "west", "finish": "west", **vehicle},
                {"name": "uav_e", "start": "east", "finish": "east", **vehicle},
            ],
            "packages": [
                {"name": "pw", "from": "w1", "to": "west"},
                {"name": "pe", "from": "e1", "to": "east"},
            ],
        }
    )
    near, far = 3.0, 30.0
    lengths = {}
    for a in ("west", "w1", "east", "e1"):
        for b in ("west", "w1", "east", "e1"):
            if a != b:
                lengths[a, b] = near if (a[0] == b[0] or {a, b} <= {"west", "w1"}) else far
    plan = plan_activities(scenario, lengths, options=PortfolioOptions(engines=("kairos",), time_budget_s=BUDGET))
    assert plan.status == "solved", plan.reports
    assert not (faults := schedule_faults(scenario, plan.schedule, lengths)), faults
    deliveries = {a.parameters[0]: a.parameters[1] for a in plan.schedule if a.action == "deliver"}
    assert deliveries == {"uav_w": "pw", "uav_e": "pe"}
    # they work at the same time: the makespan is one vehicle's round trip, not two
    assert plan.makespan < 2 * (near + 2 + near + 2)


class SleepingEngine(Engine, OneshotPlannerMixin):
    """An engine that never answers (for the timeout test)."""

    @property
    def name(self):
        return "sleeping"

    @staticmethod
    def supported_kind():
        return build_mission_model.__globals__["upm"].ProblemKind()

    @staticmethod
    def supports(problem_kind):
        return True

    def _solve(self, problem, heuristic=None, timeout=None, output_stream=None):
        (Path(os.environ["SLEEPING_ENGINE_PID_FILE"])).write_text(str(os.getpid()))
        time.sleep(3600)


def register():
    from unified_planning.environment import get_environment

    if "sleeping" not in get_environment().factory.engines:
        get_environment().factory.add_engine("sleeping", __name__, "SleepingEngine")


def test_a_hung_engine_ends_as_a_timeout_and_leaves_no_process(paper, monkeypatch, tmp_path):
    from drake_mapp.activity.portfolio import supervisor

    monkeypatch.setattr(supervisor, "GRACE_S", 0.5)  # the overrun allowed before its group is killed (2 s)
    pid_file = tmp_path / "pid"
    monkeypatch.setenv("SLEEPING_ENGINE_PID_FILE", str(pid_file))
    monkeypatch.setitem(
        engines.ENGINES, "sleeping", EngineSpec("sleeping", "sleeping", __name__, MissionModelOptions())
    )
    monkeypatch.setitem(
        engines.ENGINES,
        "missing",
        EngineSpec("missing", "missing", "no_such_planner_module", MissionModelOptions()),
    )
    started = time.monotonic()
    plan = plan_activities(
        paper, PAPER_LENGTHS, options=PortfolioOptions(engines=("sleeping", "missing"), time_budget_s=1.0)
    )
    elapsed = time.monotonic() - started
    reports = {r.engine: r for r in plan.reports}
    assert plan.status == "unsolved" and plan.schedule == ()
    assert reports["sleeping"].status == "timeout"
    assert reports["missing"].status == "unavailable" and "no_such_planner_module" in reports["missing"].message
    assert elapsed < 1.0 + supervisor.GRACE_S + 3.0
    pid = int(pid_file.read_text())
    with pytest.raises(ProcessLookupError):
        os.kill(pid, 0)


def test_solve_pddl_solves_the_exported_files(paper, paper_plan, tmp_path):
    model = build_mission_model(paper, PAPER_LENGTHS)
    paths = model.write_pddl(tmp_path)
    plan = solve_pddl(
        paths["domain"], paths["problem"], options=PortfolioOptions(engines=("kairos",), time_budget_s=BUDGET)
    )
    assert plan.status == "solved" and plan.engine == "kairos"
    assert {a.action for a in plan.schedule} >= {"navigate", "pickup", "deliver"}
    assert plan.makespan >= optimal_single_vehicle_plan(paper, PAPER_LENGTHS).makespan - 1e-6


def test_unknown_engine_names_are_refused():
    with pytest.raises(Exception, match="unknown planning engine"):
        engines.engine_spec("colin")
    assert engines.engine_spec("up-kairos").name == "kairos"


CLASSICAL_DOMAIN = """(define (domain hops)
  (:requirements :strips :typing)
  (:types place)
  (:predicates (at ?p - place) (link ?a - place ?b - place))
  (:action hop :parameters (?a - place ?b - place)
    :precondition (and (at ?a) (link ?a ?b)) :effect (and (not (at ?a)) (at ?b))))
"""
CLASSICAL_PROBLEM = """(define (problem three-hops) (:domain hops)
  (:objects p0 p1 p2 p3 - place)
  (:init (at p0) (link p0 p1) (link p1 p2) (link p2 p3))
  (:goal (at p3)))
"""


def test_solve_pddl_also_solves_a_classical_problem(tmp_path):
    (tmp_path / "d.pddl").write_text(CLASSICAL_DOMAIN)
    (tmp_path / "p.pddl").write_text(CLASSICAL_PROBLEM)
    plan = solve_pddl(
        tmp_path / "d.pddl",
        tmp_path / "p.pddl",
        options=PortfolioOptions(engines=("kairos", "tamer"), time_budget_s=BUDGET),
    )
    assert plan.status == "solved", plan.reports
    assert [a.parameters for a in plan.schedule] == [("p0", "p1"), ("p1", "p2"), ("p2", "p3")]
    assert plan.makespan == 3


def test_the_default_portfolio_returns_the_proved_optimum_for_one_vehicle(paper):
    plan = plan_activities(paper, PAPER_LENGTHS, options=PortfolioOptions(time_budget_s=BUDGET))
    assert plan.status == "solved" and plan.engine == "reference"
    assert not (faults := schedule_faults(paper, plan.schedule, PAPER_LENGTHS)), faults
    assert plan.reports[0].status == "optimal"
    # the optimum by brute force (every order, every recharge choice), code apart from the exact search
    truth = vehicle_optimum(paper, paper.vehicles[0], list(paper.packages), PAPER_LENGTHS)
    assert truth - 1e-6 <= plan.makespan <= truth + 0.05  # the 0.001 s separations only
    assert {r.status for r in plan.reports[1:]} == {"not-run"}


def test_the_integer_variant_for_engines_without_reals_gives_plans_valid_for_the_real_mission(paper, monkeypatch):
    integer = MissionModelOptions(recharge="fixed", durations="table", integer_units=True)
    kinds = build_mission_model(paper, PAPER_LENGTHS, options=integer).problem.kind
    assert not kinds.has_real_fluents()
    monkeypatch.setitem(engines.ENGINES, "kairos-int", EngineSpec("kairos-int", "kairos", "up_kairos", integer))
    plan = plan_activities(
        paper, PAPER_LENGTHS, options=PortfolioOptions(engines=("kairos-int",), time_budget_s=BUDGET)
    )
    assert plan.status == "solved", plan.reports
    assert not (faults := schedule_faults(paper, plan.schedule, PAPER_LENGTHS)), faults
    with pytest.raises(ValueError, match="integer_units"):
        MissionModelOptions(integer_units=True)


def test_the_exact_fleet_optimum_shares_packages_and_beats_one_vehicle(paper):
    from drake_mapp.testing.brute_force import fleet_optimum

    second = dataclasses.replace(paper.vehicles[0], name="quad1", start="recharge2", finish="recharge2")
    fleet = dataclasses.replace(paper, vehicles=(paper.vehicles[0], second))
    # stations that take both vehicles: the fleet optimum is then the best assignment, which brute force finds
    roomy = dataclasses.replace(
        fleet, regions_of_interest=tuple(dataclasses.replace(r, capacity=2) for r in fleet.regions_of_interest)
    )
    plan = plan_activities(roomy, PAPER_LENGTHS, options=PortfolioOptions(time_budget_s=BUDGET))
    # a fleet goes to the fleet optimiser; the exact search (every assignment) is checked on its own below
    assert plan.status == "solved" and plan.engine == "fleet"
    assert not (faults := schedule_faults(roomy, plan.schedule, PAPER_LENGTHS)), faults
    assert plan.reports[0].engine == "reference" and plan.reports[0].status == "not-run"
    assert {a.vehicle for a in plan.schedule if a.action == "deliver"} == {"quad0", "quad1"}
    alone = optimal_single_vehicle_plan(paper, PAPER_LENGTHS).makespan
    assert plan.makespan < alone
    # every assignment, every order, every recharge stop, checked by code apart from the exact search
    truth = fleet_optimum(roomy, PAPER_LENGTHS, max_stops=2)
    assert truth - 1e-6 <= plan.makespan <= truth + 0.05  # the 0.001 s separations only
    assert plan.lower_bound == pytest.approx(truth, abs=1e-6)  # the fleet optimiser's bound, carried into the plan
    from drake_mapp.activity.exact.search import optimal_plan

    exact = optimal_plan(roomy, PAPER_LENGTHS, epsilon=0.001)
    assert exact.lower_bound == pytest.approx(truth, abs=1e-6)
    assert not (faults := schedule_faults(roomy, exact.schedule, PAPER_LENGTHS)), faults


def _random_mission(seed: int):
    """Four places around a depot and one station, two packages, a random initial battery."""
    import random

    rng = random.Random(seed)
    names = ["depot", "c0", "c1", "s"]
    points = {n: (rng.uniform(-15, 15), rng.uniform(-15, 15)) for n in names}
    kinds = {"depot": "depot", "c0": "customer", "c1": "customer", "s": "recharge"}
    packages = [dict(zip(("from", "to"), rng.sample(names[:-1], 2), strict=True), name=f"p{i}") for i in range(2)]
    scenario = scenario_from_dict(
        {
            "bounds": {"min": [-20, -20], "max": [20, 20]},
            "regions_of_interest": {n: {"kind": kinds[n], "box": _box(*points[n])} for n in names},
            "vehicles": [
                {
                    "name": "v",
                    "start": "depot",
                    "finish": "depot",
                    "speed": 1.0,
                    "energy_capacity": 40,
                    "initial_energy": rng.uniform(10, 40),
                    "energy_per_length": 1.0,
                    "recharge_rate": 2.0,
                }
            ],
            "packages": packages,
        }
    )
    lengths = {(a, b): float(np.hypot(*np.subtract(points[a], points[b]))) for a in names for b in names if a != b}
    return scenario, lengths


@pytest.mark.parametrize("seed", [0, 2, 3, 5])
def test_no_engine_beats_the_exact_search_and_none_solves_what_it_proves_infeasible(seed):
    from drake_mapp.activity.exact.search import optimal_plan

    scenario, lengths = _random_mission(seed)
    exact = optimal_plan(scenario, lengths, epsilon=0.001)
    engine = plan_activities(scenario, lengths, options=PortfolioOptions(engines=("kairos",), time_budget_s=1.5))
    (report,) = engine.reports
    if exact.status == "infeasible":
        assert not engine.ok and engine.schedule == () and report.plans_valid == 0
        return
    assert not (faults := schedule_faults(scenario, exact.schedule, lengths)), faults
    # A mission with a plan: kairos may run out of time, never claim there is none.
    assert engine.status in ("solved", "unsolved") and report.status != "unsolvable", report
    if engine.ok:
        assert not schedule_faults(scenario, engine.schedule, lengths) and engine.makespan >= exact.makespan - 1e-6
    else:  # then it says why: no valid plan in its budget
        assert engine.schedule == () and report.plans_valid == 0 and report.status in ("timeout", "no-plan", "invalid")


def test_a_mission_the_exact_search_proves_impossible_is_reported_infeasible():
    scenario, lengths = _random_mission(5)  # passes the data diagnosis; no plan exists
    plan = plan_activities(scenario, lengths, options=PortfolioOptions(time_budget_s=BUDGET))
    assert plan.status == "infeasible" and plan.schedule == ()
    assert plan.reports[0].status == "unsolvable" and {r.status for r in plan.reports[1:]} == {"not-run"}
