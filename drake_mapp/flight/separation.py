"""Separation in the air: conflicts between vehicles flying at the same time, resolved by waiting on the ground.

Takes the schedule as flown (:class:`~drake_mapp.activity.schedule.ScheduledAction` tuples), the trajectory of
every navigate action by its schedule index (a Drake ``Trajectory`` of ``BezierCurve`` pieces timed from 0 at
the navigate's start to its duration, as :attr:`~drake_mapp.trajectory.common.SmoothPath.trajectory` is), the
:class:`~drake_mapp.scenario.Scenario` and :class:`SeparationOptions`; gives a frozen :class:`SeparationResult`:
the schedule with departures delayed so that every two vehicles flying at once stay at least their separation
apart at every moment, the waits, the conflicts found before, the closest approach after and the makespan cost.

Only flights count: a vehicle standing in a region of interest (before, between or after its flights, picking
up, delivering, recharging or waiting) is on the ground, where the capacity of the place governs it.

Closest approach of two flights: a branch and bound in time over the window both fly. On an interval whose
ends have offsets ``r_a, r_b`` (first minus second), the distance stays above two certified bounds built from
the Bezier control points (convex hull property): ``(|r_a| + |r_b| - v * width) / 2`` with ``v`` the two speed
bounds summed (largest derivative control points), and the chord's distance from 0 less ``a * width^2 / 8``
with ``a`` the acceleration bounds summed (second derivative control points; plus ``width / 4`` times any jump of
velocity at a joint). The second bound keeps the search short for vehicles flying together. Intervals that
might hold a distance more than ``tolerance`` below the best sample are split until none is left; the best
sample is then polished by a bounded scalar minimisation. A conflict is a certified lower bound below the
separation, so a pair called clear is clear for the continuous curves.

Resolution delays departures: a vehicle waits where it stands before a flight, and its later actions shift
alike (no energy is spent waiting, so battery and goals are unchanged; the caller replays to confirm). Flights
are placed one at a time in a priority order, each at the earliest start that keeps it clear of every flight
already placed. The earliest start is found without gaps: if a flight shifted by ``d`` comes within ``c`` of a
placed flight needing ``s``, no shift below ``d + (s - c) / v`` can clear it (``v`` its speed bound), so the
search jumps there. Several orders are tried (first come first served, and every priority order of the vehicles
up to ``max_priority_orders``); the one with the lowest makespan wins (the search stops early when the waits
cost no makespan). Where its waits still cost makespan, a local search swaps who waits for whom in one
conflict at a time, keeping a swap that lowers the makespan (``max_swaps`` placements at most). Delaying always succeeds (at worst the
flights are serialised), so a separated schedule is always returned when ``resolve`` is on.
"""

from __future__ import annotations

import enum
import itertools
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np
from scipy.optimize import minimize_scalar

from drake_mapp.activity.schedule import TIME_TOLERANCE, ScheduledAction
from drake_mapp.scenario import Scenario

DEFAULT_SEPARATION_MARGIN = 0.02
"""Without ``Scenario.separation``: the margin added to the two vehicles' radii, as a fraction of the map's
diagonal (1.13 map units on the paper's 40 x 40 map), so that vehicles without a radius keep a real distance."""


def required_separation(scenario: Scenario, first: str, second: str) -> float:
    """The least distance vehicles ``first`` and ``second`` keep while both fly.

    ``Scenario.separation`` when given; otherwise the sum of their radii (0 for a vehicle without one) plus
    :data:`DEFAULT_SEPARATION_MARGIN` x the map's diagonal.
    """
    asked = getattr(scenario, "separation", None)
    if asked is not None:
        return float(asked)

    def radius(name: str) -> float:
        return float(getattr(scenario.vehicle(name), "radius", None) or 0.0)

    diagonal = float(np.linalg.norm(np.asarray(scenario.bounds_max) - np.asarray(scenario.bounds_min)))
    return radius(first) + radius(second) + DEFAULT_SEPARATION_MARGIN * diagonal


