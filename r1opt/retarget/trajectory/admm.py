"""A sparse QP solver for problems banded in the variable order: OSQP's ADMM with a banded Cholesky.

Problem (:class:`SparseQP`)::

    min_x ½ xᵀPx + qᵀx    s.t.   l ≤ A x ≤ u

ADMM (Stellato et al., "OSQP", 2020, Algorithm 1), on the problem scaled by ``x = D x̂`` with
``D = diag(P)^(−1/2)`` and rows ``E`` normalised, with step sizes ``σ`` and ``R = diag(ρ_i)`` (``10³ ρ`` on
equality rows)::

    (P + σI + AᵀRA) x̃ = σ xᵏ − q + Aᵀ(R zᵏ − yᵏ)                     (1) the only linear system
    z̃ = A x̃
    xᵏ⁺¹ = α x̃ + (1 − α) xᵏ
    zᵏ⁺¹ = Π_[l,u](α z̃ + (1 − α) zᵏ + R⁻¹ yᵏ)
    yᵏ⁺¹ = yᵏ + R (α z̃ + (1 − α) zᵏ − zᵏ⁺¹)

stopping on ``‖Ax − z‖∞ ≤ ε_prim`` (an absolute bound on every row's violation, which the caller's
limit margins absorb) and ``‖Px + q + Aᵀy‖∞ ≤ ε_abs + ε_rel max(‖Px‖∞, ‖Aᵀy‖∞, ‖q‖∞)`` (unscaled). ``ρ`` adapts every
``adaptive_rho_interval`` iterations to the ratio of the normalised residuals (OSQP's rule), and the
system matrix is refactored only when ρ changes by more than ``adaptive_rho_tolerance``×.

Where the structure pays: when every row of ``P`` and ``A`` only couples variables within ``b`` positions
of each other (a trajectory in time-major order: ``b ≈ 2–3 × 21``), the matrix of (1) is banded with
half-bandwidth ``b`` and is factorised by LAPACK's banded Cholesky (``pbtrf``, ``O(n b²)``) and solved in
``O(n b)`` (``pbtrs``), against ``O(n b²)``-plus-fill for a general sparse LDLᵀ. Warm starts pass the
previous ``(x, y)`` (a window's overlap, a Gauss–Newton iteration's predecessor).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numba import njit
from scipy.linalg import lapack


@dataclass(frozen=True)
class SparseQP:
    """``min ½ xᵀPx + qᵀx + Σᵢ ρᵢ max(0, lᵢ − aᵢᵀx, aᵢᵀx − uᵢ)  s.t.  l ≤ Ax ≤ u`` on the rows with ``ρᵢ = 0``;
    ``P`` symmetric (both triangles stored), ±inf bounds allowed. Rows with a ``penalty`` ``ρᵢ > 0`` are
    *elastic* (an exact L1 penalty, Nocedal & Wright §17.2): the problem is feasible whatever they ask, and a row
    that can be met is met exactly where ``ρᵢ`` exceeds its multiplier (inequality rows only)."""

    P: sp.csc_matrix
    q: np.ndarray
    A: sp.spmatrix  # CSR (the stage's window_qp) or CSC
    lower: np.ndarray  # l
    upper: np.ndarray  # u
    penalty: np.ndarray | None = None  # (m,) ρ ≥ 0 per row, 0: hard; None: every row hard

    @property
    def n(self) -> int:
        return self.q.shape[0]

    @property
    def elastic(self) -> np.ndarray:
        """(m,) bool: the rows with a penalty."""
        return np.zeros(len(self.lower), dtype=bool) if self.penalty is None else self.penalty > 0

    def excess(self, x: np.ndarray) -> np.ndarray:
        """(m,) ``max(l − Ax, Ax − u, 0)`` per row at ``x``."""
        Ax = self.A @ x
        return np.maximum(np.maximum(self.lower - Ax, Ax - self.upper), 0.0)

    def violation(self, x: np.ndarray) -> float:
        """``max(l − Ax, Ax − u, 0)`` (∞-norm) over the hard rows at ``x``."""
        return float(np.max(self.excess(x)[~self.elastic], initial=0.0))

    def objective(self, x: np.ndarray) -> float:
        """``½ xᵀPx + qᵀx`` plus the elastic rows' penalties."""
        penalty = 0.0 if self.penalty is None else float(self.penalty[self.elastic] @ self.excess(x)[self.elastic])
        return float(0.5 * x @ (self.P @ x) + self.q @ x) + penalty

    def shifted(self, x0: np.ndarray) -> "SparseQP":
        """The same problem in ``δ = x − x0``: ``q + P x0`` and ``l − A x0 ≤ A δ ≤ u − A x0``."""
        Ax0 = self.A @ x0
        return SparseQP(self.P, self.q + self.P @ x0, self.A, self.lower - Ax0, self.upper - Ax0, self.penalty)

    def with_slacks(self) -> "SparseQP":
        """The same problem with explicit slacks and hard rows only, in ``[x; v]`` (for solvers without elastic
        rows, the qpsolvers references): each finite side of an elastic row gets a ``v ≥ 0`` of cost ``ρᵢ``,
        ``aᵢᵀx + v ≥ lᵢ`` and ``aᵢᵀx − v ≤ uᵢ``; ``x`` is the first ``n`` entries of its solution."""
        elastic = self.elastic
        if not elastic.any():
            return self
        A = self.A.tocsr()
        sides = [(np.flatnonzero(elastic & np.isfinite(bound)), sign) for bound, sign in
                 ((self.lower, 1.0), (self.upper, -1.0))]
        k = sum(len(rows) for rows, _ in sides)
        hard = np.flatnonzero(~elastic)
        blocks, lower, upper, start = [sp.hstack([A[hard], sp.csr_matrix((len(hard), k))])], [self.lower[hard]], \
            [self.upper[hard]], 0
        for rows, sign in sides:
            slack = sp.csr_matrix((np.full(len(rows), sign), (np.arange(len(rows)), start + np.arange(len(rows)))),
                                  shape=(len(rows), k))
            blocks.append(sp.hstack([A[rows], slack]))
            lower.append(self.lower[rows] if sign > 0 else np.full(len(rows), -np.inf))
            upper.append(self.upper[rows] if sign < 0 else np.full(len(rows), np.inf))
            start += len(rows)
        blocks.append(sp.hstack([sp.csr_matrix((k, self.n)), sp.identity(k, format="csr")]))
        lower.append(np.zeros(k))
        upper.append(np.full(k, np.inf))
        cost = np.concatenate([self.penalty[rows] for rows, _ in sides])
        return SparseQP(sp.block_diag([self.P, sp.csc_matrix((k, k))], format="csc"), np.r_[self.q, cost],
                        sp.vstack(blocks, format="csc"), np.concatenate(lower), np.concatenate(upper))


