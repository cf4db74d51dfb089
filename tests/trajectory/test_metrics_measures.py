"""Measures of a path computed once and the exact clearance in runs: a path's segment lengths are measured once and
never carried to a path with other segments or timing; minimum_clearance is the minimum over every point and every
polygon (inside ones too)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scipy.spatial import ConvexHull

from drake_mapp.trajectory import metrics
from drake_mapp.trajectory.common import BezierSegment, SmoothPath
from drake_mapp.trajectory.metrics import minimum_clearance, path_length, segment_lengths, signed_distance_to_polygons


def path_of(*segments) -> SmoothPath:
    return SmoothPath("hand", "optimal", tuple(BezierSegment(d, np.asarray(p, dtype=float)) for d, p in segments),
                      "-", 0.0)


def test_segment_lengths_are_measured_once_and_stay_with_their_curve(monkeypatch):
    path = path_of((2.0, [[0, 0], [1, 1], [2, 2], [3, 3]]), (1.0, [[3, 3], [4, 3], [5, 3], [6, 3]]))
    measured = []
    real = metrics._segment_lengths
    monkeypatch.setattr(metrics, "_segment_lengths", lambda p, n: measured.append(p) or real(p, n))
    lengths = segment_lengths(path)
    np.testing.assert_allclose(lengths, [np.sqrt(18), 3.0])
    lengths[0] = -1.0  # the caller's copy: the path's measure is unchanged
    assert path_length(path) == pytest.approx(np.sqrt(18) + 3.0) and measured == [path]
    # other segments or another timing: measured anew
    other = replace(path, segments=path.segments[1:], _trajectory=None)  # as SmoothPath.retimed does
    assert path_length(other) == pytest.approx(3.0)
    retimed = path.retimed(30.0)
    assert path_length(retimed) == pytest.approx(np.sqrt(18) + 3.0)
    assert measured == [path, other, retimed]
    assert segment_lengths(path, nodes=8) == pytest.approx([np.sqrt(18), 3.0]) and len(measured) == 4


def _polygons(rng, count):
    shapes = []
    for _ in range(count):
        points = rng.random((7, 2)) * rng.uniform(0.5, 3.0) + rng.random(2) * 40
        shapes.append(points[ConvexHull(points).vertices])  # counter-clockwise hull vertices
    return shapes


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_minimum_clearance_is_the_minimum_over_every_point_and_polygon(seed):
    rng = np.random.default_rng(seed)
    polygons = _polygons(rng, 60)
    for _ in range(4):  # a random walk (a path's samples), long enough for several runs, crossing polygons
        steps = rng.normal(scale=0.05, size=(1500, 2)) + rng.normal(scale=0.05, size=2)
        points = np.cumsum(steps, axis=0) + rng.random(2) * 40
        expected = float(signed_distance_to_polygons(points, polygons).min())
        assert minimum_clearance(points, polygons) == expected
    inside = np.vstack([polygons[3].mean(axis=0) + 0.01 * k for k in range(600)])  # from deep inside, outwards
    assert minimum_clearance(inside, polygons) == float(signed_distance_to_polygons(inside, polygons).min()) < 0
    assert minimum_clearance(inside, []) == float("inf")
