"""A unified-planning problem that is finished: it refuses changes and works out its kind once.

Takes nothing; gives :class:`FrozenProblem` (UP's ``Problem``, frozen by :meth:`FrozenProblem.freeze`) and
:class:`FrozenProblemError` (what a change to a frozen problem raises).

Why: UP 1.3's ``Problem.kind`` walks every action, expression, initial value and goal on each read (its doc:
"this property does a lot of computation, so it should be called as seldom as possible"), and UP reads it often:
its ``PDDLWriter`` five times per problem written, every plan validator once per plan, every engine once per
solve. Up-kairos' validator writes the problem as PDDL for each plan it checks, so one validated plan of the
paper mission computed the kind six times (about 30 ms each under the profiler). The mission model's problem is
built once and never changed after (:func:`~drake_mapp.activity.model.problem.build_mission_model` freezes it),
so its kind is computed once. Frozen, every one of UP's methods that changes a problem (``add_*``, ``set_*``,
``clear_*`` and the setters of ``name``, ``epsilon``, ``discrete_time``, ``self_overlapping``) raises instead,
so the kept kind cannot go stale; ``clone()`` gives UP's own, unfrozen ``Problem`` (what UP's compilers change).
The problem's actions are its own objects, made for it by :func:`~drake_mapp.activity.model.domain.domain_actions`;
nothing changes them once they are added.
"""

from __future__ import annotations

import functools
from typing import Any

from unified_planning.model import Problem, ProblemKind

from drake_mapp.exceptions import DrakeMappError

__all__ = ["CHANGING_PROPERTIES", "FrozenProblem", "FrozenProblemError", "changing_methods"]

CHANGING_PREFIXES = ("add_", "set_", "clear_")
"""Name prefixes of UP's ``Problem`` methods that change a problem."""

CHANGING_PROPERTIES = ("name", "epsilon", "discrete_time", "self_overlapping")
"""UP's ``Problem`` properties that have a setter."""


class FrozenProblemError(DrakeMappError):
    """A frozen problem was asked to change."""


def changing_methods() -> tuple[str, ...]:
    """Every public method of UP's ``Problem`` whose name says it changes the problem, sorted."""
    return tuple(sorted(
        name for name in dir(Problem)
        if name.startswith(CHANGING_PREFIXES) and callable(getattr(Problem, name))
    ))


class FrozenProblem(Problem):
    """UP's ``Problem``, built as usual; after :meth:`freeze` it refuses changes and keeps its kind."""

    _frozen_kind: ProblemKind | None = None

    def freeze(self) -> FrozenProblem:
        """Work out the kind (UP's own computation) and refuse every change from now on; gives ``self``."""
        if self._frozen_kind is None:
            self._frozen_kind = Problem.kind.fget(self)
        return self

    @property
    def frozen(self) -> bool:
        """Whether :meth:`freeze` was called."""
        return self._frozen_kind is not None

    @property
    def kind(self) -> ProblemKind:
        """UP's problem kind: once frozen, a copy of the one worked out by :meth:`freeze` (a caller changing its
        copy changes nothing here)."""
        kept = self._frozen_kind
        if kept is None:
            return Problem.kind.fget(self)
        return ProblemKind(kept.features, version=kept.version)

    def _refuse(self, what: str) -> None:
        if self._frozen_kind is not None:
            raise FrozenProblemError(
                f"problem {self._name!r} is frozen (its kind is kept), so {what} is refused; change a clone() of "
                "it (UP's own Problem) instead"
            )


def _refusing(name: str):
    method = getattr(Problem, name)

    @functools.wraps(method)
    def refusing(self: FrozenProblem, *args: Any, **kwargs: Any):
        self._refuse(f"{name}()")
        return method(self, *args, **kwargs)

    return refusing


def _refusing_setter(name: str) -> property:
    inherited = getattr(Problem, name)

    def setter(self: FrozenProblem, value: Any) -> None:
        self._refuse(f"setting {name}")
        inherited.fset(self, value)

    return property(inherited.fget, setter, doc=inherited.__doc__)


for _name in changing_methods():
    setattr(FrozenProblem, _name, _refusing(_name))
for _name in CHANGING_PROPERTIES:
    setattr(FrozenProblem, _name, _refusing_setter(_name))
del _name