@dataclass(frozen=True, kw_only=True)
class SeparationOptions:
    """Options of :func:`separate_flights`."""

    resolve: bool = True
    """Delay departures until no conflict is left; False only measures (status ``conflicts`` if any)."""
    tolerance: float = 1e-3
    """Fraction of the separation: how far the true distance may dip below the samples (sets the time step)."""
    max_samples: int = 200_000
    """Cap on the samples of one pair of flights (the step is coarsened beyond it; the bound stays certified)."""
    max_priority_orders: int = 6
    """Try every priority order of the vehicles when there are at most this many (3 vehicles: 6; 4 would need
    24), else each vehicle first in turn; first come first served is always tried."""

    max_swaps: int = 30
    """Placements the local search may try after the best order, where a wait costs makespan: each swaps who
    waits for whom in one conflict (0: none)."""

    def __post_init__(self):
        if self.max_swaps < 0:
            raise ValueError(f"max_swaps must not be negative, not {self.max_swaps}")
        if not 0.0 < self.tolerance < 1.0:
            raise ValueError(f"tolerance is a fraction of the separation in (0, 1), not {self.tolerance!r}")
        if self.max_samples < 64:
            raise ValueError(f"max_samples must be at least 64, not {self.max_samples}")
        if self.max_priority_orders < 0:
            raise ValueError(f"max_priority_orders must not be negative, not {self.max_priority_orders}")


class SeparationStatus(enum.Enum):
    SEPARATED = "separated"
    """Every two simultaneous flights stay their separation apart (after the waits, if any)."""
    CONFLICTS = "conflicts"
    """Some simultaneous flights come closer (only when ``resolve`` is off)."""


@dataclass(frozen=True)
class Approach:
    """The closest approach of two flights while both are in the air."""

    first: int
    second: int
    """Schedule indices of the two navigate actions."""
    first_vehicle: str
    second_vehicle: str
    time_s: float
    """Mission time of the closest approach."""
    distance: float
    """Distance at ``time_s`` (an attained value: the true minimum is at most this)."""
    lower_bound: float
    """Certified: the distance never falls below this while both fly."""
    required: float

    @property
    def margin(self) -> float:
        return self.distance - self.required

    @property
    def conflict(self) -> bool:
        return self.lower_bound < self.required


@dataclass(frozen=True)
class Wait:
    """A vehicle waiting on the ground, where it stands, before one of its flights."""

    schedule_index: int
    vehicle: str
    place: str
    seconds: float


@dataclass(frozen=True)
class SeparationResult:
    """What :func:`separate_flights` found and did."""

    status: SeparationStatus
    schedule: tuple[ScheduledAction, ...]
    """The schedule with the waits (same actions, same order, later starts where a vehicle waits)."""
    waits: tuple[Wait, ...]
    conflicts: tuple[Approach, ...]
    """Conflicts in the schedule as given (before any wait)."""
    closest: Approach | None
    """The pair of simultaneous flights with the least margin in ``schedule`` (None: no two vehicles fly at once)."""
    strategy: str
    """The order that won: ``none needed``, ``first come first served`` or ``priority a > b > ...``."""
    strategies_tried: int
    makespan_before: float
    makespan: float
    solve_time_s: float

    @property
    def ok(self) -> bool:
        return self.status is SeparationStatus.SEPARATED

    @property
    def makespan_cost_s(self) -> float:
        """What separation added to the makespan."""
        return self.makespan - self.makespan_before


@dataclass(frozen=True)
class _Flight:
    index: int
    vehicle: str
    start: float
    duration: float
    trajectory: object
    max_speed: float
    """A bound on the speed: the largest derivative control point of the pieces (convex hull property)."""
    max_acceleration: float
    """Likewise for the acceleration."""
    velocity_jumps: float
    """The sum over the joints of the jump in velocity (0 for a C1 path; solver round-off otherwise)."""
    breaks: np.ndarray
    """Piece start times from the flight's start, then its duration."""
    boxes: np.ndarray
    """Per piece, the box ``[lower, upper]`` of its control points (it holds the piece: convex hull property)."""

    @property
    def end(self) -> float:
        return self.start + self.duration

    def positions(self, times: np.ndarray) -> np.ndarray:
        local = np.clip(np.asarray(times, dtype=float) - self.start, 0.0, self.duration)
        return np.asarray(self.trajectory.vector_values(local)).T

    def box(self, lower: float, upper: float) -> np.ndarray:
        """A box holding the flight over mission times [lower, upper]."""
        first = max(0, int(np.searchsorted(self.breaks, lower - self.start, side="right")) - 1)
        last = max(first + 1, int(np.searchsorted(self.breaks, upper - self.start, side="left")))
        pieces = self.boxes[first:last]
        return np.stack([pieces[:, 0].min(axis=0), pieces[:, 1].max(axis=0)])


