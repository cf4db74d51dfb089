"""The shortcut phase's IRIS calls on two cores: while this process grows the region the phase asks for, a forked
helper grows the ones it will most likely ask for next, so the cover is the same as when grown one region at a time.
The regions of interest's phase uses it too (its regions, one per region of interest, depend on nothing else).

Takes the cover's :class:`~drake_mapp.geometry.cover.state.CoverState`, the check points along the polylines and
their clearance; gives :class:`RunRegions`, which answers "the region grown along the run of check points
``first..last``" (or None when IRIS failed there, with the reason in ``errors``), from the helper when it has it.

Why the same cover: a region grown along a run depends only on the run's two end points and their clearance from
the obstacles (:func:`~drake_mapp.geometry.cover.shortcuts.grow_along`: Drake's ``Iris`` is deterministic), never
on the regions grown so far; those only decide which run the phase takes next. So a region grown ahead of time for
a run is the region the phase would grow for it, and the phase takes it only when it chooses that run. The helper
is told the best of the remaining runs that nobody has grown yet (on the 200-obstacle world 9 of the 160 regions grown,
79 of them ahead, were never taken). A helper that cannot start, or stops, costs only time: the rest is grown here.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Sequence

import numpy as np
from pydrake.geometry.optimization import HPolyhedron

from drake_mapp.environment import fork_helper, second_core_for_a_fork
from drake_mapp.exceptions import GeometryError
from drake_mapp.geometry.cover.state import bounding_box

__all__ = ["RunRegions", "helper_wanted", "run_regions"]

_LOG = logging.getLogger(__name__)

Run = tuple[int, int]
"""A run of check points first..last."""

MIN_RUNS = 8
"""Fewer runs to close than this: no helper (starting one costs about what a region does)."""

QUEUED = 1
"""Runs the helper is given at a time. With one it waits while this process takes each region in (its overlaps, the
check points it joins, the runs left); with two it never waited, but on the paper map (load 8) it spent 0.86-0.90 s
of CPU instead of 0.59-0.69 s (regions grown ahead that the phase never took, or took from here first) for 0.02 s
less in this process: on a loaded machine, where a helper only shares this process's cores, that was slower."""


def helper_wanted(workers: int, runs: int) -> bool:
    """Whether a helper process is worth starting: two workers asked for, enough runs, a second core, and a
    platform whose processes fork (Linux)."""
    return workers >= 2 and runs >= MIN_RUNS and second_core_for_a_fork()


def _helper(grow: Callable[[Run], HPolyhedron], requests, answers) -> None:
    """The forked helper: grow the region of every run asked for (and find its bounding box, which this process
    would find next), in the order asked, until asked for None or this process is gone (it is ended otherwise:
    :meth:`RunRegions.close`)."""
    try:
        while (run := requests.recv()) is not None:
            try:
                region = grow(run)
                answers.send((run, region.A(), region.b(), bounding_box(region), ""))
            except GeometryError as error:
                answers.send((run, None, None, None, str(error)))
    except (EOFError, OSError):
        pass


