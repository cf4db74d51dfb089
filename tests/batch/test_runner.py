"""drake_mapp.batch on a real Dask LocalCluster of two workers: rows for every run (a plan, an infeasible
mission with its reason, a timed-out run), the runs spread over both workers, a re-run that skips what is
recorded, and the summary files. Outcomes are judged against the examples registry, not the batch code."""

from __future__ import annotations

import importlib.util
import json

import pytest

from drake_mapp.batch import BatchOptions, BatchStatus, RunStatus, expand_grid, expand_sources, run_batch
from drake_mapp.exceptions import ScenarioError
from drake_mapp.scenario.examples import get_example

pytestmark = pytest.mark.skipif(importlib.util.find_spec("distributed") is None, reason="needs Dask's distributed")
"""Dask is imported by the cluster's fixture: importing it while every module is collected cost each test process
1.4 s of CPU, and only this module's tests run on it."""


PLANNING_STACK = ["distributed", "drake_mapp.batch.task", "drake_mapp.mission.plan", "drake_mapp.activity.exact.search",
                  "drake_mapp.activity.engines.validation"]
"""What a worker's first run imports (Drake, unified-planning, scipy, ...; UP's engines are left to the validation's
own way of importing them). Measured on this module's first batch (load 6.5): spawned workers, 10.2 s of CPU for
the two and the four runs done after 31 s; forked from a server that imported these, 4.1 s and the server 2.0 s,
done after 19 s."""


@pytest.fixture(scope="module")
def scheduler():
    """A LocalCluster of two worker processes, forked from a server process that imported the planning stack once
    (Dask's ``forkserver`` method): spawned (Dask's default), each worker started a fresh interpreter (1.2 s of CPU)
    and imported the stack on its first run."""
    import multiprocessing

    import dask
    import distributed
    from distributed.utils import get_mp_context

    with dask.config.set({"distributed.worker.multiprocessing-method": "forkserver"}):
        get_mp_context()  # Dask sets its own preload of the forkserver the first time; ours replaces it
        multiprocessing.get_context("forkserver").set_forkserver_preload(PLANNING_STACK)
        cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    with cluster:
        yield cluster.scheduler_address


def test_batch_runs_every_scenario_and_option_on_two_workers(scheduler, tmp_path):
    # in the workers themselves (isolate=False): no interpreter start per run; the timeout test below runs isolated
    options = BatchOptions(out=tmp_path, scheduler=scheduler, timeout_s=240, progress=False, isolate=False)
    sources = ["two_rooms", "unreachable_customer"]
    grid = {"max_iterations": [3, 6]}
    result = run_batch(sources, grid, options=options)
    assert result.status is BatchStatus.COMPLETE and result.ok
    assert result.ran == 4 and result.skipped == 0 and len(result.rows) == 4
    assert len({row["id"] for row in result.rows}) == 4
    assert len({row["worker"] for row in result.rows}) == 2, "both workers took runs"
    bound = get_example("two_rooms").makespan_bound
    for row in result.rows:
        assert row["options"]["max_iterations"] in (3, 6)
        if row["scenario"] == "two_rooms":
            assert row["status"] == RunStatus.CONSISTENT and RunStatus(row["status"]).ok
            assert 0 < row["makespan_s"] <= bound and row["paths"] == 2 and row["min_clearance"] > 0
            assert set(row["stage_times_s"]) >= {"free space (IRIS)", "linear paths"}
        else:
            # c2 is walled in: refused by the planner (infeasible) or by the free-space stage, naming c2
            assert row["status"] in (RunStatus.INFEASIBLE, RunStatus.GEOMETRY_FAILED)
            assert not RunStatus(row["status"]).ok and "c2" in row["reason"]
    lines = (tmp_path / "runs.jsonl").read_text().splitlines()
    assert [json.loads(line)["id"] for line in lines] == [row["id"] for row in result.rows]
    summary = (tmp_path / "summary.md").read_text()
    assert "| max_iterations=3 | 2 | 1 | 1 |" in summary and "| max_iterations=6 | 2 | 1 | 1 |" in summary
    assert (tmp_path / "summary.png").read_bytes()[:4] == b"\x89PNG"

    again = run_batch(sources, grid, options=options)
    assert again.ran == 0 and again.skipped == 4 and again.rows == result.rows
    assert (tmp_path / "runs.jsonl").read_text().splitlines() == lines, "a re-run appends nothing"


def test_a_run_over_its_time_limit_is_a_row_with_its_reason(scheduler, tmp_path):
    result = run_batch(["paper_delivery"], options=BatchOptions(out=tmp_path, scheduler=scheduler, timeout_s=1.0,
                                                                progress=False))
    (row,) = result.rows
    assert row["status"] == RunStatus.TIMED_OUT and "1 s" in row["reason"] and row["wall_s"] < 30
    retried = run_batch(["paper_delivery"], options=BatchOptions(out=tmp_path, scheduler=scheduler, timeout_s=1.0,
                                                                 retry_failed=True, progress=False))
    assert retried.ran == 1 and len(retried.rows) == 1


def test_sources_and_grid_are_checked_before_any_cluster(tmp_path):
    with pytest.raises(ScenarioError, match="random:COUNT"):
        expand_sources([str(tmp_path / "missing.yaml")])
    with pytest.raises(ValueError, match="known: method"):
        run_batch(["two_rooms"], {"speed": [1]}, options=BatchOptions(out=tmp_path))
    specs = expand_sources(["random:3:10", "random-mixed:2"])
    assert [s["seed"] for s in specs] == [10, 11, 12, 0, 1] and specs[3]["mixed"] and not specs[0]["mixed"]
    assert expand_grid({"method": ["bezier", "gcs"], "max_iterations": [2]}) == [
        {"max_iterations": 2, "method": "bezier"}, {"max_iterations": 2, "method": "gcs"}]
    assert expand_grid({"max_iterations": ["3"], "planner_time": ["2.5"]}) == [
        {"max_iterations": 3, "planner_time": 2.5}], "command-line strings are typed, so a run keeps its key"
    with pytest.raises(ValueError, match="max_iterations.*int"):
        expand_grid({"max_iterations": ["many"]})
    assert not (tmp_path / "runs.jsonl").exists()


@pytest.mark.parametrize("engines", ["", "reference+", "nosuch"])
def test_an_empty_or_unknown_engine_in_the_grid_is_refused_naming_the_known_ones(engines, tmp_path, capsys):
    from drake_mapp.cli import main

    with pytest.raises(ValueError, match="known: reference, fleet, kairos"):
        run_batch(["two_rooms"], {"engines": [engines]}, options=BatchOptions(out=tmp_path))
    assert main(["batch", "two_rooms", "--grid", f"engines={engines}", "--out", str(tmp_path / "cli")]) == 2
    error = capsys.readouterr().err
    assert "Traceback" not in error
    assert ("known: reference, fleet" if engines else "write KEY=V1,V2") in error  # '--grid engines=' is no grid
    assert not (tmp_path / "runs.jsonl").exists() and not (tmp_path / "cli" / "runs.jsonl").exists()
