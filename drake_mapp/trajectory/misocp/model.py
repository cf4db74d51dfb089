"""The mixed-integer baseline's program (Deits and Tedrake 2015), in two formulations of one model.

Takes the candidate safe regions, a start and a goal (points or ``HPolyhedron``) and, optionally, which
regions each segment may use; gives a :class:`MisocpProgram`: one Drake ``MathematicalProgram`` with
``segments`` polynomials of ``degree`` in s in [0, 1] (power basis), one binary ``H[j, r]`` per (segment,
region) with each segment in exactly one region, C2 joins, zero velocity and acceleration at both ends, and
the sum of the squared jerk as objective. Containment, ``containment``:

* ``sos`` (the paper's): for each face ``a.x <= b`` of region r, ``b - a.p(s)`` is ``s s1(s) + (1 - s) s2(s)``
  with s1, s2 quadratic SOS (each the cone ``c1^2 <= 4 c0 c2``): exact containment of a cubic on [0, 1]
  (Lukacs' theorem), so the model is "every segment wholly inside its region";
* ``bezier``: the segment's Bezier control points in the region (linear; sufficient, slightly conservative).

Formulation of the region choice, ``formulation`` (the same feasible set at every 0/1 point, so the same
optimum; they differ in the continuous relaxation that branch and bound works on):

* ``big_m`` (the paper's): the containment of segment j in region r holds ``+ M (1 - H[j, r])`` (M from the
  regions' vertices), vacuous when H = 0;
* ``hull`` (the convex hull of each segment's disjunction; Balas 1985, the perspective formulation of
  Marcucci et al. 2023): a copy ``C[j, r]`` of the segment's coefficients per candidate region with
  ``C[j] = sum_r C[j, r]`` and the containment of ``C[j, r]`` in ``H[j, r]`` times region r. With H = 0 the
  copy is 0 (a bounded region's recession cone is {0}); with H = 1 it is the segment. Plus the transition
  inequalities ``H[j + 1, r'] <= sum over r meeting r' of H[j, r]`` (and backwards): consecutive segments
  share an end point, so their regions meet. Valid at every 0/1 point; they only cut fractional ones.

``candidates[j]`` limits segment j to some regions (the others' binaries are fixed to 0 and get no
containment): callers pass only what is proven not to change the optimum (:mod:`.regions`).
``relaxed=True`` builds the same program with the binaries continuous in [0, 1] and the variables in the
same order (the convex relaxation, solved by an interior-point solver; its points feed the mixed-integer
program as warm starts).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from pydrake.geometry.optimization import HPolyhedron, VPolytope
from pydrake.solvers import MathematicalProgram

from drake_mapp.exceptions import OptionsError
from drake_mapp.trajectory.common import Endpoint, check_inputs, power_to_bezier_matrix

CONTAINMENTS = ("sos", "bezier")
FORMULATIONS = ("hull", "big_m")
_CONE = np.array([[2.0, 0, 0], [0, 0, 2.0], [0, 1.0, 0]])
"""(2 c0)(2 c2) >= c1^2 as a rotated Lorentz cone on (c0, c1, c2): c1^2 - 4 c0 c2 <= 0, c0, c2 >= 0."""


@dataclass(frozen=True)
class MisocpProgram:
    """The built program and the handles to read its solution back."""

    program: MathematicalProgram
    coefficients: np.ndarray
    """Decision variables, shape (segments, degree + 1, dimension): power-basis coefficients."""
    assignment: np.ndarray
    """Binary variables (continuous in [0, 1] when relaxed), shape (segments, regions)."""
    candidates: tuple[tuple[int, ...], ...]
    """Per segment, the regions it may use (the other binaries are fixed to 0)."""
    assignment_bounds: dict
    """(j, r) -> the bounding-box binding of ``assignment[j, r]``; fix or free it with ``set_bounds``."""
    certificates: tuple = ()
    """big_m + sos: per (segment, region, face), ``(j, r, f, variables c0 c1 c2 e0 e1 e2)``."""
    big_m: tuple = ()


def face_big_m(regions: Sequence[HPolyhedron]) -> list[np.ndarray]:
    """Per region, per face: max over every candidate region's vertices of a.x - b (>= 0)."""
    vertices = np.hstack([VPolytope(r).vertices() for r in regions]).T
    return [np.maximum((vertices @ r.A().T - r.b()).max(axis=0), 0.0) + 1e-6 for r in regions]


