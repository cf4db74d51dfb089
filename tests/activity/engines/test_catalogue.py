"""The engine catalogue: names resolve with or without the package prefix, the default portfolios name known
engines, and reading it (as the command line's help and the portfolio's options do) imports no planner."""

from __future__ import annotations

import subprocess
import sys

import pytest

from drake_mapp.activity.engines.catalogue import (
    DEFAULT_ENGINES,
    ENGINES,
    IN_PROCESS,
    PDDL_ENGINES,
    engine_spec,
)
from drake_mapp.exceptions import DrakeMappError


def test_names_resolve_with_or_without_the_package_prefix_and_unknown_ones_list_the_known():
    assert engine_spec("up-kairos") is engine_spec("UP_Kairos") is ENGINES["kairos"]
    with pytest.raises(DrakeMappError, match="unknown planning engine 'colin'; known: reference, fleet, kairos"):
        engine_spec("colin")


def test_the_portfolios_name_known_engines_and_run_this_projects_own_first():
    assert set(DEFAULT_ENGINES) | set(PDDL_ENGINES) | set(IN_PROCESS) <= set(ENGINES)
    assert DEFAULT_ENGINES[:len(IN_PROCESS)] == IN_PROCESS  # the exact search, then the fleet optimiser
    assert not set(PDDL_ENGINES) & set(IN_PROCESS)  # they need a scenario, a PDDL pair has none
    for name, spec in ENGINES.items():
        assert spec.name == name and (spec.up_name == "") == (name in IN_PROCESS), name


def test_reading_the_catalogue_and_the_portfolio_options_imports_no_planner():
    code = ("import sys; from drake_mapp.activity.engines.catalogue import ENGINES; "
            "from drake_mapp.activity.portfolio.options import PortfolioOptions; PortfolioOptions(); "
            "print(sorted(m for m in ('unified_planning', 'ConfigSpace', 'scipy.stats') if m in sys.modules))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert result.stdout.strip() == "[]"
