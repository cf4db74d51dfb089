"""The portfolio's options: engines named as the CLI writes them, bad values refused with an options error."""

from __future__ import annotations

import pytest

from drake_mapp.activity.engines.catalogue import DEFAULT_ENGINES
from drake_mapp.activity.portfolio.options import PortfolioOptions, portfolio_options
from drake_mapp.exceptions import OptionsError


def test_engines_joined_by_plus_and_a_budget_make_the_options():
    options = portfolio_options("reference+up-kairos", time_budget_s=3.0)
    assert options.engines == ("reference", "up-kairos") and options.time_budget_s == 3.0
    assert portfolio_options() == PortfolioOptions()


@pytest.mark.parametrize(("overrides", "named"), [
    ({"engines": ()}, "at least one engine"), ({"engines": ("nope",)}, "unknown planning engine 'nope'"),
    ({"time_budget_s": 0.0}, "time_budget_s"), ({"max_parallel": 0}, "max_parallel"),
    ({"stop_within_gap": 1.0}, "stop_within_gap")])
def test_a_bad_value_is_an_options_error(overrides, named):
    with pytest.raises(OptionsError, match=named):
        PortfolioOptions(**overrides)


def test_the_portfolio_is_built_one_way_and_refuses_empty_and_unknown_names():
    assert portfolio_options() == PortfolioOptions()
    joined = portfolio_options("reference+kairos", time_budget_s=3.0)
    assert joined.engines == ("reference", "kairos") and joined.time_budget_s == 3.0
    assert portfolio_options(["tamer"]).engines == ("tamer",)
    assert portfolio_options(time_budget_s=2.5).engines == DEFAULT_ENGINES
    for bad in ("", [], "kairos+", ["kairos", " "], "colin", ["up-kairos", "colin"]):
        with pytest.raises(ValueError, match="known: reference, fleet, kairos, tamer"):
            portfolio_options(bad)
    with pytest.raises(ValueError, match="time_budget_s"):
        portfolio_options("kairos", time_budget_s=0.0)
