"""One linearised IK step: the weighted QP or the lexicographic hierarchy of QPs, with a safe fallback.

* ``weighted`` (paper eq. 3, GMR): every task row of every level in one QP::

      min_x  Σ_i w_i ‖J_i x + e_i‖² + λ_e ‖x‖²   s.t.  lb ≤ x ≤ ub

* ``hierarchical``: level ``k`` (rows ``J_k, e_k, w_k``) solved after levels ``0..k−1``, keeping
  every higher level's linearised rows exactly where that level put them::

      x_k = argmin_x  Σ_{i∈k} w_i ‖J_i x + e_i‖² + λ_e ‖x‖²
            s.t.  lb ≤ x ≤ ub,   J_j x = J_j x_j  for every level j < k

  solved in the null space of the higher levels: ``x = x_{k−1} + N_k z`` with ``N_k`` an orthonormal
  basis of ``ker [J_0; …; J_{k−1}]`` (``scipy.linalg.null_space``; singular values below
  ``qp.hierarchy_tolerance`` × the largest count as zero), so the level-``k`` QP is, in ``z``::

      min_z  ‖A N z + (A x_{k−1} + b)‖² + λ_e ‖x_{k−1} + N z‖²   s.t.  lb − x_{k−1} ≤ N z ≤ ub − x_{k−1}

  Because a least-squares objective has a unique optimal image ``J_j x``, this set is exactly the set of
  level-``j`` optima: a lower level never changes a higher level's residual, and the limits hold at every
  level. The reduction removes the redundant constraints (more higher-level rows than coordinates) that
  an equality formulation would hand the backends. Levels stop once ``N_k`` is empty (no freedom left);
  a level with no positive weight is skipped.

``λ_e = λ + μ Σ w‖e‖²`` (``qp.damping``, ``qp.error_damping``: Levenberg–Marquardt style), over the rows
of that QP. A QP that fails is replaced, never raised: at the first QP by the damped least-squares step
``x = −H⁻¹g`` clipped to the box, at a lower level by the previous level's solution (which satisfies
every constraint of that level); each replacement is counted in :attr:`Step.fallbacks`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import null_space

from r1opt.config import QPConfig
from r1opt.qp.backends import ProxsuiteBackend, QpsolversBackend
from r1opt.qp.problem import QPProblem, TaskRows, TaskStack

_NO_ROWS = np.zeros((0, 0))
_NO_BOUNDS = np.zeros(0)


@dataclass(frozen=True)
class Step:
    """The step over the free coordinates, the status of each QP solved, and how many fell back."""

    dq: np.ndarray
    statuses: tuple[str, ...]
    fallbacks: int


def damped_least_squares(problem: QPProblem) -> np.ndarray:
    """``x = −H⁻¹ g`` (least squares where H is singular), clipped to ``[lb, ub]``."""
    try:
        x = -np.linalg.solve(problem.H, problem.g)
    except np.linalg.LinAlgError:
        x = -np.linalg.lstsq(problem.H, problem.g, rcond=None)[0]
    if not np.isfinite(x).all():
        x = np.zeros_like(problem.g)
    return np.clip(x, problem.lb, problem.ub)


class StepSolver:
    """Solves one step in the configured ``qp.mode`` with one backend (whose workspaces it reuses)."""

    def __init__(self, config: QPConfig, backend: ProxsuiteBackend | QpsolversBackend):
        self.config = config
        self.backend = backend

    def _damping(self, rows: TaskRows) -> float:
        return self.config.damping + self.config.error_damping * rows.weighted_error_sq

    def solve(self, stack: TaskStack, lower: np.ndarray, upper: np.ndarray, free: np.ndarray | None) -> Step:
        """Step at the configuration ``stack`` was last evaluated at, within the box ``[lower, upper]``."""
        if self.config.mode == "weighted":
            return self._weighted(stack, lower, upper, free)
        return self._hierarchical(stack, lower, upper, free)

    def _weighted(self, stack: TaskStack, lower, upper, free) -> Step:
        rows = stack.rows(stack.all_rows, free)
        H, g = rows.objective(self._damping(rows))
        problem = QPProblem(H, g, _NO_ROWS.reshape(0, g.shape[0]), _NO_BOUNDS, _NO_BOUNDS, lower, upper)
        solution = self.backend.solve(problem, slot=0)
        if solution.ok:
            return Step(solution.x, (solution.status,), 0)
        return Step(damped_least_squares(problem), (solution.status,), 1)

    def _hierarchical(self, stack: TaskStack, lower, upper, free) -> Step:
        n = lower.shape[0]
        x = np.zeros(n)
        basis = None  # N_k; None while nothing is fixed (the identity)
        statuses: list[str] = []
        fallbacks = 0
        for slot, block in enumerate(stack.level_rows):
            rows = stack.rows(block, free)
            if rows.error.shape[0] == 0:
                continue
            if basis is not None and basis.shape[1] == 0:
                break
            problem = self._level_problem(rows, x, basis, lower, upper)
            solution = self.backend.solve(problem, slot=slot)
            statuses.append(solution.status)
            if solution.ok:
                z = solution.x
            else:
                fallbacks += 1
                z = damped_least_squares(problem) if basis is None else np.zeros(basis.shape[1])
            x = z if basis is None else x + basis @ z
            local = null_space(rows.jacobian if basis is None else rows.jacobian @ basis, rcond=self.config.hierarchy_tolerance)
            basis = local if basis is None else basis @ local
        return Step(x, tuple(statuses), fallbacks)

    def _level_problem(self, rows: TaskRows, x: np.ndarray, basis: np.ndarray | None, lower, upper) -> QPProblem:
        """The level's QP: over ``x`` with the limit box (top level), or over ``z`` in ``x + N z``."""
        damping = self._damping(rows)
        if basis is None:
            H, g = rows.objective(damping)
            return QPProblem(H, g, _NO_ROWS.reshape(0, g.shape[0]), _NO_BOUNDS, _NO_BOUNDS, lower, upper)
        A, b = rows.weighted()
        AN = A @ basis
        H = AN.T @ AN
        H.flat[:: H.shape[0] + 1] += damping
        g = AN.T @ (A @ x + b) + damping * (basis.T @ x)
        bounded = np.isfinite(lower) | np.isfinite(upper)
        d = basis.shape[1]
        unbounded = np.full(d, np.inf)
        return QPProblem(H, g, basis[bounded], lower[bounded] - x[bounded], upper[bounded] - x[bounded], -unbounded, unbounded)
