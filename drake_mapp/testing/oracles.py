"""Independent checks for the tests, written apart from the code they check (no Drake, no drake_mapp geometry,
no replay): a point-in-convex-polygon test by cross products, the exact shortest free path length by Dijkstra
on the visibility graph of the obstacle corners, a Bezier chain sampled by Bernstein sums, lon/lat to metres by
a projection of pyproj's other than the one drake_mapp uses, and a ledger of a schedule (every vehicle's place,
battery and cargo, action by action) that lists what a plan breaks."""

from __future__ import annotations

import heapq

import numpy as np

from drake_mapp.scenario import Scenario


def strictly_inside_polygon(vertices: np.ndarray, points: np.ndarray, margin: float = 1e-6) -> np.ndarray:
    """Independent 2D test (cross products, no Drake): which points lie in a convex polygon's interior.

    (The next vertices by slicing and the edge lengths by ``sqrt``: ``np.roll`` and ``np.linalg.norm`` took
    most of the time of the tests' many calls on small arrays; the same numbers.)"""
    following = np.concatenate([vertices[1:], vertices[:1]])
    edges = following - vertices
    area = np.sum(vertices[:, 0] * following[:, 1] - following[:, 0] * vertices[:, 1])
    sign = 1.0 if area > 0 else -1.0
    rel = points[:, None, :] - vertices[None, :, :]
    cross = edges[None, :, 0] * rel[:, :, 1] - edges[None, :, 1] * rel[:, :, 0]
    lengths = np.sqrt(edges[:, 0] * edges[:, 0] + edges[:, 1] * edges[:, 1])
    return np.all(sign * cross / lengths[None, :] > margin, axis=1)


def shortest_free_lengths(scenario: Scenario, points: dict[str, np.ndarray]) -> dict[tuple[str, str], float]:
    """Independent check (no Drake, no drake_mapp geometry): the exact shortest obstacle-avoiding path length
    between every two named points, by Dijkstra on the visibility graph of the obstacle corners.

    Corners are moved 1e-7 out from their polygon's centroid; a segment is blocked by a polygon when it
    properly crosses one of its edges or one of 9 points along it lies strictly inside it (this catches
    diagonals between corners of one polygon). 2D only.
    """
    polygons = [obstacle.vertices for obstacle in scenario.obstacles]
    names = list(points)
    nodes = [np.asarray(points[name], dtype=float) for name in names]
    for polygon in polygons:
        centre = polygon.mean(axis=0)
        for vertex in polygon:
            out = vertex + 1e-7 * (vertex - centre) / np.linalg.norm(vertex - centre)
            inside_bounds = np.all(out >= scenario.bounds_min) and np.all(out <= scenario.bounds_max)
            if inside_bounds and not any(strictly_inside_polygon(p, out[None, :], 0.0)[0] for p in polygons):
                nodes.append(out)
    nodes_array = np.array(nodes)
    count = len(nodes_array)
    i, j = np.triu_indices(count, k=1)
    p, q = nodes_array[i], nodes_array[j]
    blocked = np.zeros(len(i), dtype=bool)

    def orientation(a, b, c):
        return (b[..., 0] - a[..., 0]) * (c[..., 1] - a[..., 1]) - (b[..., 1] - a[..., 1]) * (c[..., 0] - a[..., 0])

    t = np.linspace(0.1, 0.9, 9)
    along = p[:, None, :] + t[None, :, None] * (q - p)[:, None, :]
    for polygon in polygons:
        for a, b in zip(polygon, np.roll(polygon, -1, axis=0), strict=True):
            d1, d2 = orientation(a, b, p), orientation(a, b, q)
            d3, d4 = orientation(p, q, a[None, :]), orientation(p, q, b[None, :])
            blocked |= (d1 * d2 < 0) & (d3 * d4 < 0)
        blocked |= strictly_inside_polygon(polygon, along.reshape(-1, 2), 1e-9).reshape(len(i), -1).any(axis=1)
    neighbours: list[list[tuple[int, float]]] = [[] for _ in range(count)]
    for a, b, length in zip(i[~blocked], j[~blocked], np.linalg.norm(q - p, axis=1)[~blocked], strict=True):
        neighbours[a].append((b, float(length)))
        neighbours[b].append((a, float(length)))
    lengths: dict[tuple[str, str], float] = {}
    for source, name in enumerate(names):
        best = np.full(count, np.inf)
        best[source] = 0.0
        queue = [(0.0, source)]
        while queue:
            distance, node = heapq.heappop(queue)
            if distance > best[node]:
                continue
            for other, step in neighbours[node]:
                if distance + step < best[other]:
                    best[other] = distance + step
                    heapq.heappush(queue, (best[other], other))
        lengths.update({(name, other): float(best[k]) for k, other in enumerate(names) if k != source})
    return lengths


