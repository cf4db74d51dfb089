"""Reading the PDDL 2.1 that planning competitions write, with rewrites that keep its meaning.

Takes a PDDL domain and problem (files or text) and gives back a :class:`PddlInput`: the
unified-planning problem, the route taken ('as-is' when UP's ``PDDLReader`` reads the files unchanged,
'rewritten' when it needed the rewrites below) and the list of rewrites, each said in words.

UP 1.3's reader fails on two constructs of the IPC-2002 temporal domains; each has an equivalent
rewrite, done on the S-expressions before UP reads them:

* ``either`` types (``?x - (either person aircraft)``). In a predicate or function declaration the
  argument's type is widened to the closest common supertype of the alternatives: the actions, whose
  parameters keep their types, and the initial state, which names only well-typed atoms, are
  unchanged, so no plan or state changes. In an action's parameter the type is widened the same way
  and a static condition ``(or (is-a-person ?x) (is-a-aircraft ?x))`` holds at start, with the
  ``is-a-T`` facts added to the initial state for every object of type T or of a subtype of T.
* A metric that mixes ``total-time`` with fluents (zenotravel's ``(+ (* 4 (total-time)) (* 0.005
  (total-fuel-used)))``) has no counterpart in UP's model: it is dropped and said so, and plans are
  ranked by makespan. This changes which plan is preferred, never which plans are valid.
* ``?duration`` inside conditions and effects (rovers' recharge: ``(increase (energy ?x) (* ?duration
  (recharge-rate ?x)))``), for actions of fixed duration ``(= ?duration E)``. In ``at start`` parts,
  ``?duration`` becomes ``E`` (evaluated in the same state as the duration). In ``at end`` and ``over
  all`` parts it becomes ``E`` too when no action changes a function that ``E`` reads; otherwise the
  value of ``E`` at the start is kept in a new function ``(duration-of-A ?params)``, assigned by an ``at
  start`` effect, and read where ``?duration`` was. That is exact unless two instances of the same
  action with the same parameters overlap in time (they would share the stored value), so
  :func:`~drake_mapp.activity.engines.checks.overlapping_instances` finds such plans and the portfolio
  rejects them rather than trust them.

Kairos' own check rejects every plan of IPC rovers-9 with the stored duration, so engines plan on a variant that
reads ``E`` at the end too (``PddlInput.planning_variant``); their plans must be valid on the exact rewrite.

Three more quirks of the IPC-2006/2011 domains, each read by an equivalent rewrite: one name for two kinds of
element (floor-tile's action and predicate ``up``: the one no plan mentions is renamed, an action written back
in plans by ``PddlInput.original_action``; :mod:`~drake_mapp.activity.pddl.names`), and a type of two parents
(storage's ``area``) or an object of two types (temporal-machine-shop's ``kiln0``), made a tree with static
``is-a-TYPE`` facts (:mod:`~drake_mapp.activity.pddl.types`). ``PddlInput.grounded``: the relevant actions only.

``?duration`` in the body of an action whose duration is only bounded (``(<= ?duration 5)``) has no
equivalent in UP's model (the value is the planner's choice): :class:`PddlInputError` says so.
Everything else goes to UP's reader as written; whatever it cannot read is reported with its message.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction
from functools import cached_property
from pathlib import Path

from drake_mapp.activity.pddl.names import rename_clashes
from drake_mapp.activity.pddl.relevance import PrunedProblem, prune_problem
from drake_mapp.activity.pddl.sexpr import (
    _actions,
    _add_conjunct,
    _changed_functions,
    _get,
    _heads,
    _is_either,
    _low,
    _mentions,
    _replace,
    _section,
    _set,
    _timed_map,
    _typed_list,
    _untyped,
    format_sexpr,
    parse_sexpr,
)
from drake_mapp.activity.pddl.types import TypeHierarchy, tree_objects, tree_types_section
from drake_mapp.exceptions import PddlInputError

__all__ = ["PddlInput", "PddlInputError", "format_sexpr", "parse_sexpr", "read_pddl", "rewrite_pddl"]


@dataclass(frozen=True)
class PddlInput:
    """What :func:`read_pddl` read.

    ``route``: 'as-is' (UP's reader, files unchanged) or 'rewritten' (UP's reader after the rewrites
    in ``rewrites``, each one line in words). ``captured_actions``: the actions whose ``?duration`` is
    kept in a new function, so plans overlapping two of their equal instances are not trusted.
    ``domain_text``/``problem_text``: what UP read.
    """

    problem: object
    route: str
    rewrites: tuple[str, ...] = ()
    captured_actions: tuple[str, ...] = ()
    domain_text: str = ""
    problem_text: str = ""
    planning_variant: object | None = None
    """With captured actions: the same problem with ``?duration`` read as ``E`` at the end as well. Not
    equivalent (a change of E's fluents during the action changes the effect), so engines may plan on
    it but a plan counts only once valid on ``problem``, the exact rewrite."""
    renamed_actions: tuple[tuple[str, str], ...] = ()
    """(name in ``problem``, name in the original domain) of every action the rewrites renamed."""

    @cached_property
    def grounded(self) -> tuple[PrunedProblem | None, str]:
        """(``planning_variant`` or ``problem`` on its relevant ground actions, or None; why), on first use."""
        return prune_problem(self.planning_variant or self.problem)

    def original_action(self, name: str) -> str:
        """The original domain's name of the action ``name`` of ``problem`` (plans are written back with it)."""
        return dict(self.renamed_actions).get(name.lower(), name)


# --- the rewrites ----------------------------------------------------------------------------


@dataclass
class _Rewrite:
    domain: list
    problem: list
    notes: list[str]
    captured: list[str]
    type_facts: dict[str, set[str]]
    """TYPE of each is-a-TYPE fact -> the types of the parameters it is checked on."""
    original_actions: dict[str, str] = field(default_factory=dict)


def _add_start_conditions(action, checks) -> None:
    """Add each of ``checks`` to the action's condition: at start (durative) or to its precondition."""
    durative = _low(action[0]) == ":durative-action"
    key = ":condition" if durative else ":precondition"
    condition = _get(action, key)
    for check in checks:
        condition = _add_conjunct(condition, ["at", "start", check] if durative else check)
    _set(action, key, condition)


def _rewrite_typing(state: _Rewrite, types: TypeHierarchy) -> None:
    """Types of several parents and objects of several types, as a tree (see :mod:`~drake_mapp.activity.pddl.types`)."""
    if not types.redeclared and types.is_tree:
        return
    section = _section(state.domain, ":types")
    if section is not None:
        section[:] = tree_types_section(types)
    constants = _section(state.domain, ":constants")
    constant_names = {name.lower() for name, _ in _typed_list(constants[1:] if constants else [])}
    objects = _section(state.problem, ":objects")
    again = sorted({n for n, _ in _typed_list(objects[1:] if objects else []) if n.lower() in constant_names})
    for root, key in ((state.problem, ":objects"), (state.domain, ":constants")):
        declared = _section(root, key)
        if declared is not None:  # each once; a problem's object that is also a domain constant stays a constant
            names = list(dict.fromkeys(name for name, _ in _typed_list(declared[1:])))
            if key == ":objects":
                names = [name for name in names if name.lower() not in constant_names]
            declared[:] = [key, *tree_objects(types, names)]
    several = [f"{t} under {' and '.join(p)}" for t, p in types.parents.items() if len(p) > 1]
    typed = [f"{o} as {' and '.join(ts)}" for o, ts in types.objects.items() if len(ts) > 1]
    state.notes.append(
        "types declared once each in a tree"
        + (f" (a type of several parents: {'; '.join(several)})" if several else "")
        + (f" (an object of several types: {'; '.join(typed)})" if typed else "")
        + (f" (objects that are also the domain's constants: {', '.join(again[:5])}"
           + (", ..." if len(again) > 5 else "") + ")" if again else "")
    )
    widened = types.widened()
    if not widened:
        return
    for key in (":predicates", ":functions"):
        section = _section(state.domain, key)
        for declaration in section[1:] if section else []:
            if isinstance(declaration, list):
                pairs = _typed_list(declaration[1:])
                if any(isinstance(t, str) and t.lower() in widened for _, t in pairs):
                    declaration[1:] = _untyped(
                        [(n, widened.get(t.lower(), t) if isinstance(t, str) else t) for n, t in pairs]
                    )
    for action in _actions(state.domain):
        pairs = _typed_list(_get(action, ":parameters") or [])
        checks = [[f"is-a-{t.lower()}", n] for n, t in pairs if isinstance(t, str) and t.lower() in widened]
        if not checks:
            continue
        _set(action, ":parameters", _untyped([(n, widened.get(t.lower(), t) if isinstance(t, str) else t)
                                               for n, t in pairs]))
        _add_start_conditions(action, checks)
        for check in checks:
            state.type_facts.setdefault(check[0][len("is-a-"):], set()).add(widened[check[0][len("is-a-"):]])
    state.notes.append(
        "types with members outside their tree read through static is-a-TYPE facts: "
        + ", ".join(f"{t} as {w}" for t, w in sorted(widened.items()))
    )


def _rewrite_either(state: _Rewrite, types: TypeHierarchy) -> None:
    domain = state.domain
    for key in (":predicates", ":functions"):
        section = _section(domain, key)
        if section is None:
            continue
        for declaration in section[1:]:
            if not isinstance(declaration, list):
                continue
            pairs = _typed_list(declaration[1:])
            if not any(_is_either(t) for _, t in pairs):
                continue
            widened = [
                (n, types.common_supertype([x.lower() for x in t[1:]]) if _is_either(t) else t) for n, t in pairs
            ]
            state.notes.append(
                f"{key[1:-1].rstrip('s')} {declaration[0]}: "
                + ", ".join(
                    f"{n} {format_sexpr(t, 1)} -> {w}" for (n, t), (_, w) in zip(pairs, widened, strict=True) if t != w
                )
                + " (only well-typed atoms occur, so nothing changes)"
            )
            declaration[1:] = _untyped(widened)
    for action in _actions(domain):
        parameters = _get(action, ":parameters")
        pairs = _typed_list(parameters or [])
        if not any(_is_either(t) for _, t in pairs):
            continue
        widened, checks = [], []
        for name, type_ in pairs:
            if not _is_either(type_):
                widened.append((name, type_))
                continue
            alternatives = [x.lower() for x in type_[1:]]
            widened.append((name, types.common_supertype(alternatives)))
            for alternative in alternatives:
                state.type_facts.setdefault(alternative, set()).add(widened[-1][1])
            checks.append(["or", *[[f"is-a-{t}", name] for t in alternatives]])
        _set(action, ":parameters", _untyped(widened))
        _add_start_conditions(action, checks)
        state.notes.append(
            f"action {action[1]}: either-typed parameters widened, with an at-start condition on static "
            f"is-a-TYPE facts ({', '.join(format_sexpr(c, 1) for c in checks)})"
        )


def _rewrite_duration(state: _Rewrite, *, store: bool = True) -> None:
    domain = state.domain
    actions = _actions(domain, (":durative-action",))
    changed = set()
    for action in _actions(domain):
        changed |= _changed_functions(_get(action, ":effect"))
    new_functions = []
    for action in actions:
        name = str(action[1])
        body = {k: _get(action, k) for k in (":condition", ":effect")}
        if not any(_mentions(v, "?duration") for v in body.values() if v is not None):
            continue
        duration = _get(action, ":duration")
        fixed = (
            isinstance(duration, list)
            and len(duration) == 3
            and duration[0] == "="
            and _low(duration[1]) == "?duration"
        )
        if not fixed:
            raise PddlInputError(
                f"action {name}: ?duration is used in its condition or effect but its duration is not one "
                f"value ({format_sexpr(duration, 1)}); UP cannot model a planner-chosen duration inside effects, "
                "and no equivalent rewrite exists: give the action a fixed (= ?duration ...) or use a planner "
                "that reads PDDL 2.1 itself"
            )
        value = duration[2]
        static = not (_heads(value) & changed)
        parameter_names = [n for n, _ in _typed_list(_get(action, ":parameters") or [])]
        stored = [f"duration-of-{name}", *parameter_names]
        uses: set[str] = set()

        def visit(timing, part, value=value, stored=stored, static=static, uses=uses):
            if not _mentions(part, "?duration"):
                return part
            if timing == "at start" or static or not store:
                return _replace(part, "?duration", value)
            uses.add(timing)
            return _replace(part, "?duration", stored)

        for key, part in body.items():
            if part is not None:
                _set(action, key, _timed_map(part, visit))
        if uses:
            _set(action, ":effect", _add_conjunct(_get(action, ":effect"), ["at", "start", ["assign", stored, value]]))
            new_functions.append(_untyped(_typed_list(_get(action, ":parameters") or [])))
            new_functions[-1].insert(0, stored[0])
            state.captured.append(name.lower())
            state.notes.append(
                f"action {name}: ?duration in its {' and '.join(sorted(uses))} parts reads the new function "
                f"{stored[0]}, assigned {format_sexpr(value, 1)} at start (exact unless two equal instances overlap)"
            )
        else:
            state.notes.append(f"action {name}: ?duration in its condition/effect replaced by {format_sexpr(value, 1)}")
    if new_functions:
        section = _section(domain, ":functions")
        if section is None:
            section = [":functions"]
            first_action = next(
                i for i, s in enumerate(domain) if isinstance(s, list) and _low(s[0]) in (":action", ":durative-action")
            )
            domain.insert(first_action, section)
        section += new_functions


def _add_type_facts(state: _Rewrite, types: TypeHierarchy) -> None:
    if not state.type_facts:
        return
    predicates = _section(state.domain, ":predicates")
    if predicates is None:
        raise PddlInputError("either-typed action parameters but no (:predicates ...) section to extend")
    predicates += [[f"is-a-{t}", "?x", "-", types.common_supertype(sorted(checked))]
                   for t, checked in sorted(state.type_facts.items())]
    init = _section(state.problem, ":init")
    if init is None:
        raise PddlInputError("the problem has no (:init ...) section")
    for t in sorted(state.type_facts):
        init += [[f"is-a-{t}", name] for name in sorted(types.members(t))]


def _rewrite_metric(state: _Rewrite) -> None:
    metric = _section(state.problem, ":metric")
    if metric is None or len(metric) != 3:
        return
    expression = metric[2]
    if _mentions(expression, "total-time") and _heads(expression) - {"total-time"}:
        state.problem.remove(metric)
        state.notes.append(
            f"metric {format_sexpr(metric, 1)} dropped: UP's model has no metric that mixes total-time with "
            "fluents; plans are ranked by makespan, which the metric also rewards"
        )


def _rewrite(domain_text: str, problem_text: str, *, store_durations: bool = True) -> _Rewrite:
    state = _Rewrite(parse_sexpr(domain_text), parse_sexpr(problem_text), [], [], {})
    notes, state.original_actions = rename_clashes(state.domain, state.problem)
    state.notes += notes
    types = TypeHierarchy(state.domain, state.problem)
    _rewrite_typing(state, types)
    _rewrite_either(state, types)
    _rewrite_duration(state, store=store_durations)
    _add_type_facts(state, types)
    _rewrite_metric(state)
    return state


def rewrite_pddl(
    domain_text: str, problem_text: str, *, store_durations: bool = True
) -> tuple[str, str, tuple[str, ...], tuple[str, ...]]:
    """The rewrites of the module docstring: (domain text, problem text, notes, captured actions).

    Texts come back unchanged (and no notes) when no construct occurs. ``store_durations=False``
    gives the planning variant instead: ``?duration`` read as ``E`` at the end too (not equivalent).
    """
    state = _rewrite(domain_text, problem_text, store_durations=store_durations)
    if not state.notes:
        return domain_text, problem_text, (), ()
    return format_sexpr(state.domain), format_sexpr(state.problem), tuple(state.notes), tuple(state.captured)


def read_pddl(domain: str | Path, problem: str | Path) -> PddlInput:
    """Read a PDDL pair with UP: as written if UP can, else after the equivalent rewrites.

    Raises:
        PddlInputError: neither route reads it (the message names the construct and the reader's error).
    """
    from unified_planning.io import PDDLReader

    domain_text = Path(domain).read_text(encoding="utf-8", errors="replace")
    problem_text = Path(problem).read_text(encoding="utf-8", errors="replace")
    try:
        parsed = PDDLReader().parse_problem_string(domain_text, problem_text)
        return PddlInput(parsed, "as-is", domain_text=domain_text, problem_text=problem_text)
    except Exception as error:  # UP's reader raises pyparsing's and its own errors
        first_error = _first_line(error)
    state = _rewrite(domain_text, problem_text)
    notes, captured = tuple(state.notes), tuple(state.captured)
    new_domain, new_problem = format_sexpr(state.domain), format_sexpr(state.problem)
    if not notes:
        raise PddlInputError(f"UP's PDDL reader cannot read it, and no known rewrite applies: {first_error}")
    try:
        parsed = PDDLReader().parse_problem_string(new_domain, new_problem)
    except Exception as error:
        raise PddlInputError(
            f"UP's PDDL reader failed ({first_error}) and still fails after the rewrites "
            f"({'; '.join(notes)}): {_first_line(error)}"
        ) from error
    _default_stored_durations(parsed, captured)
    variant = None
    if captured:  # Kairos' own check fails on stored durations (rovers-9): engines may plan on the variant
        variant_domain, variant_problem, _, _ = rewrite_pddl(domain_text, problem_text, store_durations=False)
        variant = PDDLReader().parse_problem_string(variant_domain, variant_problem)
    return PddlInput(parsed, "rewritten", notes, captured, new_domain, new_problem, variant,
                     tuple(sorted(state.original_actions.items())))


def _default_stored_durations(parsed, captured) -> None:
    """The stored-duration functions start at 0 (never read before their action's start assigns them)."""
    for name in captured:
        fluent = parsed.fluent(f"duration-of-{name}")
        parsed.fluents_defaults[fluent] = parsed.environment.expression_manager.Real(Fraction(0))


def _first_line(error: Exception) -> str:
    text = str(error).strip()
    return text.splitlines()[0] if text else type(error).__name__
