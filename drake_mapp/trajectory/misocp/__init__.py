"""The mixed-integer baseline of Deits and Tedrake (the paper's MISOCP), made to finish on open solvers.

* :mod:`.solve` - :class:`MisocpOptions` and :func:`solve_misocp_path` (SCIP, Drake's branch and bound,
  Gurobi/Mosek when licensed), the preparation before the mixed-integer solve;
* :mod:`.model` - the program, in the paper's big-M and the convex-hull formulation of one model;
* :mod:`.regions` - candidate regions per segment that keep the optimum, and a first feasible assignment;
* :mod:`.scip_bridge` - a faithful Drake ``MathematicalProgram`` -> SCIP (pyscipopt) bridge.
"""

from drake_mapp.trajectory.misocp.model import (
    CONTAINMENTS,
    FORMULATIONS,
    MisocpProgram,
    MisocpShape,
    sos_certificate,
)
from drake_mapp.trajectory.misocp.solve import (
    CANDIDATES,
    SCIP_PARAMETERS,
    SOLVERS,
    MisocpOptions,
    Preparation,
    build_misocp_program,
    prepare_assignment,
    solve_misocp_path,
)

__all__ = ["CANDIDATES", "CONTAINMENTS", "FORMULATIONS", "SCIP_PARAMETERS", "SOLVERS", "MisocpOptions",
           "MisocpProgram", "MisocpShape", "Preparation", "build_misocp_program", "prepare_assignment",
           "solve_misocp_path", "sos_certificate"]
