"""Flight tables: what each vehicle's flight between two places costs, from the geometry's lengths.

Takes a :class:`~drake_mapp.scenario.Scenario` and the table of path lengths (``lengths[(from, to)]``,
map units, per ordered pair of region-of-interest names; optionally the paper's separate energy table) and
gives back seconds and energy per flight (:func:`vehicle_flights` for one vehicle, :func:`flight_tables`
for the fleet), the least energy between every two places with flights chained (:func:`cheapest_energy`,
through :func:`scipy.sparse.csgraph.shortest_path`), each place's capacity in force
(:func:`place_capacities`) and what makes two vehicles interchangeable (:func:`vehicle_kind`). Every stage
after the geometry (the planning model, the exact search, the fleet optimiser, the diagnosis) reads its costs
from here, so they agree.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import shortest_path

from drake_mapp.scenario import Scenario, Vehicle

Lengths = Mapping[tuple[str, str], float]


def vehicle_flights(
    vehicle: Vehicle, lengths: Lengths, energies: Lengths | None = None
) -> tuple[dict[tuple[str, str], float], dict[tuple[str, str], float]]:
    """(seconds, energy) per (from, to) flight of one vehicle, for every pair with a finite length."""
    times, spent = {}, {}
    for (a, b), length in lengths.items():
        if a == b or length is None or not math.isfinite(length):
            continue
        times[a, b] = float(length) / vehicle.speed
        spent[a, b] = float(energies[a, b]) if energies is not None else vehicle.energy_per_length * float(length)
    return times, spent


def flight_tables(
    scenario: Scenario, lengths: Lengths, energies: Lengths | None = None
) -> tuple[dict[tuple[str, str, str], float], dict[tuple[str, str, str], float]]:
    """(time, energy) per (vehicle, from, to) for every pair with a finite length."""
    times, spent = {}, {}
    for vehicle in scenario.vehicles:
        t, e = vehicle_flights(vehicle, lengths, energies)
        times.update({(vehicle.name, a, b): value for (a, b), value in t.items()})
        spent.update({(vehicle.name, a, b): value for (a, b), value in e.items()})
    return times, spent


def cheapest_energy(costs: Mapping[tuple[str, str], float], names: Sequence[str]) -> dict[tuple[str, str], float]:
    """The least energy from each place to each other with flights chained and no recharge (inf: none)."""
    index = {name: i for i, name in enumerate(names)}
    rows, cols, data = [], [], []
    for (a, b), cost in costs.items():
        if a in index and b in index and a != b:
            rows.append(index[a])
            cols.append(index[b])
            # csgraph drops explicit zeros: a free flight becomes the smallest positive float
            data.append(max(float(cost), np.finfo(float).tiny))
    graph = csr_matrix((data, (rows, cols)), shape=(len(names), len(names)))
    best = shortest_path(graph, method="auto", directed=True)
    return {(x, y): float(best[index[x], index[y]]) for x in names for y in names}


def place_capacities(scenario: Scenario) -> dict[str, int]:
    """Vehicles allowed to use each place at once, for the places where that limit can bind (fewer than the fleet)."""
    fleet = len(scenario.vehicles)
    return {
        r.name: r.vehicles_at_once
        for r in scenario.regions_of_interest
        if r.vehicles_at_once is not None and r.vehicles_at_once < fleet
    }


def vehicle_kind(vehicle: Vehicle) -> tuple:
    """Everything but the name: vehicles of one kind have the same optimum for the same packages (the fleet
    optimiser's search and its lower bound both pool vehicles by it)."""
    return tuple(getattr(vehicle, f.name) for f in dataclasses.fields(vehicle) if f.name != "name")
