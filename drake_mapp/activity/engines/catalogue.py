"""The catalogue of planning engines: each engine's name, the package that provides it, the model variant it reads.

Takes nothing; gives :class:`EngineSpec`, :data:`ENGINES` (by name), the default portfolios
(:data:`DEFAULT_ENGINES` for missions, :data:`PDDL_ENGINES` for PDDL pairs), :data:`IN_PROCESS` and
:func:`engine_spec`. Plain data, importable without unified-planning (whose engine registry pulls ConfigSpace
and scipy.stats, about a second): the command line's help and :class:`~drake_mapp.activity.portfolio.options.
PortfolioOptions` read it; :mod:`drake_mapp.activity.engines.registry` runs the engines it names.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

from drake_mapp.activity.model.options import MissionModelOptions
from drake_mapp.exceptions import DrakeMappError

__all__ = ["EngineSpec", "ENGINES", "IN_PROCESS", "DEFAULT_ENGINES", "PDDL_ENGINES", "engine_spec"]


@dataclass(frozen=True)
class EngineSpec:
    """How to run one engine: its UP name, the package that provides it and the model variant it can read."""

    name: str
    up_name: str
    module: str
    model: MissionModelOptions
    anytime: bool = False
    params: Mapping[str, object] = field(default_factory=dict)
    grounded: bool = False
    """On a PDDL pair: plans on the problem grounded on its relevant actions when there is one
    (``PddlInput.grounded``), not on the lifted problem."""


ENGINES: dict[str, EngineSpec] = {
    # this project's exact search (drake_mapp.activity.exact.search), run in this process, first
    "reference": EngineSpec("reference", "", "drake_mapp.activity.exact.search", MissionModelOptions()),
    # the fleet optimiser (drake_mapp.activity.fleet.optimiser): proven bound and gap, run in this process
    # after 'reference'
    "fleet": EngineSpec("fleet", "", "drake_mapp.activity.fleet.optimiser", MissionModelOptions()),
    # lifted, not grounded: on the grounded problems it gave shorter plans (parc-printer, turn-and-open) but beside
    # it LPG solved IPC-2011 storage in 8 of 19 runs of 15 s, against 9 of 9 beside the lifted Kairos
    "kairos": EngineSpec("kairos", "kairos", "up_kairos", MissionModelOptions(), anytime=True),
    "tamer": EngineSpec(
        "tamer", "tamer", "up_tamer", MissionModelOptions(recharge="fixed", stations="fluent", metric=False)
    ),
    "aries": EngineSpec(
        "aries", "aries", "up_aries", MissionModelOptions(recharge="fixed", durations="table", integer_units=True),
        grounded=True,
    ),
    "nextflap": EngineSpec("nextflap", "nextflap", "up_nextflap", MissionModelOptions(recharge="full")),
    # LPG-td through up-lpg's binary, with a plan reader that understands its temporal plans
    "lpg": EngineSpec("lpg", "lpg-td", "drake_mapp.activity.engines.lpg", MissionModelOptions(recharge="full")),
    "enhsp": EngineSpec("enhsp", "enhsp", "up_enhsp", MissionModelOptions(recharge="full")),
}
"""Known engines. Names may also be given with the package prefix (``up-kairos``)."""

IN_PROCESS = ("reference", "fleet")
"""Engines of this project, run in this process, in this order, before the UP engines."""
DEFAULT_ENGINES = ("reference", "fleet", "kairos", "tamer")
"""Measured (benchmarks/bench_planners.py): the exact search proves the optimum of the paper mission in
~0.05 s (Kairos is 0.7-0.8 % above it after 20 s, Tamer 32 %), and of a 2-vehicle, 5-package mission in
~1.3 s (591 s, where Kairos returns 2031 s in 15 s). Kairos (anytime) and Tamer (fixed recharges) run
when the exact search cannot finish in half the budget. The fleet optimiser (benchmarks/bench_fleet.py)
runs when the exact search gives up or cannot prove its fleet plan (vehicles taking turns at a station): it
proves 3 vehicles x 8 packages optimal in 2-8 s where the exact search and both UP engines return nothing
in 10 s, and proves the 2-quadcopter, 5-package mission (591 s) in ~0.2 s."""
PDDL_ENGINES = ("kairos", "lpg", "tamer", "aries")
"""solve_pddl's default (measured on the IPC-2002 temporal domains, benchmarks/bench_ipc.py): Kairos
solves most; LPG-td (the ``lpg`` extra) the depots problems where Kairos times out; Tamer only
domains without type hierarchies (up-tamer 1.1.6 rejects an object of a subtype as a parameter); Aries (the
``aries`` extra; last, so it starts when another engine is done) the problems grounded on their relevant
actions (IPC temporal-machine-shop: its required concurrency at one action instance per ground action),
and refuses those with real-valued functions."""


def engine_spec(name: str) -> EngineSpec:
    """The engine of ``name``, which may carry the package's prefix (``up-kairos``, ``up_kairos``).

    Raises:
        DrakeMappError: no engine of that name (the message lists the known ones).
    """
    key = name.lower().removeprefix("up-").removeprefix("up_")
    if key not in ENGINES:
        raise DrakeMappError(f"unknown planning engine {name!r}; known: {', '.join(ENGINES)}")
    return ENGINES[key]
