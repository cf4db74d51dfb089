"""Drake's solvers by name, one table for every stage: ``clarabel``, ``clp``, ``osqp``, ``scs``, ``snopt``,
``ipopt``, ``gurobi``, ``mosek`` (any case). The open ones are in Drake's wheel; Gurobi and Mosek are used
only where this Drake build has them and a licence is found.
"""

from __future__ import annotations

from pydrake.solvers import (
    ChooseBestSolver,
    ClarabelSolver,
    ClpSolver,
    GurobiSolver,
    IpoptSolver,
    MakeSolver,
    MathematicalProgram,
    MosekSolver,
    OsqpSolver,
    ScsSolver,
    SnoptSolver,
)

from drake_mapp.exceptions import OptionsError, SolverFailure

SOLVERS = {cls.id().name().lower(): cls for cls in (ClarabelSolver, ClpSolver, OsqpSolver, ScsSolver, SnoptSolver,
                                                    IpoptSolver, GurobiSolver, MosekSolver)}
"""Lower-case name -> Drake solver class."""


def check_solver_name(name: str | None) -> None:
    """Raise OptionsError naming the known solvers if ``name`` is not one (None: Drake chooses)."""
    if name is not None and name.lower() not in SOLVERS:
        raise OptionsError(f"unknown solver {name!r}; known: {', '.join(SOLVERS)} (or None to let Drake choose)")


def make_solver(name: str | None, program: MathematicalProgram | None = None, *, stage: str = "solve"):
    """The Drake solver called ``name``, or Drake's best choice for ``program`` when ``name`` is None.

    Raises:
        OptionsError: an unknown name.
        SolverFailure: the solver is not available or not licensed in this Drake build.
    """
    check_solver_name(name)
    if name is None:
        if program is None:
            raise ValueError("give a solver name, or the program for Drake to choose a solver for")
        solver = MakeSolver(ChooseBestSolver(program))
    else:
        solver = SOLVERS[name.lower()]()
    if not (solver.available() and solver.enabled()):
        raise SolverFailure(stage, solver.solver_id().name(), "not available or not licensed in this Drake build")
    return solver
