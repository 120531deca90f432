"""A primal–dual interior-point method for QPs banded in the variable order (Mehrotra's predictor–corrector).

Problem (:class:`~r1opt.retarget.trajectory.admm.SparseQP`): ``min ½ xᵀPx + qᵀx  s.t.  l ≤ Ax ≤ u``. Rows with
``l < u`` get slacks ``s_l = Ax − l ≥ 0`` / ``s_u = u − Ax ≥ 0`` (finite sides only) and multipliers
``z_l, z_u ≥ 0``; rows with ``l = u`` a multiplier ``y``. One Newton step of the perturbed KKT conditions
(``s ∘ z = σμ``) reduces to one banded system (Nocedal & Wright, *Numerical Optimization*, §16.6)::

    (P + Aᵀ W A + A_Eᵀ A_E / δ) Δx = −r_d − Aᵀ c − A_Eᵀ r_E / δ,     W = z_l / s_l + z_u / s_u

with ``r_d = Px + q + Aᵀ(z_u − z_l) + A_Eᵀ y``, ``r_E = A_E x − b`` and ``c`` the complementarity and primal
residual terms; ``δ`` regularises the equality rows (the residual ``r_E`` is recomputed exactly every
iteration, so ``x`` still converges to ``A_E x = b``). ``Aᵀ W A`` is added into LAPACK's lower band storage
by a compiled kernel (:func:`add_gram_band`) and factorised by ``pbtrf`` (``O(n b²)``). Where ADMM
(:mod:`~r1opt.retarget.trajectory.admm`) needs hundreds of iterations — the balance rows' long active stretches
— this takes 15–30 factorisations, whatever the conditioning.

Stopping: every row within ``eps_primal`` of its bounds, ``‖r_d‖∞ ≤ eps_abs + eps_rel max(‖Px‖∞, ‖q‖∞)`` and the
mean complementarity ``μ ≤ eps_abs``, on the problem scaled as ours (Jacobi variables, unit rows). Unsolved: after
``max_iter`` iterations, or from iteration ``stall_after`` on where the largest violation is still above one limit
(``stall_violation``) and less than halved over the last ``stall_window`` iterations — an infeasible QP (the balance
rows of a bend the body cannot balance: stuck at 10–20 limits) rather than a slow one (the trajectory stage's
converged QPs had a violation below 1 or falling ≥ 3x per 6 iterations by iteration 12: demo, 01_03, 05_06, bend).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numba import njit
from scipy.linalg import lapack

from r1opt.retarget.trajectory.admm import ADMMResult, SparseQP, _Scaling, bandwidth


@njit(cache=True, nogil=True)
def add_gram_band(indptr, indices, data, weights, band):
    """``band += lower band of Aᵀ diag(w) A`` (in place; ``band[i − j, j]`` holds entry ``(i, j)``, ``i ≥ j``) for a
    CSR ``A`` with sorted column indices: per row, the outer product of its few nonzeros."""
    for row in range(len(indptr) - 1):
        w = weights[row]
        if w == 0.0:
            continue
        start, stop = indptr[row], indptr[row + 1]
        for a in range(start, stop):
            i, value = indices[a], w * data[a]
            for b in range(start, a + 1):
                band[i - indices[b], indices[b]] += value * data[b]


def row_span(A: sp.csr_matrix) -> int:
    """Largest ``max col − min col`` over the rows of a CSR matrix with sorted indices: ``AᵀA``'s half-bandwidth."""
    filled = np.diff(A.indptr) > 0
    if not filled.any():
        return 0
    return int(np.max(A.indices[A.indptr[1:][filled] - 1] - A.indices[A.indptr[:-1][filled]]))


def band_of(matrix: sp.spmatrix, kd: int) -> np.ndarray:
    """(kd + 1, n) LAPACK lower band storage of a symmetric sparse matrix of half-bandwidth ≤ ``kd``."""
    lower = sp.tril(matrix).tocoo()
    band = np.zeros((kd + 1, matrix.shape[0]), order="F")
    np.add.at(band, (lower.row - lower.col, lower.col), lower.data)
    return band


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


