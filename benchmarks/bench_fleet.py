"""Benchmark of the fleet optimiser: makespan, proven lower bound, gap and time against the other planners.

Generates fleets of 2, 3 and 5 vehicles with 4, 8, 12 and 20 packages and 2-4 recharge stations (one
vehicle charging at a time, the default) on random maps of places (straight-line lengths between 12 random
places in a 40 x 40 square, depots, customers and stations; a fixed seed per size), and prints one Markdown
row per (size, method): the makespan, the proven lower bound, the gap, the time, and whether the
independent replay accepts the plan including the capacity of places. Methods: the fleet optimiser
(:mod:`drake_mapp.activity.fleet.optimiser`; for the makespan its threshold search, ``fleet-bb`` its branch and
bound
over
assignments instead, as for the energy objective), the exact search
(:func:`drake_mapp.activity.exact.search.optimal_plan`,
where it finishes) and the UP engines (``kairos``, ``tamer``) through the portfolio (UP validation and the
replay); ``bound`` runs the fleet optimiser's lower bound alone (:mod:`drake_mapp.activity.fleet.bound`) for
the whole budget and prints it with the exact value of the best assignment its rounds met.
``--maps`` adds the bundled examples' maps (``paper_delivery``, ``city_block``, ``two_quadcopters``: their
obstacles and places, lengths from the linear paths of their free-space cover, copies of their first vehicle at
their depots, random packages between their places that are not stations). Separation in the air is judged
downstream of the activity plan, by flying it: with ``--fly``, on a bundled map, the fleet optimiser's plan is
flown end to end (:func:`~drake_mapp.mission.plan_mission` with the cover reused: smooth paths, the replay,
separation after the fact and the planner-aware rounds) and a row gives the flown makespan and the closest
approach between flying vehicles against the separation.

``--batteries free`` gives the random maps batteries that never need a station (the same places and packages), and
``--peer`` runs OR-Tools routing (:mod:`drake_mapp.bench.routing_peer`, the ``bench`` extra) on every instance
where no vehicle needs to recharge, with the same table, service times, return rule and budget: its makespan is a
row of its own, and each method's row gives the ratio of its makespan to OR-Tools' (below 1: ours is shorter).
On instances with recharges only the bound and the gap are printed. The last table gives, per size and method,
the medians over the seeds.

Run: ``python benchmarks/bench_fleet.py [--sizes 3x8,5x20] [--methods fleet,fleet-bb,reference,kairos,tamer,bound]
[--budget 60] [--objective makespan|energy] [--maps random,paper_delivery,city_block,two_quadcopters] [--fly]
[--batteries recharge|free|both] [--peer]``.
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import random
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from drake_mapp.activity.exact.search import optimal_plan  # noqa: E402
from drake_mapp.activity.fleet.bound import fleet_lower_bound  # noqa: E402
from drake_mapp.activity.fleet.optimiser import FleetOptions, optimise_fleet  # noqa: E402
from drake_mapp.activity.fleet.oracle import VehicleOracle  # noqa: E402
from drake_mapp.activity.portfolio.options import PortfolioOptions  # noqa: E402
from drake_mapp.activity.portfolio.supervisor import plan_activities  # noqa: E402
from drake_mapp.bench.routing_peer import needs_no_recharge, ortools_makespan  # noqa: E402
from drake_mapp.environment import machine_description  # noqa: E402
from drake_mapp.exceptions import DrakeMappError  # noqa: E402
from drake_mapp.geometry.inflation import inflate_scenario  # noqa: E402
from drake_mapp.geometry.stage import build_geometry  # noqa: E402
from drake_mapp.mission import plan_mission  # noqa: E402
from drake_mapp.mission.options import MissionOptions  # noqa: E402
from drake_mapp.scenario import Package  # noqa: E402
from drake_mapp.scenario.examples import load_example  # noqa: E402
from drake_mapp.testing.fleets import random_fleet  # noqa: E402

SIZES = [(v, p) for v in (2, 3, 5) for p in (4, 8, 12, 20)]
GOALS = {(3, 8): "proven within 1 % in <= 10 s", (5, 20): "within 5 % of its bound in <= 60 s",
         (2, 20): "no worse than OR-Tools (free); gap <= 5 % in 60 s", (3, 20): "the same",
         (3, 30): "no worse than OR-Tools (free)", (5, 40): "no worse than OR-Tools (free); gap <= 10 % in 120 s"}



MAPS = ("random", "paper_delivery", "city_block", "two_quadcopters")
"""``random``: places in a square with straight-line lengths; the others: the bundled examples' maps."""
_GEOMETRY: dict[str, object] = {}


