"""Figures by name, and a forked helper process that draws figures to PNG files beside this process.

A :class:`Drawing` names the function that makes a figure (module and function) and holds its arguments: plain
data and stage results, so that it pickles; naming the function rather than holding it keeps matplotlib (about
0.5 s of CPU to import) out of a process that only describes its figures. A :class:`FigureHelper` is a forked
process that draws figures on the second core: those it is started with (inherited by the fork, any callables)
and those sent to it afterwards (pickled Drawings), until :meth:`FigureHelper.finish` says the last one has come;
it answers the seconds of each. It runs at this process's priority: at a lower one (``os.nice(10)``), on a machine
loaded by other programs, it waited as long as the whole planning (10 s for its 0.5 s of imports) and held up the
files. A helper that cannot start, fails or stops answering costs only time: its figures are drawn here (an error
in a figure is raised here). Started with ``validate``, the same process validates the plans of a mission too, on a
thread of its own (:attr:`FigureHelper.validation`), so that planning needs one helper process beside it, not two.

Takes ``(path, make)`` pairs (``make()`` returns a matplotlib figure); gives ``(path, seconds)`` per figure.
"""

from __future__ import annotations

import gc
import importlib
import logging
import queue
import signal
import threading
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from drake_mapp.environment import fork_helper, second_core_free
from drake_mapp.report.png import PngWriter

if TYPE_CHECKING:
    from drake_mapp.activity.engines.validation import ValidationHelper

__all__ = ["Drawing", "FigureHelper", "HELPER_TIMEOUT_S", "helper_wanted"]

_log = logging.getLogger("drake_mapp.report")

HELPER_TIMEOUT_S = 120.0
"""How long :meth:`FigureHelper.finish` waits for the helper's answer before drawing its figures itself."""

Job = tuple[Path, Callable]
"""A figure to write: its path and what makes it (a callable returning a matplotlib figure)."""


@dataclass(frozen=True)
class Drawing:
    """``module.function(*args, **kwargs)``, a matplotlib figure, called by name (see the module doc)."""

    module: str
    function: str
    args: tuple = ()
    kwargs: Mapping = field(default_factory=dict)

    def __call__(self):
        return getattr(importlib.import_module(self.module), self.function)(*self.args, **self.kwargs)


def helper_wanted() -> bool:
    """Whether a forked helper process may draw figures: a core free now (:func:`~drake_mapp.environment.
    second_core_free`: a platform whose processes fork, and fewer tasks running now than cores), as for
    the plans' validation helper. Measured on the paper mission's first write (2 cores, shared): at load 1.7-2.0
    the files took 1.20-1.60 s with a helper and 1.42-1.59 s without; at load 2.1-2.2 about the same either way
    (1.43-1.65 s against 1.45-1.70 s), the helper only competing for the cores."""
    return second_core_free()


