"""Compiled inner loops of one IK iteration (numba): the arithmetic on the small dense arrays of the
task stack, each kernel the formula of the method that calls it.

At 21 coordinates and 8 frame tasks every NumPy call costs more in dispatch than in arithmetic, and one
iteration needs ~60 of them; these kernels do each formula in one compiled call. Pinocchio does the
kinematics (joint placements and world joint Jacobians); ``log3`` / ``Jlog3`` are compiled here because
Pinocchio's cannot be called from compiled code (tests hold them to Pinocchio's and to finite differences).
Compiled on first use and cached on disk (``cache=True``), so only a fresh install pays the few seconds.
"""

from __future__ import annotations

import numpy as np
from numba import njit

_COMPILE = {"cache": True, "nogil": True}


@njit(**_COMPILE)
def frame_task_rows(placement, world_jacobian, support, target_rotation, target_translation, error, jacobian):
    """Residual and Jacobian rows of every frame task (:class:`~r1opt.qp.tasks.FrameTaskBatch`), in place.

    Task ``k`` at placement ``(R, p)`` with target ``(R*, p*)``, ``E = R*ᵀR``, the world joint Jacobian
    columns ``[J_v; J_ω]`` (at the world origin) and the 0/1 support ``S``::

        e = [ p − p* ;  R* log3(E) ]        J = [ (J_v + J_ω × p) S ;  R* Jlog3(E) Rᵀ J_ω S ]
    """
    nv = world_jacobian.shape[1]
    for k in range(placement.shape[0]):
        R, p, Rs = placement[k, :3, :3], placement[k, :3, 3], target_rotation[k]
        log = log3(_mul3(Rs.T, R))
        rate_map = _mul3(_mul3(Rs, jlog3(log)), R.T)  # R* Jlog3(E) Rᵀ
        row = 6 * k
        for i in range(3):
            error[row + i] = p[i] - target_translation[k, i]
            error[row + 3 + i] = Rs[i, 0] * log[0] + Rs[i, 1] * log[1] + Rs[i, 2] * log[2]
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


#: below this angle (rad) log3 uses θ/sin θ ≈ 1 + θ²/6 (next term θ⁴·7/360: < 1e-17 here)
_SMALL_ANGLE = 1e-4
#: below this angle (rad) Jlog3's coefficient is its series 1/12 + θ²/720 + θ⁴/30240 (the closed form
#: cancels: 1e-16/θ²), accurate to 1e-18 here
_SMALL_ANGLE_JLOG = 1e-2
#: within this of π log3 reads the axis from the symmetric part of R (sin θ is too small to divide by)
_NEAR_PI = 1e-3


@njit(**_COMPILE)
def log3(R):
    """Rotation vector ``r = θ a`` with ``R = exp([r]×)``, ``θ ∈ [0, π]`` (Pinocchio's ``log3``)::

        θ = atan2(‖vee(R − Rᵀ)‖ / 2, (tr R − 1) / 2),     r = θ / (2 sin θ) · vee(R − Rᵀ)

    ``θ/sin θ ≈ 1 + θ²/6`` near 0; near π the axis comes from ``R + Rᵀ = 2 cos θ I + 2 (1 − cos θ) a aᵀ``
    (largest diagonal entry first, sign from ``vee(R − Rᵀ) = 2 sin θ a``).
    """
    vee = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    cos = 0.5 * (R[0, 0] + R[1, 1] + R[2, 2] - 1.0)
    theta = np.arctan2(0.5 * np.sqrt(vee[0] ** 2 + vee[1] ** 2 + vee[2] ** 2), cos)  # well conditioned at 0 and π
    if theta < _SMALL_ANGLE:
        return 0.5 * (1.0 + theta * theta / 6.0) * vee
    if np.pi - theta > _NEAR_PI:
        return theta / (2.0 * np.sin(theta)) * vee
    axis_sq = np.array([(R[i, i] - cos) / (1.0 - cos) for i in range(3)])
    k = int(np.argmax(axis_sq))
    axis = np.empty(3)
    axis[k] = np.sqrt(max(axis_sq[k], 0.0)) * (1.0 if vee[k] >= 0.0 else -1.0)
    for j in range(3):
        if j != k:
            axis[j] = (R[k, j] + R[j, k]) / (2.0 * (1.0 - cos) * axis[k])
    return theta * axis / np.sqrt(axis[0] ** 2 + axis[1] ** 2 + axis[2] ** 2)


@njit(**_COMPILE)
def jlog3(r):
    """``Jlog3 = ∂ log3(R exp([δ]×)) / ∂δ`` at ``R = exp([r]×)``, the inverse right Jacobian (Pinocchio's ``Jlog3``)::

        Jlog3 = I + ½ [r]× + (1/θ² − (1 + cos θ) / (2 θ sin θ)) [r]×²        (coefficient → 1/12 at θ → 0)
    """
    theta = np.sqrt(r[0] ** 2 + r[1] ** 2 + r[2] ** 2)
    if theta < _SMALL_ANGLE_JLOG:
        alpha = 1.0 / 12.0 + theta * theta / 720.0 + theta**4 / 30240.0
    else:
        alpha = 1.0 / (theta * theta) - (1.0 + np.cos(theta)) / (2.0 * theta * np.sin(theta))
    S = np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])
    return np.eye(3) + 0.5 * S + alpha * _mul3(S, S)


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
    """``x_F = H_FF⁻¹ b_F`` by Cholesky (``free`` a boolean mask); ``ok`` False when ``H_FF`` is not pos. definite."""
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


@njit(**_COMPILE)
def step_box(q, a_lo, a_hi, gain):
    """``max_k (a_lo,k − g_k q) ≤ Δq ≤ min_k (a_hi,k − g_k q)`` per coordinate, an empty interval collapsed onto
    its end nearer zero (:class:`r1opt.qp.limits.StepBox`). Returns ``(lower, upper)``."""
    k, n = a_lo.shape
    lower, upper = np.empty(n), np.empty(n)
    for j in range(n):
        low, high = -np.inf, np.inf
        for i in range(k):
            low = max(low, a_lo[i, j] - gain[i, j] * q[j])
            high = min(high, a_hi[i, j] - gain[i, j] * q[j])
        if low > high:
            low = high = low if abs(low) < abs(high) else high
        lower[j], upper[j] = low, high
    return lower, upper