def bundled_fleet(name: str, vehicles: int, packages: int, seed: int = 0):
    """A bundled example's map (obstacles, places, the linear paths' lengths, its free-space cover computed once)
    with copies of its first vehicle at its depots and random packages between its places that are not stations."""
    base = load_example(name)
    if name not in _GEOMETRY:
        _GEOMETRY[name] = build_geometry(inflate_scenario(base))
    geometry = _GEOMETRY[name]
    rng = random.Random(1000 * vehicles + packages + seed)
    depots = [r.name for r in base.regions_of_interest if r.kind == "depot"] or [base.vehicles[0].start]
    places = [r.name for r in base.regions_of_interest if r.kind != "recharge"]
    template = base.vehicles[0]
    fleet = tuple(
        dataclasses.replace(template, name=f"uav{i}", start=depots[i % len(depots)], finish=depots[i % len(depots)])
        for i in range(vehicles)
    )
    parcels = tuple(Package(f"p{i}", *rng.sample(places, 2)) for i in range(packages))
    scenario = dataclasses.replace(base, name=f"{name}_{vehicles}x{packages}", vehicles=fleet, packages=parcels)
    stations = sum(r.kind == "recharge" for r in base.regions_of_interest)
    return scenario, geometry.distances.lengths(), stations


def fly(scenario, where: str, budget: float) -> str:
    """The fleet optimiser's plan flown end to end on the map (cover reused): separated makespan and closest
    approach in the air against the separation, or why it failed."""
    options = MissionOptions(planner=PortfolioOptions(engines=("fleet",), time_budget_s=budget))
    try:
        plan = plan_mission(scenario, options=options, cover=_GEOMETRY[where].cover)
    except DrakeMappError as error:
        return f"failed: {str(error)[:50]}"
    closest = plan.separation.closest if plan.separation is not None else None
    if closest is None:
        return f"{plan.status}, flown {plan.replay.makespan:.1f} s, none fly together"
    holds = "holds" if not closest.conflict else "VIOLATED"
    return (f"{plan.status}, flown {plan.replay.makespan:.1f} s, closest {closest.distance:.3f} "
            f"(separation {closest.required:.3f}) {holds}")


def _cell(value, digits=1):
    return "-" if value is None else f"{value:.{digits}f}"


