"""The fleet optimiser's phases on big missions: the route search, the column bound, the route search again.

Each takes the optimiser's shared state (``_Run`` of :mod:`~drake_mapp.activity.fleet.optimiser`: the scenario,
the options, the time budget, the plan in hand and the bounds) and leaves its result there.

- :func:`route_search`: the large neighbourhood search over routes
  (:mod:`~drake_mapp.activity.fleet.neighbourhood`, with a pool of the routes it met, which it recombines:
  :mod:`~drake_mapp.activity.fleet.recombine`) from regret insertion and the plan in hand, for
  ``route_share`` of the time on missions of more than ``exact_load`` packages a vehicle (a tenth of it, with
  an iteration cap, on smaller ones), and, on big missions with the column bound, the pooled relaxation's
  share too (the column bound's grid passes that bound within a second; the relaxation only runs, after the
  column bound, if that proves nothing); its best routes are offered as a plan.
- :func:`column_bound` (makespan, big missions): the column generation bound
  (:mod:`~drake_mapp.activity.fleet.master`) for at most ``column_share`` of the time, until its bisections
  converge (optionally each labelling makespan within ``label_share`` of the time). Whatever is left of its
  share goes back to the route search, resumed where it stopped (the same walk, its best kept: the plan in
  hand never gets worse, and more time only adds iterations).
- :func:`threshold_stop` and :func:`last_route_search`: the threshold search after them may take
  ``threshold_share`` of the time on big missions (its families of sets of 20 or more packages are not
  enumerated in time: on 2 x 20 it spent the last 12 s of 60 on one threshold and proved nothing); if it decided
  nothing by then, the route search resumes until the deadline.

No cap on the labelling by default: the first makespan it proves is the slow one. On 3 x 20 with recharges
(seed 2, 60 s, load 2) the grid bisection converged in 1.9 s at 112.46; the labelling's first proof (114.15)
took 12.3 s more, the next three 0.4-0.7 s each, and it converged at 118.27 after 15.7 s (2.3 s given back).
A cap of 9 s a makespan stopped it at 112.5; on 2 x 20 the same cap changed the bound by at most 0.3.
"""

from __future__ import annotations

import logging
import math
import time

from drake_mapp.activity.fleet.master import MasterBound
from drake_mapp.activity.fleet.neighbourhood import NeighbourhoodResult, RouteSearch
from drake_mapp.activity.fleet.recombine import RoutePool, mask_of
from drake_mapp.activity.fleet.routes import route_of
from drake_mapp.status import BoundStatus

_LOG = logging.getLogger(__name__)


def route_search(run) -> None:
    """The route search for its share of the time (see the module); its search kept as ``run.walker``."""
    options = run.options
    share = options.route_share * (1.0 if run.big else 0.1)
    if share <= 0 or not run.count:
        return
    iterations = options.route_iterations
    if iterations is None and not run.big:  # small missions: a start for the exact phases, which decide them
        iterations = 20 * run.count
    elif iterations is None and options.time_limit_s is None:
        iterations = 50 * run.count
    stop = None if options.time_limit_s is None else time.monotonic() + share * run.budget + run.spare
    if run.deadline is not None:
        stop = min(stop, run.deadline)
    start = None
    if run.masks is not None:
        start = [route_of(part, run.scenario) for part, _ in run._parts()]
    walker = RouteSearch(run.routes, options.objective, turns=run._with_turns, exact=run._exact_stops,
                         pool=RoutePool(run.routes), adaptive=options.adaptive_destroy)
    found = walker.run(start=start, stop=stop, iterations=iterations)
    if found is None:
        return
    run.walker = walker
    _offer(run, found)
    if math.isinf(run.first):
        run.first = found.with_turns


def column_bound(run) -> None:
    """The column bound for at most its share of the time, then the route search resumed until that share ends
    (see the module); only with a time limit does the route search get time back (without one it ran its
    iterations already)."""
    options = run.options
    share = options.column_share
    if not (run.big and run.search.makespan and share > 0 and run.masks is not None):
        return
    stop = min(time.monotonic() + share * run.budget, run.deadline or math.inf)
    master = MasterBound(run.scenario, run.lengths, run.energies,
                         routes=[route_of(schedule, run.scenario) for schedule, _ in run._parts()])
    label_s = None if options.label_share is None else options.label_share * run.budget
    found = master.run(run.relaxed, run.least_free, stop, label_s=label_s)
    run.columned = found.value  # each T logged as it is proven
    run.relaxed = max(run.relaxed, run.columned)
    if found.status != BoundStatus.PROVEN and run.spare > 0:  # nothing proven: the pooled relaxation it stood in for
        run.pooled_relaxation(min(run.spare, max((run.deadline or math.inf) - time.monotonic(), 1e-3)))
    left = stop - time.monotonic()
    run.column_time_s, run.returned_s = found.time_s, max(0.0, left)
    cap = options.route_iterations  # a cap on all the route search's iterations, the first run's included
    more = None if cap is None else cap - run.iterations
    if run.walker is None or options.time_limit_s is None or left <= 0 or more == 0:
        return
    _LOG.info("fleet: column bound done in %.1f s; the route search goes on for the %.1f s left", found.time_s, left)
    _offer(run, run.walker.resume(stop=stop, iterations=more))


def threshold_stop(run) -> float | None:
    """When the threshold search after the column bound stops: on big missions (with a route search to resume and
    a time limit) after ``threshold_share`` of the time, else at the deadline."""
    if not run.big or run.walker is None or run.deadline is None:
        return run.deadline
    return min(run.deadline, time.monotonic() + run.options.threshold_share * run.budget)


def last_route_search(run) -> None:
    """The route search resumed until the deadline (the threshold search decided nothing in its slice)."""
    cap = run.options.route_iterations
    more = None if cap is None else cap - run.iterations
    if run.walker is None or run.deadline is None or more == 0 or time.monotonic() >= run.deadline:
        return
    _LOG.info("fleet: the route search goes on for the %.1f s left", run.deadline - time.monotonic())
    _offer(run, run.walker.resume(stop=run.deadline, iterations=more))


def _offer(run, found: NeighbourhoodResult) -> None:
    run.iterations = found.iterations
    masks = [mask_of(route) for route in found.routes]
    parts = [(run.routes.schedule(v, r), run.routes.value(v, r)) for v, r in enumerate(found.routes)]
    run.offer(masks, found.with_turns, found.value, parts)
