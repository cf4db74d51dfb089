"""The smooth-path benchmark's harness (drake_mapp.bench.paths): rows measured on a geometry given (a notebook's
cover and distance table) are those measured on the geometry it builds itself; a half-given geometry is refused.
Its files under the names of docs/benchmarks are checked through ``drake-mapp bench`` (tests/cli/test_commands.py)."""

from __future__ import annotations

import math
from dataclasses import astuple, replace

import pytest

from drake_mapp.bench.paths import run_path_benchmark
from drake_mapp.geometry import build_distance_table, build_region_cover, build_region_graph
from drake_mapp.scenario.examples import load_example


def _measured(row) -> tuple:
    """A row without its solve time (the one field that differs between two runs of the same solve)."""
    return tuple("nan" if isinstance(v, float) and math.isnan(v) else v for v in astuple(replace(row, solve_time_s=0)))


def test_rows_on_a_given_cover_and_table_are_the_rows_on_its_own(monkeypatch):
    import drake_mapp.geometry as geometry

    scenario = load_example("two_rooms")
    cover = build_region_cover(scenario)
    table = build_distance_table(scenario, cover, build_region_graph(scenario, cover))
    methods = ("bezier_paper", "gcs_restriction")
    own = run_path_benchmark(scenario, methods=methods, repeats=1)
    for name in ("build_region_cover", "build_region_graph", "build_distance_table"):  # given: none built again
        monkeypatch.setattr(geometry, name, lambda *args, _name=name, **kwargs: pytest.fail(f"{_name} called"))
    given = run_path_benchmark(scenario, methods=methods, repeats=1, cover=cover, table=table)
    assert len(own) == 3 * len(methods)  # three pairs of regions of interest
    assert [_measured(row) for row in given] == [_measured(row) for row in own]
    assert all(row.obstacle_free and row.shortest_ratio >= 1 - 1e-9 for row in given)


def test_a_cover_without_its_table_or_beside_the_adaptive_geometry_is_refused():
    scenario = load_example("two_rooms")
    cover = build_region_cover(scenario)
    with pytest.raises(ValueError, match="together"):
        run_path_benchmark(scenario, methods=("bezier_paper",), cover=cover)
    table = build_distance_table(scenario, cover, build_region_graph(scenario, cover))
    with pytest.raises(ValueError, match="adaptive"):
        run_path_benchmark(scenario, methods=("bezier_paper",), cover=cover, table=table, adaptive=True)
