"""The machine: the one line every benchmark's header names it by, whether a forked helper process can run on a
second core (the cover's IRIS helper) and finds one free now (the validation and figures' helpers), and the fork
of such a helper with its two pipes (:func:`fork_helper`)."""

from __future__ import annotations

import logging
import os
import platform
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Any

CORE_PACKAGES = ("drake", "unified-planning", "pyscipopt")


def cpu_name() -> str:
    """The processor's model name (from /proc/cpuinfo where there is one)."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def machine_description(packages: Sequence[str] = CORE_PACKAGES) -> str:
    """CPU, cores, OS, Python, the versions of ``packages`` (installed ones), and the load average."""
    versions = []
    for name in packages:
        try:
            versions.append(f"{name} {version(name)}")
        except PackageNotFoundError:
            versions.append(f"{name} not installed")
    load = ""
    if hasattr(os, "getloadavg"):
        load = ", load average {:.2f} {:.2f} {:.2f}".format(*os.getloadavg())
    return (f"{cpu_name()}, {os.cpu_count()} cores, {platform.system()} {platform.release()}, "
            f"Python {platform.python_version()}, " + ", ".join(versions) + load)


def second_core_for_a_fork() -> bool:
    """Whether a forked helper process can run beside this one: two cores or more, and a platform whose processes
    fork (Linux)."""
    return (os.cpu_count() or 1) >= 2 and sys.platform.startswith("linux")


def second_core_free() -> bool:
    """Whether a forked helper would find a core free now: :func:`second_core_for_a_fork`, and fewer tasks running
    now than cores (:func:`running_tasks`, which counts this process), or where that cannot be read, the last
    minute's load average below the number of cores. On a busy machine a helper only shares this process's cores,
    and its work costs as much there as here. The tasks running now, not the load average: the average lags a
    minute behind, so a job that just ended (a benchmark's last run, a test) kept the helpers off an idle machine,
    and one that just started let them onto a busy one."""
    if not second_core_for_a_fork():
        return False
    cores = os.cpu_count() or 1
    running = running_tasks()
    if running is not None:
        return running < cores
    return not hasattr(os, "getloadavg") or os.getloadavg()[0] < cores


def running_tasks(samples: int = 3) -> int | None:
    """The tasks running on the machine now, this process among them: the least of ``samples`` readings of
    ``procs_running`` in /proc/stat (a kernel thread waking for a moment is not a busy core); None where there is
    no such file (not Linux)."""
    counts = []
    for _ in range(samples):
        try:
            text = Path("/proc/stat").read_text()
        except OSError:
            return None
        counts += [int(line.split()[1]) for line in text.splitlines() if line.startswith("procs_running ")]
    return min(counts) if counts else None


@dataclass(frozen=True)
class ForkedHelper:
    """A helper process forked by :func:`fork_helper`, and this process's ends of its one-way pipes."""

    process: Any
    """The ``multiprocessing`` process (a daemon: it dies with this process)."""
    requests: Any
    """The connection this process sends the helper's work on."""
    answers: Any
    """The connection this process reads the helper's answers from."""
    more: tuple[tuple[Any, Any], ...] = ()
    """The (requests, answers) connections of the helper's further channels, for a second kind of work."""


def fork_helper(target: Callable[..., None], *args, log: logging.Logger, fallback: str,
                name: str | None = None, channels: int = 1) -> ForkedHelper | None:
    """Fork a daemon helper process running ``target(*args, requests, answers)`` (its ends of the two pipes;
    with ``channels`` > 1, the ends of each further channel's two pipes follow, in order), this process's ends
    closed in it and its ends closed here. None where no process can be forked (a platform without fork, a daemon
    process, which cannot have children): then ``log`` says at DEBUG level ``"<fallback>: no helper (<why>)"``
    and the caller does the work itself."""
    import multiprocessing

    try:
        context = multiprocessing.get_context("fork")
        pipes = [(context.Pipe(duplex=False), context.Pipe(duplex=False)) for _ in range(channels)]
        theirs = [end for (requests_out, _), (_, answers_in) in pipes for end in (requests_out, answers_in)]
        process = context.Process(target=target, args=(*args, *theirs), daemon=True, name=name)
        process.start()
    except (OSError, ValueError, AssertionError) as error:
        log.debug("%s: no helper (%s)", fallback, error)
        return None
    for end in theirs:
        end.close()
    ours = [(requests, answers) for (_, requests), (answers, _) in pipes]
    return ForkedHelper(process, *ours[0], more=tuple(ours[1:]))
