"""Which engines the portfolio runs, and for how long: :class:`PortfolioOptions` and :func:`portfolio_options`.

Takes engine names of the catalogue (:data:`~drake_mapp.activity.engines.catalogue.ENGINES`); gives the frozen
options that :mod:`drake_mapp.activity.portfolio.supervisor` runs (checked on creation: an
:class:`~drake_mapp.exceptions.OptionsError` names a bad field and lists the known engines).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from drake_mapp.activity.engines.catalogue import DEFAULT_ENGINES, ENGINES, engine_spec
from drake_mapp.exceptions import DrakeMappError, OptionsError

__all__ = ["PortfolioOptions", "portfolio_options"]


@dataclass(frozen=True, kw_only=True)
class PortfolioOptions:
    """Which engines run, and for how long."""

    engines: tuple[str, ...] = DEFAULT_ENGINES
    """Engine names (see ENGINES), started in this order."""
    time_budget_s: float = 10.0
    """Wall-clock seconds for the whole portfolio; anytime engines improve until then."""
    max_parallel: int = 2
    """Engines running at once (one per core)."""
    stop_when_optimal: bool = True
    """Stop every engine once one proves its plan optimal."""
    stop_within_gap: float = 0.2
    """Do not start the UP engines once an in-process engine (the exact search, the fleet optimiser) has a
    plan proven within this fraction of the optimum, (makespan - lower bound) / makespan; 0: only a proof
    stops them. Measured: on fleets the UP engines never improved such a plan (benchmarks/bench_fleet.py:
    no plan at 3 x 8 or 5 x 20; on a 200-obstacle, 3-vehicle world with turns at the chargers, Kairos
    333.6 s after 9.6 s against the fleet optimiser's 173.3 s, proven within 10.4 %, in 0.03 s)."""

    def __post_init__(self):
        known = ", ".join(ENGINES)
        if not self.engines:
            raise OptionsError(f"name at least one engine; known: {known}")
        for name in self.engines:
            if not isinstance(name, str) or not name.strip():
                raise OptionsError(f"an empty engine name in {self.engines!r}; known: {known}")
            try:
                engine_spec(name)
            except DrakeMappError as error:  # an unknown engine is a bad option, like the other fields
                raise OptionsError(str(error)) from None
        if not self.time_budget_s > 0:
            raise OptionsError(f"time_budget_s must be a positive number of seconds, not {self.time_budget_s!r}")
        if self.max_parallel < 1:
            raise OptionsError(f"max_parallel must be at least 1, not {self.max_parallel!r}")
        if not 0.0 <= self.stop_within_gap < 1.0:
            raise OptionsError(f"stop_within_gap is a fraction in [0, 1), not {self.stop_within_gap!r}")


def portfolio_options(engines: str | Sequence[str] | None = None, *,
                      time_budget_s: float | None = None) -> PortfolioOptions:
    """The default portfolio with the engines and budget given, if any (the CLI's and the batch's one way).

    Args:
        engines: Engine names (see ENGINES), or one string of names joined by '+' (``"reference+kairos"``);
            None keeps DEFAULT_ENGINES.
        time_budget_s: The portfolio's budget in seconds; None keeps the default.

    Raises:
        OptionsError: No engine, an empty or an unknown engine name (the message lists the known engines), or a
            budget that is not a positive number of seconds.
    """
    overrides: dict[str, object] = {}
    if engines is not None:
        overrides["engines"] = tuple(engines.split("+") if isinstance(engines, str) else engines)
    if time_budget_s is not None:
        overrides["time_budget_s"] = time_budget_s
    return PortfolioOptions(**overrides)
