"""UP's validators on a plan, here or in a helper process that imports them while this one computes the geometry.

Takes a UP problem and a plan (time-triggered or sequential); gives ``(valid, which validator and what it said)``
(:func:`validate_plan`). Every plan an engine or the portfolio keeps goes through it.

Why a helper: UP's validators live in ``unified_planning.engines``, whose import brings ConfigSpace and
scipy.stats, and Kairos' validator comes with UP's engine factory, which imports every installed engine package:
about a second of CPU on a first run, for a validation of 0.03 s. Inside :func:`validation_helper` (the mission
opens it before the geometric stages) a forked helper process makes those imports on the second core while this
process computes the free space, then validates every plan of the block: the problem and the plan are pickled
together (as UP's own ``Parallel`` engine sends problems to its processes) and the answer is the one
:func:`validate_here` gives in the helper. Where no helper can start (one core, a platform that does not fork,
a daemon process, the engines imported here already) or it fails, the plans are validated here: the same
answer, later.
"""

from __future__ import annotations

import logging
import multiprocessing
import signal
import sys
import warnings
from collections.abc import Iterator
from contextlib import contextmanager

from drake_mapp.activity.engines.catalogue import ENGINES
from drake_mapp.activity.engines.checks import unchecked_durative_conditions
from drake_mapp.activity.model.up_environment import engine_factory, register_engine
from drake_mapp.environment import second_core_for_a_fork

__all__ = ["VALIDATORS", "validate_plan", "validate_here", "validation_helper", "helper_wanted"]

_log = logging.getLogger(__name__)

VALIDATORS = ("up_time_triggered_validator", "kairos-val")
"""The validators of time-triggered plans, in the order tried (problems with continuous effects: the last only)."""

HELPER_TIMEOUT_S = 60.0
"""Seconds a validation may wait for the helper (its imports first) before the plan is validated here."""


def validate_plan(problem, plan) -> tuple[bool, str]:
    """UP's validator on a plan: (valid, which validator and what it said), from the helper of the enclosing
    :func:`validation_helper` when there is one, else from :func:`validate_here`."""
    helper = _Helper.current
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
    during a recharge), so problems with them go to Kairos' validator only.
    """
    import unified_planning.shortcuts as up_shortcuts
    from unified_planning.plans import SequentialPlan

    _load_validators()
    messages = []
    kind = problem.kind
    continuous = kind.has_increase_continuous_effects() or kind.has_decrease_continuous_effects()
    if isinstance(plan, SequentialPlan):
        names = ("sequential_plan_validator", "kairos-val")
    else:
        names = VALIDATORS[1:] if continuous else VALIDATORS
    for name in names:
        if name not in engine_factory().engines:
            continue
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                with up_shortcuts.PlanValidator(name=name) as validator:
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


def _load_validators() -> None:
    """UP's engine factory built, with Kairos' validator in it when up-kairos is installed."""
    try:  # Kairos' validator, when installed, reads what UP's own cannot (continuous effects)
        register_engine(ENGINES["kairos"].module, ENGINES["kairos"].up_name)
    except Exception:  # noqa: BLE001 - without it, UP's own validators alone
        pass


def helper_wanted() -> bool:
    """Whether a helper process would gain anything: UP's engines not imported here yet, a second core and a
    platform whose processes fork (Linux)."""
    return "unified_planning.engines" not in sys.modules and second_core_for_a_fork()


@contextmanager
def validation_helper(*, helper: bool | None = None) -> Iterator[None]:
    """Validate the plans of the block in a forked helper process, started now (``helper``: None, where
    :func:`helper_wanted`; False, never). Nested blocks share the outer one's helper; the helper is stopped at
    the end of the block that started it."""
    if _Helper.current is not None or not (helper_wanted() if helper is None else helper):
        yield
        return
    started = _Helper.start()
    _Helper.current = started
    try:
        yield
    finally:
        _Helper.current = None
        if started is not None:
            started.stop()


def _serve(requests, answers) -> None:
    """The helper process: UP's validators imported first, then every (problem, plan) received validated, until
    None is received. Ctrl-C is the parent's to handle (it stops the helper)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    warnings.filterwarnings("ignore")
    try:
        _load_validators()
    except Exception as error:  # noqa: BLE001 - each request will say it; the parent validates then
        _log.debug("validation helper: UP's validators did not load (%s)", error)
    while (request := requests.recv()) is not None:
        try:
            answers.send(("answer", validate_here(*request)))
        except Exception as error:  # noqa: BLE001 - the parent validates this plan itself
            answers.send(("failed", f"{type(error).__name__}: {error}"))


class _Helper:
    """The forked validation helper of the current :func:`validation_helper` block."""

    current: _Helper | None = None

    def __init__(self, process, requests, answers):
        self.process, self.requests, self.answers = process, requests, answers

    @classmethod
    def start(cls) -> _Helper | None:
        """A helper process started, or None where none can start (it is logged)."""
        try:
            context = multiprocessing.get_context("fork")
            requests_out, requests = context.Pipe(duplex=False)
            answers, answers_in = context.Pipe(duplex=False)
            process = context.Process(target=_serve, args=(requests_out, answers_in), daemon=True)
            process.start()
            requests_out.close()
            answers_in.close()
        except (OSError, ValueError, AssertionError) as error:  # no fork here, or a daemon cannot have children
            _log.debug("plans validated in this process: no helper (%s)", error)
            return None
        return cls(process, requests, answers)

    def validate(self, problem, plan) -> tuple[bool, str] | None:
        """The helper's answer on ``(problem, plan)``, or None (it failed, died or took too long: it is not
        asked again)."""
        if self.process is None:
            return None
        try:
            self.requests.send((problem, plan))
            if self.answers.poll(HELPER_TIMEOUT_S):
                word, answer = self.answers.recv()
                if word == "answer":
                    return answer
                _log.debug("validation helper failed on a plan (%s); validated here", answer)
                return None
            why = f"no answer in {HELPER_TIMEOUT_S:g} s"
        except (OSError, EOFError, ValueError) as error:
            why = f"{type(error).__name__}: {error}"
        except Exception as error:  # noqa: BLE001 - a problem that does not pickle
            _log.debug("validation helper not asked (%s: %s); validated here", type(error).__name__, error)
            return None
        _log.debug("validation helper stopped (%s); plans validated here", why)
        self.stop()
        return None

    def stop(self) -> None:
        """End the helper process (asked first, then terminated)."""
        process, self.process = self.process, None
        if process is None:
            return
        try:
            self.requests.send(None)
        except (OSError, ValueError):
            pass
        process.join(1.0)
        if process.is_alive():
            process.terminate()
            process.join(1.0)
        self.requests.close()
        self.answers.close()
