"""The CLI's front: bad options are bad input (exit 2, one line, no traceback), and the one progress path shows
stage timings as table rows on stdout and other progress lines on stderr."""

from __future__ import annotations

import logging

from drake_mapp.cli.commands import COMMANDS
from drake_mapp.cli.main import main
from drake_mapp.cli.parser import EXIT_BAD_INPUT, EXIT_OK
from drake_mapp.mission import MissionOptions
from drake_mapp.progress import StageTimer


def test_an_options_error_exits_with_bad_input_in_one_line(monkeypatch, capsys):
    def plan(args):
        MissionOptions(energy_reserve=1.5)  # out of [0, 1): the options refuse it

    monkeypatch.setitem(COMMANDS, "plan", plan)
    assert main(["plan", "two_rooms"]) == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert err.startswith("error: energy_reserve") and err.count("\n") == 1 and "Traceback" not in err


def test_stage_timings_are_rows_on_stdout_and_other_progress_lines_go_to_stderr(monkeypatch, capsys):
    def plan(args):
        StageTimer().add("region graph", 0.25)
        logging.getLogger("drake_mapp.geometry.cover.builder").info("IRIS cover: %d regions", 25)
        return EXIT_OK

    monkeypatch.setitem(COMMANDS, "plan", plan)
    assert main(["plan", "two_rooms"]) == EXIT_OK
    captured = capsys.readouterr()
    assert f"  {'region graph':<22s} {0.25:8.3f} s\n" in captured.out and "IRIS" not in captured.out
    assert "  IRIS cover: 25 regions\n" in captured.err and "region graph" not in captured.err


def test_the_process_entry_point_exits_with_mains_code_and_freezes_only_after_the_command(monkeypatch):
    import importlib

    import pytest

    entry = importlib.import_module("drake_mapp.cli.main")  # the module: drake_mapp.cli.main is also the function

    calls = []
    monkeypatch.setattr(entry, "main", lambda: calls.append("main") or EXIT_BAD_INPUT)
    monkeypatch.setattr(entry.gc, "freeze", lambda: calls.append("freeze"))  # not this test process's objects
    monkeypatch.setattr(entry.gc, "set_threshold", lambda *levels: calls.append(levels))
    with pytest.raises(SystemExit) as stop:
        entry.run()
    older = entry.gc.get_threshold()[1:]
    assert stop.value.code == EXIT_BAD_INPUT
    assert calls == [(entry.YOUNG_COLLECTION_THRESHOLD, *older), "main", "freeze"]