def _flight(index: int, action: ScheduledAction, trajectory) -> _Flight:
    speeds, accelerations, breaks, boxes, velocity_jump = [0.0], [0.0], [], [], 0.0
    previous_velocity = None
    for i in range(trajectory.get_number_of_segments()):
        piece = trajectory.segment(i)
        if not hasattr(piece, "MakeDerivative") or not hasattr(piece, "control_points"):
            raise TypeError(f"flight trajectories must be Bezier pieces, not {type(piece).__name__}")
        points = np.asarray(piece.control_points())
        breaks.append(piece.start_time() - trajectory.start_time())
        boxes.append(np.stack([points.min(axis=1), points.max(axis=1)]))
        if piece.end_time() - piece.start_time() > 0 and points.shape[1] > 1:
            velocity = np.asarray(piece.MakeDerivative().control_points())
            speeds.append(float(np.linalg.norm(velocity, axis=0).max()))
            if points.shape[1] > 2:
                acceleration = np.asarray(piece.MakeDerivative(2).control_points())
                accelerations.append(float(np.linalg.norm(acceleration, axis=0).max()))
            if previous_velocity is not None:
                velocity_jump += float(np.linalg.norm(velocity[:, 0] - previous_velocity))
            previous_velocity = velocity[:, -1]
    breaks.append(trajectory.end_time() - trajectory.start_time())
    return _Flight(index, action.vehicle, action.start, action.duration, trajectory, max(speeds),
                   max(accelerations), velocity_jump, np.array(breaks), np.array(boxes))


def closest_approach(first: _Flight, second: _Flight, required: float, *, options: SeparationOptions,
                     search: bool = False) -> Approach | None:
    """The closest approach of two flights over the time both fly (None if they do not overlap in time).

    Branch and bound on the time: an interval between samples at distances ``d_a, d_b`` keeps the distance
    above ``(d_a + d_b - rate * width) / 2``; intervals that might hold a distance more than ``tolerance`` below
    the best sample are split until none is left, then the best sample is polished by a bounded scalar
    minimisation. With ``search`` it stops as soon as a conflict is certain or excluded (for the resolver).
    """
    lower, upper = max(first.start, second.start), min(first.end, second.end)
    if upper - lower <= TIME_TOLERANCE:
        return None
    tolerance = max(options.tolerance * required, 1e-6)  # absolute floor: separation 0 only measures
    if search:  # the boxes of their pieces over the overlap keep them apart: clear, no sampling needed
        box_a, box_b = first.box(lower, upper), second.box(lower, upper)
        apart = float(np.linalg.norm(np.maximum(0.0, np.maximum(box_a[0] - box_b[1], box_b[0] - box_a[1]))))
        if apart >= required:
            return Approach(first=first.index, second=second.index, first_vehicle=first.vehicle,
                            second_vehicle=second.vehicle, time_s=lower, distance=math.inf, lower_bound=apart,
                            required=required)

    rate = first.max_speed + second.max_speed
    bend = first.max_acceleration + second.max_acceleration
    kinks = first.velocity_jumps + second.velocity_jumps

    def offsets(times: np.ndarray) -> np.ndarray:
        return first.positions(times) - second.positions(times)

    def gap(times: np.ndarray) -> np.ndarray:
        return np.linalg.norm(offsets(times), axis=1)

    times = np.linspace(lower, upper, 65)
    vectors = offsets(times)
    gaps = np.linalg.norm(vectors, axis=1)
    starts, ends, at_start, at_end = times[:-1], times[1:], vectors[:-1], vectors[1:]
    best = int(np.argmin(gaps))
    when, distance = float(times[best]), float(gaps[best])
    evaluated, pruned = len(times), math.inf
    while True:
        bounds = _interval_bounds(at_start, at_end, ends - starts, rate, bend, kinks)
        open_ = bounds < distance - tolerance
        if search:
            open_ &= bounds < required
        if (~open_).any():
            pruned = min(pruned, float(bounds[~open_].min()))
        if not open_.any():
            break
        if (search and distance < required) or evaluated >= options.max_samples:
            # a conflict is certain (search), or refining stops: the bound stays certified, only looser
            pruned = min(pruned, float(bounds[open_].min()))
            break
        starts, ends, at_start, at_end = starts[open_], ends[open_], at_start[open_], at_end[open_]
        pieces = 8
        fractions = np.linspace(0.0, 1.0, pieces + 1)
        grid = starts[:, None] + (ends - starts)[:, None] * fractions[None, :]
        values = np.empty(grid.shape + (at_start.shape[1],))
        values[:, 0], values[:, -1] = at_start, at_end
        inner = grid[:, 1:-1].ravel()
        values[:, 1:-1] = offsets(inner).reshape(grid.shape[0], pieces - 1, -1)
        evaluated += inner.size
        norms = np.linalg.norm(values, axis=2)
        k = int(np.argmin(norms))
        if norms.flat[k] < distance:
            when, distance = float(grid.flat[k]), float(norms.flat[k])
        starts, ends = grid[:, :-1].ravel(), grid[:, 1:].ravel()
        at_start = values[:, :-1].reshape(-1, values.shape[2])
        at_end = values[:, 1:].reshape(-1, values.shape[2])
    bound = max(0.0, min(pruned, distance))
    if not search:
        step = (upper - lower) / 64
        found = minimize_scalar(lambda t: float(gap(np.array([t]))[0]), method="bounded",
                                bounds=(max(lower, when - step), min(upper, when + step)),
                                options={"xatol": 1e-10 * max(1.0, upper)})
        if found.fun < distance:
            when, distance = float(found.x), float(found.fun)
    return Approach(first=first.index, second=second.index, first_vehicle=first.vehicle,
                    second_vehicle=second.vehicle, time_s=when, distance=distance,
                    lower_bound=min(bound, distance), required=required)


