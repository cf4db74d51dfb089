"""UP's validators on a plan, here or in a helper process that imports them while this one computes the geometry.

Takes a UP problem and a plan (time-triggered or sequential); gives ``(valid, which validator and what it said)``
(:func:`validate_plan`). Every plan an engine or the portfolio keeps goes through it.

Why a helper: UP's validators live in ``unified_planning.engines`` (imported without ConfigSpace and scipy.stats,
:mod:`~drake_mapp.activity.engines.up_engines`) and up-kairos: 0.23-0.27 s of CPU on a first run (load 6.7), and
Kairos' validation of the paper mission's plan took 0.4 s more (load 8). (The validators are made as UP's factory
makes them, without building the factory, which would import every installed engine package too.) Inside
:func:`validation_helper` (a mission opens it before its geometric stages) a forked helper process makes those
imports on the second core while this process computes the free space, then validates every plan of the block: the
problem and the plan are pickled together (as UP's own ``Parallel`` engine sends problems to its processes) and the
answer is the one :func:`validate_here` gives in the helper. The helper may be a thread of another helper's process
(:func:`serve_in_thread`, :meth:`ValidationHelper.beside`: the CLI's figure helper validates too, so that the
cover's IRIS helper keeps the second core). Where no helper can start (one core, a platform that does not fork, a
machine whose cores are busy, a daemon process, the engines imported here already, a helper run in this process
before) or it fails, the plans are validated here: the same answer, later.
"""

from __future__ import annotations

import gc
import importlib
import logging
import signal
import sys
import threading
import warnings
from collections.abc import Iterator
from contextlib import contextmanager

from drake_mapp.activity.engines.up_core import import_up_core

import_up_core()  # the first import of UP on a plan's way (here, before the next lines): without networkx
from drake_mapp.activity.engines.checks import unchecked_durative_conditions  # noqa: E402
from drake_mapp.activity.engines.up_engines import import_up_engines  # noqa: E402
from drake_mapp.activity.model.up_environment import planning_environment  # noqa: E402
from drake_mapp.environment import fork_helper, second_core_free  # noqa: E402

__all__ = ["VALIDATORS", "ValidationHelper", "helper_wanted", "serve_in_thread", "validate_here", "validate_plan",
           "validation_helper"]

_log = logging.getLogger(__name__)

VALIDATORS = ("up_time_triggered_validator", "kairos-val")
"""The validators of time-triggered plans, in the order tried (problems with continuous effects: the last only)."""

HELPER_TIMEOUT_S = 30.0
"""Seconds a validation may wait for the helper's answer (its imports first, about a second) before the helper is
stopped and the plan validated here."""

STOP_WAIT_S = 0.5
"""Seconds the helper may take to end when asked, before it is terminated."""


def validate_plan(problem, plan) -> tuple[bool, str]:
    """UP's validator on a plan: (valid, which validator and what it said), from the helper of the enclosing
    :func:`validation_helper` when there is one, else from :func:`validate_here`."""
    helper = ValidationHelper.current()
    if helper is not None:
        answer = helper.validate(problem, plan)
        if answer is not None:
            return answer
    return validate_here(problem, plan)


def validate_here(problem, plan) -> tuple[bool, str]:
    """UP's validator on a plan, in this process: (valid, which validator and what it said).

    UP's own time-triggered validator first; Kairos' (VAL-like) validator where that one cannot
    read the problem. A plan UP's validator accepts is also checked for the ``over all`` conditions it
    does not evaluate (:func:`~drake_mapp.activity.engines.checks.unchecked_durative_conditions`).
    UP 1.3's own validator ignores continuous effects (it rejects a correct plan whose battery rises
    during a recharge), so problems with them go to Kairos' validator only. A validator whose package is not
    installed is skipped.
    """
    from unified_planning.plans import SequentialPlan

    messages = []
    kind = problem.kind
    continuous = kind.has_increase_continuous_effects() or kind.has_decrease_continuous_effects()
    if isinstance(plan, SequentialPlan):
        names = ("sequential_plan_validator", "kairos-val")
    else:
        names = VALIDATORS[1:] if continuous else VALIDATORS
    for name in names:
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                validator = _validator(name)
                if validator is None:
                    continue
                with validator:
                    result = validator.validate(problem, plan)
        except Exception as error:  # a validator that cannot read this problem: try the next one
            messages.append(f"{name}: {type(error).__name__}")
            continue
        if result.status.name == "VALID":
            skipped = (
                unchecked_durative_conditions(problem, plan, result.trace)
                if name == "up_time_triggered_validator"
                else []
            )
            if skipped:  # UP 1.3 does not evaluate some over-all conditions (plan_checks)
                return False, f"{name} accepted it, but: {'; '.join(skipped[:2])}"
            return True, name
        if result.status.name == "INVALID":
            reason = "; ".join(str(m) for m in (result.log_messages or [])[:2])
            return False, f"{name}: invalid ({result.reason}) {reason}"
        messages.append(f"{name}: {result.status.name.lower()}")
    return False, "no validator could check the plan: " + "; ".join(messages)


