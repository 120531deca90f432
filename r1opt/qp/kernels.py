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
def frame_task_rows(placements, frames, world_jacobian, support, target_rotation, target_translation, error, jacobian):
    """Residual and Jacobian rows of every frame task (:class:`~r1opt.qp.tasks.FrameTaskBatch`), in place.

    Task ``k`` at the placement ``(R, p)`` of frame ``frames[k]`` (``placements``: one row of 12 per frame of the
    model, ``R`` column-major then ``p``, Pinocchio's ``data.oMf`` read in place) with target ``(R*, p*)``,
    ``E = R*ᵀR``, the world joint Jacobian columns ``[J_v; J_ω]`` (at the world origin) and the 0/1 support ``S``::

        e = [ p − p* ;  R* log3(E) ]        J = [ (J_v + J_ω × p) S ;  R* Jlog3(E) Rᵀ J_ω S ]

    The 3×3 intermediates live in five scratch arrays allocated once per call (not ~12 per task).
    """
    nv = world_jacobian.shape[1]
    E, jl, skew, rs_jl, rate_map = np.empty((3, 3)), np.empty((3, 3)), np.empty((3, 3)), np.empty((3, 3)), \
        np.empty((3, 3))
    log = np.empty(3)
    for k in range(frames.shape[0]):
        placement = placements[frames[k]]
        R, p, Rs = placement[:9].reshape((3, 3)).T, placement[9:], target_rotation[k]
        _mul3_into(Rs.T, R, E)
        _log3_into(E, log)
        _jlog3_into(log, skew, jl)
        _mul3_into(Rs, jl, rs_jl)
        _mul3_into(rs_jl, R.T, rate_map)  # R* Jlog3(E) Rᵀ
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
    out = np.empty(3)
    _log3_into(R, out)
    return out


@njit(**_COMPILE)
def _log3_into(R, out):
    """:func:`log3` written into ``out`` (3,)."""
    v0, v1, v2 = R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]
    cos = 0.5 * (R[0, 0] + R[1, 1] + R[2, 2] - 1.0)
    theta = np.arctan2(0.5 * np.sqrt(v0**2 + v1**2 + v2**2), cos)  # well conditioned at 0 and π
    if theta < _SMALL_ANGLE or np.pi - theta > _NEAR_PI:
        scale = 0.5 * (1.0 + theta * theta / 6.0) if theta < _SMALL_ANGLE else theta / (2.0 * np.sin(theta))
        out[0], out[1], out[2] = scale * v0, scale * v1, scale * v2
        return
    vee = np.array([v0, v1, v2])
    axis_sq = np.array([(R[i, i] - cos) / (1.0 - cos) for i in range(3)])
    k = int(np.argmax(axis_sq))
    axis = np.empty(3)
    axis[k] = np.sqrt(max(axis_sq[k], 0.0)) * (1.0 if vee[k] >= 0.0 else -1.0)
    for j in range(3):
        if j != k:
            axis[j] = (R[k, j] + R[j, k]) / (2.0 * (1.0 - cos) * axis[k])
    out[:] = theta * axis / np.sqrt(axis[0] ** 2 + axis[1] ** 2 + axis[2] ** 2)


@njit(**_COMPILE)
def jlog3(r):
    """``Jlog3 = ∂ log3(R exp([δ]×)) / ∂δ`` at ``R = exp([r]×)``, the inverse right Jacobian (Pinocchio's ``Jlog3``)::

        Jlog3 = I + ½ [r]× + (1/θ² − (1 + cos θ) / (2 θ sin θ)) [r]×²        (coefficient → 1/12 at θ → 0)
    """
    out = np.empty((3, 3))
    _jlog3_into(r, np.empty((3, 3)), out)
    return out


@njit(**_COMPILE)
def _jlog3_into(r, skew, out):
    """:func:`jlog3` written into ``out`` (3, 3), with ``skew`` (3, 3) as scratch for ``[r]×``."""
    theta = np.sqrt(r[0] ** 2 + r[1] ** 2 + r[2] ** 2)
    if theta < _SMALL_ANGLE_JLOG:
        alpha = 1.0 / 12.0 + theta * theta / 720.0 + theta**4 / 30240.0
    else:
        alpha = 1.0 / (theta * theta) - (1.0 + np.cos(theta)) / (2.0 * theta * np.sin(theta))
    skew[0, 0], skew[0, 1], skew[0, 2] = 0.0, -r[2], r[1]
    skew[1, 0], skew[1, 1], skew[1, 2] = r[2], 0.0, -r[0]
    skew[2, 0], skew[2, 1], skew[2, 2] = -r[1], r[0], 0.0
    for i in range(3):
        for j in range(3):
            square = skew[i, 0] * skew[0, j] + skew[i, 1] * skew[1, j] + skew[i, 2] * skew[2, j]
            out[i, j] = ((1.0 if i == j else 0.0) + 0.5 * skew[i, j]) + alpha * square