def _interval_bounds(at_start: np.ndarray, at_end: np.ndarray, widths: np.ndarray, rate: float,
                     bend: float, kinks: float) -> np.ndarray:
    """Certified lower bounds on ``|r(t)|`` over intervals, from ``r`` at their ends (rows): the larger of the
    first-order bound (``|r'| <= rate``) and the second-order one: with ``|r''| <= bend`` and jumps of ``r'``
    summing to at most ``kinks``, ``r`` stays within ``bend * width^2 / 8 + kinks * width / 4`` of its chord, so
    ``|r|`` stays above the chord's distance from 0 less that."""
    near, far = np.linalg.norm(at_start, axis=1), np.linalg.norm(at_end, axis=1)
    first_order = (near + far - rate * widths) / 2
    chord = at_end - at_start
    length2 = np.einsum("ij,ij->i", chord, chord)
    along = np.clip(-np.einsum("ij,ij->i", at_start, chord) / np.where(length2 > 0, length2, 1.0), 0.0, 1.0)
    to_chord = np.linalg.norm(at_start + along[:, None] * chord, axis=1)
    second_order = to_chord - bend * widths**2 / 8 - kinks * widths / 4
    return np.maximum(0.0, np.maximum(first_order, second_order))


def separate_flights(scenario: Scenario, schedule: Sequence[ScheduledAction], trajectories: Mapping[int, object],
                     *, options: SeparationOptions | None = None) -> SeparationResult:
    """Keep every two simultaneous flights of ``schedule`` their separation apart by delaying departures.

    Args:
        scenario: the vehicles (radii) and ``separation``.
        schedule: the schedule as flown; navigate ``i`` flies ``trajectories[i]`` from its start.
        trajectories: per navigate's schedule index, a trajectory of Bezier pieces over [0, duration].
        options: :class:`SeparationOptions`.

    Raises:
        ValueError: a navigate without a trajectory, or one whose duration differs from its action's.
    """
    options = options or SeparationOptions()
    started = time.perf_counter()
    schedule = tuple(schedule)
    flights = []
    for index, action in enumerate(schedule):
        if action.action != "navigate":
            continue
        if index not in trajectories:
            raise ValueError(f"separation: no trajectory for navigate {index} ({' '.join(action.parameters)})")
        trajectory = trajectories[index]
        length = trajectory.end_time() - trajectory.start_time()
        if abs(length - action.duration) > 1e-6 * max(1.0, action.duration):
            raise ValueError(f"separation: the trajectory of navigate {index} lasts {length:.6g} s, "
                             f"the action {action.duration:.6g} s; retime it to the action")
        flights.append(_flight(index, action, trajectory))
    names = [v.name for v in scenario.vehicles]
    required = {(a, b): required_separation(scenario, a, b) for a in names for b in names}
    makespan_before = max((a.end for a in schedule), default=0.0)
    pairs = _Pairs(required, options)
    conflicts = tuple(a for a in _approaches(flights, pairs) if a.conflict)
    waits: dict[int, float] = {}
    strategy, tried = "none needed", 0
    if conflicts and options.resolve:
        best = None
        for label, key in _strategies(flights, names, options):
            tried += 1
            candidate, blockers = _place(flights, key, pairs)
            score = (_makespan(schedule, candidate), sum(candidate.values()))
            if best is None or score < best[0]:
                best = (score, label, key, frozenset(), candidate, blockers)
            if score[0] <= makespan_before + TIME_TOLERANCE:
                break  # the waits cost no makespan: no order can do better
        if best[0][0] > makespan_before + TIME_TOLERANCE and options.max_swaps:
            best, more = _improve(schedule, flights, best, pairs, options.max_swaps)
            tried += more
        strategy, waits = best[1], best[4]
    separated = _shifted(schedule, waits)
    moved = [replace(f, start=separated[f.index].start) for f in flights]
    after = _approaches(moved, pairs)
    closest = min(after, key=lambda a: (a.margin, a.distance), default=None)
    status = SeparationStatus.CONFLICTS if any(a.conflict for a in after) else SeparationStatus.SEPARATED
    wait_list = tuple(Wait(i, schedule[i].vehicle, schedule[i].parameters[1], seconds)
                      for i, seconds in sorted(waits.items()) if seconds > 0)
    return SeparationResult(status=status, schedule=separated, waits=wait_list, conflicts=conflicts,
                            closest=closest, strategy=strategy, strategies_tried=tried,
                            makespan_before=makespan_before, makespan=max((a.end for a in separated), default=0.0),
                            solve_time_s=time.perf_counter() - started)


