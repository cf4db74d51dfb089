"""A small, faithful bridge from a Drake ``MathematicalProgram`` to SCIP (PyPI ``pyscipopt``).

Takes a Drake program made of linear (in)equalities, bounding boxes, Lorentz and rotated Lorentz cones,
linear and convex quadratic costs, with continuous and binary variables; gives a :class:`ScipSolution`
(values in the order of ``program.decision_variables()``, status, objective, gap, time, nodes).

Written the way SCIP solves it fast (measured on the mixed-integer baseline):

* each quadratic cost ``0.5 x'Qx + b'x + c`` becomes, per positive eigenvalue of Q, its own epigraph
  variable ``t >= (v'x)^2`` (one epigraph for the whole sum was 40x slower);
* a rotated cone ``z0 z1 >= |z_2..|^2`` is written ``|z_2..|^2 - z0 z1 <= 0`` with ``z0, z1 >= 0``
  (for the SOS cones ``c1^2 - 4 c0 c2 <= 0``; a square-root form found nothing in 180 s);
* a Lorentz cone ``z0 >= |z_1..|`` is written ``|z_1..|^2 - z0^2 <= 0`` with ``z0 >= 0``.

Any other constraint or cost type is refused (:class:`~drake_mapp.exceptions.SolverFailure`), never dropped.

SoPlex writes "Cannot set feasibility tolerance to small value ... without GMP" straight to the C streams
whenever SCIP tightens its LP tolerances (numerical trouble), which ``hideOutput`` does not silence; while SCIP
solves, :func:`quiet_gmp_notes` captures file descriptors 1 and 2 and passes on every other line.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import sys
import tempfile
import time
from dataclasses import dataclass

import numpy as np
from pydrake.solvers import MathematicalProgram
from pydrake.symbolic import Variable

from drake_mapp.exceptions import SolverFailure

_SUPPORTED_CONSTRAINTS = ("linear_constraints", "linear_equality_constraints", "bounding_box_constraints",
                          "lorentz_cone_constraints", "rotated_lorentz_cone_constraints")
_SUPPORTED_COSTS = ("linear_costs", "quadratic_costs")


GMP_NOTE = "without GMP"
"""The part of SoPlex's tolerance note that marks it (the rest names the tolerance and values)."""


