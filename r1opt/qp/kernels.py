"""Compiled inner loops of one IK iteration (numba): the arithmetic on the small dense arrays of the
task stack, each kernel the formula of the method that calls it.

At 21 coordinates and 8 frame tasks every NumPy call costs more in dispatch than in arithmetic, and one
iteration needs ~60 of them; these kernels do each formula in one compiled call. Pinocchio still does
the kinematics (placements, joint Jacobians, ``log3``, ``Jlog3``). Compiled on first use and cached on
disk (``cache=True``), so only a fresh install pays the few seconds of compilation.
"""

from __future__ import annotations

import numpy as np
from numba import njit

_COMPILE = {"cache": True, "nogil": True}


@njit(**_COMPILE)
def frame_task_rows(placement, world_jacobian, support, target_rotation, target_translation, log, jlog, error, jacobian):
    """Residual and Jacobian rows of every frame task (:class:`~r1opt.qp.tasks.FrameTaskBatch`), in place.

    Task ``k`` at placement ``(R, p)`` with target ``(R*, p*)``, ``log = log3(R*ᵀR)``, ``jlog = Jlog3(R*ᵀR)``,
    the world joint Jacobian columns ``[J_v; J_ω]`` (at the world origin) and the 0/1 support ``S``::

        e = [ p − p* ;  R* log ]        J = [ (J_v + J_ω × p) S ;  R* jlog Rᵀ J_ω S ]
    """
    nv = world_jacobian.shape[1]
    for k in range(placement.shape[0]):
        R, p, Rs = placement[k, :3, :3], placement[k, :3, 3], target_rotation[k]
        rate_map = _mul3(_mul3(Rs, jlog[k]), R.T)  # R* Jlog3(E) Rᵀ
        row = 6 * k
        for i in range(3):
            error[row + i] = p[i] - target_translation[k, i]
            error[row + 3 + i] = Rs[i, 0] * log[k, 0] + Rs[i, 1] * log[k, 1] + Rs[i, 2] * log[k, 2]
        for c in range(nv):
            if not support[k, c]:
                for i in range(6):
                    jacobian[row + i, c] = 0.0
                continue
            wx, wy, wz = world_jacobian[3, c], world_jacobian[4, c], world_jacobian[5, c]
            jacobian[row, c] = world_jacobian[0, c] + wy * p[2] - wz * p[1]
            jacobian[row + 1, c] = world_jacobian[1, c] + wz * p[0] - wx * p[2]
            jacobian[row + 2, c] = world_jacobian[2, c] + wx * p[1] - wy * p[0]
            for i in range(3):
                jacobian[row + 3 + i, c] = rate_map[i, 0] * wx + rate_map[i, 1] * wy + rate_map[i, 2] * wz


@njit(**_COMPILE)
def _mul3(A, B):
    """``A B`` of two 3×3 matrices (any memory layout)."""
    out = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            out[i, j] = A[i, 0] * B[0, j] + A[i, 1] * B[1, j] + A[i, 2] * B[2, j]
    return out


@njit(**_COMPILE)
def normal_equations(jacobian, weights, error, posture_weights, posture_errors, damping, free):
    """``H = Jᵀ W J + diag(λ + Σ_p w_p)``, ``g = Jᵀ W e + Σ_p w_p e_p`` over the ``free`` columns (indices).

    ``J, W, e``: the frame-task rows (zero-weight rows add nothing); each posture block ``p`` (rows of
    ``posture_weights`` / ``posture_errors``, one per posture task) is the identity rows ``√w_p (I Δq + e_p)``.
    """
    n = free.shape[0]
    A = np.empty((jacobian.shape[0], n))
    for a in range(n):
        A[:, a] = jacobian[:, free[a]]
    WA = A * weights[:, None]
    H = A.T @ WA
    g = WA.T @ error
    for a in range(n):
        H[a, a] += damping
        for p in range(posture_weights.shape[0]):
            H[a, a] += posture_weights[p, free[a]]
            g[a] += posture_weights[p, free[a]] * posture_errors[p, free[a]]
    return H, g


@njit(**_COMPILE)
def _spd_solve(H, b, free):
    """``x_F = H_FF⁻¹ b_F`` by Cholesky (``free`` a boolean mask); ``ok`` False when ``H_FF`` is not positive definite."""
    index = np.flatnonzero(free)
    n = index.shape[0]
    L = np.zeros((n, n))
    for i in range(n):
        for j in range(i + 1):
            s = H[index[i], index[j]]
            for k in range(j):
                s -= L[i, k] * L[j, k]
            if i == j:
                if not s > 0.0:
                    return np.zeros(n), False
                L[i, i] = np.sqrt(s)
            else:
                L[i, j] = s / L[j, j]
    y = np.empty(n)
    for i in range(n):
        s = b[index[i]]
        for k in range(i):
            s -= L[i, k] * y[k]
        y[i] = s / L[i, i]
    x = np.empty(n)
    for i in range(n - 1, -1, -1):
        s = y[i]
        for k in range(i + 1, n):
            s -= L[k, i] * x[k]
        x[i] = s / L[i, i]
    return x, True


@njit(**_COMPILE)
def box_active_set(H, g, lower, upper, max_changes):
    """``argmin ½ xᵀHx + gᵀx  s.t.  lower ≤ x ≤ upper`` for ``H ≻ 0``, primal active set (see
    :func:`r1opt.qp.step.box_active_set`). Returns ``(x, settled)``; ``settled`` False: not positive
    definite, not finite, or still changing after ``max_changes`` rounds."""
    n = g.shape[0]
    at_lower = np.zeros(n, np.bool_)
    at_upper = np.zeros(n, np.bool_)
    x = np.zeros(n)
    for _ in range(max_changes + 1):
        free = ~(at_lower | at_upper)
        x = np.where(at_lower, lower, np.where(at_upper, upper, 0.0))
        rhs = -(g + H @ np.where(free, 0.0, x))
        x_free, ok = _spd_solve(H, rhs, free)
        if not ok:
            return x, False
        x[free] = x_free
        gradient = H @ x + g
        low, high = free & (x < lower), free & (x > upper)
        release = (at_lower & (gradient < 0.0)) | (at_upper & (gradient > 0.0))
        if not (low.any() or high.any() or release.any()):
            return x, bool(np.isfinite(x).all())
        at_lower = (at_lower & ~release) | low
        at_upper = (at_upper & ~release) | high
    return x, False


@njit(**_COMPILE)
def task_norms(error, jacobian, dq, task_level, levels):
    """Per level ``Σ_{i∈level} ‖e_i + J_i dq‖`` over the 6-row frame tasks (``dq`` of length 0: ``Σ ‖e_i‖``)."""
    out = np.zeros(levels)
    nv = jacobian.shape[1]
    predicted = dq.shape[0] == nv
    for task in range(task_level.shape[0]):
        square = 0.0
        for r in range(6 * task, 6 * task + 6):
            value = error[r]
            if predicted:
                for c in range(nv):
                    value += jacobian[r, c] * dq[c]
            square += value * value
        out[task_level[task]] += np.sqrt(square)
    return out
