"""The geometric stages: IRIS free-space cover, region graph and region paths, linear paths.

Scenario -> :func:`build_region_cover` -> :func:`build_region_graph` -> :func:`build_distance_table`; all of them,
adapted to the map and judged against the exact free space (:func:`free_space_oracle`), in :func:`build_geometry`.
A vehicle body: :func:`inflate_scenario` first.
"""

from drake_mapp.lazy import lazy_exports

_EXPORTS = {
    "drake_mapp.geometry.cover.builder": ("CoverBuilder", "RegionCover", "RegionCoverOptions", "build_region_cover"),
    "drake_mapp.geometry.cover.io": (
        "cached_region_cover", "load_region_cover", "region_cover_key", "save_region_cover",
    ),
    "drake_mapp.geometry.free_space": ("FreeSpace", "free_space_oracle"),
    "drake_mapp.geometry.graph": ("RegionGraph", "build_region_graph", "floyd_warshall"),
    "drake_mapp.geometry.inflation": ("inflate_obstacle", "inflate_scenario"),
    "drake_mapp.geometry.linear": (
        "DistanceTable", "LinearPath", "LinearPathOptions", "WaypointSolution", "build_distance_table",
        "linear_path", "solve_linear_path",
    ),
    "drake_mapp.geometry.polytopes": (
        "bounds_polyhedron", "free_point_in_roi", "obstacle_polyhedra", "roi_polyhedron",
    ),
    "drake_mapp.geometry.region_paths": ("candidate_region_paths", "hop_count_region_path", "region_path_between"),
    "drake_mapp.geometry.stage": ("Geometry", "GeometryOptions", "build_geometry"),
}

__all__ = [
    "FreeSpace",
    "Geometry",
    "GeometryOptions",
    "build_geometry",
    "free_space_oracle",
    "inflate_obstacle",
    "inflate_scenario",
    "CoverBuilder",
    "DistanceTable",
    "LinearPath",
    "LinearPathOptions",
    "RegionCover",
    "RegionCoverOptions",
    "RegionGraph",
    "WaypointSolution",
    "bounds_polyhedron",
    "build_distance_table",
    "build_region_cover",
    "build_region_graph",
    "cached_region_cover",
    "candidate_region_paths",
    "floyd_warshall",
    "free_point_in_roi",
    "hop_count_region_path",
    "linear_path",
    "load_region_cover",
    "obstacle_polyhedra",
    "region_cover_key",
    "region_path_between",
    "roi_polyhedron",
    "save_region_cover",
    "solve_linear_path",
]

__getattr__, __dir__ = lazy_exports(__name__, globals(), _EXPORTS)
