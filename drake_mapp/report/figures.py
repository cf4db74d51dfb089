"""The figures of a mission's files: which ones, where, and what each is drawn from; and the geometry's figures
drawn ahead, while the rest of the mission is planned.

Takes the geometric stages' results (a mapping with ``scenario``, ``cover``, ``graph``, ``distances``) or a
:class:`~drake_mapp.mission.MissionPlan`; gives ``(path, Drawing)`` pairs (:class:`~drake_mapp.report.drawing.
Drawing`: the plotting function by name and its arguments, plain data: the flights sampled, not their Drake
trajectories), so that a helper process can be sent them and this process need not import matplotlib.
:class:`FiguresAhead` starts that helper as soon as the geometry is known (``plan_mission(on_geometry=...)``);
:func:`~drake_mapp.report.files.write_mission_files` then sends it the mission's figures.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from drake_mapp.report.drawing import Drawing, FigureHelper, helper_wanted
from drake_mapp.trajectory.common import evenly_sampled

__all__ = ["GEOMETRY", "FiguresAhead", "geometry_figures", "inputs_figure", "mission_figures"]

GEOMETRY = ("scenario", "cover", "graph", "distances")
"""What the geometry's figures are drawn from (the keys of a geometry mapping; all but the scenario may be
missing, as after a failed stage)."""

_MAPS = "drake_mapp.plotting.geometry"
_MAPS_3D = "drake_mapp.plotting.geometry3d"


def geometry_figures(out: Path, geometry: Mapping) -> list[tuple[Path, Drawing]]:
    """The geometry's figures (``figures/scenario.png``, ``regions.png``, ``region_graph.png``, ``linear_paths.png``;
    in 3D without the graph): those of the stages in ``geometry``."""
    scenario, cover, graph, distances = (geometry.get(key) for key in GEOMETRY)
    figures = Path(out) / "figures"
    if scenario.dimension == 3:
        jobs = [(figures / "scenario.png", Drawing(_MAPS_3D, "plot_scenario_3d", (scenario,)))]
        if cover is not None:
            jobs.append((figures / "regions.png", Drawing(_MAPS_3D, "plot_regions_3d", (scenario, cover))))
        if distances is not None:
            jobs.append((figures / "linear_paths.png", Drawing(_MAPS_3D, "plot_paths_3d", (scenario, distances))))
        return jobs
    if scenario.dimension != 2:
        return []
    jobs = [(figures / "scenario.png", Drawing(_MAPS, "plot_scenario", (scenario,)))]
    if cover is not None:  # the regions and nodes numbered up to plotting.geometry.LABEL_LIMIT of them
        jobs.append((figures / "regions.png", Drawing(_MAPS, "plot_regions", (scenario, cover))))
    if graph is not None:
        jobs.append((figures / "region_graph.png", Drawing(_MAPS, "plot_region_graph", (scenario, cover, graph))))
    if distances is not None:
        jobs.append((figures / "linear_paths.png", Drawing(_MAPS, "plot_linear_paths", (scenario, cover, distances))))
    return jobs


def mission_figures(plan, out: Path) -> list[tuple[Path, Drawing]]:
    """The mission's map (``figures/mission.png``: every flight sampled from its trajectory) and, in 2D, its
    schedule (``figures/schedule.png``)."""
    scenario, figures = plan.scenario, Path(out) / "figures"
    if scenario.dimension == 3:
        lines = [(f"{f.vehicle}: {f.origin}->{f.destination}", evenly_sampled(f.smooth.trajectory, 200))
                 for f in plan.paths]
        return [(figures / "mission.png", Drawing(_MAPS_3D, "plot_lines_3d", (scenario, lines)))]
    if scenario.dimension != 2:
        return []
    flights = [(f.vehicle, evenly_sampled(f.smooth.trajectory)) for f in plan.paths]
    return [(figures / "mission.png", Drawing("drake_mapp.plotting.mission", "plot_flights", (scenario, flights),
                                              {"makespan": plan.makespan, "cover": plan.cover})),
            (figures / "schedule.png", Drawing("drake_mapp.plotting.schedule", "plot_mission_schedule",
                                               (scenario, plan.schedule, plan.replay)))]


def inputs_figure(plan, out: Path, streams: Mapping) -> list[tuple[Path, Drawing]]:
    """``figures/flight_inputs.png`` (every vehicle's inputs against its limits, from its setpoint stream) when
    a vehicle has a model or limits; none for point vehicles without limits."""
    if not any(v.model != "point" or v.limits.given() for v in plan.scenario.vehicles):
        return []
    return [(Path(out) / "figures" / "flight_inputs.png",
             Drawing("drake_mapp.plotting.flight", "plot_inputs_against_limits", (dict(streams), plan.scenario)))]


class FiguresAhead:
    """The geometry's figures drawn by a helper process while the rest of the mission is planned, into ``out``.

    Give :meth:`geometry_known` to :func:`~drake_mapp.mission.plan_mission` (``on_geometry``) and this object
    to :func:`~drake_mapp.report.files.write_mission_files` (or ``write_geometry_files`` after a failure), which
    take its helper (:meth:`take`) and send it the mission's figures too. Nothing starts when a helper is not
    wanted (:func:`~drake_mapp.report.drawing.helper_wanted`: one core, or no CPU to spare); the files are then
    written as without it. A context manager: a helper nobody took is stopped.
    """

    def __init__(self, out: str | Path) -> None:
        self.out = Path(out)
        self._helper: FigureHelper | None = None
        self._geometry: dict = {}

    def geometry_known(self, geometry: Mapping) -> None:
        """Start drawing the figures of ``geometry`` (the geometric stages' results) in a helper process."""
        if self._helper is not None or not helper_wanted():
            return
        helper = FigureHelper()
        if helper.start(geometry_figures(self.out, geometry)):
            self._helper, self._geometry = helper, {key: geometry.get(key) for key in GEOMETRY}

    def take(self, out: Path, geometry: Mapping) -> FigureHelper | None:
        """The helper drawing the figures of this very ``geometry`` into ``out``, now the caller's to finish
        (None: there is none, or it draws another geometry's figures: then it is stopped)."""
        helper, self._helper = self._helper, None
        if helper is None:
            return None
        if Path(out) == self.out and all(self._geometry[key] is geometry.get(key) for key in GEOMETRY):
            return helper
        helper.stop()
        return None

    def __enter__(self) -> FiguresAhead:
        return self

    def __exit__(self, *exc) -> None:
        if self._helper is not None:
            self._helper.stop()
            self._helper = None