@njit(**_COMPILE)
def _mul3_into(A, B, out):
    """``out = A B`` of two 3×3 matrices (any memory layout; ``out`` distinct from both)."""
    for i in range(3):
        for j in range(3):
            out[i, j] = A[i, 0] * B[0, j] + A[i, 1] * B[1, j] + A[i, 2] * B[2, j]


@njit(**_COMPILE)
def normal_equations(jacobian, weights, error, posture_weights, posture_errors, damping, free):
    """``H = Jᵀ W J + diag(λ + Σ_p w_p)``, ``g = Jᵀ W e + Σ_p w_p e_p`` over the ``free`` columns (indices).

    ``J, W, e``: the frame-task rows; each posture block ``p`` (rows of ``posture_weights`` / ``posture_errors``, one
    per posture task) is the identity rows ``√w_p (I Δq + e_p)``. Row by row, skipping the zero-weight rows and each
    row's zero entries (the columns that do not move its frame), one triangle of ``H`` then mirrored.
    """
    n = free.shape[0]
    H, g = np.empty((n, n)), np.empty(n)
    _normal_equations_into(jacobian, weights, error, posture_weights, posture_errors, damping, free, H, g)
    return H, g


@njit(**_COMPILE)
def _normal_equations_into(jacobian, weights, error, posture_weights, posture_errors, damping, free, H, g):
    """:func:`normal_equations` written into ``H`` (n, n) and ``g`` (n,)."""
    n = free.shape[0]
    H[:, :] = 0.0
    g[:] = 0.0
    row, nonzero = np.empty(n), np.empty(n, np.int64)
    for r in range(jacobian.shape[0]):
        w = weights[r]
        if w == 0.0:
            continue
        count = 0
        for a in range(n):
            row[a] = jacobian[r, free[a]]
            if row[a] != 0.0:
                nonzero[count] = a
                count += 1
        for i in range(count):
            a = nonzero[i]
            weighted = w * row[a]
            g[a] += weighted * error[r]
            for k in range(i, count):
                H[a, nonzero[k]] += weighted * row[nonzero[k]]
    for a in range(n):
        H[a, a] += damping
        for p in range(posture_weights.shape[0]):
            H[a, a] += posture_weights[p, free[a]]
            g[a] += posture_weights[p, free[a]] * posture_errors[p, free[a]]
        for b in range(a):
            H[a, b] = H[b, a]


@njit(**_COMPILE)
def _spd_solve_into(H, b, index, m, L, y, x):
    """``x_F = H_FF⁻¹ b_F`` by Cholesky ``H_FF = L Lᵀ`` over the ``m`` coordinates ``index[:m]``, written into
    ``x[index[:m]]`` (``L`` (n, n) and ``y`` (n,) scratch); False when ``H_FF`` is not positive definite."""
    for i in range(m):
        for j in range(i + 1):
            s = H[index[i], index[j]]
            for k in range(j):
                s -= L[i, k] * L[j, k]
            if i == j:
                if not s > 0.0:
                    return False
                L[i, i] = np.sqrt(s)
            else:
                L[i, j] = s / L[j, j]
    for i in range(m):
        s = b[index[i]]
        for k in range(i):
            s -= L[i, k] * y[k]
        y[i] = s / L[i, i]
    for i in range(m - 1, -1, -1):
        s = y[i]
        for k in range(i + 1, m):
            s -= L[k, i] * x[index[k]]
        x[index[i]] = s / L[i, i]
    return True


#: rounds of block pivoting before the box active set changes one coordinate a round (05_06 and the demo, cold starts:
#: 22 of 2,616 step QPs cycled unsettled past 16 rounds, 2 with this switch, at 2.83 rounds a QP instead of 2.77)
_BLOCK_ROUNDS = 6


@njit(**_COMPILE)
def box_active_set(H, g, lower, upper, max_changes):
    """``argmin ½ xᵀHx + gᵀx  s.t.  lower ≤ x ≤ upper`` for ``H ≻ 0``, primal active set (see
    :func:`r1opt.qp.step.box_active_set`). Returns ``(x, settled)``; ``settled`` False: not positive
    definite, not finite, or still changing after ``max_changes`` rounds."""
    n = g.shape[0]
    x = np.zeros(n)
    settled = _box_active_set_into(H, g, lower, upper, max_changes, np.zeros(n, np.int8), x)
    return x, settled


