"""Fixtures shared by the tests: the paper scenario and its geometry (computed once per session), a tiny
two-room map, and an independent point-in-polygon test (cross products, no Drake)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from drake_mapp.geometry.graph import RegionGraph, build_region_graph
from drake_mapp.geometry.regions import RegionCover, build_region_cover
from drake_mapp.scenario import Scenario, load_scenario, scenario_from_dict

PAPER = Path(__file__).resolve().parents[1] / "scenarios" / "paper_delivery.yaml"


def two_rooms(door: bool = True, *, corner: bool = False) -> Scenario:
    """A 10 x 5 map split by a wall at x = 5 with (or without) a door at y in [2, 3]; optionally a third
    region of interest in the left room's upper corner."""
    wall = ([{"name": "wall_low", "box": {"min": [4.5, 0], "max": [5.5, 2]}},
             {"name": "wall_high", "box": {"min": [4.5, 3], "max": [5.5, 5]}}] if door
            else [{"name": "wall", "box": {"min": [4.5, 0], "max": [5.5, 5]}}])
    rois = {"depot": {"kind": "depot", "box": {"min": [1, 1], "max": [2, 2]}},
            "shop": {"kind": "customer", "box": {"min": [8, 3], "max": [9, 4]}}}
    if corner:
        rois["corner"] = {"kind": "customer", "box": {"min": [1, 3.5], "max": [2, 4.5]}}
    return scenario_from_dict({
        "name": "two_rooms",
        "dimension": 2,
        "bounds": {"min": [0, 0], "max": [10, 5]},
        "obstacles": wall,
        "regions_of_interest": rois,
        "vehicles": [{"name": "quad0", "start": "depot", "finish": "depot", "speed": 1.0,
                      "energy_capacity": 100, "initial_energy": 50, "energy_per_length": 1.0,
                      "recharge_rate": 5}],
        "packages": [{"name": "p1", "from": "depot", "to": "shop"}],
    })


def strictly_inside_polygon(vertices: np.ndarray, points: np.ndarray, margin: float = 1e-6) -> np.ndarray:
    """Independent 2D test (cross products, no Drake): which points lie in a convex polygon's interior."""
    edges = np.roll(vertices, -1, axis=0) - vertices
    area = np.sum(vertices[:, 0] * np.roll(vertices[:, 1], -1) - np.roll(vertices[:, 0], -1) * vertices[:, 1])
    sign = 1.0 if area > 0 else -1.0
    rel = points[:, None, :] - vertices[None, :, :]
    cross = edges[None, :, 0] * rel[:, :, 1] - edges[None, :, 1] * rel[:, :, 0]
    return np.all(sign * cross / np.linalg.norm(edges, axis=1)[None, :] > margin, axis=1)


@pytest.fixture(scope="session")
def paper_cover() -> tuple[Scenario, RegionCover]:
    """The paper scenario and its IRIS cover, built once for the whole session."""
    scenario = load_scenario(PAPER)
    return scenario, build_region_cover(scenario)


@pytest.fixture(scope="session")
def paper(paper_cover) -> tuple[Scenario, RegionCover, RegionGraph]:
    """The paper scenario, its cover and its region graph."""
    scenario, cover = paper_cover
    return scenario, cover, build_region_graph(scenario, cover)