@dataclass(frozen=True)
class ADMMSettings:
    """OSQP's parameters; ``ρ``, the tolerances and the scaling chosen on the trajectory QP (its Ruiz
    equilibration needed 1.5–3× the iterations there)."""

    rho: float = 1.0
    sigma: float = 1e-6
    alpha: float = 1.6
    eps_primal: float = 1e-2
    eps_abs: float = 1e-4
    eps_rel: float = 1e-3
    max_iter: int = 4000
    check_interval: int = 5
    adaptive_rho_interval: int = 25
    adaptive_rho_tolerance: float = 5.0
    scaling: bool = True  # Jacobi scaling of the variables and unit rows (:meth:`_Scaling.jacobi`)
    polish: bool = True  # try the exact solution on the active set (:meth:`BandedADMM._polish`) ...
    polish_primal: float = 0.1  # ... once the primal residual is below this
    polish_interval: int = 50  # iterations between attempts
    polish_rho: float = 1e6
    polish_delta: float = 1e-9
    polish_refinements: int = 4
    polish_rounds: int = 4  # active-set corrections per attempt (8: 2x the time on 01_03, same error)
    polish_tolerance: float = 1e-6  # scaled rows


@dataclass(frozen=True)
class ADMMResult:
    """Primal ``x``, dual ``y`` (of ``l ≤ Ax ≤ u``), iterations, factorisations and whether it converged."""

    x: np.ndarray
    y: np.ndarray
    iterations: int
    factorizations: int
    converged: bool
    primal_residual: float
    dual_residual: float


def bandwidth(matrix: sp.spmatrix) -> int:
    """Half-bandwidth ``max |i − j|`` over the stored entries of a square sparse matrix."""
    coo = matrix.tocoo()
    return int(np.max(np.abs(coo.row - coo.col), initial=0))


@njit(cache=True, nogil=True)
def _pack_lower(indptr, indices, data, scale, band):
    """``band[i − j, j] += s_i K_ij s_j`` for the stored entries ``i ≥ j`` of a CSC ``K`` (duplicates summed)."""
    for j in range(len(indptr) - 1):
        for k in range(indptr[j], indptr[j + 1]):
            i = indices[k]
            if i >= j:
                band[i - j, j] += scale[i] * data[k] * scale[j]