@contextlib.contextmanager
def quiet_gmp_notes():
    """While inside, C-level output to stdout and stderr is captured; on leaving, every line but SoPlex's
    "... without GMP ..." notes is written to stderr (the order of lines is kept, stdout's among them)."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = {fd: os.dup(fd) for fd in (1, 2)}
    with tempfile.TemporaryFile() as capture:
        try:
            for fd in saved:
                os.dup2(capture.fileno(), fd)
            yield
        finally:
            with contextlib.suppress(Exception):  # C stdio buffers (SoPlex's std::cout is synced with them)
                ctypes.CDLL(None).fflush(None)
            for fd, copy in saved.items():
                os.dup2(copy, fd)
                os.close(copy)
            capture.seek(0)
            kept = [line for line in capture.read().decode(errors="replace").splitlines(keepends=True)
                    if GMP_NOTE not in line]
            if kept:
                sys.stderr.write("".join(kept))
                sys.stderr.flush()


@dataclass(frozen=True)
class ScipSolution:
    """What SCIP found. ``values`` is None when it found no feasible point."""

    status: str
    """``optimal`` (proven, or within the gap asked), ``time_limit`` (feasible, stopped), ``failed``."""
    values: np.ndarray | None
    objective: float
    gap: float
    solve_time_s: float
    nodes: int
    scip_status: str
    message: str


def _linear(model, variables, coefficients, constant=0.0):
    from pyscipopt import quicksum

    nonzero = np.flatnonzero(np.abs(coefficients) > 0)
    return quicksum(float(coefficients[k]) * variables[k] for k in nonzero) + float(constant)


def to_scip(program: MathematicalProgram):
    """Translate ``program`` into a ``pyscipopt.Model``; returns (model, scip variables in Drake order)."""
    known = sum(len(getattr(program, name)()) for name in _SUPPORTED_CONSTRAINTS)
    if known != len(program.GetAllConstraints()):
        raise SolverFailure("scip bridge", "scip", "the program has constraint types the bridge does not handle")
    if len(program.generic_costs()) or len(program.l2norm_costs()):
        raise SolverFailure("scip bridge", "scip", "the program has cost types the bridge does not handle")
    bridge = _Bridge(program)
    bridge.add_linear_constraints()
    bridge.add_bounds()
    bridge.add_cones()
    bridge.set_objective()
    bridge.model.data = bridge.derived  # how to compute the bridge's own variables from a Drake solution (warm starts)
    return bridge.model, bridge.variables


class _Bridge:
    """One translation: the SCIP model, its variables in Drake's order, and the variables the bridge adds (each as
    (scip variable, Drake indices, coefficients, constant, squared?), to compute them from a Drake solution)."""

    def __init__(self, program: MathematicalProgram):
        from pyscipopt import Model

        self.program = program
        self.model = model = Model()
        model.hideOutput()
        self.derived: list[tuple] = []
        self.variables = []
        for i, variable in enumerate(program.decision_variables()):
            if variable.get_type() == Variable.Type.BINARY:
                self.variables.append(model.addVar(name=f"x{i}", vtype="B"))
            elif variable.get_type() == Variable.Type.CONTINUOUS:
                self.variables.append(model.addVar(name=f"x{i}", vtype="C", lb=None, ub=None))
            else:
                raise SolverFailure("scip bridge", "scip", f"variable type {variable.get_type()} is not supported")

    def _bound(self, binding):
        """The binding's Drake indices and its SCIP variables."""
        indices = self.program.FindDecisionVariableIndices(binding.variables())
        return indices, [self.variables[k] for k in indices]

    def add_linear_constraints(self) -> None:
        """Each row of every linear (in)equality: one equality, or a constraint per finite side."""
        model = self.model
        for binding in self.program.linear_constraints() + self.program.linear_equality_constraints():
            _, variables = self._bound(binding)
            evaluator = binding.evaluator()
            a, lower, upper = evaluator.GetDenseA(), evaluator.lower_bound(), evaluator.upper_bound()
            for row, lo, hi in zip(a, lower, upper, strict=True):
                expression = _linear(model, variables, row)
                if lo == hi:
                    model.addCons(expression == float(lo))
                    continue
                if np.isfinite(lo):
                    model.addCons(expression >= float(lo))
                if np.isfinite(hi):
                    model.addCons(expression <= float(hi))

    def add_bounds(self) -> None:
        """The bounding boxes, intersected per variable, as the variables' own bounds."""
        lower_bounds, upper_bounds = {}, {}
        for binding in self.program.bounding_box_constraints():
            evaluator = binding.evaluator()
            indices, _ = self._bound(binding)
            for k, lo, hi in zip(indices, evaluator.lower_bound(), evaluator.upper_bound(), strict=True):
                lower_bounds[k] = max(lower_bounds.get(k, -np.inf), float(lo))
                upper_bounds[k] = min(upper_bounds.get(k, np.inf), float(hi))
        for k, lo in lower_bounds.items():
            if np.isfinite(lo):
                self.model.chgVarLb(self.variables[k], lo)
        for k, hi in upper_bounds.items():
            if np.isfinite(hi):
                self.model.chgVarUb(self.variables[k], hi)

    def _nonnegative(self, coefficients, constant, indices, variables):
        """A cone's z0 (or z1) as a term over a variable with lower bound 0, so SCIP recognises the cone."""
        nonzero = np.flatnonzero(np.abs(coefficients) > 0)
        if len(nonzero) == 1 and constant == 0.0 and coefficients[nonzero[0]] > 0:
            variable = variables[nonzero[0]]
            if not (variable.getLbOriginal() >= 0.0):
                self.model.chgVarLb(variable, 0.0)
            return float(coefficients[nonzero[0]]) * variable
        auxiliary = self.model.addVar(vtype="C", lb=0.0, ub=None)
        self.model.addCons(auxiliary == _linear(self.model, variables, coefficients, constant))
        self.derived.append((auxiliary, indices, coefficients, constant, False))
        return auxiliary

    def add_cones(self) -> None:
        """Rotated cones as sum z_i^2 <= z0 z1, Lorentz cones as sum z_i^2 <= z0^2 (z0, z1 >= 0)."""
        model = self.model
        for binding in self.program.rotated_lorentz_cone_constraints():
            indices, variables = self._bound(binding)
            evaluator = binding.evaluator()
            a, b = np.asarray(evaluator.A().todense()), evaluator.b()
            z0 = self._nonnegative(a[0], b[0], indices, variables)
            z1 = self._nonnegative(a[1], b[1], indices, variables)
            rest = [_linear(model, variables, a[i], b[i]) for i in range(2, a.shape[0])]
            model.addCons(sum((zi * zi for zi in rest), 0) - z0 * z1 <= 0)
        for binding in self.program.lorentz_cone_constraints():
            indices, variables = self._bound(binding)
            evaluator = binding.evaluator()
            a, b = np.asarray(evaluator.A().todense()), evaluator.b()
            z0 = self._nonnegative(a[0], b[0], indices, variables)
            rest = [_linear(model, variables, a[i], b[i]) for i in range(1, a.shape[0])]
            model.addCons(sum((zi * zi for zi in rest), 0) - z0 * z0 <= 0)

    def set_objective(self) -> None:
        """Linear costs as they are; a convex quadratic cost as epigraphs of its eigen-directions' squares."""
        from pyscipopt import quicksum

        model, objective, offset = self.model, [], 0.0
        for binding in self.program.linear_costs():
            _, variables = self._bound(binding)
            evaluator = binding.evaluator()
            objective.append(_linear(model, variables, evaluator.a()))
            offset += float(evaluator.b())
        for index, binding in enumerate(self.program.quadratic_costs()):
            indices, variables = self._bound(binding)
            evaluator = binding.evaluator()
            q = 0.5 * (evaluator.Q() + evaluator.Q().T)
            eigenvalues, vectors = np.linalg.eigh(q)
            scale = max(1.0, float(np.abs(eigenvalues).max()))
            if eigenvalues.min() < -1e-9 * scale:
                raise SolverFailure("scip bridge", "scip", f"quadratic cost {index} is not convex")
            for value, vector in zip(eigenvalues, vectors.T, strict=True):
                if value <= 1e-12 * scale:
                    continue
                epigraph = model.addVar(name=f"t{index}_{len(objective)}", vtype="C", lb=0.0, ub=None)
                term = _linear(model, variables, vector)
                model.addCons(term * term - epigraph <= 0)
                self.derived.append((epigraph, indices, vector, 0.0, True))
                objective.append(0.5 * float(value) * epigraph)
            objective.append(_linear(model, variables, evaluator.b()))
            offset += float(evaluator.c())
        model.setObjective(quicksum(objective), "minimize")
        if offset:
            model.addObjoffset(offset)


