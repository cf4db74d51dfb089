"""unified-planning's model and plans imported without networkx, which they import for a few graph methods.

Takes nothing; gives :func:`import_up_core` (``unified_planning.model`` and ``unified_planning.plans`` imported),
:func:`import_up_io` (``unified_planning.io``, for the PDDL files) and :class:`DeferredNetworkx` (the module UP's
modules hold as ``nx`` when this module imported them).

Why: UP 1.3's ``model/problem.py``, ``plans/sequential_plan.py`` and ``plans/partial_order_plan.py`` run
``import networkx as nx`` at module level, and networkx is 0.21 s of the 1.46 s a first ``drake-mapp plan`` spends
importing (main dcce400, load 1); its graphs serve methods this project never calls on the way to a plan (the causal
graph, a sequential plan's partial order, a partial-order plan's sorts). Only ``nx.DiGraph`` is read when UP's
modules are imported (in annotations). So while they are imported, a stand-in module named ``networkx`` answers
``DiGraph`` with a class that makes a real ``networkx.DiGraph``, and any other name by importing the real package;
the first such use puts the real package in every module that holds the stand-in, and the stand-in leaves
``sys.modules`` as soon as UP is imported, so that the next ``import networkx`` is the real one. Where networkx is
imported already, nothing is deferred; where UP's model was imported before (not by this module), so was networkx.
"""

from __future__ import annotations

import importlib
import sys
import types
from collections.abc import Callable, Iterator
from contextlib import AbstractContextManager, contextmanager
from typing import Any

__all__ = ["DeferredNetworkx", "import_up_core", "import_up_io", "module_stand_in", "networkx_deferred"]

_NAME = "networkx"


def import_up_core() -> None:
    """Import UP's model and plans packages (as UP's own imports would, but without networkx when nothing imported it
    yet: see the module doc)."""
    with networkx_deferred():
        importlib.import_module("unified_planning.model")
        importlib.import_module("unified_planning.plans")


def import_up_io() -> None:
    """Import UP's io package (its PDDL writer and readers; its ANML reader imports networkx too) the same way."""
    with networkx_deferred():
        importlib.import_module("unified_planning.io")


def networkx_deferred() -> AbstractContextManager[None]:
    """The stand-in as ``networkx`` inside the block, when networkx is not imported yet (nor deferred already)."""
    return module_stand_in(_NAME, DeferredNetworkx)


@contextmanager
def module_stand_in(name: str, make: Callable[[str], types.ModuleType]) -> Iterator[None]:
    """``make(name)`` as the module ``name`` inside the block, when nothing named so is imported yet (a stand-in
    neither); it leaves ``sys.modules`` at the block's end, unless the real package took its place meanwhile."""
    if name in sys.modules:
        yield
        return
    stand_in = make(name)
    sys.modules[name] = stand_in
    try:
        yield
    finally:
        if sys.modules.get(name) is stand_in:
            del sys.modules[name]


def _real_networkx() -> types.ModuleType:
    """The real networkx, imported (the stand-in out of the way first) and put in place of the stand-in in every
    module holding it."""
    if isinstance(sys.modules.get(_NAME), DeferredNetworkx):
        del sys.modules[_NAME]
    real = importlib.import_module(_NAME)
    for module in list(sys.modules.values()):
        names = getattr(module, "__dict__", None)
        if names is None or not str(getattr(module, "__name__", "")).startswith("unified_planning"):
            continue
        for key, value in list(names.items()):
            if isinstance(value, DeferredNetworkx):
                names[key] = real
    return real


class _DeferredDiGraph:
    """``networkx.DiGraph`` as UP's annotations name it while networkx is deferred: making one makes a real one."""

    def __new__(cls, *args, **kwargs):
        return _real_networkx().DiGraph(*args, **kwargs)


class DeferredNetworkx(types.ModuleType):
    """The module ``networkx`` while UP's modules are imported (:func:`networkx_deferred`): ``DiGraph`` is deferred,
    any other name comes from the real package (imported then)."""

    DiGraph = _DeferredDiGraph

    def __getattr__(self, name: str) -> Any:
        if name.startswith("__"):
            raise AttributeError(name)
        return getattr(_real_networkx(), name)
