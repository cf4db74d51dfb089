"""The ``drake-mapp`` command: ``plan``, ``bench``, ``solve-pddl``, ``check``, ``batch``, ``simulate``.

The CLI only combines stages: the parser is :mod:`drake_mapp.cli.parser`, the commands
:mod:`drake_mapp.cli.commands`; this module runs one and shows the progress of its stages
(:mod:`drake_mapp.progress`). Every error of the project's own is printed as one line, without a traceback, and
exits non-zero: bad input (a scenario or options error) with 2, an infeasible mission or a solver failure with 1;
whatever was computed before a failure is still written to the output directory.
"""

from __future__ import annotations

import gc
import logging
import sys
from typing import NoReturn

from drake_mapp.cli.commands import COMMANDS, default_scenario
from drake_mapp.cli.parser import EXIT_BAD_INPUT, EXIT_FAILED, EXIT_INTERRUPTED, EXIT_OK, build_parser

__all__ = ["main", "run", "build_parser", "default_scenario", "EXIT_OK", "EXIT_FAILED", "EXIT_BAD_INPUT"]

_parser = build_parser  # the name the tests and older callers use


def main(argv: list[str] | None = None) -> int:
    """Run the CLI; returns the exit code (0 on success)."""
    args = build_parser().parse_args(argv)
    from drake_mapp.exceptions import DrakeMappError, OptionsError, ScenarioError

    _show_progress()

    try:
        return COMMANDS[args.command](args)
    except (ScenarioError, OptionsError) as error:  # bad input: one line, no traceback
        print(f"error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except DrakeMappError as error:
        print(f"error: {error}", file=sys.stderr)
        return EXIT_FAILED
    except OSError as error:  # an output directory that cannot be written
        print(f"error: {error.filename or ''}: {error.strerror or error}; give a writable directory with --out",
              file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED


def run() -> NoReturn:
    """The process's entry point (``drake-mapp``, ``python -m drake_mapp.cli``): :func:`main`, then exit with its code.

    Two settings of the garbage collector that only a process about to end can afford (measured on a paper-mission
    run, at load 4 on 2 cores):

    - the young generation is collected every :data:`YOUNG_COLLECTION_THRESHOLD` allocations instead of 700: a run
      allocates hundreds of thousands of short-lived objects (UP expressions, Drake bindings' wrappers), and its
      ~480 young collections took 0.4 s of CPU (0.1 s with the higher threshold). Cycles are still collected,
      a little later;
    - before the interpreter shuts down, every object left is moved to the collector's permanent generation
      (``gc.freeze``), so that the shutdown's collections do not traverse the ~180,000 objects that Drake,
      unified-planning and scipy.stats leave behind (1.0-1.3 s). Objects are still freed by reference counting
      and the atexit handlers still run; only objects in reference cycles are left for the OS to reclaim, and
      Python does not promise their finalisers at exit anyway.

    Call :func:`main` to run a command inside a process that goes on.
    """
    gc.set_threshold(YOUNG_COLLECTION_THRESHOLD, *gc.get_threshold()[1:])
    code = main()
    gc.freeze()
    sys.exit(code)


YOUNG_COLLECTION_THRESHOLD = 10_000
"""Allocations between two collections of the youngest generation in a ``drake-mapp`` process (Python's: 700)."""


class _CurrentStream(logging.StreamHandler):
    """A handler that writes to whatever ``sys.stdout`` or ``sys.stderr`` is when a line is logged (tests capture
    them)."""

    def __init__(self, stream_name: str):
        super().__init__(getattr(sys, stream_name))
        self.stream_name = stream_name

    def emit(self, record: logging.LogRecord) -> None:
        self.stream = getattr(sys, self.stream_name)
        super().emit(record)  # flushes


class _StageLine(logging.Formatter):
    """A stage timing as a row of the plan's table: ``  <stage, 22 wide> <seconds> s``."""

    def format(self, record: logging.LogRecord) -> str:
        return f"  {record.stage:<22s} {record.seconds:8.3f} s"


def _show_progress() -> None:
    """The one progress path (:mod:`drake_mapp.progress`) on the terminal: stage timings as a table on stdout
    beside the plan's own lines, every other progress line of the ``drake_mapp`` logger (a long IRIS cover, a
    ``gcs_graph`` search) on stderr; unless the caller gave that logger handlers of its own."""
    from drake_mapp.progress import LOGGER, is_stage_record

    if LOGGER.handlers:
        return
    stages = _CurrentStream("stdout")
    stages.setFormatter(_StageLine())
    stages.addFilter(is_stage_record)
    lines = _CurrentStream("stderr")
    lines.setFormatter(logging.Formatter("  %(message)s"))
    lines.addFilter(lambda record: not is_stage_record(record))
    LOGGER.addHandler(stages)
    LOGGER.addHandler(lines)
    LOGGER.setLevel(logging.INFO)
