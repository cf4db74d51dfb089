"""The plans the lon/lat file tests read, each planned once for the session (about 2 s each): the L-shaped block
on the globe (drake_mapp.testing.builders.l_block) and a 3D tower with a customer on its roof."""

from __future__ import annotations

from dataclasses import replace

import pytest

from drake_mapp.activity.portfolio.options import PortfolioOptions
from drake_mapp.mission import MissionOptions, plan_mission
from drake_mapp.scenario import scenario_from_dict
from drake_mapp.scenario.geo import LocalFrame
from drake_mapp.testing.builders import l_block

FAST = MissionOptions(planner=PortfolioOptions(time_budget_s=5.0))

TOWER = {"min": [7, 7, 0], "max": [13, 13, 6]}
"""The 3D world's one building, metres."""


@pytest.fixture(scope="session")
def l_block_plan():
    plan = plan_mission(l_block(), options=FAST)
    assert plan.ok, plan.status
    return plan


@pytest.fixture(scope="session")
def tower_plan():
    vehicle = {"name": "q", "start": "depot", "finish": "depot", "speed": 2.0, "energy_capacity": 200,
               "initial_energy": 200, "energy_per_length": 1.0, "recharge_rate": 5, "radius": 0.3}
    scenario = scenario_from_dict({
        "name": "tower", "dimension": 3, "bounds": {"min": [0, 0, 0], "max": [20, 20, 10]},
        "obstacles": [{"name": "tower", "box": TOWER}],
        "regions_of_interest": {"depot": {"kind": "depot", "box": {"min": [1, 1, 0.5], "max": [3, 3, 2.5]}},
                                "roof": {"kind": "customer", "box": {"min": [9, 9, 6.5], "max": [11, 11, 8]}},
                                "far": {"kind": "customer", "box": {"min": [17, 17, 0.5], "max": [19, 19, 2.5]}}},
        "vehicles": [vehicle],
        "packages": [{"name": "p1", "from": "depot", "to": "far"}, {"name": "p2", "from": "depot", "to": "roof"}],
        "free_space": {"coverage_target": 0.9, "random_seed": 0}})
    plan = plan_mission(replace(scenario, frame=LocalFrame((-122.4194, 37.7749))), options=FAST)
    assert plan.ok, plan.status
    return plan