@njit(**_COMPILE)
def _box_active_set_into(H, g, lower, upper, max_changes, state, x):
    """:func:`box_active_set` from the active set ``state`` (−1 at the lower bound, +1 at the upper, 0 free; updated
    in place) into ``x``; returns ``settled``.

    A round solves the free block ``H_FF x_F = −(g_F + H_FA x_A)``, then moves the free coordinates outside their bounds
    onto them and releases the active ones whose gradient ``(Hx + g)_i`` points out of the box: every such change at
    once for the first :data:`_BLOCK_ROUNDS` rounds (block pivoting, which can cycle), then only the last coordinate
    that needs one (Murty's least-index rule, which cannot: ``H ≻ 0``). Loops over preallocated buffers (the products
    ``Hx`` summed in index order): a whole solve allocates four arrays."""
    n = g.shape[0]
    rhs, y, index, L = np.empty(n), np.empty(n), np.empty(n, np.int64), np.empty((n, n))
    for i in range(n):  # a warm start never holds a coordinate at an infinite bound
        if (state[i] < 0 and not np.isfinite(lower[i])) or (state[i] > 0 and not np.isfinite(upper[i])):
            state[i] = 0
    for round in range(max_changes + 1):
        m = 0
        for i in range(n):
            x[i] = lower[i] if state[i] < 0 else (upper[i] if state[i] > 0 else 0.0)
            if state[i] == 0:
                index[m] = i
                m += 1
        for k in range(m):
            i, s = index[k], 0.0
            for j in range(n):
                if state[j] != 0:
                    s += H[i, j] * x[j]
            rhs[i] = -(g[i] + s)
        if not _spd_solve_into(H, rhs, index, m, L, y, x):
            return False
        last = -1  # the last coordinate whose state changes
        for i in range(n):
            if state[i] == 0:
                if x[i] < lower[i] or x[i] > upper[i]:
                    rhs[i] = -1.0 if x[i] < lower[i] else 1.0  # the new state, applied after the gradients
                    last = i
                else:
                    rhs[i] = 0.0
                continue
            s = 0.0
            for j in range(n):
                s += H[i, j] * x[j]
            gradient = s + g[i]
            release = gradient < 0.0 if state[i] < 0 else gradient > 0.0
            rhs[i] = 0.0 if release else state[i]
            if release:
                last = i
        if last < 0:
            return bool(np.isfinite(x).all())
        if round < _BLOCK_ROUNDS:
            for i in range(n):
                state[i] = np.int8(rhs[i])
        else:
            state[last] = np.int8(rhs[last])
    return False


@njit(**_COMPILE)
def box_step(q, a_lo, a_hi, gain, jacobian, weights, error, posture_weights, posture_errors, damping, free,
             max_changes, state, H, g, lower, upper, x):
    """One weighted step in one call (:meth:`r1opt.qp.step.StepSolver.solve_in_box`): the step box at ``q``
    (:func:`step_box`) over the ``free`` coordinates into ``lower, upper``, the normal equations
    (:func:`normal_equations`) into ``H, g``, and their box QP by the active set (:func:`box_active_set`, from
    ``state``: a warm start, updated in place) into ``x``. Returns ``settled``; where it is False the caller hands
    ``H, g, lower, upper`` to a backend."""
    full_lower, full_upper = np.empty(q.shape[0]), np.empty(q.shape[0])
    _step_box_into(q, a_lo, a_hi, gain, full_lower, full_upper)
    for a in range(free.shape[0]):
        lower[a], upper[a] = full_lower[free[a]], full_upper[free[a]]
    _normal_equations_into(jacobian, weights, error, posture_weights, posture_errors, damping, free, H, g)
    return _box_active_set_into(H, g, lower, upper, max_changes, state, x)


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
def level_norms(weights, error, jacobian, dq, row_level, levels):
    """Per level ``sqrt(Σ_{rows of k} w (e + J dq)²)`` over every row of a stack (``dq`` of length 0: ``sqrt(Σ w e²)``,
    ``jacobian`` then unused), rows summed in order."""
    out = np.zeros(levels)
    nv = dq.shape[0]
    for r in range(error.shape[0]):
        value = error[r]
        if nv:
            step = 0.0
            for c in range(nv):
                step += jacobian[r, c] * dq[c]
            value = value + step
        out[row_level[r]] += weights[r] * (value * value)
    return np.sqrt(out)


@njit(**_COMPILE)
def step_box(q, a_lo, a_hi, gain):
    """``max_k (a_lo,k − g_k q) ≤ Δq ≤ min_k (a_hi,k − g_k q)`` per coordinate, an empty interval collapsed onto
    its end nearer zero (:class:`r1opt.qp.limits.StepBox`). Returns ``(lower, upper)``."""
    lower, upper = np.empty(q.shape[0]), np.empty(q.shape[0])
    _step_box_into(q, a_lo, a_hi, gain, lower, upper)
    return lower, upper


@njit(**_COMPILE)
def _step_box_into(q, a_lo, a_hi, gain, lower, upper):
    """:func:`step_box` written into ``lower``, ``upper``."""
    k, n = a_lo.shape
    for j in range(n):
        low, high = -np.inf, np.inf
        for i in range(k):
            low = max(low, a_lo[i, j] - gain[i, j] * q[j])
            high = min(high, a_hi[i, j] - gain[i, j] * q[j])
        if low > high:
            low = high = low if abs(low) < abs(high) else high
        lower[j], upper[j] = low, high
