"""The fleet optimiser: packages assigned to vehicles, with a proven lower bound and gap.

Takes a scenario with any number of vehicles, the path lengths (optionally the paper's energy table) and
:class:`FleetOptions` (the objective: ``"makespan"``, the paper's, or ``"energy"``, the energy flown by the
whole fleet; a time limit; a gap at which to stop), and gives back an
:class:`~drake_mapp.activity.schedule.ActivityPlan` (engine ``"fleet"``) whose ``lower_bound`` is proven and
whose ``gap`` is ``(value - lower_bound) / value``, with the search's :class:`FleetStats` in ``reports``.

In this model vehicles share nothing but the places (no hand-overs: a package is delivered by the vehicle that
picked it up), so a fleet plan is an assignment of packages to vehicles plus each vehicle's own plan, and the
capacity-free optimum of an assignment is each vehicle's exact single-vehicle optimum (the oracle,
:mod:`~drake_mapp.activity.fleet.oracle`, memoised per vehicle kind and set of packages). A vehicle's optimum
never falls when it is given one more package (drop that package's pickup and delivery from a plan and it
stays a plan, flights unchanged). The methods (chosen by measuring, ``benchmarks/bench_fleet.py``):

- **Makespan: the threshold search** (:mod:`~drake_mapp.activity.fleet.thresholds`, the default). A greedy
  assignment improved by moves and swaps (:mod:`~drake_mapp.activity.fleet.assignments`) gives a plan in hand;
  the pooled routing relaxation (:mod:`~drake_mapp.activity.fleet.bound`, a short share of the time) and the
  hardest package give a first bound; then, for rising makespans T, every set of packages each vehicle kind
  can deliver within T is enumerated and a set-partitioning MILP decides whether one set per vehicle covers
  every package: the first T where one does gives the exact optimum; until then each T is a proven bound.
- **Big missions: the route search** (:mod:`~drake_mapp.activity.fleet.neighbourhood`, over routes timed with
  their recharges by :mod:`~drake_mapp.activity.fleet.routes`). Above ``exact_load`` packages a vehicle the
  greedy assignment's exact searches of big sets would take the whole budget, so the first plan comes from a
  large neighbourhood search (remove a few packages, put them back by cheapest or regret insertion) for
  ``route_share`` of the time; on smaller missions a short one gives the exact phases a better plan in hand.
  Every hundred iterations the best routes it met, one per set of packages, are recombined by a MILP
  (:mod:`~drake_mapp.activity.fleet.recombine`). Its plan is the upper end the threshold search rises to, which
  then raises the bound for the time left (on big missions for at most ``threshold_share`` of the time: the
  route search resumes for the rest if it decided nothing by then).
- **Big missions, makespan: the column generation bound** (:mod:`~drake_mapp.activity.fleet.master`), for
  at most ``column_share`` of the time after the route search: a makespan T is too short when Farley's bound
  of the set-covering LP over the routes within T passes 1; a bisection raises the bound from there. Once it
  converges (or, with ``label_share``, a labelling makespan takes longer than that), the route search goes
  on with the time it left (:mod:`~drake_mapp.activity.fleet.big`).
- **Energy (and makespan with** ``threshold_search=False``**): branch and bound over assignments.** The bound
  of a partial assignment is the vehicles' values so far and, for every package still unassigned, the least
  any vehicle's value would become with it added (makespan: the largest of these; energy: the largest least
  increase). Best-first search on it, started from the greedy assignment improved by moves and swaps and by
  set-partitioning rounds over the sets priced so far (:mod:`~drake_mapp.activity.fleet.columns`), proves
  the optimum or, when time runs out, reports the smallest bound still open. Identical vehicles with
  identical loads are branched on once. Before it, ``relaxation_share`` of the time goes to
  :mod:`~drake_mapp.activity.fleet.bound` (logic-based Benders over assignments, and the pooled routing
  relaxation); the reported bound is the larger of the two, and its best assignment is a candidate plan.

Capacity of places (one vehicle charging at a time at a station by default) is not in the bound: the
chosen assignment's plans take turns where a place is full (:func:`~drake_mapp.activity.capacity.serialise_places`);
when that delays the end, the threshold search tries other choices of sets below the delayed makespan for one
whose turns cost less, and the branch and bound then goes on for the time left (its leaves take turns too).
The capacity-free optimum is still a valid lower bound; when taking turns delays the end, the plan is 'solved'
with the gap that delay leaves, not 'optimal'. A vehicle landing on a place as another takes off from it waits on
the ground before that flight (``pad_clearance_s``, 1 s). The phases share one state (``_Run``): the relaxation,
the first assignment, the route search, the column bound, then the threshold search or the tree; the plan in hand
only ever improves, and the last step (:mod:`~drake_mapp.activity.fleet.assembly`) re-times each vehicle's part
without flights to places where nothing happens.
"""