def bezier_chain_points(segments, per_segment: int = 2000) -> np.ndarray:
    """``(count, dimension)`` points along a chain of Bezier segments (each with ``control_points``), evaluated
    as Bernstein sums at ``per_segment`` + 1 equally spaced parameters each (not by Drake, not by subdivision)."""
    from math import comb

    s = np.linspace(0.0, 1.0, per_segment + 1)[:, None]
    points = []
    for segment in segments:
        control = np.asarray(segment.control_points, dtype=float)
        n = len(control) - 1
        basis = np.hstack([comb(n, i) * s**i * (1 - s) ** (n - i) for i in range(n + 1)])
        points.append(basis @ control)
    return np.vstack(points)


def lonlat_to_metres(origin: tuple[float, float]):
    """A function mapping ``(count, 2)`` [lon, lat] degrees to east/north metres at ``origin`` by pyproj's
    azimuthal equidistant projection (drake_mapp's frame is a transverse Mercator: within a few hundred metres
    of the origin the two agree to far below a millimetre, so a swapped axis or a wrong origin shows at once)."""
    from pyproj import Transformer

    lon, lat = origin
    transformer = Transformer.from_crs("EPSG:4326", f"+proj=aeqd +lat_0={lat} +lon_0={lon} +datum=WGS84 +units=m",
                                       always_xy=True)

    def to_metres(lonlat) -> np.ndarray:
        points = np.atleast_2d(np.asarray(lonlat, dtype=float))
        x, y = transformer.transform(points[:, 0], points[:, 1])
        return np.column_stack([x, y])

    return to_metres


