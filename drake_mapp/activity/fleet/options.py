"""What the fleet optimiser (:mod:`~drake_mapp.activity.fleet.optimiser`) is told and what it reports.

:class:`FleetOptions`: the objective, the time limit and how it is shared among the phases, the gap at which to
stop, the pad clearance; :class:`FleetStats`: what the search did (in the plan's ``reports``).
"""

from __future__ import annotations

from dataclasses import dataclass

from drake_mapp.activity.exact.search import OBJECTIVES
from drake_mapp.exceptions import OptionsError


@dataclass(frozen=True, kw_only=True)
class FleetOptions:
    """What the fleet optimiser minimises and how long it may search; a value out of its range raises
    :class:`~drake_mapp.exceptions.OptionsError` naming the field."""

    objective: str = "makespan"
    """'makespan' (seconds until the last action ends, the paper's) or 'energy' (energy flown by every vehicle)."""
    time_limit_s: float | None = 30.0
    """Wall-clock seconds for the search; the best plan so far and the smallest open bound are returned then."""
    relative_gap: float = 0.0
    """Stop once the plan is proven within this fraction of the optimum (0: prove the optimum)."""
    epsilon: float = 0.001
    """Seconds between consecutive actions of a vehicle in the returned schedule (as PDDL validators need)."""
    max_labels: int = 2_000_000
    """Cap on one single-vehicle search (labels created); beyond it the search stops with what it has."""
    improve: bool = True
    """Improve the greedy first assignment by moving and swapping packages before the tree search."""
    exact_size: int = 12
    """While building the first assignment, a vehicle with at most this many packages flies its exact plan
    if that search ends within ``first_try_s``; otherwise it takes them three at a time (each chunk
    an exact plan), so a first plan comes fast on big missions. The tree search and the bound use exact
    values only."""
    first_try_s: float | None = None
    """Seconds an exact search may take while building the first assignment (None: 5 % of the time limit,
    or 0.2 s without one)."""

    relaxation_share: float = 0.3
    """Share of the time limit (of 30 s without one) for the routing relaxation's bound
    (:mod:`~drake_mapp.activity.fleet.bound`), solved before the search; 0: the search's own bound only. With
    the threshold search, a third of it goes to the pooled relaxation alone (the first bound the thresholds
    rise from); on big missions with the column bound that third goes to the route search instead (the
    relaxation then runs only if the column bound proves nothing)."""

    partition_rounds: int = 8
    """After the moves and swaps, up to this many rounds of a set-partitioning MILP over every set of packages
    priced so far (:mod:`~drake_mapp.activity.fleet.columns`), each followed by moves and swaps again;
    they end early once every vehicle's splits were priced in vain; 0: none."""
    pricing_share: float = 0.15
    """Share of the time left that each partition round first spends pricing new sets: the worst vehicle's
    packages with each other vehicle's, split every way into sets of the current sizes."""

    threshold_search: bool = True
    """Makespan: after the first assignment (greedy, then moves and swaps for at most ``improve_share`` of the
    time limit), the optimum is decided by the threshold search (:mod:`~drake_mapp.activity.fleet.thresholds`: every
    set a vehicle can deliver within a makespan, then set partitioning) instead of the Benders rounds, the
    partition rounds and the branch and bound (False: those, as for the energy objective)."""
    improve_share: float = 0.05
    """With the threshold search: the share of the time limit (of 30 s without one) the moves and swaps may take."""

    route_share: float = 0.55
    """Share of the time limit (of 30 s without one) for the large neighbourhood search over routes
    (:mod:`~drake_mapp.activity.fleet.neighbourhood`) on missions of more than ``exact_load`` packages a vehicle;
    a tenth of it on smaller ones (whose optimum the threshold search or the tree then decides); 0: none."""
    column_share: float = 0.4
    """Makespan, on missions of more than ``exact_load`` packages a vehicle: share of the time limit (of 30 s
    without one) for the column generation bound (:mod:`~drake_mapp.activity.fleet.master`), after the route
    search; 0: none. Its labelling stage gains most from more time: on 5 x 40 seed 0 (load 9) the grid stage took
    21 s, and the labelling's bound rose 163.6 -> 164.1 -> 167.8 -> 173.4 in the next 28 s (0.3 of 120 s: 163.9)."""
    label_share: float | None = None
    """Share of the time limit (of 30 s without one) each makespan the column bound's labelling bisection may
    take; the first left undecided ends the column bound (None: no cap but the column bound's share). Whatever
    the column bound leaves of its share, converged or capped, goes back to the route search."""
    threshold_share: float = 0.05
    """Makespan, on missions of more than ``exact_load`` packages a vehicle: share of the time limit the threshold
    search may take after the column bound (on such missions its families of sets are seldom enumerated in time);
    if it decides nothing by then, the route search resumes for the time left
    (:func:`~drake_mapp.activity.fleet.big.last_route_search`)."""
    adaptive_destroy: bool = False
    """The route search draws its destroy operators by adaptive weights, from six (ALNS), instead of four with
    fixed odds (:mod:`~drake_mapp.activity.fleet.destroy`: better on 10 of 21 instances, worse on 11, so off)."""
    route_iterations: int | None = None
    """Cap on the route search's iterations (None: its share of the time; without a time limit, 50 a package)."""
    exact_load: int = 6
    """Above this many packages a vehicle on average, the first plan comes from the route search alone: the
    greedy assignment's exact searches of big sets would take the whole budget."""
    pad_clearance_s: float = 1.0
    """Seconds between a vehicle landing on a place and another taking off from it (either order): the second
    waits on the ground (:func:`~drake_mapp.activity.capacity.serialise_places`); 0: none."""

    def __post_init__(self):
        if not self.pad_clearance_s >= 0:
            raise OptionsError(f"pad_clearance_s must be zero or more seconds, not {self.pad_clearance_s!r}")
        if self.label_share is not None and not 0 < self.label_share < 1:
            raise OptionsError(f"label_share must be in (0, 1) or None, not {self.label_share!r}")
        for name in ("relaxation_share", "improve_share", "route_share", "column_share", "threshold_share"):
            if not 0 <= getattr(self, name) < 1:
                raise OptionsError(f"{name} must be in [0, 1), not {getattr(self, name)!r}")
        if self.objective not in OBJECTIVES:
            raise OptionsError(f"objective must be one of {OBJECTIVES}, not {self.objective!r}")
        if self.time_limit_s is not None and not self.time_limit_s > 0:
            raise OptionsError(f"time_limit_s must be a positive number of seconds or None, not {self.time_limit_s!r}")
        if not 0 <= self.relative_gap < 1:
            raise OptionsError(f"relative_gap must be in [0, 1), not {self.relative_gap!r}")
        if not self.epsilon >= 0:
            raise OptionsError(f"epsilon must be zero or more seconds, not {self.epsilon!r}")