from __future__ import annotations

import dataclasses
import heapq
import itertools
import logging
import math
import time
from collections.abc import Sequence

from drake_mapp.activity.airspace import Airspace, FlightExclusion
from drake_mapp.activity.capacity import serialise_places
from drake_mapp.activity.fleet.assembly import assemble
from drake_mapp.activity.fleet.assignments import AssignmentSearch
from drake_mapp.activity.fleet.big import column_bound, last_route_search, route_search, threshold_stop
from drake_mapp.activity.fleet.bound import fleet_lower_bound
from drake_mapp.activity.fleet.columns import best_partition, price_pairs
from drake_mapp.activity.fleet.options import FleetOptions, FleetStats
from drake_mapp.activity.fleet.oracle import VehicleOracle
from drake_mapp.activity.fleet.routes import RouteModel, route_of
from drake_mapp.activity.fleet.thresholds import exact_makespan, turn_aware_choice
from drake_mapp.activity.schedule import ActivityPlan, replay
from drake_mapp.activity.tables import Lengths
from drake_mapp.exceptions import DrakeMappError
from drake_mapp.scenario import Scenario
from drake_mapp.status import ThresholdStatus

__all__ = ["FleetOptions", "FleetStats", "optimise_fleet"]
_LOG = logging.getLogger(__name__)
_TOLERANCE = 1e-9


def optimise_fleet(
    scenario: Scenario,
    lengths: Lengths,
    *,
    energies: Lengths | None = None,
    options: FleetOptions | None = None,
    airspace: Airspace | Sequence[FlightExclusion] | None = None,
) -> ActivityPlan:
    """The best fleet plan found, its proven lower bound and gap (see the module docstring).

    Status: 'optimal' (the search closed and taking turns at full places delayed nothing), 'solved' (a
    plan, with the gap to the bound still open), 'infeasible' (no assignment has a plan: proven, as the
    capacity-free problem is a relaxation) or 'unsolved' (time or a single-vehicle search's label cap ran
    out before any plan; the reason is in the stats). ``airspace``
    (:class:`~drake_mapp.activity.airspace.Airspace` or its exclusions): flights two vehicles may not fly at
    some relative times; the vehicles wait for them as at a full place, and the search sees what that costs.
    """
    options = options or FleetOptions()
    if airspace is not None and not isinstance(airspace, Airspace):
        airspace = Airspace(airspace)
    run = _Run(scenario, lengths, energies, options, airspace)
    try:
        if run.count:
            run.relax()
        run.first_assignment()
        run.route_search()
        run.column_bound()
        run.decide()
    except DrakeMappError as error:
        run.stopped_early(str(error))
    return run.plan()


