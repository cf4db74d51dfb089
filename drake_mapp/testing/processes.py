"""A snippet of Python run in a fresh interpreter, for the tests of what a process imports (or does) from its
start: the package first on its path, and its last line of output read as JSON."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]
"""The folder holding the ``drake_mapp`` package these tests import (a checkout, or site-packages)."""


def run_fresh(code: str, *args: str, timeout_s: float = 120.0) -> Any:
    """Run ``code`` (with ``args`` as ``sys.argv[1:]``) in a fresh interpreter whose path starts with :data:`ROOT`,
    in that folder, and give back its last line of standard output read as JSON.

    Raises:
        AssertionError: the process failed (its standard error in the message) or printed nothing.
    """
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    run = subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True, env=env, cwd=ROOT,
                         timeout=timeout_s, check=False)
    assert run.returncode == 0, f"the fresh process exited with {run.returncode}: {run.stderr}"
    lines = run.stdout.strip().splitlines()
    assert lines, f"the fresh process printed nothing: {run.stderr}"
    return json.loads(lines[-1])
