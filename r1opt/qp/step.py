"""One linearised IK step: the weighted QP or the lexicographic hierarchy of QPs, with a safe fallback.

* ``weighted`` (paper eq. 3, GMR): every task row of every level in one QP::

      min_x  Σ_i w_i ‖J_i x + e_i‖² + λ_e ‖x‖²   s.t.  lb ≤ x ≤ ub

* ``hierarchical``: level ``k`` (rows ``J_k, e_k, w_k``) solved after levels ``0..k−1``, keeping
  every higher level's linearised rows exactly where that level put them::

      x_k = argmin_x  Σ_{i∈k} w_i ‖J_i x + e_i‖² + λ_e ‖x‖²
            s.t.  lb ≤ x ≤ ub,   J_j x = J_j x_j  for every level j < k

  solved in the null space of the higher levels: with ``N_k`` an orthonormal basis of
  ``ker [J_0; …; J_{k−1}]`` (grown level by level from rank-revealing QRs, :func:`_grow_null_space`;
  pivots below ``qp.hierarchy_tolerance`` × the largest count as zero) and the projector ``P = N_k N_kᵀ``, the step
  is ``x = x_{k−1} + P y`` and the level-``k`` QP, in ``y`` (n variables, so one warm-started workspace
  per level whatever the rank, and a projector that varies continuously from frame to frame, unlike
  the basis itself), is::

      min_y  ½ yᵀ [P (AᵀA + λ_e I) P + (I − P)] y + [P (Aᵀ(A x_{k−1} + b) + λ_e x_{k−1})]ᵀ y
      s.t.   lb − x_{k−1} ≤ P y ≤ ub − x_{k−1}   (rows of coordinates with ‖P_i‖ ≤ tolerance dropped:
                                                 the higher levels fixed them; the others normalised)

  (the ``(I − P)`` term makes it strictly convex without touching the solution: the gradient has no
  component in ``ker P``, so the optimal ``y`` lies in ``range P``).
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

from typing import NamedTuple

import numpy as np
from scipy.linalg import qr

from r1opt.qp import kernels
from r1opt.qp.backends import QPBackend, QPSolution
from r1opt.qp.config import QPConfig
from r1opt.qp.limits import StepBox
from r1opt.qp.problem import QPProblem, TaskRows, TaskStack

_NO_ROWS = np.zeros((0, 0))
_NO_BOUNDS = np.zeros(0)


class Step(NamedTuple):  # immutable, and built in a third of a frozen dataclass's time: one a step
    """The step over the free coordinates, the status of each QP solved, and how many fell back."""

    dq: np.ndarray
    statuses: tuple[str, ...]
    fallbacks: int


#: status of a step solved by :func:`box_active_set` (no backend called)
BOX_ACTIVE_SET = "box-active-set"
#: status of a hierarchy level whose unconstrained minimiser satisfied every constraint (no backend called)
UNCONSTRAINED = "unconstrained"


def box_active_set(H: np.ndarray, g: np.ndarray, lower: np.ndarray, upper: np.ndarray,
                   max_changes: int) -> np.ndarray | None:
    """``argmin ½ xᵀHx + gᵀx  s.t.  lower ≤ x ≤ upper`` for ``H ≻ 0`` by a primal active-set method.

    Start with every bound free; solve the free block ``H_FF x_F = −(g_F + H_FA x_A)`` (Cholesky) with the
    active coordinates ``A`` at their bounds; fix the free coordinates that violate a bound, release the active
    ones whose multiplier has the wrong sign (``λ = −(Hx + g)_i`` must push into the box: ``∇_i ≥ 0`` at a lower
    bound, ``≤ 0`` at an upper one), and repeat. When no change is
    needed the KKT conditions hold and ``x`` is the exact solution. Returns None when it has not settled
    after ``max_changes`` rounds or ``H`` is not positive definite: the caller then asks the backend.
    Compiled: :func:`r1opt.qp.kernels.box_active_set`.
    """
    x, settled = kernels.box_active_set(H, g, lower, upper, max_changes)
    return x if settled else None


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

    def __init__(self, config: QPConfig, backend: QPBackend):
        self.config = config
        self.backend = backend
        self._box_buffers: dict[int, tuple[np.ndarray, ...]] = {}  # per number of free coordinates

    def solve_in_box(self, stack: TaskStack, box: StepBox, q: np.ndarray, free: np.ndarray | None) -> Step:
        """:meth:`solve` within ``box`` at ``q`` over the ``free`` coordinate indices (None: all). In weighted mode
        with the exact box solve (``qp.box_active_set_changes > 0``) the box, the normal equations and the active set
        are one compiled call (:func:`~r1opt.qp.kernels.box_step`), the backend only asked where it has not settled.
        The active set starts from the last settled step's with as many free coordinates (the solution is the QP's
        unique minimiser whatever the start; 05_06 3.5 -> 2.5 factorisations a step, demo 2.2 -> 1.7, 01_03 2.4)."""
        config = self.config
        if config.mode != "weighted" or config.box_active_set_changes == 0:
            lower, upper = box.bounds(q)
            return self.solve(stack, lower, upper, free) if free is None else self.solve(
                stack, lower[free], upper[free], free)
        columns = stack.all_columns if free is None else free
        buffers = self._box_buffers.get(columns.shape[0])
        if buffers is None:
            n = columns.shape[0]
            buffers = self._box_buffers[n] = (np.zeros(n, np.int8), np.empty((n, n)), np.empty(n), np.empty(n),
                                              np.empty(n), np.empty(n))
        state, H, g, lower, upper, x = buffers
        if kernels.box_step(q, box.a_lo, box.a_hi, box.gain, *stack.normal_rows, stack.damping(config), columns,
                            config.box_active_set_changes, state, H, g, lower, upper, x):
            return Step(x.copy(), (BOX_ACTIVE_SET,), 0)
        state[:] = 0  # the next step starts with every bound free
        return self._backend_step(QPProblem(H.copy(), g.copy(), _NO_ROWS.reshape(0, g.shape[0]), _NO_BOUNDS,
                                            _NO_BOUNDS, lower.copy(), upper.copy()))

    def _damping(self, rows: TaskRows) -> float:
        """``λ + μ Σ w‖e‖²`` (the error term only computed when μ > 0: this runs every step)."""
        mu = self.config.error_damping
        return self.config.damping + (mu * rows.weighted_error_sq if mu > 0.0 else 0.0)

    def solve(self, stack: TaskStack, lower: np.ndarray, upper: np.ndarray, free: np.ndarray | None) -> Step:
        """Step at the configuration ``stack`` was last evaluated at, within the box ``[lower, upper]``."""
        if self.config.mode == "weighted":
            return self._weighted(stack, lower, upper, free)
        return self._hierarchical(stack, lower, upper, free)

    def _weighted(self, stack: TaskStack, lower, upper, free) -> Step:
        H, g = stack.normal_equations(self.config.damping, self.config.error_damping, free)
        if self.config.box_active_set_changes > 0:
            x = box_active_set(H, g, lower, upper, self.config.box_active_set_changes)
            if x is not None:
                return Step(x, (BOX_ACTIVE_SET,), 0)
        return self._backend_step(QPProblem(H, g, _NO_ROWS.reshape(0, g.shape[0]), _NO_BOUNDS, _NO_BOUNDS, lower,
                                            upper))

    def _backend_step(self, problem: QPProblem) -> Step:
        """The weighted QP by the backend, or the damped least-squares step where it fails."""
        solution = self.backend.solve(problem, slot=0)
        if solution.ok:
            return Step(solution.x, (solution.status,), 0)
        return Step(damped_least_squares(problem), (solution.status,), 1)

    def _hierarchical(self, stack: TaskStack, lower, upper, free) -> Step:
        n = lower.shape[0]
        x = np.zeros(n)
        basis = None  # N_k; None while nothing is fixed (the identity)
        fixed_rows = None  # rows of the last solved level, not yet folded into the basis
        statuses: list[str] = []
        fallbacks = 0
        for slot, block in enumerate(stack.level_rows):
            rows = stack.rows(block, free)
            if rows.error.shape[0] == 0:
                continue
            if fixed_rows is not None:
                basis = _grow_null_space(basis, fixed_rows, self.config.hierarchy_tolerance)
                if basis.shape[1] == 0:
                    break
            projector = None if basis is None else basis @ basis.T
            problem = self._level_problem(rows, x, projector, lower, upper)
            solution = self._without_backend(problem) or self.backend.solve(problem, slot=slot)
            statuses.append(solution.status)
            if solution.ok:
                x = solution.x if projector is None else x + projector @ solution.x
            elif projector is None:
                x = damped_least_squares(problem)
            fallbacks += not solution.ok
            fixed_rows = rows.jacobian
        return Step(x, tuple(statuses), fallbacks)

    def _without_backend(self, problem: QPProblem) -> QPSolution | None:
        """The exact solution where it needs no backend (``qp.box_active_set_changes > 0``): box-only
        problems by :func:`box_active_set`; with rows ``C``, the unconstrained minimiser ``−H⁻¹g`` when it
        satisfies every row and bound (the KKT conditions hold with zero multipliers). None otherwise."""
        changes = self.config.box_active_set_changes
        if changes == 0:
            return None
        if problem.n_in == 0:
            x = box_active_set(problem.H, problem.g, problem.lb, problem.ub, changes)
            return None if x is None else QPSolution(x, True, BOX_ACTIVE_SET)
        unbounded = np.full(problem.n, np.inf)
        x = box_active_set(problem.H, problem.g, -unbounded, unbounded, 0)  # the Cholesky solve −H⁻¹g
        if x is None:
            return None
        rows = problem.C @ x
        inside = ((rows >= problem.l).all() and (rows <= problem.u).all()
                  and (x >= problem.lb).all() and (x <= problem.ub).all())
        return QPSolution(x, True, UNCONSTRAINED) if inside else None

    def _level_problem(self, rows: TaskRows, x: np.ndarray, projector: np.ndarray | None, lower, upper) -> QPProblem:
        """The level's QP: over ``x`` with the limit box (top level), or over ``y`` in ``x + P y``."""
        damping = self._damping(rows)
        if projector is None:
            H, g = rows.objective(damping)
            return QPProblem(H, g, _NO_ROWS.reshape(0, g.shape[0]), _NO_BOUNDS, _NO_BOUNDS, lower, upper)
        A, b = rows.weighted()
        AP = A @ projector
        # P(AᵀA + λI)P + (I − P) = (AP)ᵀ(AP) + (λ − 1)P + I, as P = Pᵀ = P²
        H = AP.T @ AP + (damping - 1.0) * projector
        H.flat[:: H.shape[0] + 1] += 1.0
        g = AP.T @ (A @ x + b) + damping * (projector @ x)
        # a coordinate the higher levels have fixed (projector row ‖P_i‖ = √P_ii ≤ tolerance) cannot
        # move and keeps no row; the other rows are scaled to unit norm for the backends' sake
        row_norm = np.sqrt(np.clip(np.diag(projector), 0.0, None))
        rows_kept = (np.isfinite(lower) | np.isfinite(upper)) & (row_norm > self.config.hierarchy_tolerance)
        scale = row_norm[rows_kept]
        # y = 0 is feasible up to the previous level's solver accuracy: widen by that much, never more
        below = np.minimum(lower[rows_kept] - x[rows_kept], 0.0) / scale
        above = np.maximum(upper[rows_kept] - x[rows_kept], 0.0) / scale
        unbounded = np.full(x.shape[0], np.inf)
        return QPProblem(H, g, projector[rows_kept] / scale[:, None], below, above, -unbounded, unbounded)


def _grow_null_space(basis: np.ndarray | None, jacobian: np.ndarray, rcond: float) -> np.ndarray:
    """Orthonormal basis of ``ker [previous rows; J]`` from the basis ``N`` of the previous rows' kernel:
    ``N · ker(J N)``. The kernel comes from the rank-revealing QR ``(J N)ᵀ Π = Q R``
    (``scipy.linalg.qr`` with pivoting, LAPACK geqp3): the columns of ``Q`` past the rank, the rank
    counting ``|R_ii| > rcond · |R_00|``."""
    reduced = jacobian if basis is None else jacobian @ basis
    q, r, _ = qr(reduced.T, pivoting=True, check_finite=False)
    diagonal = np.abs(np.diagonal(r))
    rank = int(np.count_nonzero(diagonal > rcond * diagonal[0])) if diagonal.size and diagonal[0] > 0 else 0
    kernel = q[:, rank:]
    return kernel if basis is None else basis @ kernel