def solve_with_scip(program: MathematicalProgram, *, time_limit_s: float = 120.0, relative_gap: float = 0.01,
                    parameters: dict | None = None, partial_solution: dict[int, float] | None = None
                    ) -> ScipSolution:
    """Solve ``program`` with SCIP under a real time limit and relative gap.

    Args:
        partial_solution: optional values for some decision variables (by index in
            ``program.decision_variables()``); SCIP tries to complete them into a first feasible solution.
    """
    clock = time.perf_counter()
    model, scip_vars = to_scip(program)
    model.setParam("limits/time", float(time_limit_s))
    model.setParam("limits/gap", float(relative_gap))
    for key, value in (parameters or {}).items():
        model.setParam(key, value)
    if partial_solution and len(partial_solution) == len(scip_vars):  # complete: add it as a solution
        guess = model.createSol()
        x = np.array([partial_solution[i] for i in range(len(scip_vars))])
        for variable, value in zip(scip_vars, x, strict=True):
            model.setSolVal(guess, variable, float(value))
        for variable, indices, coefficients, constant, squared in model.data:
            value = float(np.dot(coefficients, x[indices]) + constant)
            model.setSolVal(guess, variable, value * value if squared else value)
        model.addSol(guess)
    elif partial_solution:  # SCIP tries to complete it
        guess = model.createPartialSol()
        for index, value in partial_solution.items():
            model.setSolVal(guess, scip_vars[index], float(value))
        model.addSol(guess)
    with quiet_gmp_notes():
        model.optimize()
    scip_status = model.getStatus()
    elapsed = time.perf_counter() - clock
    nodes = int(model.getNNodes())
    if model.getNSols() == 0:
        return ScipSolution("failed", None, float("nan"), float("nan"), elapsed, nodes, scip_status,
                            f"SCIP status {scip_status}, no feasible solution ({nodes} nodes)")
    solution = model.getBestSol()
    values = np.array([model.getSolVal(solution, v) for v in scip_vars])
    gap = float(model.getGap())
    status = "optimal" if scip_status in ("optimal", "gaplimit") else (
        "time_limit" if scip_status == "timelimit" else "suboptimal")
    return ScipSolution(status, values, float(model.getObjVal()), gap, elapsed, nodes, scip_status,
                        f"SCIP status {scip_status}, gap {gap:.3g}, {nodes} nodes")