KAIROS_VALIDATOR = ("up_kairos", "KairosValidator")
"""Where Kairos' validator is (the engine up-kairos's ``register`` adds to UP's factory as 'kairos-val')."""


def _validator(name: str):
    """UP's plan validator ``name`` (UP's own, as its factory lists them, or Kairos'), made as UP's factory makes an
    engine asked for by name (its checks of the problem kind warn rather than raise); None when its package is not
    installed. Made without building the factory, which would import every installed engine package, and with
    UP's engines imported without ConfigSpace (:func:`~drake_mapp.activity.engines.up_engines.import_up_engines`)."""
    planning_environment()  # a process that built no model yet: UP's environment without its engine factory
    import_up_engines()
    from unified_planning.engines.factory import DEFAULT_ENGINES

    module, class_name = KAIROS_VALIDATOR if name == "kairos-val" else DEFAULT_ENGINES[name]
    try:
        engine_class = getattr(importlib.import_module(module), class_name)
    except Exception:  # noqa: BLE001 - not installed, or a binary that does not load here
        return None
    validator = engine_class()
    validator.error_on_failed_checks = False
    return validator


def _load_validators() -> None:
    """The validators' modules imported (UP's engines, ConfigSpace with them, and up-kairos where installed)."""
    for name in ("sequential_plan_validator", *VALIDATORS):
        _validator(name)


def helper_wanted() -> bool:
    """Whether a helper process would gain anything: UP's engines not imported here yet, no helper run in this
    process before (a process that plans again imports them once, here, rather than in a helper per plan), and a
    second core that is free now on a platform whose processes fork (Linux)
    (:func:`~drake_mapp.environment.second_core_free`)."""
    return ("unified_planning.engines" not in sys.modules and not ValidationHelper.started_before
            and second_core_free())


@contextmanager
def validation_helper(*, helper: bool | ValidationHelper | None = None) -> Iterator[ValidationHelper | None]:
    """Validate the plans of the block (in this thread) in a forked helper process, started now (``helper``: None,
    where :func:`helper_wanted`; False, never; True, wherever one can start; a :class:`ValidationHelper`: that one,
    say the figures' helper process validating too, :meth:`ValidationHelper.beside`); gives the helper (None: the
    plans are validated here). Nested blocks share the outer one's helper (a helper given to an inner block is
    stopped unused); a helper is stopped at the end of the block that started it or was given it. Usable as a
    decorator."""
    given = helper if isinstance(helper, ValidationHelper) else None
    if (current := ValidationHelper.current()) is not None:
        if given is not None:
            given.stop()
        yield current
        return
    if given is not None:
        started = given
    elif helper_wanted() if helper is None else helper:
        started = ValidationHelper.start()
    else:
        yield None
        return
    _CURRENT.helper = started
    try:
        yield started
    finally:
        _CURRENT.helper = None
        if started is not None:
            started.stop()


def _serve(requests, answers) -> None:
    """The helper process: UP's validators imported first, then every (problem, plan) received validated, until
    None is received. Ctrl-C is the parent's to handle (it stops the helper); the objects inherited from the parent
    are left out of this process's garbage collections (``gc.freeze``: they are the parent's to collect, and
    traversing them would copy their memory pages)."""
    gc.freeze()
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    warnings.filterwarnings("ignore")
    _answer(requests, answers)