def run(method: str, scenario, lengths, budget: float, objective: str):
    started = time.monotonic()
    try:
        if method in ("fleet", "fleet-bb"):  # fleet-bb: branch and bound over assignments, no threshold search
            options = FleetOptions(time_limit_s=budget, objective=objective, threshold_search=method == "fleet")
            plan = optimise_fleet(scenario, lengths, options=options)
        elif method == "reference":
            plan = optimal_plan(scenario, lengths, epsilon=0.001, time_limit_s=budget)
        else:
            plan = plan_activities(scenario, lengths, options=PortfolioOptions(engines=(method,), time_budget_s=budget))
    except DrakeMappError as error:
        return None, time.monotonic() - started, str(error)[:60]
    return plan, time.monotonic() - started, ""


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default=",".join(f"{v}x{p}" for v, p in SIZES), help="VxP,... (default: all)")
    parser.add_argument("--methods", default="fleet,reference,kairos,tamer")
    parser.add_argument("--budget", type=float, default=60.0, help="seconds per method and size (default 60)")
    parser.add_argument("--objective", default="makespan", choices=("makespan", "energy"), help="fleet optimiser")
    parser.add_argument("--seeds", type=int, default=1, help="random maps per size (default 1)")
    parser.add_argument("--maps", default="random", help=f"comma-separated, of {', '.join(MAPS)} (default random)")
    parser.add_argument("--fly", action="store_true",
                        help="on a bundled map, also fly the fleet optimiser's plan (separation in the air)")
    parser.add_argument("--batteries", default="recharge", choices=("recharge", "free", "both"),
                        help="random maps: batteries that need the stations, that never do, or both")
    parser.add_argument("--peer", action="store_true", help="OR-Tools routing where no vehicle needs to recharge")
    args = parser.parse_args(argv)
    maps = args.maps.split(",")
    if unknown := sorted(set(maps) - set(MAPS)):
        parser.error(f"unknown map(s) {', '.join(unknown)}: choose from {', '.join(MAPS)}")
    sizes = [tuple(int(x) for x in size.split("x")) for size in args.sizes.split(",")]
    print(f"machine: {machine_description()}")
    print(f"budget {args.budget:g} s per method and size; objective {args.objective}\n")
    print(
        "| fleet | stations | method | status | makespan (s) | objective: value | lower bound | gap | time (s) "
        "| replay + capacity | / OR-Tools | column bound: value, s, s back; route iterations |"
    )
    print("| --- | ---: | --- | --- | ---: | ---: | ---: | ---: | ---: | --- | ---: | --- |")
    batteries = {"recharge": (True,), "free": (False,), "both": (True, False)}[args.batteries]
    summary: dict[tuple[str, str], list[tuple[float, float | None, float | None]]] = {}
    for where, (vehicles, packages), recharge, seed in itertools.product(maps, sizes, batteries, range(args.seeds)):
        if where == "random":
            scenario, lengths, stations = random_fleet(vehicles, packages, seed, recharge=recharge)
        else:
            scenario, lengths, stations = bundled_fleet(where, vehicles, packages, seed)
        label = f"{vehicles}x{packages}" if where == "random" else f"{where} {vehicles}x{packages}"
        label += "" if recharge or where != "random" else " free"
        peer = None
        if args.peer and needs_no_recharge(scenario, lengths):
            found = ortools_makespan(scenario, lengths, args.budget)
            peer = found.makespan
            print(f"| {label} | {stations} | OR-Tools | {found.status} | {_cell(peer)} | - | - | - "
                  f"| {found.time_s:.1f} | - | - | - |", flush=True)
            if peer is not None:
                summary.setdefault((label, "OR-Tools"), []).append((peer, None, None))
        for method in args.methods.split(","):
            if method == "bound":  # the lower bound alone (fleet_bound) for the whole budget: where the gap comes from
                oracle = VehicleOracle(scenario, lengths, None, FleetOptions(objective=args.objective), None)
                started = time.monotonic()
                found = fleet_lower_bound(
                    scenario, lengths, objective=args.objective, exact=oracle.value, time_limit_s=args.budget
                )
                print(
                    f"| {label} | {stations} | bound | {found.status}, {found.rounds} rounds | - "
                    f"| its best assignment: {_cell(found.upper)} | {_cell(found.value)} | - "
                    f"| {time.monotonic() - started:.1f} | - | - | - |",
                    flush=True,
                )
                continue
            plan, spent, note = run(method, scenario, lengths, args.budget, args.objective)
            if plan is None or not plan.schedule:
                status = note or (plan.status if plan else "-")
                print(f"| {label} | {stations} | {method} | {status} | - | - | - | - | {spent:.1f} | - | - | - |")
                continue
            checked = "ok" if plan.replay is not None and plan.replay.ok else "REFUSED"
            gap = "-" if plan.gap is None else f"{100 * plan.gap:.2f} %"
            value = f"{plan.objective}: {_cell(plan.objective_value)}"
            ratio = None if peer is None else plan.makespan / peer
            stats = plan.reports[0] if method == "fleet" and plan.reports else None
            work = "-" if stats is None else (f"{_cell(stats.column_bound)}, {stats.column_time_s:.1f}, "
                                              f"{stats.returned_s:.1f}; {stats.route_iterations}")
            print(
                f"| {label} | {stations} | {method} | {plan.status} | {plan.makespan:.1f} | {value} "
                f"| {_cell(plan.lower_bound)} | {gap} | {spent:.1f} | {checked} | {_cell(ratio, 3)} | {work} |",
                flush=True,
            )
            summary.setdefault((label, method), []).append((plan.makespan, plan.gap, ratio))
            if args.fly and where != "random" and method == "fleet":
                flown = fly(scenario, where, args.budget)
                print(f"| {label} | {stations} | fleet, flown | {flown} | | | | | | | | |", flush=True)
    print(f"\nmedians over {args.seeds} seed(s), budget {args.budget:g} s\n")
    print("| fleet | method | makespan (s) | gap | / OR-Tools |")
    print("| --- | --- | ---: | ---: | ---: |")
    for (label, method), rows in summary.items():

        def median(values, digits=1, scale=1.0):
            kept = [x for x in values if x is not None]
            return "-" if not kept else f"{scale * statistics.median(kept):.{digits}f}"

        gap = median([g for _, g, _ in rows], 2, 100.0)
        print(f"| {label} | {method} | {median([m for m, _, _ in rows])} | {gap if gap == '-' else gap + ' %'} "
              f"| {median([r for _, _, r in rows], 3)} |")
    print("\ngoals: " + "; ".join(f"{v}x{p}: {goal}" for (v, p), goal in GOALS.items()))


if __name__ == "__main__":
    main()