def schedule_faults(scenario: Scenario, schedule, lengths, *, energies=None, tolerance: float = 1e-6) -> list[str]:
    """Independent check of an activity plan (no drake_mapp replay): walks each vehicle's actions in time
    order with its own ledger of place, battery and cargo, and lists every fault; an empty list is a good plan.

    The rules, from the scenario alone: a vehicle's actions do not overlap; each starts where the last left the
    vehicle; a flight lasts at least length / speed and costs ``energy_per_length x length`` (or
    ``energies[origin, target]`` when given), which the battery must hold; a recharge happens at a station
    with nothing on board and fills at the recharge rate up to the capacity; a package is picked up once, at
    its origin, within the vehicle's capacity, and delivered by the vehicle carrying it at its destination; at
    the end every package is delivered and every vehicle at its finish; no place holds more vehicles at once
    (pickup, deliver, recharge) than it takes.
    """
    faults: list[str] = []
    vehicles = {vehicle.name: vehicle for vehicle in scenario.vehicles}
    packages = {package.name: package for package in scenario.packages}
    stations = {roi.name for roi in scenario.regions_of_interest if roi.kind == "recharge"}
    own: dict[str, list] = {name: [] for name in vehicles}
    for item in schedule:
        if not item.parameters or item.parameters[0] not in vehicles:
            faults.append(f"{item.action} {item.parameters}: no such vehicle")
        else:
            own[item.parameters[0]].append(item)
    picked, delivered = set(), set()
    for name, vehicle in vehicles.items():
        place, battery, free_at, cargo = vehicle.start, float(vehicle.initial_energy), 0.0, set()
        for item in sorted(own[name], key=lambda item: item.start):
            where = f"{name} at t={item.start:.3f} ({item.action})"
            if item.start < free_at - tolerance:
                faults.append(f"{where}: starts before its previous action ends ({free_at:.3f})")
            free_at = item.start + item.duration
            arguments = item.parameters[1:]
            if item.action == "navigate":
                origin, target = arguments
                if (origin, target) not in lengths:
                    faults.append(f"{where}: no route {origin} -> {target}")
                    place = target
                    continue
                length = float(lengths[origin, target])
                if origin != place:
                    faults.append(f"{where}: flies from {origin} but is at {place}")
                if item.duration < length / vehicle.speed - tolerance:
                    faults.append(f"{where}: {item.duration:.6g} s is faster than the speed allows")
                battery -= (vehicle.energy_per_length * length if energies is None
                            else float(energies[origin, target]))
                if battery < -tolerance:
                    faults.append(f"{where}: battery {battery:.6g} below zero")
                place = target
            elif item.action == "recharge":
                (station,) = arguments
                if station != place or station not in stations:
                    faults.append(f"{where}: recharges at {station}, is at {place} (stations: {sorted(stations)})")
                if cargo:
                    faults.append(f"{where}: recharges carrying {sorted(cargo)}")
                battery = min(float(vehicle.energy_capacity), battery + vehicle.recharge_rate * item.duration)
            elif item.action in ("pickup", "deliver"):
                package, at = arguments
                goal = packages[package].origin if item.action == "pickup" else packages[package].destination
                if at != place or at != goal:
                    faults.append(f"{where}: {item.action} of {package} at {at}, is at {place}, should be {goal}")
                if item.action == "pickup":
                    if package in picked or len(cargo) >= vehicle.capacity:
                        faults.append(f"{where}: {package} picked up twice or over capacity {vehicle.capacity}")
                    picked.add(package)
                    cargo.add(package)
                elif package not in cargo:
                    faults.append(f"{where}: delivers {package}, which it does not carry")
                else:
                    cargo.remove(package)
                    delivered.add(package)
            else:
                faults.append(f"{where}: unknown action")
        if place != vehicle.finish:
            faults.append(f"{name} ends at {place}, not at its finish {vehicle.finish}")
    faults += [f"{package} is never delivered" for package in sorted(set(packages) - delivered)]
    for roi in scenario.regions_of_interest:
        limit = roi.capacity if roi.capacity is not None else (1 if roi.kind == "recharge" else None)
        uses = [(item.start, item.start + item.duration) for item in schedule
                if item.action != "navigate" and item.parameters[-1] == roi.name and item.duration > tolerance]
        for start, _ in uses:  # the most vehicles at once is reached at some use's start
            present = sum(1 for other_start, other_end in uses if other_start <= start < other_end - tolerance)
            if limit is not None and present > limit:
                faults.append(f"{roi.name} holds {present} vehicles at t={start:.3f}, takes {limit}")
    return faults


def misocp_enumerated_optimum(regions, start, goal, segments: int, sequences) -> tuple[float, tuple[int, ...]]:
    """The mixed-integer baseline's optimum over the given region sequences (one region per segment), each the
    paper's big-M program with its binaries fixed: a convex program, solved by Drake's branch and bound over
    Clarabel (no SCIP, no pruning, no hull formulation). Returns (cost, sequence); (inf, ()) if none solves."""
    from pydrake.solvers import ClarabelSolver, MixedIntegerBranchAndBound

    from drake_mapp.trajectory.misocp import MisocpOptions, build_misocp_program

    best = (np.inf, ())
    for sequence in sequences:
        built = build_misocp_program(regions, start, goal, MisocpOptions(segments=segments, formulation="big_m"))
        fixed = np.zeros(built.assignment.shape)
        fixed[np.arange(segments), list(sequence)] = 1
        built.program.AddBoundingBoxConstraint(fixed.ravel(), fixed.ravel(), built.assignment.ravel())
        bnb = MixedIntegerBranchAndBound(built.program, ClarabelSolver().solver_id())
        if bnb.Solve().name == "kSolutionFound" and bnb.GetOptimalCost() < best[0]:
            best = (bnb.GetOptimalCost(), tuple(sequence))
    return best
