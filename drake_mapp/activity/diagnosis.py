"""Diagnosis: infeasibility that shows in the mission's data, found before any planner runs.

Takes a :class:`~drake_mapp.scenario.Scenario` and the table of path lengths (optionally the energy table)
and raises :class:`~drake_mapp.exceptions.InfeasibleMission` naming the reason when a vehicle cannot reach
its finish or a package has no vehicle that can carry it (a leg no full battery covers, places no start or
reachable station is within a battery of); returns None when it finds nothing. Necessary conditions
only: a mission that passes may still be infeasible (the exact search or the fleet optimiser proves it).
"""

from __future__ import annotations

from collections.abc import Mapping

from drake_mapp.activity.tables import Lengths, cheapest_energy, vehicle_flights
from drake_mapp.exceptions import InfeasibleMission
from drake_mapp.scenario import Scenario, Vehicle


def _vehicle_reach(scenario: Scenario, vehicle: Vehicle, cheapest: Mapping) -> tuple[dict[str, float], set[str]]:
    """The stations a vehicle can ever reach (with the budget it may leave each with) and every place it reaches."""
    stations = [r.name for r in scenario.regions_of_interest if r.kind == "recharge"]
    budget = {vehicle.start: vehicle.initial_energy}
    reached_stations: set[str] = set()
    frontier = [vehicle.start]
    while frontier:
        here = frontier.pop()
        for s in stations:
            if s not in reached_stations and cheapest[here, s] <= budget[here] + 1e-9:
                reached_stations.add(s)
                budget[s] = max(budget.get(s, 0.0), vehicle.energy_capacity)
                frontier.append(s)
    places = {y for x, e in budget.items() for y in scenario.roi_names if cheapest[x, y] <= e + 1e-9}
    return budget, places


def diagnose_mission(scenario: Scenario, lengths: Lengths, *, energies: Lengths | None = None) -> None:
    """Raise InfeasibleMission if the data alone shows the mission cannot be done.

    Checks necessary conditions only (a mission that passes may still be infeasible): each vehicle
    reaches its finish; each package has a vehicle that can fly from a place it may leave with some
    budget (its start, or a station it can reach, full) to the origin, carry the package to the destination
    without recharging, and still reach a station or its finish.
    """
    names = list(scenario.roi_names)
    stations = {r.name for r in scenario.regions_of_interest if r.kind == "recharge"}
    reasons = []
    reach = {}
    for vehicle in scenario.vehicles:
        cheapest = cheapest_energy(vehicle_flights(vehicle, lengths, energies)[1], names)
        budget, places = _vehicle_reach(scenario, vehicle, cheapest)
        reached = sorted(s for s in budget if s in stations)
        if reached:
            note = f"it reaches recharge stations {', '.join(reached)}"
        elif stations:
            nearest = min(stations, key=lambda s: cheapest[vehicle.start, s])
            note = (
                f"it reaches no recharge station (the nearest, {nearest}, needs {cheapest[vehicle.start, nearest]:.6g})"
            )
        else:
            note = "there is no recharge station"
        note = f"from {vehicle.start} with {vehicle.initial_energy:g} energy {note}"
        reach[vehicle.name] = (cheapest, budget, places, note)
        if vehicle.finish not in places:
            reasons.append(
                f"{vehicle.name} cannot reach its finish {vehicle.finish}: {note}, and no place it "
                f"can leave with a charge is within a battery of {vehicle.finish}"
            )
    for package in scenario.packages:
        why = []
        for vehicle in scenario.vehicles:
            cheapest, budget, places, note = reach[vehicle.name]
            leg = cheapest[package.origin, package.destination]
            sinks = [s for s in budget if s in stations] + [vehicle.finish]
            onward = min(cheapest[package.destination, s] for s in sinks)
            possible = any(cheapest[src, package.origin] + leg + onward <= e + 1e-9 for src, e in budget.items())
            if possible:
                break
            if leg > vehicle.energy_capacity:
                why.append(
                    f"{vehicle.name}: the leg {package.origin}->{package.destination} needs {leg:.6g} energy, "
                    f"more than a full battery ({vehicle.energy_capacity:g})"
                )
            elif package.origin not in places or package.destination not in places:
                missing = [x for x in (package.origin, package.destination) if x not in places]
                why.append(f"{vehicle.name}: cannot reach {', '.join(missing)} ({note})")
            else:
                why.append(
                    f"{vehicle.name}: no reachable start or recharge station lets it fly to "
                    f"{package.origin}, carry the package to {package.destination} and then reach a "
                    f"recharge station or its finish on one battery"
                )
        else:
            reasons.append(
                f"package {package.name} ({package.origin}->{package.destination}) cannot be "
                f"delivered: " + "; ".join(why)
            )
    if reasons:
        raise InfeasibleMission("; ".join(reasons))
