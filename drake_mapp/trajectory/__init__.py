"""The smooth-path stage: regions of a region path + start/goal -> a C2 path as Bezier segments in time.

Methods, all returning :class:`SmoothPath`:

* :func:`solve_bezier_path` - the paper's Bezier QP (variants ``paper`` and ``time_scaled``);
* :func:`solve_misocp_path` - the mixed-integer baseline of Deits and Tedrake (SCIP by default);
* :func:`solve_gcs_restriction` / :func:`solve_gcs_graph` - Drake's GCS on the region path / whole graph.

:func:`evaluate_path` measures and independently checks any of them against the scenario's polygons.
"""

from drake_mapp.lazy import lazy_exports

_EXPORTS = {
    "drake_mapp.trajectory.bezier": ("BezierOptions", "solve_bezier_path"),
    "drake_mapp.trajectory.common": (
        "BezierSegment", "SmoothPath", "hpolyhedron_box", "segments_to_trajectory", "trajectory_to_segments",
    ),
    "drake_mapp.trajectory.gcs": ("GcsOptions", "solve_gcs_graph", "solve_gcs_restriction"),
    "drake_mapp.trajectory.metrics": (
        "PathCheckOptions", "PathQuality", "evaluate_path", "max_curvature", "path_length", "sample_path",
        "segment_lengths", "snap_integral",
    ),
    "drake_mapp.trajectory.misocp": ("MisocpOptions", "build_misocp_program", "solve_misocp_path"),
    "drake_mapp.trajectory.misocp.scip_bridge": ("ScipSolution", "solve_with_scip"),
    "drake_mapp.trajectory.turning": ("TighteningOptions", "TurningRadiusResult", "enforce_turning_radius"),
}

__all__ = [
    "BezierOptions",
    "BezierSegment",
    "GcsOptions",
    "MisocpOptions",
    "PathCheckOptions",
    "PathQuality",
    "ScipSolution",
    "SmoothPath",
    "TighteningOptions",
    "TurningRadiusResult",
    "build_misocp_program",
    "enforce_turning_radius",
    "evaluate_path",
    "hpolyhedron_box",
    "max_curvature",
    "path_length",
    "sample_path",
    "segment_lengths",
    "segments_to_trajectory",
    "snap_integral",
    "solve_bezier_path",
    "solve_gcs_graph",
    "solve_gcs_restriction",
    "solve_misocp_path",
    "solve_with_scip",
    "trajectory_to_segments",
]

__getattr__, __dir__ = lazy_exports(__name__, globals(), _EXPORTS)