class _Pairs:
    """Closest approaches of two flights, each computed once for given start times (the orders tried share
    most of their placements)."""

    def __init__(self, required: Mapping[tuple[str, str], float], options: SeparationOptions):
        self.required, self.options = required, options
        self.known: dict[tuple, Approach | None] = {}

    def between(self, first: _Flight, second: _Flight, *, search: bool) -> Approach | None:
        key = (first.index, first.start, second.index, second.start, search)
        if key not in self.known:
            self.known[key] = closest_approach(first, second, self.required[first.vehicle, second.vehicle],
                                               options=self.options, search=search)
        return self.known[key]


def _approaches(flights, pairs: _Pairs) -> list[Approach]:
    found = []
    for first, second in itertools.combinations(flights, 2):
        if first.vehicle != second.vehicle:
            approach = pairs.between(first, second, search=False)
            if approach is not None:
                found.append(approach)
    return found


def _strategies(flights, names, options):
    """(label, key) pairs; a key orders the next flight of each vehicle by (vehicle, current start)."""
    rank = {name: i for i, name in enumerate(names)}
    yield "first come first served", lambda vehicle, start: (start, rank[vehicle])
    flying = [n for n in names if any(f.vehicle == n for f in flights)]
    if math.factorial(len(flying)) <= options.max_priority_orders:
        orders = list(itertools.permutations(flying))
    else:
        orders = [tuple(flying[i:] + flying[:i]) for i in range(len(flying))]
    for order in orders:
        position = {name: i for i, name in enumerate(order)}
        yield "priority " + " > ".join(order), lambda vehicle, start, p=position: (p[vehicle], start)


