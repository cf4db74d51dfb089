"""Relevance pruning: a problem grounded, with the actions that no plan needs left out.

Takes a unified-planning problem (what :func:`~drake_mapp.activity.pddl.reader.read_pddl` read) and gives back a
:class:`PrunedProblem`: the same problem grounded by UP's grounder (``CompilationKind.GROUNDING``) on the kept
ground actions only, with the grounder's map from a ground action back to the lifted action and its parameters,
so a plan found on it is written in the original actions (:meth:`PrunedProblem.lifted_plan`).

Two analyses over the ground actions, each on literals (an atom and a truth value; a numeric or object atom
counts as both its values), done on plain tuples (a ground action is a lifted action and its objects), so only
the kept actions are written by UP's grounder:

* **forward reachability, delete-relaxed**: the literals of the initial state (an atom absent from it is false)
  and of the timed effects are reachable; an action is reachable when every literal its conditions need can be
  reached (an ``or`` when one branch can; a comparison always); all its effects are then reachable. A valid plan
  makes true only reachable literals, so it holds only reachable actions.
* **backward relevance from the goal**: the literals of the goals are relevant (and the atoms the metric reads);
  an action is relevant when one of its effects makes a relevant literal true, and then the literals of its
  conditions, of its duration, of its effects' values and conditions (these both ways) are relevant too. Only
  those actions are enumerated: an effect matching a relevant literal fixes the parameters it names.

Every other ground action is dropped. That loses no plan: remove from any valid plan its irrelevant actions and
what is left is still valid, with a makespan no larger. By induction over the plan's happenings, a relevant
literal holds in the shorter plan whenever it held in the full one (its makers all stay, at the same times, with
the same effects, since what decides an effect is relevant both ways; only actions making it untrue may be
gone), and every condition of a kept action and the goal, monotone in relevant literals once written in negation
normal form, still holds. PDDL 2.1's mutual exclusion of simultaneous actions only loosens when actions go. So
the pruned problem has a plan whenever the original has one, and each of its plans is a plan of the original
(its actions are the original's ground actions, unchanged).

Problems this does not take (``None``, with the reason): quantified conditions or effects, simulated effects,
trajectory constraints or state invariants, fluents as arguments of fluents, anything UP's grounder cannot
ground, and those where the kept actions are not few (:class:`PruneOptions`): planning on the lifted problem
is then as good, without the grounding's time.

Measured (IPC temporal-machine-shop, first problem; ``benchmarks/bench_ipc.py``): 192 of 5142 ground actions
kept (2011), 382 of 20282 (2014), in ~0.1-0.7 s; Aries then solves both (makespan 20, VAL-valid on the original
files) in 1-3 s, where every engine timed out on the lifted problem.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from itertools import product

__all__ = ["PruneOptions", "PruneStats", "PrunedProblem", "prune_problem"]


@dataclass(frozen=True)
class PruneOptions:
    """When the pruned problem is worth planning on.

    ``max_kept_fraction``: ground only when at most this share of the ground actions (of every parameter choice)
    is kept; otherwise the lifted problem is hardly larger and grounding only costs time. ``max_relevant``: stop
    the analysis past this many relevant ground actions (its time: ~50 µs each). ``max_kept``: ground only up to
    this many (UP's grounder takes ~2 ms to write one, on a loaded machine)."""

    max_kept_fraction: float = 0.5
    max_relevant: int = 20_000
    max_kept: int = 2_000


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


class _Unsupported(Exception):
    """A construct the analysis does not read (the problem is then planned on as it is)."""


# --- formulas as tuples: ("lit", fluent, args) | ("not", f) | ("and"/"or", fs) | ("const", b) | ("other", atoms);
# an argument is ("?", parameter index) or ("=", object name); an atom template is (fluent, args)


def _argument(node, parameters: dict) -> tuple:
    if node.is_parameter_exp():
        return "?", parameters[node.parameter().name]
    if node.is_object_exp():
        return "=", node.object().name
    raise _Unsupported("a fluent argument that is neither a parameter nor an object")


def _atom_template(node, parameters: dict) -> tuple:
    return node.fluent().name, tuple(_argument(a, parameters) for a in node.args)


def _fluents_in(node, parameters: dict) -> tuple:
    """Every atom template in ``node`` (read both ways)."""
    found, stack = [], [node]
    while stack:
        current = stack.pop()
        if current.is_fluent_exp():
            found.append(_atom_template(current, parameters))
        elif current.is_variable_exp() or current.is_exists() or current.is_forall():
            raise _Unsupported("quantified conditions")
        else:
            stack.extend(current.args)
    return tuple(found)


def _formula(node, parameters: dict) -> tuple:
    if node.is_fluent_exp() and node.fluent().type.is_bool_type():
        return "lit", *_atom_template(node, parameters)
    if node.is_not():
        return "not", _formula(node.arg(0), parameters)
    if node.is_and() or node.is_or():
        return ("and" if node.is_and() else "or"), tuple(_formula(a, parameters) for a in node.args)
    if node.is_implies():
        return "or", (("not", _formula(node.arg(0), parameters)), _formula(node.arg(1), parameters))
    if node.is_bool_constant():
        return "const", node.bool_constant_value()
    return "other", _fluents_in(node, parameters)


def _atom(template: tuple, binding: tuple) -> tuple:
    name, arguments = template
    return name, tuple(binding[v] if kind == "?" else v for kind, v in arguments)


def _needs(formula: tuple, binding: tuple, out: set, positive: bool = True) -> None:
    """The literals ``formula`` needs, by polarity in negation normal form (under ``other``: both values)."""
    kind = formula[0]
    if kind == "lit":
        out.add((_atom(formula[1:], binding), positive))
    elif kind == "not":
        _needs(formula[1], binding, out, not positive)
    elif kind in ("and", "or"):
        for part in formula[1]:
            _needs(part, binding, out, positive)
    elif kind == "other":
        out.update((_atom(t, binding), v) for t in formula[1] for v in (True, False))


def _may_hold(formula: tuple, binding: tuple, known, positive: bool = True) -> bool:
    """Whether ``formula`` may hold once the literals ``known(literal)`` can (delete-relaxed: may, not must)."""
    kind = formula[0]
    if kind == "lit":
        return known((_atom(formula[1:], binding), positive))
    if kind == "not":
        return _may_hold(formula[1], binding, known, not positive)
    if kind == "const":
        return formula[1] == positive
    if kind == "other":
        return True
    parts = (_may_hold(p, binding, known, positive) for p in formula[1])
    return all(parts) if (kind == "and") == positive else any(parts)


# --- the actions as templates --------------------------------------------------------------------


@dataclass
class _Template:
    """A lifted action: its conditions as formulas, what its effects may make, what decides them."""

    action: object
    choices: list
    """Per parameter, the names of the objects of its type."""
    allowed: list = field(default_factory=list)
    """``choices`` as sets."""
    conditions: list = field(default_factory=list)
    makes: list = field(default_factory=list)
    """(atom template, the values it may give)."""
    reads: list = field(default_factory=list)
    """Atom templates read by durations, effect values and effect conditions (both ways)."""

    def needs(self, binding: tuple) -> set:
        out = {(_atom(t, binding), v) for t in self.reads for v in (True, False)}
        for condition in self.conditions:
            _needs(condition, binding, out)
        return out

    def made(self, binding: tuple) -> set:
        return {(_atom(t, binding), v) for t, values in self.makes for v in values}


def _effect_values(effect) -> tuple:
    if effect.fluent.type.is_bool_type() and effect.is_assignment() and effect.value.is_bool_constant():
        return (effect.value.bool_constant_value(),)
    return True, False


def _template(problem, action) -> _Template:
    from unified_planning.model import DurativeAction

    parameters = {p.name: i for i, p in enumerate(action.parameters)}
    choices = [[o.name for o in problem.objects(p.type)] for p in action.parameters]
    template = _Template(action, choices, [set(c) for c in choices])
    if isinstance(action, DurativeAction):
        conditions = [c for cs in action.conditions.values() for c in cs]
        effects = [e for es in action.effects.values() for e in es]
        for bound in (action.duration.lower, action.duration.upper):
            template.reads += _fluents_in(bound, parameters)
    else:
        conditions, effects = list(action.preconditions), list(action.effects)
    template.conditions = [_formula(c, parameters) for c in conditions]
    for effect in effects:
        if effect.is_forall():
            raise _Unsupported("quantified effects")
        template.makes.append((_atom_template(effect.fluent, parameters), _effect_values(effect)))
        template.reads += _fluents_in(effect.value, parameters) + _fluents_in(effect.condition, parameters)
    return template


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
    return ", ".join(name for name, present in checks.items() if present) or None


# --- the two analyses ----------------------------------------------------------------------------


class _Analysis:
    """Backward relevance from the goal over ground actions written as (template, binding), each made only
    when one of its effects gives a relevant literal; then forward reachability over the relevant ones. Exact
    for them: every maker of a literal a relevant action needs is relevant, so the others never make
    reachable what a relevant action needs."""

    def __init__(self, problem, max_relevant: int):
        self.problem, self.max_relevant = problem, max_relevant
        self.templates = [_template(problem, a) for a in problem.actions]
        self.makers: dict = {}
        """fluent name -> (template, its effect's atom template, the values it may give)."""
        for template in self.templates:
            for atom_template, values in template.makes:
                self.makers.setdefault(atom_template[0], []).append((template, atom_template, values))
        self.initially_true, self.known = set(), set()
        for atom, value in problem.explicit_initial_values.items():
            self._initial(atom, value)
        for effects in problem.timed_effects.values():
            for effect in effects:
                self.known |= {(_atom(_atom_template(effect.fluent, {}), ()), v) for v in _effect_values(effect)}
        self.default_true = {f.name for f, v in problem.fluents_defaults.items()
                             if f.type.is_bool_type() and v.is_bool_constant() and v.bool_constant_value()}

    def _initial(self, atom, value) -> None:
        ground = _atom(_atom_template(atom, {}), ())
        if atom.type.is_bool_type() and value.is_bool_constant() and value.bool_constant_value():
            self.initially_true.add(ground)
        elif atom.type.is_bool_type() and value.is_bool_constant():
            self.known.add((ground, False))
        else:
            self.known |= {(ground, True), (ground, False)}

    def goal_literals(self) -> set:
        out: set = set()
        goals = list(self.problem.goals) + [g for gs in self.problem.timed_goals.values() for g in gs]
        for goal in goals:
            _needs(_formula(goal, {}), (), out)
        for metric in self.problem.quality_metrics:
            expression = getattr(metric, "expression", None)
            if expression is not None:
                out |= {(_atom(t, ()), v) for t in _fluents_in(expression, {}) for v in (True, False)}
        return out

    def relevant(self) -> list | None:
        """(template, binding) of every relevant ground action; None past ``max_relevant``."""
        relevant, kept = set(), {}
        frontier = list(self.goal_literals())
        while frontier:
            literal = frontier.pop()
            if literal in relevant:
                continue
            relevant.add(literal)
            (name, objects), value = literal
            for template, (_, arguments), values in self.makers.get(name, ()):
                if value not in values:
                    continue
                for binding in _bindings(template, arguments, objects):
                    key = (id(template), binding)
                    if key in kept:
                        continue
                    kept[key] = (template, binding)
                    if len(kept) > self.max_relevant:
                        return None
                    frontier += template.needs(binding) - relevant
        return list(kept.values())

    def reachable(self, grounds: list) -> list:
        known = set(self.known) | {(a, True) for a in self.initially_true}

        def may(literal) -> bool:
            atom, value = literal
            return literal in known or (not value and atom not in self.initially_true
                                        and atom[0] not in self.default_true)

        pending, reached, changed = list(grounds), [], True
        while changed:
            changed, waiting = False, []
            for template, binding in pending:
                if all(_may_hold(c, binding, may) for c in template.conditions):
                    reached.append((template, binding))
                    known |= template.made(binding)
                    changed = True
                else:
                    waiting.append((template, binding))
            pending = waiting
        return reached


def _bindings(template: _Template, arguments: tuple, objects: tuple):
    """The parameter choices of ``template`` whose effect atom (``arguments``) is the atom of ``objects``."""
    bound: dict = {}
    for (kind, value), name in zip(arguments, objects, strict=True):
        if kind == "=":
            if value != name:
                return
        elif bound.setdefault(value, name) != name or name not in template.allowed[value]:
            return
    yield from product(*([bound[i]] if i in bound else choices for i, choices in enumerate(template.choices)))


def prune_problem(problem, *, options: PruneOptions | None = None) -> tuple[PrunedProblem | None, str]:
    """The problem grounded on its reachable and relevant actions (module docstring), or None and why not."""
    from unified_planning.engines import CompilationKind
    from unified_planning.engines.compilers.grounder import Grounder
    from unified_planning.plans import ActionInstance

    options = options or PruneOptions()
    started = time.monotonic()
    if not Grounder.supports(problem.kind):
        return None, "not grounded: UP's grounder does not take this problem's kind"
    refusal = _refusal(problem)
    if refusal:
        return None, f"not grounded: the problem has {refusal}"
    try:
        analysis = _Analysis(problem, options.max_relevant)
        relevant = analysis.relevant()
    except _Unsupported as why:
        return None, f"not grounded: the problem has {why}"
    choices = sum(math.prod(len(c) for c in t.choices) for t in analysis.templates)
    if relevant is None:
        return None, (f"not grounded: more than {options.max_relevant} ground actions are relevant "
                      "(PruneOptions.max_relevant)")
    kept = analysis.reachable(relevant)
    if len(kept) > min(options.max_kept, options.max_kept_fraction * choices):
        return None, (f"not grounded: {len(kept)} of its {choices} ground actions are relevant and reachable "
                      f"(more than PruneOptions.max_kept_fraction {options.max_kept_fraction:g} of them or "
                      f"PruneOptions.max_kept {options.max_kept})")
    em, selection = problem.environment.expression_manager, {}
    for template, binding in kept:
        selection.setdefault(template.action, []).append(tuple(em.ObjectExp(problem.object(n)) for n in binding))
    result = Grounder(grounding_actions_map=selection).compile(problem, CompilationKind.GROUNDING)
    lifted = [result.map_back_action_instance(ActionInstance(a)) for a in result.problem.actions]
    names = tuple(sorted((i.action.name, tuple(str(p) for p in i.actual_parameters)) for i in lifted))
    stats = PruneStats(choices, len(relevant), len(names), time.monotonic() - started)
    return PrunedProblem(result.problem, problem, stats, result.map_back_action_instance, names), stats.note()