def band_of(matrix: sp.spmatrix, kd: int | None = None, scale: np.ndarray | None = None) -> np.ndarray:
    """(kd + 1, n) LAPACK lower band storage (Fortran order, ``band[i − j, j] = K_ij``) of a symmetric sparse
    matrix of half-bandwidth ≤ ``kd`` (default: its own), or of ``diag(scale) K diag(scale)``."""
    K = sp.csc_matrix(matrix)
    kd = bandwidth(K) if kd is None else kd
    band = np.zeros((kd + 1, K.shape[0]), order="F")
    _pack_lower(K.indptr, K.indices, K.data.astype(float), np.ones(K.shape[0]) if scale is None else scale, band)
    return band


class BandedCholesky:
    """``K = L Lᵀ`` of a symmetric positive definite sparse ``K`` stored as LAPACK's lower band (``pbtrf``)."""

    def __init__(self, K: sp.spmatrix):
        self.factor, info = lapack.dpbtrf(band_of(K), lower=1, overwrite_ab=1)
        if info != 0:
            raise np.linalg.LinAlgError(f"banded Cholesky: matrix not positive definite (pbtrf info {info})")

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        x, info = lapack.dpbtrs(self.factor, rhs, lower=1)
        if info != 0:
            raise np.linalg.LinAlgError(f"banded Cholesky solve failed (pbtrs info {info})")
        return x


@dataclass(frozen=True)
class _Scaling:
    """Diagonal scaling: ``P̂ = c D P D``, ``q̂ = c D q``, ``Â = E A D``, ``l̂ = E l``, ``û = E u``."""

    D: np.ndarray
    E: np.ndarray
    c: float

    @classmethod
    def jacobi(cls, qp: SparseQP) -> "_Scaling":
        """``D = diag(P)^(−1/2)``, then every row of ``A D`` to unit ∞-norm; no cost scaling."""
        D = 1.0 / np.sqrt(np.clip(qp.P.diagonal(), 1e-8, None))
        row = abs(qp.A @ sp.diags(D)).max(axis=1).toarray().ravel()
        return cls(D, 1.0 / np.clip(row, 1e-8, None), 1.0)