def region_adjacency(regions: Sequence[HPolyhedron], tolerance: float = 1e-6) -> np.ndarray:
    """``adjacency[r, q]``: regions r and q meet (their intersection grown by ``tolerance`` is not empty)."""
    count = len(regions)
    adjacency = np.eye(count, dtype=bool)
    for r in range(count):
        for q in range(r + 1, count):
            meet = regions[r].Intersection(regions[q])
            adjacency[r, q] = adjacency[q, r] = not HPolyhedron(meet.A(), meet.b() + tolerance).IsEmpty()
    return adjacency


def derivative_row(degree: int, order: int, s: float) -> np.ndarray:
    """d^k/ds^k of sum_i c_i s^i at s, as a row on (c_0 .. c_n)."""
    row = np.zeros(degree + 1)
    for i in range(order, degree + 1):
        row[i] = np.prod(np.arange(i - order + 1, i + 1)) * s ** (i - order)
    return row


def _add_sos_containment(program, a, b_times, coefficients, name):
    """b_times - a . p(s) = s (c0 + c1 s + c2 s^2) + (1 - s)(e0 + e1 s + e2 s^2), both quadratics SOS.

    ``b_times[f]`` is the face's right-hand side as an expression (b, b + M (1 - H) or b H)."""
    dimension = coefficients.shape[1]
    made = []
    for f in range(a.shape[0]):
        sos = program.NewContinuousVariables(6, f"{name}_{f}")  # c0 c1 c2 e0 e1 e2
        q = [-sum(a[f, c] * coefficients[k, c] for c in range(dimension)) for k in range(coefficients.shape[0])]
        q[0] = q[0] + b_times[f]
        c0, c1, c2, e0, e1, e2 = sos
        for lhs, rhs in ((e0, q[0]), (c0 + e1 - e0, q[1]), (c1 + e2 - e1, q[2]), (c2 - e2, q[3])):
            program.AddLinearEqualityConstraint(lhs - rhs == 0)
        program.AddRotatedLorentzConeConstraint(_CONE, np.zeros(3), sos[:3])
        program.AddRotatedLorentzConeConstraint(_CONE, np.zeros(3), sos[3:])
        made.append((f, sos))
    return made


@dataclass(frozen=True)
class MisocpShape:
    """The model's choices: ``segments`` polynomials of ``degree``, the ``containment`` and the ``formulation``
    of the region choice (see the module text)."""

    segments: int = 10
    degree: int = 3
    containment: str = "sos"
    formulation: str = "hull"

    def __post_init__(self) -> None:
        if self.containment not in CONTAINMENTS:
            raise OptionsError(f"containment must be one of {CONTAINMENTS}, got {self.containment!r}")
        if self.formulation not in FORMULATIONS:
            raise OptionsError(f"formulation must be one of {FORMULATIONS}, got {self.formulation!r}")
        if self.containment == "sos" and self.degree != 3:
            raise OptionsError("the sos containment is written for cubic segments (degree 3)")
        if self.degree < 3 or self.segments < 1:
            raise OptionsError("need at least one segment of degree >= 3 (C2 joins, jerk objective)")


def formulate_misocp(regions: Sequence[HPolyhedron], start: Endpoint, goal: Endpoint,
                     shape: MisocpShape = MisocpShape(), *, candidates: Sequence[Sequence[int]] | None = None,
                     adjacency: np.ndarray | None = None, relaxed: bool = False) -> MisocpProgram:
    """Formulate the mixed-integer program once, as a Drake ``MathematicalProgram`` (see the module text)."""
    dimension = check_inputs(regions, start, goal)
    m, count = shape.segments, len(regions)
    candidates = tuple(tuple(sorted(set(c))) for c in candidates) if candidates is not None else (
        (tuple(range(count)),) * m)
    if len(candidates) != m or any(not c or min(c) < 0 or max(c) >= count for c in candidates):
        raise ValueError(f"candidates must list, for each of the {m} segments, a non-empty set of region indices")
    program = MathematicalProgram()
    coefficients = np.array([program.NewContinuousVariables(shape.degree + 1, dimension, f"c{j}")
                             for j in range(m)])
    assignment, bounds = _assignment(program, m, count, candidates, relaxed)
    _ends_and_joins(program, coefficients, start, goal)
    certificates, big_m = [], ()
    if shape.formulation == "big_m":
        big_m = tuple(face_big_m(regions))
        certificates = _big_m_containment(program, regions, shape.containment, coefficients, assignment,
                                          candidates, big_m)
    else:
        _hull_containment(program, regions, shape.containment, coefficients, assignment, candidates)
        _transitions(program, assignment, candidates, region_adjacency(regions) if adjacency is None else adjacency)
    _jerk_objective(program, coefficients)
    return MisocpProgram(program, coefficients, assignment, candidates, bounds, tuple(certificates), big_m)