class FigureHelper:
    """Figures drawn by a forked helper process, or here when there is none (see the module doc). A context
    manager: leaving it stops the helper (its figures unwanted, as after an error).

    :meth:`start` forks the helper with the figures known so far; :meth:`send` gives it more (Drawings);
    :meth:`finish` gives ``(path, seconds)`` for every figure given, in the order given: the helper's answer, or,
    when it was not started or failed, the figures drawn here.
    """

    def __init__(self) -> None:
        self.jobs: list[Job] = []
        """Every figure given, in order (those to draw here if the helper does not answer)."""
        self.validation: ValidationHelper | None = None
        """The plans' validation helper answering from this helper's process (:meth:`start` with ``validate``)."""
        self._process = None
        self._requests = None
        self._answers = None

    @property
    def running(self) -> bool:
        return self._process is not None

    def start(self, jobs: Sequence[Job] = (), *, prepare: Callable[[], None] | None = None,
              validate: bool = False) -> bool:
        """Fork the helper; it calls ``prepare()`` first (say, imports what the figures need), then draws ``jobs``
        (inherited, not pickled). ``validate``: the same process validates plans too, in a thread of its own
        (:func:`~drake_mapp.activity.engines.validation.serve_in_thread`), for :attr:`validation`: one helper
        process for both, so that the cover's IRIS helper keeps the second core. False when no process can be
        forked here (then :meth:`finish` draws the figures in this process, and the plans are validated here)."""
        if self._process is not None:
            raise RuntimeError("the figure helper is already running")
        self.jobs.extend(jobs)
        forked = fork_helper(_serve, list(jobs), prepare, log=_log, fallback="figures drawn in this process only",
                             name="drake_mapp-figures", channels=2 if validate else 1)
        if forked is None:
            return False
        self._process, self._requests, self._answers = forked.process, forked.requests, forked.answers
        if validate:
            from drake_mapp.activity.engines.validation import ValidationHelper

            self.validation = ValidationHelper.beside(forked.process, *forked.more[0])
        return True

    def send(self, jobs: Sequence[tuple[Path, Drawing]]) -> None:
        """More figures for the helper (pickled; :class:`Drawing` s make them). Without a helper they are drawn by
        :meth:`finish`, here."""
        jobs = list(jobs)
        self.jobs.extend(jobs)
        if self._requests is not None and jobs:
            try:
                self._requests.send(jobs)
            except Exception as error:  # the helper is gone, or a figure does not pickle: finish() draws them here
                _log.debug("the figure helper takes no more figures (%s: %s)", type(error).__name__, error)

    def finish(self) -> list[tuple[Path, float]]:
        """Every figure given, written: ``(path, seconds)`` in the order given (seconds: making, drawing,
        encoding and writing it, wherever it ran)."""
        answer = self._answer()
        jobs, self.jobs = self.jobs, []
        if answer is not None and answer[0] == "ok" and len(answer[1]) == len(jobs):
            return [(Path(path), seconds) for path, seconds in answer[1]]
        if answer is not None:
            _log.debug("the figure helper gave no figures (%s): drawn here", answer[1])
        with PngWriter() as png:
            for path, make in jobs:
                png.write(path, make)
            return png.finish()

    def _answer(self):
        """The helper's last word after the last figure (None: no helper, or it did not answer in time)."""
        if self._process is None:
            return None
        answer = None
        try:
            self._requests.send(None)
            if self._answers.poll(HELPER_TIMEOUT_S):
                answer = self._answers.recv()
            else:
                _log.debug("the figure helper did not answer in %.0f s", HELPER_TIMEOUT_S)
        except (EOFError, OSError, ValueError):
            _log.debug("the figure helper stopped before it answered")
        self.stop(wait_s=5.0)
        return answer

    def stop(self, *, wait_s: float = 0.0) -> None:
        """End the helper: let it end by itself within ``wait_s`` (it ends once it has answered), else kill it;
        close its pipes."""
        process, self._process = self._process, None
        if process is None:
            return
        for connection in (self._requests, self._answers):
            connection.close()
        self._requests = self._answers = None
        process.join(timeout=wait_s)
        if process.is_alive():
            process.kill()
            process.join()

    def __enter__(self) -> FigureHelper:
        return self

    def __exit__(self, *exc) -> None:
        self.stop()


_DONE = object()
"""What the helper's reader thread queues when its parent has sent the last figure (or is gone)."""


def _serve(jobs: list[Job], prepare, requests, answers, *validations) -> None:
    """The helper: ``prepare()``, draw ``jobs``, then each batch ``requests`` brings (read by a thread as they come,
    so the parent never waits for the helper to take them) until ``None``; answer the seconds of each, or the
    error. ``validations``: the ends of the plans' validation pipes, answered by a thread of their own."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle; the parent ends this process
    gc.freeze()  # the parent's objects, inherited: never scanned here (nor their pages copied by the collector)
    if validations:
        from drake_mapp.activity.engines.validation import serve_in_thread

        serve_in_thread(*validations)
    incoming: queue.SimpleQueue = queue.SimpleQueue()
    threading.Thread(target=_read, args=(requests, incoming), daemon=True, name="drake_mapp-requests").start()
    try:
        if prepare is not None:
            prepare()
        with PngWriter() as png:
            batch = jobs
            while batch is not _DONE:
                if isinstance(batch, Exception):
                    raise batch
                for path, make in batch:
                    png.write(path, make)
                batch = incoming.get()
            answer = ("ok", [(str(path), seconds) for path, seconds in png.finish()])
    except Exception as error:  # told to the parent, which draws these figures itself and raises it there
        answer = ("error", f"{type(error).__name__}: {error}")
    try:
        answers.send(answer)
    except OSError:  # the parent is gone
        pass
    answers.close()


def _read(requests, incoming: queue.SimpleQueue) -> None:
    """Queue each batch of figures the parent sends; then :data:`_DONE` (after ``None``, or when the parent is
    gone), or the error that kept a batch from being read."""
    try:
        while (batch := requests.recv()) is not None:
            incoming.put(batch)
    except (EOFError, OSError):  # the parent is gone: draw what came, answer to no one
        pass
    except Exception as error:  # a batch that does not unpickle here: the parent draws every figure itself
        incoming.put(error)
    incoming.put(_DONE)
