"""The convex-hull formulation is the paper's model: the same optimum as its big-M formulation and as an
enumeration of every assignment, on a small U-shaped map (three rooms)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from drake_mapp.exceptions import OptionsError
from drake_mapp.testing.builders import U_ROOMS
from drake_mapp.testing.oracles import misocp_enumerated_optimum
from drake_mapp.trajectory.misocp import MisocpOptions, build_misocp_program, solve_misocp_path
from drake_mapp.trajectory.misocp.model import MisocpShape, region_adjacency

REGIONS, START, GOAL = U_ROOMS
SEGMENTS = 5
PAPER = {"formulation": "big_m", "candidates": "all", "incumbent": False}
"""The paper's formulation: big-M, every region for every segment, no incumbent."""


def walks(segments: int):
    """Every sequence from the left column to the right one through rooms that meet (checked below)."""
    return [s for s in itertools.product(range(3), repeat=segments)
            if s[0] == 0 and s[-1] == 2 and all(abs(a - b) <= 1 for a, b in zip(s, s[1:], strict=False))]


def test_rooms_meet_as_the_enumeration_assumes():
    assert region_adjacency(REGIONS).astype(int).tolist() == [[1, 1, 0], [1, 1, 1], [0, 1, 1]]
    assert [r.PointInSet(START) for r in REGIONS] == [True, False, False]
    assert [r.PointInSet(GOAL) for r in REGIONS] == [False, False, True]


@pytest.mark.parametrize("containment", [pytest.param("sos", marks=pytest.mark.slow), "bezier"])
def test_hull_formulation_gives_the_paper_formulations_optimum(containment):
    # sos: ~13-28 s on the loaded 2-core machine, most of it the paper's big-M model
    tight = {"relative_gap": 1e-5, "time_limit_s": 60.0, "segments": SEGMENTS, "containment": containment}
    paper = solve_misocp_path(REGIONS, START, GOAL, options=MisocpOptions(**tight, **PAPER))
    default = solve_misocp_path(REGIONS, START, GOAL, options=MisocpOptions(**tight))
    hull_only = solve_misocp_path(REGIONS, START, GOAL, options=MisocpOptions(
        **tight, formulation="hull", candidates="all", incumbent=False))
    big_m_pruned = solve_misocp_path(REGIONS, START, GOAL, options=MisocpOptions(**tight, formulation="big_m"))
    for path in (paper, default, hull_only, big_m_pruned):
        assert path.status == "optimal", path.message
        assert path.cost == pytest.approx(paper.cost, rel=1e-4)
    if containment == "sos":
        known = misocp_enumerated_optimum(REGIONS, START, GOAL, SEGMENTS, walks(SEGMENTS))
        assert paper.cost == pytest.approx(known[0], rel=1e-4)
        assert default.region_path == known[1]
    for path in (default, hull_only):  # every segment inside its region (boxes: sampled points suffice)
        for segment, region in zip(path.segments, path.region_path, strict=True):
            samples = segment.control_points.T @ np.array(
                [[(1 - s) ** 3, 3 * s * (1 - s) ** 2, 3 * s**2 * (1 - s), s**3] for s in np.linspace(0, 1, 41)]).T
            assert all(REGIONS[region].PointInSet(p, 1e-5) for p in samples.T)


def test_candidates_are_checked():
    with pytest.raises(ValueError, match="non-empty"):
        build_misocp_program(REGIONS, START, GOAL, MisocpOptions(segments=2), candidates=[(0,), ()])
    with pytest.raises(OptionsError, match="formulation"):
        build_misocp_program(REGIONS, START, GOAL, MisocpOptions(formulation="convex"))
    with pytest.raises(OptionsError, match="cubic"):
        MisocpShape(degree=5, containment="sos")
    with pytest.raises(OptionsError, match="containment"):
        MisocpShape(containment="ellipsoid")