def _assignment(program, segments: int, count: int, candidates, relaxed: bool):
    """``H[j, r]``, each row summing to 1, fixed to 0 outside the candidates; and the candidates' bindings."""
    if relaxed:
        assignment = program.NewContinuousVariables(segments, count, "H")
    else:
        assignment = program.NewBinaryVariables(segments, count, "H")
    bounds = {}
    for j in range(segments):
        for r in range(count):
            allowed = r in candidates[j]
            binding = program.AddBoundingBoxConstraint(0.0, 1.0 if allowed else 0.0, assignment[j, r])
            if allowed:
                bounds[j, r] = binding
        program.AddLinearEqualityConstraint(np.ones((1, count)), [1.0], assignment[j])
    return assignment, bounds


def _ends_and_joins(program, coefficients: np.ndarray, start: Endpoint, goal: Endpoint) -> None:
    """Rest (zero velocity and acceleration) at both ends, the ends at ``start`` and ``goal``, C2 joins."""
    m, n, dimension = coefficients.shape[0], coefficients.shape[1] - 1, coefficients.shape[2]
    eye = np.eye(dimension)
    for c in range(dimension):
        for order in (1, 2):
            program.AddLinearEqualityConstraint(derivative_row(n, order, 0.0)[None], [0.0], coefficients[0, :, c])
            program.AddLinearEqualityConstraint(derivative_row(n, order, 1.0)[None], [0.0], coefficients[-1, :, c])
    for endpoint, j, s in ((start, 0, 0.0), (goal, m - 1, 1.0)):
        position = np.kron(eye, derivative_row(n, 0, s)[None])  # (d, (n+1) d) on coefficients[j].T.ravel()
        variables = coefficients[j].T.ravel()
        if isinstance(endpoint, HPolyhedron):
            program.AddLinearConstraint(endpoint.A() @ position, np.full(endpoint.b().size, -np.inf),
                                        endpoint.b(), variables)
        else:
            program.AddLinearEqualityConstraint(position, np.asarray(endpoint, dtype=float), variables)
    for j in range(m - 1):  # C0, C1, C2
        for order in range(3):
            row = np.concatenate([derivative_row(n, order, 1.0), -derivative_row(n, order, 0.0)])
            for c in range(dimension):
                program.AddLinearEqualityConstraint(
                    row[None], [0.0], np.concatenate([coefficients[j, :, c], coefficients[j + 1, :, c]]))


def _big_m_containment(program, regions, containment: str, coefficients, assignment, candidates, big_m) -> list:
    """The paper's formulation: segment j in region r ``+ M (1 - H[j, r])``; the SOS certificates' handles."""
    n = coefficients.shape[1] - 1
    to_bezier = power_to_bezier_matrix(n)
    certificates = []
    for j, allowed in enumerate(candidates):
        for r in allowed:
            a, b, big = regions[r].A(), regions[r].b(), big_m[r]
            if containment == "bezier":
                # a_f . (to_bezier @ C)_k - b_f <= M_f (1 - H): rows over (k, f); vars [C.T.ravel(), H].
                for k in range(n + 1):
                    lhs = np.hstack([np.kron(a, to_bezier[k][None]), big[:, None]])
                    program.AddLinearConstraint(lhs, np.full(b.size, -np.inf), b + big,
                                                np.concatenate([coefficients[j].T.ravel(), [assignment[j, r]]]))
                continue
            right = [b[f] + big[f] * (1 - assignment[j, r]) for f in range(b.size)]
            for f, sos in _add_sos_containment(program, a, right, coefficients[j], f"s{j}_{r}"):
                certificates.append((j, r, f, sos))
    return certificates


