"""The fresh-process runner: the package's own checkout first on the path, the last line read as JSON, and a
failed process reported with its error."""

from __future__ import annotations

import pytest

from drake_mapp.testing.processes import ROOT, run_fresh


def test_a_fresh_process_imports_this_checkout_and_gives_back_its_last_line():
    found = run_fresh("import json, sys, drake_mapp; print('noise'); "
                      "print(json.dumps({'file': drake_mapp.__file__, 'args': sys.argv[1:], "
                      "'fresh': 'pytest' not in sys.modules}))", "a", "b")
    assert found["file"].startswith(str(ROOT)) and found["args"] == ["a", "b"] and found["fresh"]


def test_a_failed_process_is_an_assertion_with_its_error():
    with pytest.raises(AssertionError, match="exited with 3.*the cause"):
        run_fresh("import sys; sys.stderr.write('the cause'); sys.exit(3)")
    with pytest.raises(AssertionError, match="printed nothing"):
        run_fresh("pass")
