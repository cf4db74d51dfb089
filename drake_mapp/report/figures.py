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
from contextlib import ExitStack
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
    """Figures drawn ahead by a helper process while the mission of ``scenario`` is planned, into ``out`` (the
    CLI's ``drake-mapp plan``). A context manager: entering it starts the helper (when one is wanted:
    :func:`~drake_mapp.report.drawing.helper_wanted`), which imports matplotlib and the plotting modules at once, on
    the second core, while this process plans, and then draws the scenario's map; leaving it stops a helper nobody
    took. With ``validate`` (and where a validation helper is wanted: :func:`~drake_mapp.activity.engines.
    validation.helper_wanted`), the same process validates the plans of the block too, on a thread of its own
    (``plan_mission``'s :func:`~drake_mapp.activity.engines.validation.validation_helper` then shares it): one helper
    process beside the planning, not two, so that the cover's IRIS helper has the second core.

    Give :meth:`geometry_known` to :func:`~drake_mapp.mission.plan_mission` (``on_geometry``): the rest of the
    geometry's figures are sent to the helper then, drawn while the activities are planned. Give this object to
    :func:`~drake_mapp.report.files.write_mission_files` (or ``write_geometry_files`` after a failure), which take
    the helper (:meth:`take`) and send it the mission's figures too. Without a helper the files are written as
    without this object.
    """

    def __init__(self, out: str | Path, scenario=None, *, validate: bool = True) -> None:
        self.out = Path(out)
        self.scenario = scenario
        self.validate = validate
        """Whether the helper validates the plans of the block too (where a validation helper is wanted)."""
        self._helper: FigureHelper | None = None
        self._validating = ExitStack()
        """The block of :func:`~drake_mapp.activity.engines.validation.validation_helper` the helper validates in."""
        self._sent: set[Path] = set()
        self._drawn_from: dict = {}
        """What the figures sent so far are drawn from (a part of a geometry mapping)."""

    def __enter__(self) -> FiguresAhead:
        if helper_wanted():
            from drake_mapp.activity.engines import validation

            helper = FigureHelper()
            if helper.start(prepare=_import_plotting, validate=self.validate and validation.helper_wanted()):
                self._helper = helper
                if helper.validation is not None:  # the block's plans validated by this helper's process too
                    self._validating.enter_context(validation.validation_helper(helper=helper.validation))
                if self.scenario is not None:
                    self._send({"scenario": self.scenario})
        return self

    def geometry_known(self, geometry: Mapping) -> None:
        """Send the figures of ``geometry`` (the geometric stages' results) not sent yet to the helper."""
        if self._helper is not None and self._drawn_from_part_of(geometry):
            self._send(geometry)

    def take(self, out: Path, geometry: Mapping) -> FigureHelper | None:
        """The helper, drawing the figures of ``geometry`` into ``out`` (those not sent before sent now), now the
        caller's to finish. None: there is none, or it draws into another directory or another geometry's figures
        (then it is stopped: its files are not these)."""
        helper = self._helper
        if helper is None:
            return None
        if Path(out) != self.out or not self._drawn_from_part_of(geometry):
            self.__exit__()
            return None
        self._send(geometry)
        self._helper = None
        return helper

    def _drawn_from_part_of(self, geometry: Mapping) -> bool:
        """Whether the figures sent so far are drawn from these very stage results (not equal ones: the same)."""
        return all(geometry.get(key) is value for key, value in self._drawn_from.items())

    def _send(self, geometry: Mapping) -> None:
        """The figures of ``geometry`` not sent yet, to the helper."""
        jobs = [(path, make) for path, make in geometry_figures(self.out, geometry) if path not in self._sent]
        self._sent.update(path for path, _ in jobs)
        self._drawn_from.update((key, geometry[key]) for key in GEOMETRY if geometry.get(key) is not None)
        self._helper.send(jobs)

    def __exit__(self, *exc) -> None:
        self._validating.close()
        if self._helper is not None:
            self._helper.stop()
            self._helper = None


def _import_plotting() -> None:
    """What the figures of a mission need, imported (about 0.5 s of CPU), and the text machinery warmed up by a
    small figure drawn and dropped (its font loaded, as the first figure would otherwise)."""
    import matplotlib.pyplot as plt

    import drake_mapp.plotting.flight
    import drake_mapp.plotting.geometry
    import drake_mapp.plotting.mission
    import drake_mapp.plotting.schedule  # noqa: F401
    from drake_mapp.report.png import figure_pixels

    figure = plt.figure(figsize=(1.0, 0.5))
    figure.text(0.5, 0.5, "drake_mapp", fontsize=7)
    figure_pixels(figure)
    plt.close(figure)
