"""A primal–dual interior-point method for QPs banded in the variable order (Mehrotra's predictor–corrector).

Problem (:class:`~r1opt.retarget.trajectory.admm.SparseQP`): ``min ½ xᵀPx + qᵀx  s.t.  l ≤ Ax ≤ u`` (some rows
elastic: below). Rows with
``l < u`` get slacks ``s_l = Ax − l ≥ 0`` / ``s_u = u − Ax ≥ 0`` (finite sides only) and multipliers
``z_l, z_u ≥ 0``; rows with ``l = u`` a multiplier ``y``. One Newton step of the perturbed KKT conditions
(``s ∘ z = σμ``) reduces to one banded system (Nocedal & Wright, *Numerical Optimization*, §16.6)::

    K Δx = −r_d − Aᵀ c,     K = P + Aᵀ W A,     W = z_l / s_l + z_u / s_u + 1/δ [l = u]

with ``r_d = Px + q + Aᵀ(z_u − z_l + y)``, ``r_E = A_E x − b`` and ``c`` the complementarity and primal
residual terms; ``δ`` regularises the equality rows (the residual ``r_E`` is recomputed exactly every
iteration, so ``x`` still converges to ``A_E x = b``). ``K`` is assembled in LAPACK's lower band storage by a
compiled kernel (:func:`add_gram_band`) and factorised by ``pbtrf`` (``O(n b²)``); the residuals, the right-hand
side, the recovery of ``Δs, Δz, Δy`` and the step length are compiled kernels over the CSR arrays of the scaled
``A`` (no transpose is formed: ``Aᵀv`` is scattered row by row). An iteration on a 150-frame window (3,213
variables, half-bandwidth 63) costs ≈ 3.4 ms at best: ``pbtrf`` 1.6, the Gram 0.5, two ``pbtrs`` 0.4, the rest 0.9
(8.7–10.5 ms with SciPy products and NumPy masks). Where ADMM
(:mod:`~r1opt.retarget.trajectory.admm`) needs hundreds of iterations — the balance rows' long active stretches
— this takes 6–30 factorisations, whatever the conditioning.

Elastic rows (``SparseQP.penalty`` ``ρ_i > 0``: the exact L1 penalty ``ρ_i max(0, l_i − a_iᵀx, a_iᵀx − u_i)``,
Nocedal & Wright §17.2; SNOPT's elastic mode): each finite side gets a slack ``v ≥ 0`` of cost ``ρ v`` —
``a_iᵀx + v_l ≥ l_i``, ``a_iᵀx − v_u ≤ u_i`` — so ``s_l = Ax + v_l − l``, and the multiplier ``w ≥ 0`` of ``v ≥ 0``
is ``w = ρ − z`` (stationarity in ``v``: kept exact, ``Δw = −Δz``; so ``0 ≤ z ≤ ρ``). With ``g = aᵀΔx + r`` (the
lower side; the upper one with ``−aᵀΔx``), the linearised ``Δs = g + Δv``, ``z Δs + s Δz = c`` and
``w Δv + v Δw = c_v`` give, row by row,

    Δv = (s c_v + v c − v z g) / (zv + ws),     Δz = κ − W g,
    W = zw / (zv + ws),     κ = (wc − z c_v) / (zv + ws),

the hard side's ``W = z/s``, ``κ = c/s`` in series with the slack's ``w/v`` (``v → 0``: the hard row). So ``v`` and
``w`` leave the Newton system as they come: ``K = P + Aᵀ W A`` keeps its band and half-bandwidth, the right-hand
side has ``Wr − κ`` in place of ``(zr − c)/s``, and only the recovery and the step length see ``Δv, Δw``. A row's
scaling ``E`` multiplies its violation, so its penalty is ``ρ / E`` in the scaled problem. Start: ``z = min(1, ρ/2)``,
``w = ρ − z`` and ``v = max(l − Ax, 0) + s`` (the violation at the start covered; ``v = sz/w``, the complementary
guess, took 26–48 iterations on the stage's QPs whose rows ask for metres at the per-frame IK's point, this 22–32,
and ``z`` near ``ρ`` on the rows violated at the start 38–80+: the step moves most of them inside). The stall rule
below watches the hard rows only (an elastic row is always met by its ``v``).

Not done, measured: leaving rows of small weight ``W_i ‖a_i‖²`` out of ``K`` (an inexact Newton step). On the
trajectory QP 97 % of the Gram work is the balance and torque rows (18–63 nonzeros each), and at the stopping
tolerance (``μ ≤ 10⁻²``) over 90 % of that work has ``W_i ‖a_i‖² > 10⁻²`` relative to the scaled ``diag P = 1`` at
every iteration: a bound safe for the convergence skipped under 3 % of the rows, the sparse ones. Nor Gondzio's
centrality correctors (1996) after Mehrotra's: one or two saved 11–17 % of the iterations on the demo and 01_03
(902 → 800 / 745, measured with the stall rule below at 8 / 4) at the same outcomes, but each costs a solve, a
right-hand side and a recovery, and the QPs took 4 % / 9 % longer.

Starting point: ``x = 0`` (the caller's warm start: the trajectory stage solves for the step from its
linearisation point), slacks at their residuals pushed into the interior, ``s = max(r, 1)`` (scaled rows: one
limit), and ``z = 1``. Measured against Gertz & Wright's ``z = μ₀ / s`` (*OOQP*, 2003): ``μ₀ = 30`` saved 10 % of
the iterations on the demo and 01_03 (159 → 143, 791 → 723) but a slowly converging QP of 05_06 (25 iterations
from this start) stalled, which changes the stage's output; ``μ₀`` 1 or 10 cost more iterations. The duals are
not warm-started: consecutive linearisations of a window have different rows (the balance and torque rows come and
go), so a row's multiplier has no successor to start.

Stopping: every row within ``eps_primal`` of its bounds (elastic rows: with their ``v``),
``‖r_d‖∞ ≤ eps_abs + eps_rel max(‖Px‖∞, ‖q‖∞)`` and the mean complementarity ``μ ≤ eps_abs``, on the problem
scaled as ours (Jacobi variables, unit rows). Unsolved: after ``max_iter`` iterations, or from iteration
``stall_after`` on where the hard rows' largest violation is still above one limit (``stall_violation``) and less
than halved over the last ``stall_window`` iterations — an infeasible QP (hard balance rows of a bend the body
cannot balance: stuck at 1–20 limits) rather than a slow one (the trajectory stage's converged QPs had a violation
below 1 or falling ≥ 3x per 6 iterations by iteration 12: demo, 01_03, 05_06, bend).
Earlier is not safe: ``stall_after`` 8 with ``stall_window`` 4 (or 10 with 5) ends the same QPs unsolved on the
199 QPs of the demo, bend, 01_03, 05_06 and squat stages (bend 721 → 572 iterations), but also a converging QP of
the stage test's draw 3944300 (``tests/test_trajectory_stage.py``), which then keeps its previous iterate.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numba import njit
from scipy.linalg import lapack

from r1opt.retarget.trajectory.admm import ADMMResult, SparseQP, band_of, bandwidth

#: row kinds (bit flags): a finite lower side, a finite upper side, l = u, a penalty (its finite sides elastic)
LOWER, UPPER, EQUAL, ELASTIC = 1, 2, 4, 8


@njit(cache=True, nogil=True)
def add_gram_band(indptr, indices, data, weights, band):
    """``band += lower band of Aᵀ diag(w) A`` (in place; ``band[i − j, j]`` holds entry ``(i, j)``, ``i ≥ j``) for a
    CSR ``A`` with sorted column indices: per row, the outer product of its few nonzeros. Rows on consecutive
    columns — the balance and torque rows — are dense triangles, added column by column (contiguous in the band),
    up to three consecutive rows on the same columns at once (one pass over the band for the three: the
    support triangle's edges)."""
    row, m = 0, len(indptr) - 1
    while row < m:
        start, stop = indptr[row], indptr[row + 1]
        if stop - start > 1 and indices[stop - 1] - indices[start] == stop - start - 1:  # consecutive columns
            group = 1  # the following rows on the same columns
            while (group < 3 and row + group < m and indptr[row + group + 1] - indptr[row + group] == stop - start
                   and indices[indptr[row + group]] == indices[start]
                   and indices[indptr[row + group + 1] - 1] == indices[stop - 1]):
                group += 1
            _add_dense_rows(data, indptr, row, group, indices[start], stop - start, weights, band)
            row += group
            continue
        w = weights[row]
        for b in range(start, stop):
            j, value = indices[b], w * data[b]
            for a in range(b, stop):
                band[indices[a] - j, j] += value * data[a]
        row += 1


@njit(cache=True, nogil=True, fastmath=True)
def _add_dense_rows(data, indptr, row, group, first, count, weights, band):
    """The lower triangles of ``group`` (1–3) rows on columns ``first … first + count − 1``, weighted, into ``band``."""
    r0, r1, r2 = indptr[row], indptr[row + min(1, group - 1)], indptr[row + min(2, group - 1)]
    w0 = weights[row]
    w1 = weights[row + 1] if group > 1 else 0.0
    w2 = weights[row + 2] if group > 2 else 0.0
    for b in range(count):
        column = band[:, first + b]
        v0, v1, v2 = w0 * data[r0 + b], w1 * data[r1 + b], w2 * data[r2 + b]
        x0, x1, x2 = data[r0 + b:r0 + count], data[r1 + b:r1 + count], data[r2 + b:r2 + count]
        for a in range(count - b):
            column[a] += v0 * x0[a] + v1 * x1[a] + v2 * x2[a]


def row_span(A: sp.csr_matrix) -> int:
    """Largest ``max col − min col`` over the rows of a CSR matrix with sorted indices: ``AᵀA``'s half-bandwidth."""
    filled = np.diff(A.indptr) > 0
    if not filled.any():
        return 0
    return int(np.max(A.indices[A.indptr[1:][filled] - 1] - A.indices[A.indptr[:-1][filled]]))


@njit(cache=True, nogil=True)
def _scaled_rows(indptr, indices, data, D):
    """``Â = E A D`` (CSR data), ``E`` scaling every row of ``A D`` to unit ∞-norm (``_Scaling.jacobi``'s rule)."""
    m = len(indptr) - 1
    out, E = np.empty_like(data), np.empty(m)
    for i in range(m):
        big = 0.0
        for k in range(indptr[i], indptr[i + 1]):
            out[k] = data[k] * D[indices[k]]
            big = max(big, abs(out[k]))
        E[i] = 1.0 / max(big, 1e-8)
        for k in range(indptr[i], indptr[i + 1]):
            out[k] *= E[i]
    return out, E


@njit(cache=True, nogil=True, fastmath=True)
def _band_product(band, x, out):
    """``out = K x`` for a symmetric ``K`` in lower band storage: column ``j`` of the band adds ``K_{j+d, j} x_j``
    below the diagonal and ``Σ_d K_{j+d, j} x_{j+d}`` to row ``j`` (both contiguous in the band)."""
    n, kd = len(x), band.shape[0] - 1
    out[:] = 0.0
    for j in range(n):
        column, xj, total = band[:, j], x[j], band[0, j] * x[j]
        for d in range(1, min(kd, n - 1 - j) + 1):
            out[j + d] += column[d] * xj
            total += column[d] * x[j + d]
        out[j] += total


@njit(cache=True, nogil=True, inline="always")
def _weight(s, z, v, w, elastic):
    """A side's ``W``: ``z/s`` (hard) or ``zw / (zv + ws)`` (elastic; module docstring)."""
    return z * w / (z * v + w * s) if elastic else z / s


@njit(cache=True, nogil=True, inline="always")
def _kappa(s, z, v, w, c, cv, elastic):
    """A side's ``κ``: ``c/s`` (hard) or ``(wc − z c_v) / (zv + ws)`` (elastic; module docstring)."""
    return (w * c - z * cv) / (z * v + w * s) if elastic else c / s


@njit(cache=True, nogil=True)
def _residuals(indptr, indices, data, P_band, q, lo, up, kind, D, E, x, s_l, s_u, z_l, z_u, y, v_l, v_u, w_l, w_u,
               Ax, r_l, r_u, r_e, r_d, Px):
    """``Ax``, ``Px``, the residuals ``r_l = Ax + v_l − l − s_l``, ``r_u = u − Ax + v_u − s_u`` (``v = 0`` on hard
    rows), ``r_E = Ax − b``, ``r_d = Px + q + Aᵀ(z_u − z_l + y)`` (in place) and ``(μ, unscaled violation, unscaled
    ‖r_d‖∞, ‖Px‖∞ ∨ ‖q‖∞, the hard rows' violation)``; ``μ`` over the pairs ``s z`` and ``v w``, the violation of
    ``Ax + v ≥ l`` and ``Ax − v ≤ u``."""
    n, m = len(x), len(kind)
    _band_product(P_band, x, Px)
    for j in range(n):
        r_d[j] = Px[j] + q[j]
    gap, count, primal, hard = 0.0, 0, 0.0, 0.0
    for i in range(m):
        total = 0.0
        for k in range(indptr[i], indptr[i + 1]):
            total += data[k] * x[indices[k]]
        Ax[i] = total
        worst = 0.0
        elastic = kind[i] & ELASTIC
        if kind[i] & LOWER:
            give = v_l[i] if elastic else 0.0
            r_l[i] = total + give - lo[i] - s_l[i]
            gap += s_l[i] * z_l[i] + (v_l[i] * w_l[i] if elastic else 0.0)
            count += 2 if elastic else 1
            worst = max(worst, lo[i] - total - give)
        if kind[i] & UPPER:
            give = v_u[i] if elastic else 0.0
            r_u[i] = up[i] - total + give - s_u[i]
            gap += s_u[i] * z_u[i] + (v_u[i] * w_u[i] if elastic else 0.0)
            count += 2 if elastic else 1
            worst = max(worst, total - up[i] - give)
        if kind[i] & EQUAL:
            r_e[i] = total - lo[i]
            worst = max(worst, abs(r_e[i]))
        primal = max(primal, worst / E[i])
        if not elastic:
            hard = max(hard, worst / E[i])
        v = z_u[i] - z_l[i] + y[i]
        if v != 0.0:
            for k in range(indptr[i], indptr[i + 1]):
                r_d[indices[k]] += data[k] * v
    dual = dual_n = 0.0
    for j in range(n):
        dual = max(dual, abs(r_d[j] / D[j]))
        dual_n = max(dual_n, abs(Px[j] / D[j]), abs(q[j] / D[j]))
    return gap / max(count, 1), primal, dual, dual_n, hard


@njit(cache=True, nogil=True)
def _system(P_band, indptr, indices, data, kind, s_l, s_u, z_l, z_u, v_l, v_u, w_l, w_u, inv_delta, band):
    """``band = K = P + Aᵀ W A`` (:func:`add_gram_band`) in place, ``W`` the sides' :func:`_weight`."""
    W = np.empty(len(kind))
    for i in range(len(kind)):
        w, elastic = inv_delta[i], kind[i] & ELASTIC
        if kind[i] & LOWER:
            w += _weight(s_l[i], z_l[i], v_l[i], w_l[i], elastic)
        if kind[i] & UPPER:
            w += _weight(s_u[i], z_u[i], v_u[i], w_u[i], elastic)
        W[i] = w
    for j in range(band.shape[1]):  # band = P (Fortran order: column by column)
        for d in range(band.shape[0]):
            band[d, j] = P_band[d, j]
    add_gram_band(indptr, indices, data, W, band)


@njit(cache=True, nogil=True)
def _targets(kind, s_l, s_u, z_l, z_u, v_l, v_u, w_l, w_u, affine, sigma_mu, corrector, c_l, c_u, cv_l, cv_u):
    """Complementarity targets per pair, ``s z = −c`` and ``v w = −c_v``: ``c = −s z`` (affine) or, for the
    corrector, ``c = −s z − Δs_aff Δz_aff + σμ`` (Mehrotra; ``affine``: the affine step's Δs_l, Δs_u, Δz_l, Δz_u,
    Δy, Δv_l, Δv_u, Δw_l, Δw_u), zero on absent sides (in place)."""
    ds_l, ds_u, dz_l, dz_u, _, dv_l, dv_u, dw_l, dw_u = affine
    for i in range(len(kind)):
        c_l[i] = c_u[i] = cv_l[i] = cv_u[i] = 0.0
        elastic = kind[i] & ELASTIC
        if kind[i] & LOWER:
            c_l[i] = -s_l[i] * z_l[i] + (sigma_mu - ds_l[i] * dz_l[i] if corrector else 0.0)
            if elastic:
                cv_l[i] = -v_l[i] * w_l[i] + (sigma_mu - dv_l[i] * dw_l[i] if corrector else 0.0)
        if kind[i] & UPPER:
            c_u[i] = -s_u[i] * z_u[i] + (sigma_mu - ds_u[i] * dz_u[i] if corrector else 0.0)
            if elastic:
                cv_u[i] = -v_u[i] * w_u[i] + (sigma_mu - dv_u[i] * dw_u[i] if corrector else 0.0)


@njit(cache=True, nogil=True)
def _rhs(indptr, indices, data, kind, s_l, s_u, z_l, z_u, v_l, v_u, w_l, w_u, r_l, r_u, r_e, inv_delta, r_d, c_l, c_u,
         cv_l, cv_u, rhs):
    """``rhs = −r_d − Aᵀc`` with ``c = (κ_u − W_u r_u) − (κ_l − W_l r_l) + r_E/δ`` (:func:`_weight`, :func:`_kappa`;
    in place)."""
    for j in range(len(r_d)):
        rhs[j] = -r_d[j]
    for i in range(len(kind)):
        c = inv_delta[i] * r_e[i] if kind[i] & EQUAL else 0.0
        elastic = kind[i] & ELASTIC
        if kind[i] & UPPER:
            c += _kappa(s_u[i], z_u[i], v_u[i], w_u[i], c_u[i], cv_u[i], elastic) - \
                _weight(s_u[i], z_u[i], v_u[i], w_u[i], elastic) * r_u[i]
        if kind[i] & LOWER:
            c += _weight(s_l[i], z_l[i], v_l[i], w_l[i], elastic) * r_l[i] - \
                _kappa(s_l[i], z_l[i], v_l[i], w_l[i], c_l[i], cv_l[i], elastic)
        if c != 0.0:
            for k in range(indptr[i], indptr[i + 1]):
                rhs[indices[k]] -= data[k] * c


@njit(cache=True, nogil=True, inline="always")
def _side_step(g, s, z, v, w, c, cv, elastic):
    """``(Δs, Δz, Δv, Δw)`` of one side from ``g = ±AΔx + r`` (module docstring); hard: ``Δs = g``, ``Δv = Δw = 0``."""
    if not elastic:
        return g, (c - z * g) / s, 0.0, 0.0
    den = z * v + w * s
    dv = (s * cv + v * c - v * z * g) / den
    dz = (w * c - z * cv - z * w * g) / den
    return g + dv, dz, dv, -dz


@njit(cache=True, nogil=True, inline="always")
def _boundary(alpha, value, step):
    """The largest ``α`` up to ``alpha`` keeping ``value + α step ≥ 0``."""
    return min(alpha, -value / step) if step < 0.0 else alpha


@njit(cache=True, nogil=True)
def _recover(indptr, indices, data, kind, dx, s_l, s_u, z_l, z_u, v_l, v_u, w_l, w_u, r_l, r_u, r_e, inv_delta, c_l,
             c_u, cv_l, cv_u, out):
    """Into ``out`` (Δs_l, Δs_u, Δz_l, Δz_u, Δy, Δv_l, Δv_u, Δw_l, Δw_u): per side :func:`_side_step` of
    ``g_l = AΔx + r_l``, ``g_u = −AΔx + r_u``, and ``Δy = (AΔx + r_E)/δ``; returns the largest ``α ≤ 1`` keeping every
    slack and multiplier positive and the mean complementarity at that ``α``."""
    ds_l, ds_u, dz_l, dz_u, dy, dv_l, dv_u, dw_l, dw_u = out
    alpha = 1.0
    for i in range(len(kind)):
        Adx = 0.0
        for k in range(indptr[i], indptr[i + 1]):
            Adx += data[k] * dx[indices[k]]
        elastic = kind[i] & ELASTIC
        if kind[i] & LOWER:
            ds_l[i], dz_l[i], dv_l[i], dw_l[i] = _side_step(Adx + r_l[i], s_l[i], z_l[i], v_l[i], w_l[i], c_l[i],
                                                            cv_l[i], elastic)
            alpha = _boundary(_boundary(alpha, s_l[i], ds_l[i]), z_l[i], dz_l[i])
            if elastic:
                alpha = _boundary(_boundary(alpha, v_l[i], dv_l[i]), w_l[i], dw_l[i])
        if kind[i] & UPPER:
            ds_u[i], dz_u[i], dv_u[i], dw_u[i] = _side_step(r_u[i] - Adx, s_u[i], z_u[i], v_u[i], w_u[i], c_u[i],
                                                            cv_u[i], elastic)
            alpha = _boundary(_boundary(alpha, s_u[i], ds_u[i]), z_u[i], dz_u[i])
            if elastic:
                alpha = _boundary(_boundary(alpha, v_u[i], dv_u[i]), w_u[i], dw_u[i])
        if kind[i] & EQUAL:
            dy[i] = inv_delta[i] * (Adx + r_e[i])
    gap, count = 0.0, 0
    for i in range(len(kind)):
        elastic = kind[i] & ELASTIC
        if kind[i] & LOWER:
            slack, extra, pairs = _side_gap(alpha, s_l[i], ds_l[i], z_l[i], dz_l[i], v_l[i], dv_l[i], w_l[i], dw_l[i],
                                            elastic)
            gap, count = gap + slack + extra, count + pairs
        if kind[i] & UPPER:
            slack, extra, pairs = _side_gap(alpha, s_u[i], ds_u[i], z_u[i], dz_u[i], v_u[i], dv_u[i], w_u[i], dw_u[i],
                                            elastic)
            gap, count = gap + slack + extra, count + pairs
    return alpha, gap / max(count, 1)


@njit(cache=True, nogil=True, inline="always")
def _side_gap(alpha, s, ds, z, dz, v, dv, w, dw, elastic):
    """One side's complementarity products at ``α``: ``(s + αΔs)(z + αΔz)``, the elastic pair's ``(v + αΔv)(w + αΔw)``
    (0 for a hard side) and how many pairs that is."""
    if elastic:
        return (s + alpha * ds) * (z + alpha * dz), (v + alpha * dv) * (w + alpha * dw), 2
    return (s + alpha * ds) * (z + alpha * dz), 0.0, 1


@njit(cache=True, nogil=True)
def _advance(alpha, x, dx, state, step):
    """The iterate plus ``α`` times the step (in place): ``x`` and each of ``state`` (s_l, s_u, z_l, z_u, y, v_l,
    v_u, w_l, w_u) by its ``step``."""
    for j in range(len(x)):
        x[j] += alpha * dx[j]
    for value, delta in zip(state, step):
        for i in range(len(value)):
            value[i] += alpha * delta[i]


@njit(cache=True, nogil=True, inline="always")
def _elastic_start(excess, s, rho):
    """``(v, z, w)`` of an elastic side exceeding its bound by ``excess`` at the start, with slack ``s``."""
    z = min(1.0, 0.5 * rho)
    return max(excess, 0.0) + s, z, rho - z


@njit(cache=True, nogil=True)
def _start(indptr, indices, data, lo, up, kind, rho, x, s_min, s_l, s_u, z_l, z_u, v_l, v_u, w_l, w_u):
    """Slacks at their residuals at ``x`` pushed to at least ``s_min``, multipliers 1 on every finite side; on an
    elastic side ``z = min(1, ρ/2)``, ``w = ρ − z`` and ``v = max(l − Ax, 0) + s`` (module docstring; in place)."""
    for i in range(len(kind)):
        Ax = 0.0
        for k in range(indptr[i], indptr[i + 1]):
            Ax += data[k] * x[indices[k]]
        s_l[i] = max(Ax - lo[i], s_min) if kind[i] & LOWER else 1.0
        s_u[i] = max(up[i] - Ax, s_min) if kind[i] & UPPER else 1.0
        z_l[i] = 1.0 if kind[i] & LOWER else 0.0
        z_u[i] = 1.0 if kind[i] & UPPER else 0.0
        v_l[i] = v_u[i] = w_l[i] = w_u[i] = 0.0
        if kind[i] & ELASTIC:
            if kind[i] & LOWER:
                v_l[i], z_l[i], w_l[i] = _elastic_start(lo[i] - Ax, s_l[i], rho[i])
            if kind[i] & UPPER:
                v_u[i], z_u[i], w_u[i] = _elastic_start(Ax - up[i], s_u[i], rho[i])


@dataclass(frozen=True)
class IPMSettings:
    eps_primal: float = 1e-2
    eps_abs: float = 1e-4
    eps_rel: float = 1e-3
    max_iter: int = 60
    delta: float = 1e-8  # regularisation of the equality rows
    stall_after: int = 12  # unsolved from this iteration on where the violation ...
    stall_violation: float = 1.0  # ... is above this (a fraction of a limit, as eps_primal) ...
    stall_window: int = 6  # ... and less than halved over this many iterations (module docstring)
    step: float = 0.99  # fraction of the step to the boundary
    start_slack: float = 1.0  # s_min of the starting point (scaled rows: a fraction of a limit)


@dataclass
class _Scaled:
    """The problem scaled as ours (``x = D x̂``, rows ``E``) in the kernels' arrays."""

    D: np.ndarray
    E: np.ndarray
    P_band: np.ndarray  # (kd + 1, n) lower band of D P D
    indptr: np.ndarray  # CSR of E A D
    indices: np.ndarray
    data: np.ndarray
    q: np.ndarray
    lo: np.ndarray  # E l (0 where absent; b on equality rows)
    up: np.ndarray
    kind: np.ndarray  # LOWER | UPPER | EQUAL | ELASTIC flags
    rho: np.ndarray  # the elastic rows' penalties in the scaled rows, ρ / E (0 on hard rows)

    @classmethod
    def of(cls, qp: SparseQP) -> "_Scaled":
        """Jacobi variables ``D = diag(P)^(−1/2)``, unit rows (``_Scaling.jacobi``'s scaling); a row scaled by ``E``
        measures its violation ``E``-fold, so its penalty becomes ``ρ / E``."""
        D = 1.0 / np.sqrt(np.clip(qp.P.diagonal(), 1e-8, None))
        A = qp.A.tocsr()
        A.sum_duplicates()  # canonical: sorted indices, no duplicates
        data, E = _scaled_rows(A.indptr, A.indices, A.data, D)
        kd = max(bandwidth(qp.P), row_span(A))
        P_band = band_of(qp.P, kd, D)
        lo, up = E * qp.lower, E * qp.upper
        equality = (up - lo) < 1e-9 * np.maximum(1.0, np.abs(lo))
        elastic = qp.elastic
        if np.any(elastic & equality):
            raise ValueError("SparseQP: a penalty on an equality row (elastic rows are inequality rows)")
        has_lo, has_up = np.isfinite(lo) & ~equality, np.isfinite(up) & ~equality
        kind = (LOWER * has_lo + UPPER * has_up + EQUAL * equality + ELASTIC * elastic).astype(np.int8)
        rho = np.zeros(len(kind)) if qp.penalty is None else np.where(elastic, qp.penalty / E, 0.0)
        return cls(D, E, P_band, A.indptr, A.indices, data, D * qp.q, np.where(has_lo | equality, lo, 0.0),
                   np.where(has_up, up, 0.0), kind, rho)


class BandedInteriorPoint:
    """Mehrotra's predictor–corrector on the banded normal equations (module docstring)."""

    def __init__(self, settings: IPMSettings | None = None):
        self.settings = settings or IPMSettings()

    def solve(self, qp: SparseQP, x0: None = None, y0: np.ndarray | None = None) -> ADMMResult:
        """From ``x = 0`` and the pushed slacks (module docstring: ``x0``, ``y0`` are ignored)."""
        s_, p = self.settings, _Scaled.of(qp)
        csr, kind = (p.indptr, p.indices, p.data), p.kind
        n, m = qp.n, len(kind)
        x = np.zeros(n)
        state = tuple(np.zeros(m) for _ in range(9))  # s_l, s_u, z_l, z_u, y, v_l, v_u, w_l, w_u
        s_l, s_u, z_l, z_u, y, v_l, v_u, w_l, w_u = state
        sides = (s_l, s_u, z_l, z_u, v_l, v_u, w_l, w_u)
        _start(*csr, p.lo, p.up, kind, p.rho, x, s_.start_slack, *sides)
        inv_delta = np.where(kind & EQUAL, 1.0 / s_.delta, 0.0)
        Ax, r_l, r_u, r_e = np.zeros(m), np.zeros(m), np.zeros(m), np.zeros(m)
        r_d, Px, rhs = np.zeros(n), np.zeros(n), np.zeros(n)
        targets = tuple(np.zeros(m) for _ in range(4))  # c_l, c_u, cv_l, cv_u
        affine = tuple(np.zeros(m) for _ in range(9))  # Δ of the state, in its order
        step = tuple(np.zeros(m) for _ in range(9))
        band = np.empty_like(p.P_band, order="F")
        primal = dual = np.inf
        history = []  # the largest violation per iteration
        for k in range(1, s_.max_iter + 1):
            mu, primal, dual, dual_n, hard = _residuals(*csr, p.P_band, p.q, p.lo, p.up, kind, p.D, p.E, x, s_l, s_u,
                                                        z_l, z_u, y, v_l, v_u, w_l, w_u, Ax, r_l, r_u, r_e, r_d, Px)
            if primal <= s_.eps_primal and dual <= s_.eps_abs + s_.eps_rel * dual_n and mu <= s_.eps_abs:
                return ADMMResult(p.D * x, p.E * (z_u - z_l + y), k, k - 1, True, primal, dual)
            history.append(hard)  # elastic rows can always be met (by their v): the stall rule watches the hard ones
            if k >= s_.stall_after and hard > max(s_.stall_violation, 0.5 * history[-1 - s_.stall_window]):
                return ADMMResult(p.D * x, p.E * (z_u - z_l + y), k, k - 1, False, primal, dual)
            _system(p.P_band, *csr, kind, *sides, inv_delta, band)
            factor, info = lapack.dpbtrf(band, lower=1, overwrite_ab=1)
            if info != 0:
                break

            def direction(into: tuple[np.ndarray, ...]) -> tuple[np.ndarray, float, float]:
                """Δ of (x, s, z, y, v, w) for the current targets into ``into``; the step to the boundary, μ there."""
                _rhs(*csr, kind, *sides, r_l, r_u, r_e, inv_delta, r_d, *targets, rhs)
                dx, _ = lapack.dpbtrs(factor, rhs, lower=1)
                return (dx, *_recover(*csr, kind, dx, *sides, r_l, r_u, r_e, inv_delta, *targets, into))

            _targets(kind, *sides, affine, 0.0, False, *targets)
            _, _, mu_aff = direction(affine)
            sigma = (mu_aff / max(mu, 1e-300)) ** 3
            _targets(kind, *sides, affine, sigma * mu, True, *targets)
            dx, alpha, _ = direction(step)
            _advance(min(1.0, s_.step * alpha), x, dx, state, step)
        return ADMMResult(p.D * x, p.E * (z_u - z_l + y), s_.max_iter, s_.max_iter, False, primal, dual)
