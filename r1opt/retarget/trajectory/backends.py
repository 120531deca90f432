"""Solvers of the trajectory QP: ours (``banded_ipm``, :class:`~r1opt.retarget.trajectory.ipm.BandedInteriorPoint`, the
default, or ``banded_admm``, :class:`~r1opt.retarget.trajectory.admm.BandedADMM`, hard rows only), with a fallback
where ours does not settle, or a sparse qpsolvers backend (osqp, clarabel, piqp, highs), the references it is
compared against and tested with.

A qpsolvers backend gets ``l ≤ Ax ≤ u`` as ``G x ≤ h`` (the finite sides of the inequality rows) and
``A_eq x = b`` (the rows with ``l = u``), with ``P`` and the rows as canonical CSC matrices; elastic rows (a
penalty, :class:`~r1opt.retarget.trajectory.admm.SparseQP`) as explicit slack variables (``SparseQP.with_slacks``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from r1opt.retarget.trajectory.admm import ADMMResult, ADMMSettings, BandedADMM, SparseQP
from r1opt.retarget.trajectory.ipm import BandedInteriorPoint, IPMSettings

#: sparse qpsolvers backends accepted by ``[retarget.trajectory] solver``
SPARSE_BACKENDS = ("osqp", "clarabel", "piqp", "highs")
#: every accepted solver name
TRAJECTORY_SOLVERS = ("banded_ipm", "banded_admm") + SPARSE_BACKENDS


@dataclass(frozen=True)
class TrajectorySolution:
    """A solver's answer: ``x``, the duals for warm starts (ours only), iterations (ours only), success, and
    whether ours failed and the fallback backend answered."""

    x: np.ndarray
    y: np.ndarray | None
    iterations: int
    ok: bool
    fell_back: bool = False


def _canonical(matrix: sp.spmatrix) -> sp.csc_matrix:
    """CSC with summed duplicates and sorted indices (PIQP reads an unsorted ``P`` wrongly, without an error)."""
    matrix = sp.csc_matrix(matrix, copy=True)
    matrix.sum_duplicates()
    matrix.sort_indices()
    return matrix


def _split_rows(qp: SparseQP) -> tuple[sp.csc_matrix, np.ndarray, sp.csc_matrix | None, np.ndarray | None]:
    """``G x ≤ h`` from the finite sides of the inequality rows, ``A_eq x = b`` from the rows with ``l = u``."""
    A = qp.A.tocsr()
    with np.errstate(invalid="ignore"):  # −inf lower sides: not equalities (|l| = inf would make every row one)
        equality = np.isfinite(qp.lower) & (qp.upper - qp.lower <= 1e-12 * np.maximum(1.0, np.abs(qp.lower)))
    upper = ~equality & np.isfinite(qp.upper)
    lower = ~equality & np.isfinite(qp.lower)
    G = _canonical(sp.vstack([A[upper], -A[lower]]))
    h = np.concatenate([qp.upper[upper], -qp.lower[lower]])
    if equality.any():
        return G, h, _canonical(A[equality]), qp.lower[equality]
    return G, h, None, None


def solve_with_qpsolvers(qp: SparseQP, solver: str, eps: float) -> TrajectorySolution:
    """Solve with one sparse qpsolvers backend (absolute accuracy ``eps`` where it takes one); a backend that
    raises on the problem is a failed solve, as in the per-frame IK's backends."""
    import qpsolvers  # here: importing it loads every installed solver (~0.15 s), before a clip's first frame

    from r1opt.qp.backends import SOLVER_FAILURES

    if solver not in SPARSE_BACKENDS:
        raise ValueError(f"unknown sparse QP backend {solver!r}; valid: {', '.join(SPARSE_BACKENDS)}")
    n, qp = qp.n, qp.with_slacks()  # elastic rows as explicit slacks (SparseQP.with_slacks)
    G, h, A_eq, b = _split_rows(qp)
    options = {"osqp": {"eps_abs": eps, "eps_rel": eps, "max_iter": 100000, "polishing": True},
               "clarabel": {"tol_gap_abs": eps, "tol_feas": eps}, "piqp": {"eps_abs": eps}, "highs": {}}[solver]
    problem = qpsolvers.Problem(_canonical(qp.P), qp.q, G, h, A_eq, b)
    try:
        solution = qpsolvers.solve_problem(problem, solver=solver, **options)
    except (*SOLVER_FAILURES, qpsolvers.SolverError):
        return TrajectorySolution(np.zeros(n), None, 0, False)
    ok = solution.found and solution.x is not None and np.isfinite(solution.x).all()
    return TrajectorySolution(solution.x[:n] if ok else np.zeros(n), None, 0, bool(ok))


class TrajectorySolver:
    """One configured solver for every window of a clip: ``banded_admm`` (warm-started), ``banded_ipm`` or a
    qpsolvers name. A QP ADMM does not settle within its iteration cap goes to the ``fallback`` (an
    interior-point method: ours, ``banded_ipm``, or clarabel), which the solution records."""

    def __init__(self, name: str, settings: ADMMSettings, fallback: str = "clarabel", ipm_max_iter: int = 60):
        for value in (name, fallback):
            if value not in TRAJECTORY_SOLVERS:
                raise ValueError(f"unknown trajectory solver {value!r}; valid: {', '.join(TRAJECTORY_SOLVERS)}")
        self.name, self.fallback = name, fallback
        self.settings = settings
        self._admm = BandedADMM(settings)
        self._ipm = BandedInteriorPoint(IPMSettings(settings.eps_primal, settings.eps_abs, settings.eps_rel,
                                                    ipm_max_iter))

    def solve(self, qp: SparseQP, x0: np.ndarray, y0: np.ndarray | None = None) -> TrajectorySolution:
        """Solve ``qp`` from the warm start ``x0`` (and duals ``y0``): ours in the step ``δ = x − x0``
        (:meth:`SparseQP.shifted`), whose small norms make the relative stopping test meaningful."""
        if self.name not in ("banded_admm", "banded_ipm"):
            return solve_with_qpsolvers(qp, self.name, self.settings.eps_abs)
        shifted = qp.shifted(x0)
        result: ADMMResult = (self._admm if self.name == "banded_admm" else self._ipm).solve(shifted, None, y0)
        if result.converged or self.fallback == self.name:
            return TrajectorySolution(x0 + result.x, result.y, result.iterations, result.converged)
        if self.fallback == "banded_ipm":
            answer = self._ipm.solve(shifted)
            return TrajectorySolution(x0 + answer.x, answer.y, result.iterations + answer.iterations, answer.converged,
                                      True)
        answer = solve_with_qpsolvers(qp, self.fallback, self.settings.eps_abs)
        return TrajectorySolution(answer.x, None, result.iterations, answer.ok, True)
