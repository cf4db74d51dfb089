"""Candidate regions and the incumbent keep the paper's model: reachability is exact, pruning by bound keeps
the optimal assignment, the warm start is a feasible point of the program SCIP gets (U-shaped map)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from drake_mapp.testing.builders import U_ROOMS
from drake_mapp.testing.oracles import misocp_enumerated_optimum
from drake_mapp.trajectory.misocp import MisocpOptions, build_misocp_program, prepare_assignment, solve_misocp_path
from drake_mapp.trajectory.misocp.model import MisocpShape, region_adjacency
from drake_mapp.trajectory.misocp.regions import Relaxation, find_incumbent, reachable_candidates
from drake_mapp.trajectory.misocp.scip_bridge import to_scip

REGIONS, START, GOAL = U_ROOMS
SEGMENTS = 5


@pytest.fixture(scope="module")
def known():
    """The optimum over every sequence of rooms from the left column (the start's only room) to the right one
    (the goal's), never straight from one column to the other (their x ranges [0, 1] and [3, 4] are apart)."""
    sequences = [s for s in itertools.product(range(3), repeat=SEGMENTS)
                 if s[0] == 0 and s[-1] == 2 and all(abs(a - b) <= 1 for a, b in zip(s, s[1:], strict=False))]
    assert [r.PointInSet(START) for r in REGIONS] == [True, False, False]
    assert [r.PointInSet(GOAL) for r in REGIONS] == [False, False, True]
    return misocp_enumerated_optimum(REGIONS, START, GOAL, SEGMENTS, sequences)


def test_reachable_candidates_follow_the_rooms():
    candidates = reachable_candidates(REGIONS, START, GOAL, SEGMENTS, region_adjacency(REGIONS))
    # the start is only in the left column, the goal only in the right; two steps from one to the other
    assert candidates == ((0,), (0, 1), (0, 1, 2), (1, 2), (2,))
    assert reachable_candidates(REGIONS, START, GOAL, 2, region_adjacency(REGIONS)) == ((), ())


def test_unreachable_goal_fails_clearly():
    path = solve_misocp_path(REGIONS, START, GOAL, options=MisocpOptions(segments=2))
    assert path.status == "failed" and not path.segments and "more segments" in path.message


def test_pruning_keeps_the_optimum_and_the_warm_start_is_feasible(known):
    options = MisocpOptions(segments=SEGMENTS)
    prepared = prepare_assignment(REGIONS, START, GOAL, options, deadline=np.inf)
    cost, sequence = prepared.incumbent
    assert cost >= known[0] * (1 - 1e-6)  # an incumbent is a feasible point: never below the optimum
    assert all(known[1][j] in kept for j, kept in enumerate(prepared.candidates))
    assert prepared.pairs[0] < prepared.pairs[1]
    # The incumbent as a point of the mixed-integer program SCIP gets: every constraint holds, the cost is its.
    built = build_misocp_program(REGIONS, START, GOAL, options, prepared.candidates, prepared.adjacency)
    relaxation = Relaxation(REGIONS, START, GOAL, MisocpShape(SEGMENTS, 3, "sos"),
                            candidates=prepared.candidates, adjacency=prepared.adjacency)
    point = relaxation.solve_assignment(sequence).result.get_x_val()
    for binding in built.program.GetAllConstraints():
        assert built.program.CheckSatisfied(binding, point, tol=1e-6), binding
    assert np.allclose(point[built.program.FindDecisionVariableIndices(built.assignment.ravel())],
                       np.eye(3)[list(sequence)].ravel())
    assert sum(built.program.EvalBinding(c, point)[0] for c in built.program.GetAllCosts()) == pytest.approx(cost)
    model, _ = to_scip(built.program)  # the bridge takes the program as it is
    assert model.getNVars() >= built.program.num_vars()


def test_incumbent_search_finds_the_optimum_here(known):
    adjacency = region_adjacency(REGIONS)
    candidates = reachable_candidates(REGIONS, START, GOAL, SEGMENTS, adjacency)
    relaxation = Relaxation(REGIONS, START, GOAL, MisocpShape(SEGMENTS, 3, "sos"),
                            candidates=candidates, adjacency=adjacency)
    cost, sequence = find_incumbent(relaxation, adjacency, [(0, 0, 1, 2, 2)], local_search_moves=8)
    assert cost == pytest.approx(known[0], rel=1e-5) and sequence == known[1]
