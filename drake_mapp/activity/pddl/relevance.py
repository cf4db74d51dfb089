"""Relevance pruning: a problem grounded, with the actions that no plan needs left out.

Takes a unified-planning problem (what :func:`~drake_mapp.activity.pddl.reader.read_pddl` read) and gives back a
:class:`PrunedProblem`: the same problem grounded by UP's grounder (``CompilationKind.GROUNDING``) on the kept
ground actions only, with the grounder's map from a ground action back to the lifted action and its parameters,
so a plan found on it is written in the original actions (:meth:`PrunedProblem.lifted_plan`).

Two analyses over the ground actions, each on literals (an atom and a truth value; a numeric or object atom
counts as both its values):

* **forward reachability, delete-relaxed**: the literals of the initial state (an atom absent from it is false)
  and of the timed effects are reachable; an action is reachable when every literal its conditions need can be
  reached (an ``or`` when one branch can; a comparison always); all its effects are then reachable. A valid plan
  makes true only reachable literals, so it holds only reachable actions.
* **backward relevance from the goal**: the literals of the goals are relevant (and the atoms the metric reads);
  an action is relevant when one of its effects makes a relevant literal true, and then the literals of its
  conditions, of its duration, of its effects' values and conditions (these both ways) are relevant too.

Every other ground action is dropped. That loses no plan: remove from any valid plan its irrelevant actions and
what is left is still valid, with a makespan no larger. By induction over the plan's happenings, a relevant
literal holds in the shorter plan whenever it held in the full one (its makers all stay, at the same times, with
the same effects, since what decides an effect is relevant both ways; only actions making it untrue may be
gone), and every condition of a kept action and the goal, monotone in relevant literals once written in negation
normal form, still holds. PDDL 2.1's mutual exclusion of simultaneous actions only loosens when actions go. So
the pruned problem has a plan whenever the original has one, and each of its plans is a plan of the original
(its actions are the original's ground actions, unchanged).

Problems this does not take (``None``, with the reason): quantified conditions or effects, simulated effects,
trajectory constraints or state invariants, and anything UP's grounder cannot ground.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

__all__ = ["PruneOptions", "PruneStats", "PrunedProblem", "prune_problem"]


@dataclass(frozen=True)
class PruneOptions:
    """When the pruned problem is worth planning on.

    ``max_kept_fraction``: ground only when at most this share of the ground actions of every parameter choice
    are kept (else the lifted problem is as small, and grounding only costs time). ``max_ground_actions``: give
    up past this many ground actions grounded (the grounder's time and memory)."""

    max_kept_fraction: float = 0.5
    max_ground_actions: int = 3_000


@dataclass(frozen=True)
class PruneStats:
    """Ground actions: of every parameter choice, the relevant ones, the kept ones (relevant and reachable);
    seconds spent."""

    choices: int
    relevant: int
    kept: int
    time_s: float

    def note(self) -> str:
        return (f"grounded on the {self.kept} of its {self.choices} ground actions that are relevant to the goal "
                f"and reachable ({self.relevant} relevant; {self.time_s:.1f} s)")


@dataclass(frozen=True)
class PrunedProblem:
    """The grounded problem on the kept actions, and how its plans map back to the problem it came from."""

    problem: object
    original: object
    stats: PruneStats
    map_back: object
    """UP's ``map_back_action_instance``: a ground action instance -> the original's lifted one."""
    kept_actions: tuple[tuple[str, tuple[str, ...]], ...] = ()
    """The kept ground actions as (the original's action, its parameters' object names)."""

    def lifted_plan(self, plan):
        """A plan of ``problem`` as the same plan of ``original`` (its actions lifted, times kept)."""
        return plan.replace_action_instances(self.map_back)


# --- literals ----------------------------------------------------------------------------------


def _atoms(node) -> Iterable:
    """Every fluent expression in ``node``."""
    stack = [node]
    while stack:
        current = stack.pop()
        if current.is_fluent_exp():
            yield current
        stack.extend(current.args)


def _both(node) -> set:
    return {(atom, value) for atom in _atoms(node) for value in (True, False)}


def _literals(node, positive: bool = True) -> set:
    """The literals ``node`` needs, by its polarity in negation normal form (an atom under a comparison,
    an equality or an ``iff``: both values)."""
    if node.is_fluent_exp() and node.fluent().type.is_bool_type():
        return {(node, positive)} | set().union(*(_both(a) for a in node.args)) if node.args else {(node, positive)}
    if node.is_not():
        return _literals(node.arg(0), not positive)
    if node.is_and() or node.is_or():
        return set().union(*(_literals(a, positive) for a in node.args))
    if node.is_implies():
        return _literals(node.arg(0), not positive) | _literals(node.arg(1), positive)
    return _both(node)


def _reachable(node, known: set, positive: bool = True) -> bool:
    """Whether ``node`` may hold once the literals ``known`` can (delete-relaxed: an over-approximation)."""
    if node.is_fluent_exp() and node.fluent().type.is_bool_type():
        return (node, positive) in known
    if node.is_not():
        return _reachable(node.arg(0), known, not positive)
    if node.is_and() if positive else node.is_or():
        return all(_reachable(a, known, positive) for a in node.args)
    if node.is_or() if positive else node.is_and():
        return any(_reachable(a, known, positive) for a in node.args)
    if node.is_bool_constant():
        return node.bool_constant_value() == positive
    return True


@dataclass
class _Ground:
    """One ground action as literals: what it needs, what it makes true, what decides its effects."""

    lifted: object
    parameters: tuple
    conditions: list
    made: set
    reads: set


def _effect_made(effect) -> set:
    if effect.fluent.type.is_bool_type() and effect.is_assignment() and effect.value.is_bool_constant():
        return {(effect.fluent, effect.value.bool_constant_value())}
    return {(effect.fluent, True), (effect.fluent, False)}


def _effects(action) -> list:
    from unified_planning.model import DurativeAction

    if isinstance(action, DurativeAction):
        return [e for es in action.effects.values() for e in es]
    return list(action.effects)


def _ground_view(lifted, parameters, action) -> _Ground:
    from unified_planning.model import DurativeAction

    if isinstance(action, DurativeAction):
        conditions = [c for cs in action.conditions.values() for c in cs]
        reads = _both(action.duration.lower) | _both(action.duration.upper)
    else:
        conditions, reads = list(action.preconditions), set()
    made = set()
    for effect in _effects(action):
        made |= _effect_made(effect)
        reads |= _both(effect.value) | _both(effect.condition) | set().union(*(_both(a) for a in effect.fluent.args))
    return _Ground(lifted, parameters, conditions, made, reads)


def _refusal(problem) -> str | None:
    kind = problem.kind
    checks = {
        "quantified conditions": kind.has_existential_conditions() or kind.has_universal_conditions(),
        "quantified effects": kind.has_forall_effects(),
        "simulated effects": kind.has_simulated_effects(),
        "trajectory constraints": kind.has_trajectory_constraints(),
        "state invariants": kind.has_state_invariants(),
        "bool or integer action parameters": (kind.has_bool_action_parameters()
                                              or kind.has_bounded_int_action_parameters()),
    }
    found = [name for name, present in checks.items() if present]
    return ", ".join(found) or None


def _initial_literals(problem) -> set:
    known = set()
    for atom, value in problem.explicit_initial_values.items():
        if atom.type.is_bool_type() and value.is_bool_constant():
            known.add((atom, value.bool_constant_value()))
        else:
            known |= {(atom, True), (atom, False)}
    for effects in problem.timed_effects.values():
        for effect in effects:
            known |= _effect_made(effect)
    return known


def _initially_false(problem, atom) -> bool:
    """Whether the bool atom is false at the start (closed world: absent from the explicit initial values)."""
    value = problem.explicit_initial_values.get(atom)
    if value is None:
        default = problem.fluents_defaults.get(atom.fluent())
        return default is None or not default.bool_constant_value()
    return value.is_bool_constant() and not value.bool_constant_value()


def _reachable_actions(problem, grounds: list[_Ground]) -> list[_Ground]:
    """The ground actions, of those given, whose conditions can be reached (delete-relaxed, from the initial
    state and the timed effects). Given the relevant ones, this is exact: every maker of a relevant literal is
    relevant, so the others never make reachable what a relevant action needs."""
    known = _initial_literals(problem)
    for ground in grounds:  # closed world: a bool atom not made true at the start is false there
        for condition in ground.conditions:
            known |= {(atom, False) for atom, value in _literals(condition)
                      if not value and atom.type.is_bool_type() and _initially_false(problem, atom)}
    pending, reached, changed = list(grounds), [], True
    while changed:
        changed, waiting = False, []
        for ground in pending:
            if all(_reachable(c, known) for c in ground.conditions):
                reached.append(ground)
                known |= ground.made
                changed = True
            else:
                waiting.append(ground)
        pending = waiting
    return reached


class _Relevance:
    """Backward relevance from the goal, grounding only the actions that make a relevant literal: each
    lifted effect whose atom matches a relevant literal binds the parameters it names, the others range over
    their type's objects, and UP's grounder grounds the action (dropping it when static facts contradict it)."""

    def __init__(self, problem, helper, max_ground_actions: int):
        self.problem, self.helper, self.max_ground_actions = problem, helper, max_ground_actions
        self.templates: dict = {}
        """fluent -> (lifted action, its effect's atom, the values the effect can give)."""
        for action in problem.actions:
            for effect in _effects(action):
                self.templates.setdefault(effect.fluent.fluent(), []).append(
                    (action, effect.fluent, {v for _, v in _effect_made(effect)}))
        self.grounded: dict = {}
        """(lifted action, parameters) -> its ground view, or None (the grounder dropped it)."""
        self.kept: dict = {}
        self.relevant: set = set()

    def run(self) -> list[_Ground] | None:
        """The relevant ground actions; None once more than ``max_ground_actions`` are grounded."""
        frontier = [literal for goal in self._goal_expressions() for literal in _literals(goal)]
        while frontier:
            literal = frontier.pop()
            if literal in self.relevant:
                continue
            self.relevant.add(literal)
            for key in self._makers(literal):
                ground = self.grounded[key]
                if ground is None or key in self.kept or literal not in ground.made:
                    continue
                self.kept[key] = ground
                frontier += [x for c in ground.conditions for x in _literals(c)] + list(ground.reads)
            if len(self.grounded) > self.max_ground_actions:
                return None
        return list(self.kept.values())

    def _goal_expressions(self) -> list:
        goals = list(self.problem.goals) + [g for gs in self.problem.timed_goals.values() for g in gs]
        em = self.problem.environment.expression_manager
        metrics = [getattr(m, "expression", None) for m in self.problem.quality_metrics]
        # an atom a metric reads counts both ways, like one under a comparison
        return goals + [em.Equals(m, m) for m in metrics if m is not None]

    def _makers(self, literal):
        """Keys of the ground actions whose effect may give ``literal``, grounded on first sight."""
        atom, value = literal
        if not atom.is_fluent_exp():
            return
        for action, pattern, values in self.templates.get(atom.fluent(), ()):
            if value not in values:
                continue
            for parameters in self._bindings(action, pattern, atom):
                key = (action, parameters)
                if key not in self.grounded:
                    new = self.helper.ground_action(action, parameters)
                    self.grounded[key] = None if new is None else _ground_view(action, parameters, new)
                yield key

    def _bindings(self, action, pattern, atom):
        from itertools import product

        bound: dict = {}
        for template, argument in zip(pattern.args, atom.args, strict=True):
            if template.is_parameter_exp():
                parameter = template.parameter()
                if bound.setdefault(parameter, argument) != argument or not (
                        argument.is_object_exp() and argument.object().type.is_subtype(parameter.type)):
                    return
            elif template.is_object_exp() and argument.is_object_exp() and template != argument:
                return
        em = self.problem.environment.expression_manager
        choices = [[bound[p]] if p in bound else [em.ObjectExp(o) for o in self.problem.objects(p.type)]
                   for p in action.parameters]
        yield from product(*choices)


def _naive_count(problem) -> int:
    """Ground actions of every parameter choice (what a grounder without analysis would write)."""
    import math

    return sum(math.prod(len(list(problem.objects(p.type))) for p in a.parameters) for a in problem.actions)


def prune_problem(problem, *, options: PruneOptions | None = None) -> tuple[PrunedProblem | None, str]:
    """The problem grounded on its reachable and relevant actions (module docstring), or None and why not."""
    import time

    from unified_planning.engines import CompilationKind
    from unified_planning.engines.compilers.grounder import Grounder, GrounderHelper

    options = options or PruneOptions()
    started = time.monotonic()
    refusal = _refusal(problem)
    if refusal:
        return None, f"not grounded: the problem has {refusal}"
    naive = _naive_count(problem)
    limit = min(options.max_ground_actions, int(naive * options.max_kept_fraction))
    relevant = _Relevance(problem, GrounderHelper(problem), limit).run()
    if relevant is None:
        return None, (f"not grounded: more than {limit} of its {naive} ground actions may be relevant "
                      f"(PruneOptions: max_kept_fraction {options.max_kept_fraction:g}, max_ground_actions "
                      f"{options.max_ground_actions})")
    kept = _reachable_actions(problem, relevant)
    if len(kept) > limit:
        return None, f"not grounded: {len(kept)} of its {naive} ground actions are relevant and reachable"
    selection: dict = {}
    for ground in kept:
        selection.setdefault(ground.lifted, []).append(ground.parameters)
    result = Grounder(grounding_actions_map=selection).compile(problem, CompilationKind.GROUNDING)
    stats = PruneStats(naive, len(relevant), len(kept), time.monotonic() - started)
    names = tuple(sorted((g.lifted.name, tuple(str(p) for p in g.parameters)) for g in kept))
    return PrunedProblem(result.problem, problem, stats, result.map_back_action_instance, names), stats.note()