class BandedInteriorPoint:
    """Mehrotra's predictor–corrector on the banded normal equations (module docstring)."""

    def __init__(self, settings: IPMSettings | None = None):
        self.settings = settings or IPMSettings()

    def solve(self, qp: SparseQP, x0: None = None, y0: np.ndarray | None = None) -> ADMMResult:
        """From ``x = 0`` (interior-point methods gain little from warm starts: ``x0``, ``y0`` are ignored)."""
        s_ = self.settings
        scale = _Scaling.jacobi(qp)
        D, E = scale.D, scale.E
        P = (sp.diags(D) @ qp.P @ sp.diags(D)).tocsc()
        A = (sp.diags(E) @ qp.A @ sp.diags(D)).tocsr()
        A.sort_indices()
        q, lo, up = D * qp.q, E * qp.lower, E * qp.upper
        equality = (up - lo) < 1e-9 * np.maximum(1.0, np.abs(lo))
        has_lo, has_up = np.isfinite(lo) & ~equality, np.isfinite(up) & ~equality
        lo_f, up_f, b = np.where(has_lo, lo, 0.0), np.where(has_up, up, 0.0), np.where(equality, lo, 0.0)
        kd = max(bandwidth(P), row_span(A))
        P_band = band_of(P, kd)
        AT = A.T.tocsr()
        n, m = qp.n, A.shape[0]
        x = np.zeros(n)
        Ax = A @ x
        s_l = np.where(has_lo, np.maximum(Ax - lo_f, 1.0), 1.0)
        s_u = np.where(has_up, np.maximum(up_f - Ax, 1.0), 1.0)
        z_l, z_u, y = has_lo.astype(float), has_up.astype(float), np.zeros(m)
        inv_delta = np.where(equality, 1.0 / s_.delta, 0.0)
        count = max(int(has_lo.sum() + has_up.sum()), 1)
        primal = dual = np.inf
        history = []  # the largest violation per iteration
        for k in range(1, s_.max_iter + 1):
            Ax, Px = A @ x, P @ x
            r_l = np.where(has_lo, Ax - lo_f - s_l, 0.0)
            r_u = np.where(has_up, up_f - Ax - s_u, 0.0)
            r_e = np.where(equality, Ax - b, 0.0)
            r_d = Px + q + AT @ (z_u - z_l + y)
            mu = float((np.sum(s_l * z_l * has_lo) + np.sum(s_u * z_u * has_up)) / count)
            violation = np.maximum(np.where(has_lo, lo_f - Ax, 0.0), np.where(has_up, Ax - up_f, 0.0))
            primal = float(np.max(np.maximum(violation, np.abs(r_e)) / E, initial=0.0))
            dual = float(np.max(np.abs(r_d / D), initial=0.0))
            dual_n = max(np.max(np.abs(Px / D), initial=0.0), np.max(np.abs(q / D), initial=0.0))
            if primal <= s_.eps_primal and dual <= s_.eps_abs + s_.eps_rel * dual_n and mu <= s_.eps_abs:
                return ADMMResult(D * x, E * (z_u - z_l + y), k, k - 1, True, primal, dual)
            history.append(primal)
            if k >= s_.stall_after and primal > max(s_.stall_violation, 0.5 * history[-1 - s_.stall_window]):
                return ADMMResult(D * x, E * (z_u - z_l + y), k, k - 1, False, primal, dual)
            W = np.where(has_lo, z_l / s_l, 0.0) + np.where(has_up, z_u / s_u, 0.0) + inv_delta
            band = P_band.copy(order="F")
            add_gram_band(A.indptr, A.indices, A.data, W, band)
            factor, info = lapack.dpbtrf(band, lower=1, overwrite_ab=1)
            if info != 0:
                break

            def direction(c_l: np.ndarray, c_u: np.ndarray):
                """Δ of (x, s_l, s_u, z_l, z_u, y) for complementarity targets ``s z = −c`` (per side)."""
                c = (np.where(has_up, (c_u - z_u * r_u) / s_u, 0.0) + np.where(has_lo, (-c_l + z_l * r_l) / s_l, 0.0)
                     + inv_delta * r_e)
                dx, _ = lapack.dpbtrs(factor, -r_d - AT @ c, lower=1)
                Adx = A @ dx
                ds_l, ds_u = np.where(has_lo, Adx + r_l, 0.0), np.where(has_up, -Adx + r_u, 0.0)
                dz_l = np.where(has_lo, (c_l - z_l * ds_l) / s_l, 0.0)
                dz_u = np.where(has_up, (c_u - z_u * ds_u) / s_u, 0.0)
                dy = inv_delta * (Adx + r_e)
                return dx, ds_l, ds_u, dz_l, dz_u, dy

            affine = direction(-s_l * z_l * has_lo, -s_u * z_u * has_up)
            alpha = self._step_length(s_l, s_u, z_l, z_u, affine, has_lo, has_up, 1.0)
            mu_aff = float((np.sum((s_l + alpha * affine[1]) * (z_l + alpha * affine[3]) * has_lo)
                            + np.sum((s_u + alpha * affine[2]) * (z_u + alpha * affine[4]) * has_up)) / count)
            sigma = (mu_aff / max(mu, 1e-300)) ** 3
            c_l = np.where(has_lo, -s_l * z_l - affine[1] * affine[3] + sigma * mu, 0.0)
            c_u = np.where(has_up, -s_u * z_u - affine[2] * affine[4] + sigma * mu, 0.0)
            step = direction(c_l, c_u)
            alpha = self._step_length(s_l, s_u, z_l, z_u, step, has_lo, has_up, s_.step)
            x = x + alpha * step[0]
            s_l, s_u = s_l + alpha * step[1], s_u + alpha * step[2]
            z_l, z_u, y = z_l + alpha * step[3], z_u + alpha * step[4], y + alpha * step[5]
        return ADMMResult(D * x, E * (z_u - z_l + y), s_.max_iter, s_.max_iter, False, primal, dual)

    @staticmethod
    def _step_length(s_l, s_u, z_l, z_u, step, has_lo, has_up, fraction: float) -> float:
        """Largest ``α ≤ 1`` (times ``fraction``) keeping every slack and multiplier positive."""
        alpha = 1.0
        for value, delta, mask in ((s_l, step[1], has_lo), (s_u, step[2], has_up), (z_l, step[3], has_lo),
                                   (z_u, step[4], has_up)):
            shrinking = mask & (delta < 0.0)
            if shrinking.any():
                alpha = min(alpha, float(np.min(-value[shrinking] / delta[shrinking])))
        return min(1.0, fraction * alpha)
