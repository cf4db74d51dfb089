"""unified-planning's ``engines`` package imported without ConfigSpace, which it imports for one default method.

Takes nothing; gives :func:`import_up_engines` (``unified_planning.engines`` imported) and
:class:`DeferredConfigurationSpace` (what UP's ``engine`` module holds as ``ConfigurationSpace`` when this module
imported it).

Why: UP 1.3's ``engines/engine.py`` runs ``from ConfigSpace import ConfigurationSpace`` at module level, and
ConfigSpace imports scipy.stats (with scipy.spatial, special, optimize, interpolate, ndimage): measured on this
machine, importing the engines and the two validators a plan is checked with took 2.06-2.14 s of CPU, against
0.23-0.27 s without ConfigSpace (load 6.7, 2 cores). UP uses the name in one place, ``Engine.
get_configuration_space()``'s default (an empty space, for engine tuning), which this project never calls. So
while the engines are imported, a stand-in module named ``ConfigSpace`` offers a :class:`DeferredConfigurationSpace`
that imports the real ConfigSpace when it is called; any other name asked of the stand-in imports the real
package and answers from it; the stand-in is gone from ``sys.modules`` once the import is done, so the next
``import ConfigSpace`` (up-tamer's, for one) is the real one. UP's development branch imports ConfigSpace lazily
itself (aiplan4eu/unified-planning#744); no release has it yet.
"""

from __future__ import annotations

import importlib
import sys
import types
from typing import Any

from drake_mapp.activity.engines.up_core import module_stand_in, networkx_deferred

__all__ = ["DeferredConfigurationSpace", "import_up_engines"]

_NAME = "ConfigSpace"


def import_up_engines() -> None:
    """Import ``unified_planning.engines`` (as UP's own import would, but without ConfigSpace when nothing imported
    it yet: see the module doc, nor networkx: :mod:`~drake_mapp.activity.engines.up_core`). Nothing to do when its
    ``engine`` module is imported already."""
    if "unified_planning.engines.engine" in sys.modules:
        return
    # the engines import UP's io package, whose ANML reader imports networkx
    with networkx_deferred(), module_stand_in(_NAME, _StandIn):
        importlib.import_module("unified_planning.engines")


def _real_configspace() -> types.ModuleType:
    """The real ConfigSpace package, imported (the stand-in out of the way first)."""
    module = sys.modules.get(_NAME)
    if isinstance(module, _StandIn):
        del sys.modules[_NAME]
    return importlib.import_module(_NAME)


class DeferredConfigurationSpace:
    """What ``unified_planning.engines.engine`` knows as ``ConfigurationSpace`` after :func:`import_up_engines`:
    calling it imports ConfigSpace and makes a real ``ConfigSpace.ConfigurationSpace`` of the same arguments."""

    def __new__(cls, *args, **kwargs):
        return _real_configspace().ConfigurationSpace(*args, **kwargs)


class _StandIn(types.ModuleType):
    """The module ``ConfigSpace`` while UP's engines are imported: ``ConfigurationSpace`` is deferred, any other
    name comes from the real package (imported then)."""

    ConfigurationSpace = DeferredConfigurationSpace

    def __getattr__(self, name: str) -> Any:
        if name.startswith("__"):
            raise AttributeError(name)
        return getattr(_real_configspace(), name)
