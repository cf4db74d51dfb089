"""The machine line every benchmark prints: the CPU, the cores, the OS, the versions asked for (or that one is
missing) and the load average; and whether a forked helper can run on a second core."""

from __future__ import annotations

import os
import re
import subprocess
import sys
import time
from importlib.metadata import version

import pytest

from drake_mapp import environment
from drake_mapp.environment import cpu_name, machine_description, second_core_for_a_fork, second_core_free


def test_the_machine_line_names_cores_versions_and_load():
    line = machine_description(("numpy", "surely-not-a-package"))
    assert f"{os.cpu_count()} cores" in line and cpu_name() in line
    assert f"numpy {version('numpy')}" in line and "surely-not-a-package not installed" in line
    assert re.search(r"load average \d+\.\d\d \d+\.\d\d \d+\.\d\d$", line)


def test_a_forked_helper_needs_a_second_core_and_a_platform_that_forks(monkeypatch):
    assert second_core_for_a_fork() == ((os.cpu_count() or 1) >= 2 and sys.platform.startswith("linux"))
    monkeypatch.setattr(environment.os, "cpu_count", lambda: 1)
    assert not second_core_for_a_fork()
    monkeypatch.setattr(environment.os, "cpu_count", lambda: None)
    assert not second_core_for_a_fork()
    monkeypatch.setattr(environment.os, "cpu_count", lambda: 8)
    monkeypatch.setattr(environment.sys, "platform", "darwin")
    assert not second_core_for_a_fork()
    monkeypatch.setattr(environment.sys, "platform", "linux")
    assert second_core_for_a_fork()


def test_a_free_second_core_is_one_no_other_task_runs_on_now(monkeypatch):
    monkeypatch.setattr(environment.os, "cpu_count", lambda: 2)
    monkeypatch.setattr(environment.sys, "platform", "linux")
    monkeypatch.setattr(environment.os, "getloadavg", lambda: (3.0, 3.0, 3.0))  # a busy last minute, over now
    monkeypatch.setattr(environment, "running_tasks", lambda: 1)  # this process alone
    assert second_core_free()
    monkeypatch.setattr(environment, "running_tasks", lambda: 2)  # this process and one more: both cores busy
    assert not second_core_free()
    monkeypatch.setattr(environment, "running_tasks", lambda: None)  # not readable: the load average decides
    monkeypatch.setattr(environment.os, "getloadavg", lambda: (1.2, 3.0, 3.0))  # this process and a little
    assert second_core_free()
    monkeypatch.setattr(environment.os, "getloadavg", lambda: (2.0, 0.5, 0.5))  # both cores busy
    assert not second_core_free()
    monkeypatch.setattr(environment.sys, "platform", "darwin")
    monkeypatch.setattr(environment.os, "getloadavg", lambda: (0.1, 0.1, 0.1))
    assert not second_core_free()  # no fork, however idle


def test_the_tasks_running_now_count_this_process_and_a_busy_one():
    if environment.running_tasks() is None:
        pytest.skip("no /proc/stat here")
    assert environment.running_tasks() >= 1  # this process, reading it
    busy = subprocess.Popen([sys.executable, "-c", "while True: pass"])
    try:
        time.sleep(0.3)
        assert environment.running_tasks(samples=5) >= 2  # the loop never sleeps: it runs at every reading
    finally:
        busy.kill()
        busy.wait()


def _echo_doubled(offset, requests, answers):
    while (value := requests.recv()) is not None:
        answers.send(value * 2 + offset)


def test_a_forked_helper_answers_on_its_pipes_and_none_is_forked_where_fork_fails(monkeypatch, caplog):
    import logging
    import multiprocessing

    import pytest

    if not sys.platform.startswith("linux"):
        pytest.skip("no fork on this platform")
    log = logging.getLogger("drake_mapp.test_fork")
    helper = environment.fork_helper(_echo_doubled, 1, log=log, fallback="doubled here", name="doubler")
    assert helper is not None and helper.process.daemon and helper.process.name == "doubler"
    for value in (3, 10):
        helper.requests.send(value)
        assert helper.answers.poll(30) and helper.answers.recv() == 2 * value + 1
    helper.requests.send(None)
    helper.process.join(30)
    assert helper.process.exitcode == 0

    def no_fork(*_):
        raise OSError("no fork here")

    monkeypatch.setattr(multiprocessing, "get_context", no_fork)
    with caplog.at_level(logging.DEBUG, logger=log.name):
        assert environment.fork_helper(_echo_doubled, 1, log=log, fallback="doubled here") is None
    assert any(r.getMessage() == "doubled here: no helper (no fork here)" for r in caplog.records)


def _two_kinds(requests, answers, more_requests, more_answers):
    """Doubles on the first channel, negates on the second, each until None."""
    while (value := more_requests.recv()) is not None:
        more_answers.send(-value)
    while (value := requests.recv()) is not None:
        answers.send(value * 2)


def test_a_helper_with_two_channels_answers_each_on_its_own_pipes():
    import logging

    import pytest

    if not sys.platform.startswith("linux"):
        pytest.skip("no fork on this platform")
    helper = environment.fork_helper(_two_kinds, log=logging.getLogger("drake_mapp.test_fork"), fallback="here",
                                     channels=2)
    assert helper is not None and len(helper.more) == 1
    more_requests, more_answers = helper.more[0]
    more_requests.send(5)
    assert more_answers.poll(30) and more_answers.recv() == -5
    more_requests.send(None)
    helper.requests.send(4)
    assert helper.answers.poll(30) and helper.answers.recv() == 8
    helper.requests.send(None)
    helper.process.join(30)
    assert helper.process.exitcode == 0
