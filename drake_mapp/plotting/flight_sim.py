"""Figure of a simulated mission: planned against flown positions, and the inputs over time against the limits.

Takes a :class:`~drake_mapp.flight.simulation.MissionSimulation`, the scenario and one vehicle's name; draws, on
the left, the map (2D: obstacles and regions of interest; 3D: the x-y projection) with the planned path and
the simulated one; on the right, against mission time (flights shaded): the tracking error, the tilt, the
thrust-to-weight ratio and each rotor's thrust, and the body rate, each with the vehicle's limit as a dashed
line where the scenario gives one. It computes nothing: every value is the simulation's.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from drake_mapp.plotting.geometry import plot_scenario
from drake_mapp.scenario import Scenario


def _limit(ax, value, label: str) -> None:
    if value is not None:
        ax.axhline(value, color="tab:red", linestyle="--", linewidth=1.0, label=label)


def plot_simulation(simulation, scenario: Scenario, vehicle: str) -> Figure:
    """The figure of one vehicle's simulated mission (see the module doc)."""
    flown = simulation.vehicles[vehicle]
    limits = getattr(scenario.vehicle(vehicle), "limits", None)
    figure = plt.figure(figsize=(13, 7.5), layout="constrained")
    grid = figure.add_gridspec(4, 2, width_ratios=(1.0, 1.15))
    map_ax = figure.add_subplot(grid[:, 0])
    if scenario.dimension == 2:
        plot_scenario(scenario, ax=map_ax)
    else:
        map_ax.set_aspect("equal")
    positions, planned = flown.track.positions, flown.planned
    map_ax.plot(planned[:, 0], planned[:, 1], color="tab:blue", linewidth=2.2, label="planned", zorder=6)
    map_ax.plot(positions[:, 0], positions[:, 1], color="tab:orange", linewidth=1.0, label="flown (simulated)",
                zorder=7)
    map_ax.legend(loc="lower right", fontsize=8)
    ours = [f for f in simulation.flights if f.vehicle == vehicle]
    worst = max((f.max_error_m for f in ours), default=0.0)
    closest = min((f.clearance_m for f in ours), default=float("inf"))
    map_ax.set_title(f"{scenario.name}, {vehicle}: {simulation.status.value}; max tracking error "
                     f"{1000 * worst:.3g} mm, clearance {closest:.4f} m", fontsize=9)

    times = flown.track.times
    axes = [figure.add_subplot(grid[row, 1]) for row in range(4)]
    for ax in axes:
        for flight in ours:
            ax.axvspan(flight.start_s, flight.end_s, color="0.9", zorder=0)
        ax.grid(alpha=0.3)
    error = np.linalg.norm(positions - planned, axis=1)
    axes[0].plot(times, error * 1000.0, color="tab:orange", linewidth=0.8)
    axes[0].set_ylabel("tracking\nerror (mm)")
    axes[1].plot(times, flown.tilt_deg, color="tab:purple", linewidth=0.8)
    _limit(axes[1], getattr(limits, "max_tilt_deg", None), "max tilt")
    axes[1].set_ylabel("tilt (deg)")
    for rotor in range(4):
        axes[2].plot(times, flown.rotor_thrusts[:, rotor] / (flown.params.hover_thrust_n / 4), linewidth=0.6,
                     label=f"rotor {rotor}")
    axes[2].plot(times, flown.thrust_to_weight, color="black", linewidth=1.0, label="total")
    _limit(axes[2], getattr(limits, "max_thrust_to_weight", None), "max thrust/weight")
    rotor_limit = getattr(limits, "max_rotor_thrust", None)
    _limit(axes[2], None if rotor_limit is None else rotor_limit / (flown.params.hover_thrust_n / 4),
           "max rotor thrust")
    axes[2].set_ylabel("thrust / hover\nthrust")
    axes[2].legend(fontsize=6, ncol=3, loc="upper right")
    axes[3].plot(times, flown.body_rate_deg, color="tab:green", linewidth=0.8)
    _limit(axes[3], getattr(limits, "max_body_rate_deg", None), "max body rate")
    axes[3].set_ylabel("body rate\n(deg/s)")
    axes[3].set_xlabel("mission time (s); flights shaded")
    for ax in axes[1:]:
        if ax.get_legend_handles_labels()[0] and ax is not axes[2]:
            ax.legend(fontsize=7, loc="upper right")
    return figure
