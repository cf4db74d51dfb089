"""StackedFaces: the polyhedra a segment can meet, against an LP along the segment (scipy) and dense sampling."""

from __future__ import annotations

import numpy as np
from pydrake.geometry.optimization import HPolyhedron, VPolytope
from scipy.optimize import linprog

from drake_mapp.geometry.polytopes import StackedFaces


def _meets(polyhedron: HPolyhedron, start, end, slack: float) -> bool:
    """Is there t in [0, 1] with A (start + t (end - start)) <= b + slack?"""
    A, b = polyhedron.A(), polyhedron.b()
    result = linprog([0.0], A_ub=(A @ (end - start))[:, None], b_ub=b + slack - A @ start, bounds=[(0.0, 1.0)])
    return result.status == 0


def test_the_polyhedra_meeting_a_segment_are_those_an_lp_finds():
    rng = np.random.default_rng(3)
    polyhedra = [HPolyhedron(VPolytope(rng.random((2, 6)) * 3 + rng.random((2, 1)) * 20)) for _ in range(25)]
    polyhedra.append(HPolyhedron.MakeBox([5.0, 5.0], [6.0, 6.0]))
    faces = StackedFaces(polyhedra, 2)
    segments = [(rng.random(2) * 24, rng.random(2) * 24) for _ in range(30)]
    segments += [(np.array([5.5, 0.0]), np.array([5.5, 30.0])),  # along a face normal, through the box
                 (np.array([4.0, 6.0 + 5e-7]), np.array([7.0, 6.0 + 5e-7])),  # just above the box: within slack
                 (np.array([4.0, 6.1]), np.array([7.0, 6.1])),  # parallel to its top face, above it
                 (np.array([5.2, 5.2]), np.array([5.2, 5.2]))]  # a point
    met = 0
    for start, end in segments:
        found = set(faces.meeting_segment(start, end).tolist())
        assert found == {i for i, p in enumerate(polyhedra) if _meets(p, start, end, 1e-6)}, (start, end)
        # every polyhedron holding a point of the segment (to 1e-9) is among them
        t = np.linspace(0.0, 1.0, 501)[:, None]
        points = (1 - t) * start + t * end
        assert {i for i, p in enumerate(polyhedra) if np.any(np.all(points @ p.A().T <= p.b() + 1e-9, axis=1))} <= found
        met += bool(found)
    assert met > 5
    assert StackedFaces([], 2).meeting_segment(np.zeros(2), np.ones(2)).size == 0