def serve_in_thread(requests, answers) -> threading.Thread:
    """In a helper process forked for other work (the figures', :mod:`drake_mapp.report.drawing`): a daemon thread
    that imports UP's validators and answers a :class:`ValidationHelper` made :meth:`~ValidationHelper.beside` that
    process, on its own pipes (``requests``, ``answers``), while the process's main thread does its own work."""
    thread = threading.Thread(target=_answer, args=(requests, answers), daemon=True, name="drake_mapp-validation")
    thread.start()
    return thread


def _answer(requests, answers) -> None:
    """UP's validators imported, then every (problem, plan) received validated, until None is received (or the
    parent is gone)."""
    _load_validators()
    while True:
        try:
            request = requests.recv()
        except EOFError:  # the parent ended without asking this helper to
            return
        if request is None:
            return
        try:
            answers.send(("answer", validate_here(*request)))
        except Exception as error:  # noqa: BLE001 - the parent validates this plan itself
            answers.send(("failed", f"{type(error).__name__}: {error}"))


_CURRENT = threading.local()
"""``helper``: the :class:`ValidationHelper` of this thread's :func:`validation_helper` block (None: there is none)."""


class ValidationHelper:
    """A forked validation helper: its process and the two ends of its pipes (requests out, answers in)."""

    started_before = False
    """Whether this process has started a helper before."""

    def __init__(self, process, requests, answers, *, owns_process: bool = True):
        self.process, self.requests, self.answers = process, requests, answers
        self.owns_process = owns_process
        """False: the process is another helper's, which ends it (:meth:`stop` only closes this one's pipes)."""

    @property
    def running(self) -> bool:
        """Whether the helper still validates (it has not been stopped, nor given up on)."""
        return self.process is not None

    @staticmethod
    def current() -> ValidationHelper | None:
        """The helper of this thread's :func:`validation_helper` block, if any."""
        return getattr(_CURRENT, "helper", None)

    @classmethod
    def start(cls) -> ValidationHelper | None:
        """A helper process started, or None where none can start (it is logged)."""
        forked = fork_helper(_serve, log=_log, fallback="plans validated in this process")
        if forked is None:
            return None
        cls.started_before = True
        return cls(forked.process, forked.requests, forked.answers)

    @classmethod
    def beside(cls, process, requests, answers) -> ValidationHelper:
        """A helper answering from another helper's process (which runs :func:`serve_in_thread` on these pipes'
        other ends) and is ended by it."""
        cls.started_before = True
        return cls(process, requests, answers, owns_process=False)

    def validate(self, problem, plan) -> tuple[bool, str] | None:
        """The helper's answer on ``(problem, plan)``, or None: the problem does not pickle (this plan is validated
        here), or the helper failed, died or took longer than :data:`HELPER_TIMEOUT_S` (it is stopped: every later
        plan is validated here)."""
        if self.process is None:
            return None
        try:
            self.requests.send((problem, plan))
        except (OSError, ValueError) as error:  # the helper is gone
            return self._given_up(f"{type(error).__name__}: {error}")
        except Exception as error:  # noqa: BLE001 - pickling failed before anything was sent
            _log.debug("validation helper not asked (%s: %s); validated here", type(error).__name__, error)
            return None
        try:
            if not self.answers.poll(HELPER_TIMEOUT_S):
                return self._given_up(f"no answer in {HELPER_TIMEOUT_S:g} s")
            word, answer = self.answers.recv()
        except (OSError, EOFError) as error:
            return self._given_up(f"{type(error).__name__}: {error}")
        if word != "answer":
            return self._given_up(answer)
        return answer

    def _given_up(self, why: str) -> None:
        _log.debug("validation helper stopped (%s); plans validated here", why)
        self.stop()

    def stop(self) -> None:
        """End the helper process: asked to, then terminated if it is still busy (its imports) after a moment; one
        :meth:`beside` another helper's process is only asked to (that helper ends the process)."""
        process, self.process = self.process, None
        if process is None:
            return
        try:
            self.requests.send(None)
        except (OSError, ValueError):
            pass
        if not self.owns_process:
            self.requests.close()
            self.answers.close()
            return
        process.join(STOP_WAIT_S)
        if process.is_alive():
            process.terminate()
            process.join(STOP_WAIT_S)
        self.requests.close()
        self.answers.close()