@dataclass(frozen=True)
class FleetStats:
    """What the search did."""

    nodes: int
    """Partial assignments expanded."""
    oracle_calls: int
    """Single-vehicle exact searches run (each vehicle kind and package set once)."""
    proved: bool
    """The search closed: no assignment can beat the plan (capacity aside, see the module docstring)."""
    stopped_because: str
    first_value: float
    """The greedy (and improved) assignment's value, before the tree search."""
    capacity_waits: int = 0
    relaxation_bound: float = 0.0
    """The routing relaxation's proven bound (:mod:`~drake_mapp.activity.fleet.bound`; 0: not run or none);
    with the threshold search, the largest threshold proven below the optimum."""
    thresholds: tuple[float, ...] = ()
    """The makespans the threshold search tried, in order (:mod:`~drake_mapp.activity.fleet.thresholds`)."""
    route_iterations: int = 0
    """Iterations of the route search (:mod:`~drake_mapp.activity.fleet.neighbourhood`)."""
    column_bound: float = 0.0
    """The column generation's proven bound (:mod:`~drake_mapp.activity.fleet.master`; 0: not run or none)."""
    column_time_s: float = 0.0
    """Seconds the column bound took."""
    returned_s: float = 0.0
    """Seconds of the column bound's share it left unused, given back to the route search
    (:mod:`~drake_mapp.activity.fleet.big`)."""