class RunRegions:
    """The regions grown along runs: here, or ahead of time in a forked helper (``workers >= 2``).

    ``grow(run)`` grows the region of a run (it raises GeometryError when IRIS fails there); it must depend on the
    run alone. Use as a context manager, so the helper is stopped.
    """

    def __init__(self, grow: Callable[[Run], HPolyhedron], *, helper: bool):
        self.grow = grow
        self.found: dict[Run, HPolyhedron | None] = {}
        self.errors: dict[Run, str] = {}
        """Why IRIS failed along the runs whose region is None (the GeometryError's message, wherever it was raised)."""
        self.boxes: dict[Run, tuple[np.ndarray, np.ndarray]] = {}
        """The bounding boxes of the regions the helper grew (:func:`~drake_mapp.geometry.cover.state.bounding_box`,
        found there)."""
        self.asked: list[Run] = []
        """The runs the helper is growing, in the order it answers them (empty: it is idle, or there is none)."""
        self.process = self.requests = self.answers = None
        if helper:
            self._start()

    def _start(self) -> None:
        forked = fork_helper(_helper, self.grow, log=_LOG, fallback="IRIS cover: every region grown here")
        if forked is not None:
            self.process, self.requests, self.answers = forked.process, forked.requests, forked.answers

    def __enter__(self) -> RunRegions:
        return self

    def __exit__(self, *_) -> None:
        self.close()

    def close(self) -> None:
        """Stop the helper: the regions it is growing are not wanted (the phase is over), so it is ended at once
        rather than waited for."""
        if self.process is None:
            return
        self.process.kill()
        self.process.join()
        for connection in (self.requests, self.answers):
            connection.close()
        self.process, self.asked = None, []

    def region(self, run: Run, ranked: Sequence[Run]) -> HPolyhedron | None:
        """The region grown along ``run`` (None: IRIS failed there), the phase's choice among ``ranked`` (the
        runs still open, best first): the helper's if it grew it, else grown here, while the helper grows the
        best runs after it that nobody has grown (:data:`QUEUED` at a time)."""
        while self._receive(block=False):
            pass
        growing = self.asked[0] if self.asked else None  # the run the helper is growing now; the others wait there
        here = run if run not in self.found and run != growing else None  # one waiting its turn is grown here
        if here is None and run not in self.found:  # the helper is growing it: grow the next one meanwhile
            here = self._next(ranked, besides=run)
        self._ask(ranked, besides=here)
        if here is not None:
            self.found[here] = self._grow_here(here)
        while run not in self.found:
            if not self._receive(block=True):  # the helper stopped: grow it here
                self.found[run] = self._grow_here(run)
        return self.found[run]

    def _grow_here(self, run: Run) -> HPolyhedron | None:
        try:
            return self.grow(run)
        except GeometryError as error:
            self.errors[run] = str(error)
            return None

    def _next(self, ranked: Sequence[Run], besides: Run | None) -> Run | None:
        """The best run nobody has grown or is growing, other than ``besides``."""
        return next((r for r in ranked if r not in self.found and r not in self.asked and r != besides), None)

    def _ask(self, ranked: Sequence[Run], besides: Run | None) -> None:
        """Give the helper the best runs nobody has grown or is growing, up to :data:`QUEUED` in its hands."""
        while self.process is not None and len(self.asked) < QUEUED:
            run = self._next(ranked, besides)
            if run is None:
                return
            try:
                self.requests.send(run)
                self.asked.append(run)
            except OSError:
                self._lost()

    def _receive(self, *, block: bool) -> bool:
        """Take the helper's next answer if there is one (``block``: wait for it). False: none was taken (no
        helper, nothing asked of it, or, not blocking, no answer yet)."""
        if self.process is None or not self.asked:
            return False
        try:
            if not block and not self.answers.poll():
                return False
            run, A, b, box, error = self.answers.recv()
        except (EOFError, OSError):
            self._lost()
            return False
        self.asked.remove(run)
        if run in self.found:  # grown here meanwhile (it waited its turn there): the same region
            return True
        self.found[run] = None if A is None else HPolyhedron(A, b)
        if A is None:
            self.errors[run] = error
        if box is not None:
            self.boxes[run] = box
        return True

    def _lost(self) -> None:
        _LOG.debug("IRIS cover: the helper process stopped; the other regions are grown here")
        if self.process is not None:
            self.process.kill()
            self.process.join()
        self.process, self.asked = None, []


def run_regions(grow: Callable[[Run], HPolyhedron], runs: int, workers: int) -> RunRegions:
    """The :class:`RunRegions` of a phase with ``runs`` runs to close, with a helper if it is worth one."""
    return RunRegions(grow, helper=helper_wanted(workers, runs))