class BandedADMM:
    """OSQP's ADMM (module docstring) with the linear system factorised as a band (:class:`BandedCholesky`)."""

    def __init__(self, settings: ADMMSettings | None = None):
        self.settings = settings or ADMMSettings()

    def solve(self, qp: SparseQP, x0: np.ndarray | None = None, y0: np.ndarray | None = None) -> ADMMResult:
        if qp.elastic.any():
            raise ValueError("banded_admm takes hard rows only: elastic rows (a penalty > 0: [retarget.trajectory] "
                             "balance_penalty, effort_penalty) need banded_ipm or a qpsolvers backend")
        s = self.settings
        scale = _Scaling.jacobi(qp) if s.scaling else _Scaling(np.ones(qp.n), np.ones(qp.A.shape[0]), 1.0)
        D, E, c = scale.D, scale.E, scale.c
        P = (c * (sp.diags(D) @ qp.P @ sp.diags(D))).tocsc()
        A = (sp.diags(E) @ qp.A @ sp.diags(D)).tocsc()
        AT = A.T.tocsc()
        q, lo, up = c * D * qp.q, E * qp.lower, E * qp.upper
        equality = (up - lo) < 1e-9 * np.maximum(1.0, np.abs(lo))
        x = np.zeros(qp.n) if x0 is None else x0 / D
        z = np.clip(A @ x, lo, up)
        y = np.zeros(A.shape[0]) if y0 is None else y0 * c / E
        rho = s.rho
        rho_vec, factor = self._factor(P, A, rho, equality)
        factorizations, primal, dual = 1, np.inf, np.inf
        k, next_polish, A_rows = 0, 0, A.tocsr()
        for k in range(1, s.max_iter + 1):
            x_tilde = factor.solve(s.sigma * x - q + AT @ (rho_vec * z - y))
            z_tilde = A @ x_tilde
            x = s.alpha * x_tilde + (1.0 - s.alpha) * x
            z_relaxed = s.alpha * z_tilde + (1.0 - s.alpha) * z
            z_next = np.clip(z_relaxed + y / rho_vec, lo, up)
            y = y + rho_vec * (z_relaxed - z_next)
            z = z_next
            if k % s.check_interval and k != s.max_iter:
                continue
            done, primal, dual, ratio = self._residuals(P, A, AT, q, x, y, z, scale)
            if s.polish and not done and primal <= s.polish_primal and k >= next_polish:
                polished = self._polish(P, A_rows, q, lo, up, x, y, z)
                factorizations += s.polish_rounds
                if polished is not None:
                    return ADMMResult(D * polished[0], E * polished[1] / c, k, factorizations, True, 0.0, 0.0)
                next_polish = k + s.polish_interval
            if done:
                return ADMMResult(D * x, E * y / c, k, factorizations, True, primal, dual)
            if k % s.adaptive_rho_interval == 0:
                new_rho = float(np.clip(rho * np.sqrt(ratio), 1e-6, 1e6))
                if new_rho > rho * s.adaptive_rho_tolerance or new_rho < rho / s.adaptive_rho_tolerance:
                    rho = new_rho
                    rho_vec, factor = self._factor(P, A, rho, equality)
                    factorizations += 1
        return ADMMResult(D * x, E * y / c, k, factorizations, False, primal, dual)

    def _polish(self, P, A, q, lo, up, x, y, z) -> tuple[np.ndarray, np.ndarray] | None:
        """The exact solution on ADMM's active set, corrected by a few primal–dual active-set rounds, or
        None where they do not settle (OSQP's polishing, with rounds).

        Rows at their lower bound (``z − l < −y``) or upper bound (``u − z < y``) become equalities
        ``A_a x = b``, solved by the method of multipliers on the banded ``P + δI + ρ_p A_aᵀA_a``::

            x = (P + δI + ρ_p A_aᵀA_a)⁻¹ (−q − A_aᵀλ + ρ_p A_aᵀ b),    λ ← λ + ρ_p (A_a x − b)

        Then rows that ``x`` violates join the set at the bound they cross and rows whose multiplier has
        the wrong sign leave it; when no row moves, every row holds and every multiplier has its bound's
        sign (``polish_tolerance``): the KKT conditions hold and ``x`` is optimal."""
        s, tol = self.settings, self.settings.polish_tolerance
        lower, upper = z - lo < -y, up - z < y
        multiplier = y.copy()
        for _ in range(s.polish_rounds):
            active = lower | upper
            rows, b = A[active], np.where(lower, lo, up)[active]
            K = P + s.polish_delta * sp.identity(P.shape[0], format="csc") + s.polish_rho * (rows.T @ rows)
            try:
                factor = BandedCholesky(K)
            except np.linalg.LinAlgError:
                return None
            lam, x = multiplier[active], x
            for _ in range(s.polish_refinements):
                x = factor.solve(-q - rows.T @ lam + s.polish_rho * (rows.T @ b))
                lam = lam + s.polish_rho * (rows @ x - b)
            multiplier = np.zeros_like(y)
            multiplier[active] = lam
            Ax = A @ x
            wrong = (lower & ~upper & (multiplier > tol)) | (upper & ~lower & (multiplier < -tol))
            below, above = ~active & (Ax < lo - tol), ~active & (Ax > up + tol)
            if not (wrong.any() or below.any() or above.any()):
                return (x, multiplier) if np.isfinite(x).all() else None
            lower, upper = (lower & ~wrong) | below, (upper & ~wrong) | above
        return None

    def _factor(self, P, A, rho: float, equality: np.ndarray) -> tuple[np.ndarray, BandedCholesky]:
        rho_vec = np.where(equality, 1e3 * rho, rho)
        K = P + self.settings.sigma * sp.identity(P.shape[0], format="csc") + A.T @ sp.diags(rho_vec) @ A
        return rho_vec, BandedCholesky(K)

    def _residuals(self, P, A, AT, q, x, y, z, scale: _Scaling) -> tuple[bool, float, float, float]:
        """Unscaled residuals, the stopping test and ``ratio`` for OSQP's ρ update."""
        s, D, E, c = self.settings, scale.D, scale.E, scale.c
        Ax, Px, ATy = A @ x, P @ x, AT @ y
        primal = float(np.max(np.abs((Ax - z) / E), initial=0.0))
        dual = float(np.max(np.abs((Px + q + ATy) / D), initial=0.0)) / c
        dual_n = max(np.max(np.abs(Px / D), initial=0.0), np.max(np.abs(ATy / D), initial=0.0),
                     np.max(np.abs(q / D), initial=0.0)) / c
        done = primal <= s.eps_primal and dual <= s.eps_abs + s.eps_rel * dual_n
        # scaled quantities for the ρ rule (OSQP computes it on the scaled problem)
        def norm(*vectors: np.ndarray) -> float:
            return max(max(float(np.max(np.abs(v), initial=0.0)) for v in vectors), 1e-30)
        p_scaled = norm(Ax - z) / norm(Ax, z)
        d_scaled = norm(Px + q + ATy) / norm(Px, ATy, q)
        return done, primal, dual, float(p_scaled / max(d_scaled, 1e-30))