def _hull_containment(program, regions, containment: str, coefficients, assignment, candidates) -> None:
    """The convex hull of each segment's choice: a copy of the segment per candidate region, scaled by H."""
    n, dimension = coefficients.shape[1] - 1, coefficients.shape[2]
    to_bezier = power_to_bezier_matrix(n)
    for j, allowed in enumerate(candidates):
        copies = {r: program.NewContinuousVariables(n + 1, dimension, f"c{j}_{r}") for r in allowed}
        for k in range(n + 1):
            for c in range(dimension):
                program.AddLinearEqualityConstraint(
                    coefficients[j, k, c] - sum(copy[k, c] for copy in copies.values()) == 0)
        for r, copy in copies.items():
            a, b = regions[r].A(), regions[r].b()
            if containment == "bezier":  # a . P_k <= b H for every control point P_k of the copy
                for k in range(n + 1):
                    lhs = np.hstack([np.kron(a, to_bezier[k][None]), -b[:, None]])
                    program.AddLinearConstraint(lhs, np.full(b.size, -np.inf), np.zeros(b.size),
                                                np.concatenate([copy.T.ravel(), [assignment[j, r]]]))
                continue
            _add_sos_containment(program, a, [b[f] * assignment[j, r] for f in range(b.size)], copy, f"s{j}_{r}")


def _transitions(program, assignment, candidates, adjacency: np.ndarray) -> None:
    """``H[j + 1, r'] <= sum over r meeting r' of H[j, r]``, and backwards (consecutive segments' regions meet)."""
    for j in range(len(candidates) - 1):
        for here, there in ((j + 1, j), (j, j + 1)):
            for r in candidates[here]:
                neighbours = [q for q in candidates[there] if adjacency[r, q]]
                program.AddLinearConstraint(assignment[here, r] - sum(assignment[there, q] for q in neighbours)
                                            <= 0)


def _jerk_objective(program, coefficients: np.ndarray) -> None:
    """The integral over s in [0, 1] of the squared jerk |p'''(s)|^2, one cost per squared quantity."""
    m, n, dimension = coefficients.shape[0], coefficients.shape[1] - 1, coefficients.shape[2]
    jerk_gram = np.zeros((n + 1, n + 1))
    for i in range(3, n + 1):
        for k in range(3, n + 1):
            jerk_gram[i, k] = (i * (i - 1) * (i - 2)) * (k * (k - 1) * (k - 2)) / (i + k - 5)
    eigenvalues, vectors = np.linalg.eigh(jerk_gram)
    for j in range(m):
        for c in range(dimension):
            for value, vector in zip(eigenvalues, vectors.T, strict=True):
                if value > 1e-12:
                    program.AddQuadraticCost(2 * value * np.outer(vector, vector), np.zeros(n + 1),
                                             coefficients[j, :, c], is_convex=True)


def sos_certificate(built: MisocpProgram, regions: Sequence[HPolyhedron], values: np.ndarray,
                    assignment: np.ndarray) -> dict[int, float]:
    """big_m + sos: a complete feasible point from a bezier-containment solution, exactly.

    With Bernstein coefficients beta_k = b + M (1 - H) - a.P_k >= 0 (control points contained),
    q = s (beta3 s^2 + 3 beta1 (1 - s)^2) + (1 - s)(beta0 (1 - s)^2 + 3 beta2 s^2): both multipliers are sums
    of squares with non-negative weights, so every cone holds.
    """
    to_bezier = power_to_bezier_matrix(3)
    index = built.program.FindDecisionVariableIndices
    point = dict(zip(index(built.coefficients.ravel()), values.ravel(), strict=True))
    point.update(zip(index(built.assignment.ravel()), assignment.ravel(), strict=True))
    for j, r, f, sos in built.certificates:
        a, b = regions[r].A()[f], regions[r].b()[f]
        beta = b + built.big_m[r][f] * (1 - assignment[j, r]) - (to_bezier @ values[j]) @ a
        beta = np.maximum(beta, 0.0)
        c = [3 * beta[1], -6 * beta[1], 3 * beta[1] + beta[3], beta[0], -2 * beta[0], beta[0] + 3 * beta[2]]
        point.update(zip(index(sos), c, strict=True))
    return point