def _place(flights, key, pairs: _Pairs, ahead: frozenset = frozenset()
           ) -> tuple[dict[int, float], dict[int, set[int]]]:
    """Place flights one at a time (the least ``key`` first, each vehicle in its own order), each at the
    earliest start clear of the flights placed before; ``ahead`` holds pairs (f, g): f goes before g.

    Returns the wait before each flight and, for each, the flights that made it wait.
    """
    queues = {}
    for flight in sorted(flights, key=lambda f: f.start):
        queues.setdefault(flight.vehicle, []).append(flight)
    shift = dict.fromkeys(queues, 0.0)
    placed: list[_Flight] = []
    waits, blockers = {}, {}
    done: set[int] = set()
    while any(queues.values()):
        heads = [v for v in queues if queues[v]]
        free = [v for v in heads if not any(g == queues[v][0].index and f not in done for f, g in ahead)]
        vehicle = min(free or heads, key=lambda v: key(v, queues[v][0].start + shift[v]))
        flight = queues[vehicle].pop(0)
        flight = replace(flight, start=flight.start + shift[vehicle])
        others = [p for p in placed if p.vehicle != vehicle]
        wait, blockers[flight.index] = _earliest_clear_wait(flight, others, pairs)
        shift[vehicle] += wait
        waits[flight.index] = wait
        done.add(flight.index)
        placed.append(replace(flight, start=flight.start + wait))
    return waits, blockers


def _improve(schedule, flights, best, pairs: _Pairs, budget: int):
    """Local search on the winning order: where flight f waited for flight g, try g waiting for f instead;
    keep a swap that lowers (makespan, total wait). At most ``budget`` placements."""
    score, label, key, ahead, waits, blockers = best
    tried, swaps = 0, 0
    improved = True
    while improved and tried < budget:
        improved = False
        moves = [(f, g) for f, seconds in sorted(waits.items(), key=lambda item: -item[1]) if seconds > 0
                 for g in sorted(blockers[f]) if (f, g) not in ahead and (g, f) not in ahead]
        for move in moves:
            if tried >= budget:
                break
            tried += 1
            candidate, candidate_blockers = _place(flights, key, pairs, ahead | {move})
            candidate_score = (_makespan(schedule, candidate), sum(candidate.values()))
            if candidate_score < score:
                score, ahead, waits, blockers = candidate_score, ahead | {move}, candidate, candidate_blockers
                swaps += 1
                improved = True
                break
    if swaps:
        label = f"{label}, then {swaps} swap(s)"
    return (score, label, key, ahead, waits, blockers), tried


def _earliest_clear_wait(flight, placed, pairs: _Pairs, max_probes: int = 2000) -> tuple[float, set[int]]:
    """The least wait before ``flight`` that keeps it clear of every flight in ``placed``, and the flights
    it had to wait for."""
    options = pairs.options
    wait = 0.0
    blockers: set[int] = set()
    for _ in range(max_probes):
        moved = replace(flight, start=flight.start + wait)
        jump = 0.0
        for other in placed:
            need = pairs.required[flight.vehicle, other.vehicle]
            approach = pairs.between(moved, other, search=True)
            if approach is None or not approach.conflict:
                continue
            clear_in_time = other.end - moved.start  # waiting this long, they no longer fly together
            least = max(options.tolerance * need, 1e-9) / max(flight.max_speed, 1e-12)
            if flight.max_speed > 0:
                least = max(least, (need - approach.distance) / flight.max_speed)
            jump = max(jump, min(clear_in_time, least) if flight.max_speed > 0 else clear_in_time)
            blockers.add(other.index)
        if jump == 0.0:
            return wait, blockers
        wait += jump
    # The probes ran out (a long graze): wait until every flight it still meets has landed, and go on from there.
    moved = replace(flight, start=flight.start + wait)
    landing = max((o.end for o in placed if o.end > moved.start), default=moved.start)
    rest, more = _earliest_clear_wait(replace(flight, start=landing), placed, pairs, max_probes)
    return landing - flight.start + rest, blockers | more


def _shifted(schedule: tuple[ScheduledAction, ...], waits: Mapping[int, float]) -> tuple[ScheduledAction, ...]:
    """The schedule with each vehicle's actions from a delayed flight on shifted by its waits (order kept)."""
    shifted = list(schedule)
    delay: dict[str, float] = {}
    for index in sorted(range(len(schedule)), key=lambda i: (schedule[i].start, schedule[i].end)):
        action = schedule[index]
        vehicle = action.vehicle
        delay[vehicle] = delay.get(vehicle, 0.0) + waits.get(index, 0.0)
        if delay[vehicle]:
            shifted[index] = replace(action, start=action.start + delay[vehicle])
    return tuple(shifted)


def _makespan(schedule, waits) -> float:
    return max((a.end for a in _shifted(schedule, waits)), default=0.0)
