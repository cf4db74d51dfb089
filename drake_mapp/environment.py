"""The machine: the one line every benchmark's header names it by, and whether a forked helper process can run
on a second core (the cover's IRIS helper, the figures' helper) and finds one free now (the validation helper)."""

from __future__ import annotations

import os
import platform
import sys
from collections.abc import Sequence
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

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
    """Whether a forked helper would find a core free now: :func:`second_core_for_a_fork`, and the last minute's
    load average (which counts this process) below the number of cores. On a busy machine a helper only shares
    this process's cores, and its work costs as much there as here."""
    if not second_core_for_a_fork():
        return False
    return not hasattr(os, "getloadavg") or os.getloadavg()[0] < (os.cpu_count() or 1)