class _Run:
    """The state the phases of one optimisation share: the oracle, the plan in hand, the bounds, what stopped it."""

    def __init__(self, scenario, lengths, energies, options: FleetOptions, airspace):
        self.scenario, self.lengths, self.energies, self.options, self.airspace = (
            scenario, lengths, energies, options, airspace)
        self.started = time.monotonic()
        self.budget = options.time_limit_s or 30.0  # the time the shares are of
        self.deadline = None if options.time_limit_s is None else self.started + options.time_limit_s
        self.oracle = VehicleOracle(scenario, lengths, energies, options, self.deadline)
        self.search = AssignmentSearch(self.oracle, options.objective, airspace)
        self.routes = RouteModel(scenario, lengths, energies, objective=options.objective, epsilon=options.epsilon)
        self.count = len(scenario.packages)
        self.big = self.count > options.exact_load * len(scenario.vehicles)
        self.thresholds = options.threshold_search and self.search.makespan and self.count > 0
        # the plan in hand: one mask per vehicle, its value with turns and without, and its parts if not the oracle's
        self.masks: tuple[int, ...] | None = None
        self.value = self.free = self.first = self.least_free = math.inf
        self.parts: list | None = None
        self.lower, self.relaxed, self.floor = 0.0, 0.0, math.inf  # floor: least free value of assignments with turns
        self.relaxation, self.tried, self.iterations, self.nodes, self.columned = None, (), 0, 0, 0.0
        self.heap: list = []
        self.walker = None  # the route search (big missions), resumed after the column bound
        self.column_time_s = self.returned_s = 0.0  # what the column bound took, and left to the route search
        self.spare = 0.0  # seconds of the relaxation's share it left to the route search (big missions)
        self.too_slow: set[tuple] = set()  # sets whose exact search did not end in time for the route search
        self.counter = itertools.count()
        self.stopped = "the search closed"
        self.order = list(range(self.count))

    def offer(self, masks, value: float, free: float, parts=None) -> None:
        """A plan: kept if it beats the one in hand (with turns; then without)."""
        self.least_free = min(self.least_free, free)  # an upper bound on the capacity-free optimum
        if (value, free) < (self.value, self.free):
            self.masks, self.value, self.free, self.parts = tuple(masks), value, free, parts
            _LOG.info("fleet: plan %.2f (bound %.2f) after %.1f s", value, max(self.lower, self.relaxed),
                      time.monotonic() - self.started)

    # --- the phases --------------------------------------------------------------------------------------------
    def relax(self) -> None:
        """The hardest packages first; the routing relaxation's bound (with the threshold search: pooled, briefly;
        on big missions the column bound's grid passes the pooled bound within a second, so its time goes to the
        route search, and it only runs if the column bound proves nothing)."""
        oracle, options = self.oracle, self.options
        alone = {p: min(oracle.value(v, 1 << p) for v in self.search.vehicles) for p in range(self.count)}
        self.order = sorted(range(self.count), key=lambda p: -alone[p])
        if options.relaxation_share <= 0:
            return
        share = options.relaxation_share * self.budget * (1 / 3 if self.thresholds else 1)
        if self.thresholds and self.big and options.column_share > 0:
            self.spare = share
            return
        self.pooled_relaxation(share)

    def pooled_relaxation(self, share: float) -> None:
        """The routing relaxation (:mod:`~drake_mapp.activity.fleet.bound`) for ``share`` seconds."""
        oracle, options = self.oracle, self.options
        until = time.monotonic() + share

        def exact(v, mask):  # the oracle, within the relaxation's share of the time
            return oracle.value(v, mask, limit_s=max(until - time.monotonic(), 1e-3))

        self.relaxation = fleet_lower_bound(
            self.scenario, self.lengths, energies=self.energies, objective=options.objective, exact=exact,
            time_limit_s=share, pooled=True if self.thresholds else None,
        )
        self.relaxed = max(self.relaxed, self.relaxation.value)
        _LOG.info("fleet: bound %.2f from the routing relaxation", self.relaxation.value)

    def first_assignment(self) -> None:
        """Greedy, the relaxation's assignment if better, moves and swaps (and partition rounds for the tree);
        skipped on big missions, whose first plan comes from the route search."""
        if self.big:
            return
        search, options, count = self.search, self.options, self.count
        incumbent = search.greedy(self.order)
        found = self.relaxation.assignment if self.relaxation is not None else None
        if found is not None:
            masks = [0] * len(self.scenario.vehicles)
            for p, v in enumerate(found):
                masks[v] |= 1 << p
            if search.total(masks, upper=True) < search.total(incumbent, upper=True):
                incumbent = tuple(masks)
        if options.improve and self.thresholds:
            incumbent = search.improve(incumbent, count, time.monotonic() + options.improve_share * self.budget)
        elif options.improve:
            incumbent = self._partition_rounds(incumbent)
        free = search.total(incumbent, upper=True)
        self.first = search.with_turns(incumbent, free, upper=True)
        if math.isfinite(self.first):
            self.offer(incumbent, self.first, free)

    def _partition_rounds(self, incumbent):
        search, options, oracle, deadline = self.search, self.options, self.oracle, self.deadline
        quarter = None if deadline is None else time.monotonic() + 0.25 * (deadline - time.monotonic())
        incumbent = search.improve(incumbent, self.count, quarter)
        rank = 0  # which vehicle, from the worst, has its splits priced; the next one after a round in vain
        for _ in range(options.partition_rounds):  # price splits around the plan, recombine all, improve
            if deadline is not None:
                now = time.monotonic()
                price_pairs(oracle, incumbent, now + options.pricing_share * (deadline - now), rank=rank)
            left = 5.0 if deadline is None else min(5.0, 0.1 * (deadline - time.monotonic()))
            current = search.total(incumbent, upper=True)
            found = best_partition(oracle, options.objective, left, below=current) if left > 0 else None
            if found is None or not found[1] < current - _TOLERANCE:
                rank += 1
                if rank >= len(self.scenario.vehicles):
                    break
                continue
            rank, incumbent = 0, search.improve(found[0], self.count, quarter)
        return incumbent

    def route_search(self) -> None:
        """The large neighbourhood search over routes, for its share (:mod:`~drake_mapp.activity.fleet.big`)."""
        route_search(self)

    def column_bound(self) -> None:
        """Big missions, makespan: the column bound, then the route search for the time it left unused."""
        column_bound(self)

    def _with_turns(self, routes) -> float:
        """Routes' value once the vehicles take turns (makespan: the delay added to the slowest route)."""
        values = [self.routes.value(v, r) for v, r in enumerate(routes)]
        if not self.search.makespan:
            return sum(values)
        schedule = [a for v, r in enumerate(routes) for a in self.routes.schedule(v, r)]
        taken = serialise_places(self.scenario, schedule, epsilon=self.options.epsilon, airspace=self.airspace,
                                 pad_clearance_s=self.options.pad_clearance_s)
        return max(values) + max(0.0, taken.makespan - taken.makespan_before)

    def _exact_stops(self, v: int, mask: int):
        """The vehicle's exact optimum's stops for these packages, if its search ends within a quarter second
        (a set that did not is not tried again)."""
        if (self.oracle.kinds[v], mask) in self.too_slow:
            return None
        try:
            self.oracle.value(v, mask, limit_s=0.25)
        except DrakeMappError:
            self.too_slow.add((self.oracle.kinds[v], mask))
            return None
        key = (self.oracle.kinds[v], mask)
        return route_of(self.oracle.schedule(v, mask), self.scenario) if key in self.oracle.plans else None

    def decide(self) -> None:
        """The threshold search (makespan) or the branch and bound over assignments, from the plan in hand."""
        search, options, oracle = self.search, self.options, self.oracle
        root = ((0,) * len(self.scenario.vehicles), 0)
        self.heap = [(search.bound(root[0], self.order), 0, next(self.counter), root)]
        if self.masks is None:
            return self._tree()
        if self.thresholds:
            stop = threshold_stop(self)
            decided = exact_makespan(oracle, max(self.heap[0][0], self.relaxed), self.least_free, stop,
                                     gap=options.relative_gap)
            self.relaxed, self.tried = decided.lower_bound, decided.thresholds
            if stop != self.deadline and decided.status != ThresholdStatus.OPTIMAL and time.monotonic() >= stop:
                last_route_search(self)  # the threshold search's slice ran out: the route search to the end
            if decided.status == ThresholdStatus.OPTIMAL:  # the capacity-free optimum: nothing left but the turns
                free = decided.value
                self.offer(decided.masks, search.with_turns(decided.masks, free), free)
                if self.value > free + _TOLERANCE:  # another choice of sets may cost less: the sets met, the tree
                    self.floor = free
                    other = turn_aware_choice(
                        oracle, self.value, lambda m: search.with_turns(m, search.total(m)), self.deadline)
                    if other is not None:
                        self.offer(other[0], other[1], search.total(other[0]))
                else:
                    self.heap = []
            elif self.deadline is not None and time.monotonic() >= self.deadline:
                if decided.masks is not None:  # a choice met before the time ran out: a plan, if a better one
                    self.offer(decided.masks, search.with_turns(decided.masks, decided.value), decided.value)
                raise DrakeMappError("the fleet optimiser reached its time limit in the threshold search")
            else:  # proven within the relative gap: the tree below stops at once
                self.heap = [(decided.lower_bound, 0, next(self.counter), root)]
        self._tree()

    def _tree(self) -> None:
        """Best-first branch and bound over assignments, the hardest packages first."""
        search, options, heap = self.search, self.options, self.heap
        while heap:
            bound, _, _, (masks, k) = heap[0]
            self.lower = max(min(bound, self.value, self.floor), min(self.relaxed, self.value))
            if max(bound, self.relaxed) >= self.value * (1 - options.relative_gap) - _TOLERANCE:
                return  # every open bound is at least this one: the plan is proven within the gap
            if self.deadline is not None and time.monotonic() > self.deadline:
                raise DrakeMappError("the fleet optimiser reached its time limit")
            self.nodes += 1
            if k == self.count:  # a whole assignment: its bound is its capacity-free value
                heapq.heappop(heap)
                worth = search.with_turns(masks, bound)
                self.floor = min(self.floor, bound) if worth > bound + _TOLERANCE else self.floor
                self.offer(masks, worth, bound)
                continue
            p = self.order[k]
            children = []
            for v in search.branches(masks):
                child = list(masks)
                child[v] |= 1 << p
                children.append((search.bound(child, self.order[k + 1 :]), tuple(child)))
            heapq.heappop(heap)  # only once its children are known: a stop while bounding them keeps it open
            for child_bound, child in children:
                if child_bound < self.value * (1 - options.relative_gap) - _TOLERANCE:
                    heapq.heappush(heap, (child_bound, -(k + 1), next(self.counter), (child, k + 1)))
        self.lower = min(self.value, self.floor)

    def stopped_early(self, why: str) -> None:
        """Out of time (or labels): the bound is the least still open, or what the single packages prove."""
        self.stopped = why
        oracle, value = self.oracle, self.value
        open_bounds = [entry[0] for entry in self.heap]
        # a package alone on the best vehicle for it: valid (the least over vehicles, each value known)
        singles = [[oracle.memo.get((oracle.kinds[v], 1 << p)) for v in self.search.vehicles]
                   for p in range(self.count)]
        known = [min(row) for row in singles if None not in row]
        fallback = max(known, default=0.0) if self.search.makespan else 0.0
        self.lower = min([value, self.floor, *open_bounds]) if open_bounds else min(value, fallback)
        self.lower = max(self.lower, min(self.relaxed, value))

    # --- the answer ----------------------------------------------------------------------------------------------

    def _parts(self):
        """Each vehicle's own plan in hand: (schedule, value), the route search's or the oracle's."""
        if self.parts is not None:
            return self.parts
        return [self.oracle.upper_plan(v, m) for v, m in enumerate(self.masks)]

    def plan(self) -> ActivityPlan:
        """The plan in hand scheduled, re-timed without useless flights, taking turns, replayed; its bound."""
        options = self.options
        proved = self.stopped == "the search closed"
        stopped, lower, value = self.stopped, self.lower, self.value
        if proved and lower < value - _TOLERANCE * max(1.0, abs(value)):
            stopped = (
                "the search closed, but vehicles take turns at a full place (or in the air, for the flight "
                "exclusions, or at a pad); the bound without them leaves this gap"
                if lower >= self.floor - _TOLERANCE
                else f"proven within the relative gap {options.relative_gap:g}"
            )
            proved = False
        stats = FleetStats(self.nodes, self.oracle.calls, proved, stopped, self.first, relaxation_bound=self.relaxed,
                           thresholds=self.tried, route_iterations=self.iterations, column_bound=self.columned,
                           column_time_s=self.column_time_s, returned_s=self.returned_s)
        spent = time.monotonic() - self.started
        if self.masks is None or math.isinf(value):
            status = "infeasible" if proved or stopped == "the search closed" else "unsolved"
            return ActivityPlan(status=status, schedule=(), makespan=math.inf, engine="fleet", reports=(stats,),
                                solve_time_s=spent, objective=options.objective,
                                lower_bound=lower if proved else lower or None)
        made = assemble(self.scenario, self.routes, self._parts(), objective=options.objective,
                        epsilon=options.epsilon, pad_clearance_s=options.pad_clearance_s, airspace=self.airspace)
        makespan = max((a.end for a in made.schedule), default=0.0)
        if options.objective == "makespan":
            worth, delayed = makespan, made.delayed
        else:
            worth, delayed = sum(made.values), False
        return ActivityPlan(
            status="optimal" if proved and not delayed else "solved",
            schedule=made.schedule,
            makespan=makespan,
            engine="fleet",
            reports=(dataclasses.replace(stats, capacity_waits=made.waits),),
            replay=replay(self.scenario, made.schedule, self.lengths, energies=self.energies),
            solve_time_s=time.monotonic() - self.started,
            objective=options.objective,
            objective_value=worth,
            lower_bound=lower,
            gap=max(0.0, (worth - lower) / worth) if worth > 0 else 0.0,
        )
