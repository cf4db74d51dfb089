"""unified-planning's environment for the activity stage, its engine factory built when an engine is first wanted.

Takes nothing; gives :func:`planning_environment` (UP's global environment, a :class:`LazyFactoryEnvironment`
when this project made it), :func:`engine_factory` (its engine factory, built when first asked for) and
:func:`register_engine` (an engine's package imported and added to that factory).

Why: UP 1.3's ``Environment()`` builds its engine ``Factory`` at once, and the factory imports every installed
engine package (up-aries and grpc, up-lpg and pkg_resources, up-tamer, up-kairos) and ``unified_planning.engines``,
whose ``engine`` module imports ConfigSpace and with it scipy.stats; on the paper mission's first run that was
about a second of CPU before the first stage, although writing a model (types, fluents, actions, a problem, its
PDDL) never uses an engine. A :class:`LazyFactoryEnvironment` is UP's ``Environment`` with the same managers and
walkers, whose :attr:`~LazyFactoryEnvironment.factory` is built on first use: then it is UP's full factory, every
installed engine in it, as before. (UP's development branch made the ConfigSpace import lazy, aiplan4eu/
unified-planning#744; 1.3.0, the latest release, has it at module level.)
"""

from __future__ import annotations

import importlib
import sys

import unified_planning.environment as _up_environment
from unified_planning.model import ExpressionManager, FreeVarsOracle
from unified_planning.model.type_manager import TypeManager
from unified_planning.model.walkers import FreeVarsExtractor, NamesExtractor, Simplifier, Substituter, TypeChecker

__all__ = ["LazyFactoryEnvironment", "engine_factory", "planning_environment", "register_engine"]


class LazyFactoryEnvironment(_up_environment.Environment):
    """UP's ``Environment``, its engine ``Factory`` built on the first read of :attr:`factory`.

    ``Environment.__init__`` is not called (it builds the factory); this one makes the same attributes in the
    same order, the factory left for later (``tests/activity/model/test_up_environment.py`` checks that the two
    have the same attributes, so a UP release that adds one is noticed).
    """

    def __init__(self) -> None:  # noqa: D107 - see the class
        self._type_manager = TypeManager()
        self._factory = None
        self._tc = TypeChecker(self)
        self._expression_manager = ExpressionManager(self)
        self._free_vars_oracle = FreeVarsOracle()
        self._simplifier = Simplifier(self)
        self._substituter = Substituter(self)
        self._free_vars_extractor = FreeVarsExtractor()
        self._names_extractor = NamesExtractor()
        self._credits_stream = sys.stdout
        self._error_used_name = True

    @property
    def factory(self):
        """UP's engine ``Factory`` of this environment, built (every installed engine package imported) on first
        use."""
        if self._factory is None:
            from unified_planning.engines import Factory

            self._factory = Factory(self)
        return self._factory

    @property
    def factory_built(self) -> bool:
        """Whether :attr:`factory` has been built (its engine packages imported)."""
        return self._factory is not None


def planning_environment() -> _up_environment.Environment:
    """UP's global environment (the one every UP call without an ``environment`` uses), made a
    :class:`LazyFactoryEnvironment` when there is none yet; one made before (by UP itself) is kept."""
    if _up_environment.GLOBAL_ENVIRONMENT is None:
        _up_environment.GLOBAL_ENVIRONMENT = LazyFactoryEnvironment()
    return _up_environment.get_environment()


def engine_factory():
    """UP's engine ``Factory`` of the planning environment, built now (every installed engine package imported)
    if it was not."""
    return planning_environment().factory


def register_engine(module_name: str, up_name: str) -> None:
    """Import the package ``module_name`` of the engine UP calls ``up_name`` and add the engine to the planning
    environment's factory, where the package has a ``register`` function and the factory lacks the engine (the
    factory is built then); engines' credits are not printed.

    Raises:
        Exception: whatever importing the package raises (a missing package, a binary of another platform).
    """
    module = importlib.import_module(module_name)
    planning_environment().credits_stream = None
    if hasattr(module, "register") and up_name not in engine_factory().engines:
        module.register()
