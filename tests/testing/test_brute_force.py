"""The brute-force optima the planners are checked against, checked themselves on missions solved by hand: a
recharge forced on the way out, an impossible battery, the energy objective, capacity and two vehicles
sharing the work."""

from __future__ import annotations

import dataclasses
import itertools
import math

import pytest

from drake_mapp.scenario import scenario_from_dict
from drake_mapp.testing.brute_force import _stop_choices, fleet_optimum, vehicle_optimum
from drake_mapp.testing.builders import box

LENGTHS = {("depot", "x"): 10.0, ("depot", "s"): 5.0, ("x", "s"): 5.0}
LENGTHS |= {(b, a): v for (a, b), v in LENGTHS.items()}


def _line(**vehicle):
    """depot and x 10 apart, a station s 5 from both; one package x -> depot; pickup and delivery take 2 s."""
    fields = {"name": "v", "start": "depot", "finish": "depot", "speed": 1.0, "energy_capacity": 15,
              "initial_energy": 12, "energy_per_length": 1.0, "recharge_rate": 2.0} | vehicle
    return scenario_from_dict({
        "bounds": {"min": [-20, -20], "max": [20, 20]},
        "regions_of_interest": {"depot": {"kind": "depot", "box": box(0, 0)},
                                "x": {"kind": "customer", "box": box(10, 0)},
                                "s": {"kind": "recharge", "box": box(5, 5)}},
        "vehicles": [fields],
        "packages": [{"name": "p", "from": "x", "to": "depot"}],
        "actions": {"pickup_duration": 2.0, "deliver_duration": 2.0}})


def test_a_recharge_on_the_way_out_by_hand():
    # 20 to fly, 12 on board, no charging with the parcel: depot -> s (5), charge 7 -> 15 (8 needed: 4 s at 2),
    # s -> x (5), pickup 2, x -> depot 10, deliver 2: 5 + 4 + 5 + 2 + 10 + 2 = 28 s, 20 energy flown
    scenario = _line()
    vehicle = scenario.vehicles[0]
    assert vehicle_optimum(scenario, vehicle, list(scenario.packages), LENGTHS) == pytest.approx(28.0)
    assert vehicle_optimum(scenario, vehicle, list(scenario.packages), LENGTHS, objective="energy") == \
        pytest.approx(20.0)
    full = _line(initial_energy=20, energy_capacity=20)  # straight there and back: 10 + 2 + 10 + 2 = 24 s
    assert vehicle_optimum(full, full.vehicles[0], list(full.packages), LENGTHS) == pytest.approx(24.0)
    half = _line(initial_energy=15, energy_capacity=20)  # 5 short: via s, charge 5 in 2.5 s -> 26.5 s
    assert vehicle_optimum(half, half.vehicles[0], list(half.packages), LENGTHS) == pytest.approx(26.5)


def test_an_impossible_battery_is_infinite():
    small = _line(energy_capacity=12)  # x -> depot loaded (10) after reaching x: 12 cannot do both legs
    assert vehicle_optimum(small, small.vehicles[0], list(small.packages), LENGTHS) == math.inf
    no_stops = _line()
    assert vehicle_optimum(no_stops, no_stops.vehicles[0], list(no_stops.packages), LENGTHS, max_stops=0) == math.inf


def test_two_vehicles_split_the_parcels_and_the_fleet_takes_the_longer_share():
    scenario = _line(initial_energy=20, energy_capacity=20)
    second_parcel = dataclasses.replace(scenario.packages[0], name="q", origin="s", destination="depot")
    twin = dataclasses.replace(scenario.vehicles[0], name="w")
    one = dataclasses.replace(scenario, packages=(*scenario.packages, second_parcel))
    two = dataclasses.replace(one, vehicles=(*one.vehicles, twin))
    alone = vehicle_optimum(one, one.vehicles[0], list(one.packages), LENGTHS)
    # together: v fetches p (24 s), w fetches q: depot -> s 5, pickup 2, s -> depot 5, deliver 2 = 14 s
    assert fleet_optimum(two, LENGTHS) == pytest.approx(24.0) and alone > 24.0 + 1.0
    assert fleet_optimum(one, LENGTHS) == pytest.approx(alone)


@pytest.mark.parametrize("gaps, stations, most",
                         [(0, ["s"], 2), (3, ["s"], 2), (4, ["a", "b"], 2), (2, ["a", "b", "c"], 3)])
def test_the_station_choices_are_every_way_to_make_at_most_so_many_visits(gaps, stations, most):
    """Each gap gets a sequence of station visits, at most ``most`` in all: the same choices (in the same order) as
    every combination of per-gap sequences filtered by their total."""
    per_gap = [visits for count in range(most + 1) for visits in itertools.product(stations, repeat=count)]
    every = [c for c in itertools.product(per_gap, repeat=gaps) if sum(len(visits) for visits in c) <= most]
    assert list(_stop_choices(gaps, stations, most)) == every
