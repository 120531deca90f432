"""Solvers of the trajectory QP: ours (:class:`~r1opt.retarget.trajectory.admm.BandedADMM`) or a sparse
qpsolvers backend (osqp, clarabel, piqp, highs), the references it is compared against and tested with.

A qpsolvers backend gets ``l ≤ Ax ≤ u`` as ``G x ≤ h`` (the finite sides of the inequality rows) and
``A_eq x = b`` (the rows with ``l = u``), with ``P`` and the rows as CSC matrices.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import qpsolvers
import scipy.sparse as sp

from r1opt.retarget.trajectory.admm import ADMMResult, ADMMSettings, BandedADMM, SparseQP

#: sparse qpsolvers backends accepted by ``[retarget.trajectory] solver``
SPARSE_BACKENDS = ("osqp", "clarabel", "piqp", "highs")
#: every accepted solver name
TRAJECTORY_SOLVERS = ("banded_admm",) + SPARSE_BACKENDS


@dataclass(frozen=True)
class TrajectorySolution:
    """A solver's answer: ``x``, the duals for warm starts (ours only), iterations (ours only) and success."""

    x: np.ndarray
    y: np.ndarray | None
    iterations: int
    ok: bool


def _split_rows(qp: SparseQP) -> tuple[sp.csc_matrix | None, np.ndarray | None, sp.csc_matrix | None, np.ndarray | None]:
    """``G x ≤ h`` from the finite sides of the inequality rows, ``A_eq x = b`` from the rows with ``l = u``."""
    A = qp.A.tocsr()
    equality = qp.u - qp.l <= 1e-12 * np.maximum(1.0, np.abs(qp.l))
    upper = ~equality & np.isfinite(qp.u)
    lower = ~equality & np.isfinite(qp.l)
    G = sp.vstack([A[upper], -A[lower]]).tocsc()
    h = np.concatenate([qp.u[upper], -qp.l[lower]])
    if equality.any():
        return G, h, A[equality].tocsc(), qp.l[equality]
    return G, h, None, None


def solve_with_qpsolvers(qp: SparseQP, solver: str, eps: float) -> TrajectorySolution:
    """Solve with one sparse qpsolvers backend (absolute accuracy ``eps`` where it takes one)."""
    if solver not in SPARSE_BACKENDS:
        raise ValueError(f"unknown sparse QP backend {solver!r}; valid: {', '.join(SPARSE_BACKENDS)}")
    G, h, A_eq, b = _split_rows(qp)
    options = {"osqp": {"eps_abs": eps, "eps_rel": eps, "max_iter": 100000, "polish": True},
               "clarabel": {"tol_gap_abs": eps, "tol_feas": eps}, "piqp": {"eps_abs": eps}, "highs": {}}[solver]
    solution = qpsolvers.solve_problem(qpsolvers.Problem(qp.P.tocsc(), qp.q, G, h, A_eq, b), solver=solver, **options)
    ok = solution.found and solution.x is not None and np.isfinite(solution.x).all()
    return TrajectorySolution(solution.x if ok else np.zeros(qp.n), None, 0, bool(ok))


class TrajectorySolver:
    """One configured solver for every window of a clip: ``banded_admm`` (warm-started) or a qpsolvers name."""

    def __init__(self, name: str, settings: ADMMSettings):
        if name not in TRAJECTORY_SOLVERS:
            raise ValueError(f"unknown trajectory solver {name!r}; valid: {', '.join(TRAJECTORY_SOLVERS)}")
        self.name = name
        self.settings = settings
        self._admm = BandedADMM(settings)

    def solve(self, qp: SparseQP, x0: np.ndarray, y0: np.ndarray | None = None) -> TrajectorySolution:
        """Solve ``qp`` from the warm start ``x0`` (and duals ``y0``): ours in the step ``δ = x − x0``
        (:meth:`SparseQP.shifted`), whose small norms make the relative stopping test meaningful."""
        if self.name != "banded_admm":
            return solve_with_qpsolvers(qp, self.name, self.settings.eps_abs)
        result: ADMMResult = self._admm.solve(qp.shifted(x0), None, y0)
        return TrajectorySolution(x0 + result.x, result.y, result.iterations, result.converged)
