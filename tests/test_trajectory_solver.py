"""The trajectory QP's own solvers: the banded Cholesky against a dense solve, the compiled band assembly against
SciPy's, and the banded ADMM and interior-point method against the sparse qpsolvers backends (osqp, clarabel,
piqp, highs) on a small trajectory QP of the stage's shape."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.linalg import lapack

from r1opt.retarget.trajectory import (
    SPARSE_BACKENDS,
    ADMMSettings,
    BandedADMM,
    BandedCholesky,
    SparseQP,
    TrajectorySolver,
    solve_with_qpsolvers,
)
from r1opt.retarget.trajectory.admm import band_of
from r1opt.retarget.trajectory.ipm import (
    ELASTIC,
    EQUAL,
    LOWER,
    UPPER,
    BandedInteriorPoint,
    IPMSettings,
    _recover,
    _residuals,
    _rhs,
    _Scaled,
    _start,
    _system,
    _targets,
    add_gram_band,
    row_span,
)
from r1opt.retarget.trajectory.problem import NV, RobotLimits, Smoothing, WindowData, base_twist, window_qp

SEEDS = st.integers(0, 2**32 - 1)
H = 1.0 / 30.0


def _limits() -> RobotLimits:
    lower, upper = np.full(NV, -np.inf), np.full(NV, np.inf)
    lower[3:], upper[3:] = -1.0, 1.0
    velocity, acceleration = np.full(NV, np.inf), np.full(NV, np.inf)
    velocity[3:], acceleration[3:] = 2.0, 30.0
    return RobotLimits(lower, upper, velocity, acceleration, np.array([1.0, 0.8, 1.5]), np.array([1.5, 1.5, 3.0]))


def _window(rng: np.random.Generator, frames: int, fixed: int = 0, jumps: int = 3) -> WindowData:
    """A window whose tasks are random rows around a reference too fast for the limits, with ``jumps``
    one-frame jumps of up to 1 rad (a branch switch of the per-frame IK)."""
    rows = 12
    steps = rng.normal(0.0, 0.06, (frames, NV))
    steps[rng.integers(0, frames, jumps), rng.integers(0, NV, jumps)] += rng.uniform(-1.0, 1.0, jumps)
    reference = np.cumsum(steps, axis=0)
    reference[:, 3:] = np.clip(reference[:, 3:], -1.2, 1.2)
    jacobian = rng.normal(size=(frames, rows, NV))
    error = rng.normal(0.0, 0.05, (frames, rows))
    start = np.clip(reference[0], -0.9, 0.9)  # at rest within the limits, as a previous window leaves it
    return WindowData(reference, error, jacobian, rng.uniform(1.0, 100.0, rows), reference, np.tile(start, (fixed, 1)))


def _smoothing(frames: int) -> Smoothing:
    return Smoothing(np.full((frames, NV), 0.5), 1.0, np.full(NV, 1e-4), np.full(NV, 1e-8))


@settings(max_examples=20, deadline=None)
@given(SEEDS, st.integers(20, 200), st.integers(1, 30))
def test_banded_cholesky_solves_like_dense(seed, n, band):
    rng = np.random.default_rng(seed)
    M = sp.random(n, n, density=0.3, random_state=rng, format="csr")
    M = sp.triu(sp.tril(M, band), -band)
    K = (M @ M.T + sp.identity(n)).toarray()
    b = rng.normal(size=n)
    np.testing.assert_allclose(BandedCholesky(sp.csr_matrix(K)).solve(b), np.linalg.solve(K, b), rtol=1e-8, atol=1e-10)


def test_banded_cholesky_refuses_an_indefinite_matrix():
    with pytest.raises(np.linalg.LinAlgError, match="not positive definite"):
        BandedCholesky(sp.diags([1.0, -1.0, 1.0]).tocsr())


@pytest.mark.parametrize("backend", SPARSE_BACKENDS)
def test_sparse_backends_agree_with_ours(backend):
    """Same small window QP (12 frames, limits binding): the same minimiser up to the solvers' tolerances."""
    rng = np.random.default_rng(3)
    data = _window(rng, 12, fixed=3)
    qp = window_qp(data, _smoothing(12), _limits(), H, 0.05)
    ours = BandedADMM(ADMMSettings(eps_primal=1e-7, eps_abs=1e-7, eps_rel=1e-7, max_iter=200000)).solve(qp)
    theirs = solve_with_qpsolvers(qp, backend, 1e-9)
    assert ours.converged and theirs.ok
    assert qp.violation(ours.x) < 1e-5 and qp.violation(theirs.x) < 1e-5
    assert abs(qp.objective(ours.x) - qp.objective(theirs.x)) <= 1e-5 * max(1.0, abs(qp.objective(theirs.x)))
    np.testing.assert_allclose(ours.x, theirs.x, atol=1e-3)
    rows = qp.A @ theirs.x
    active = (np.abs(rows - qp.upper) < 1e-6) | (np.abs(rows - qp.lower) < 1e-6)
    assert active.sum() > 3 * NV  # the fixed frames and some limits bind: a test of the constrained solve


@settings(max_examples=10, deadline=None)
@given(SEEDS, st.integers(5, 80), st.integers(1, 12))
def test_gram_band_is_the_band_of_the_weighted_gram_matrix(seed, n, width):
    """``P + Aᵀ diag(w) A`` in LAPACK's lower band storage, assembled row by row, equals SciPy's product: scattered
    rows, and runs of 1–5 rows on the same consecutive columns (dense triangles, added up to three at once)."""
    rng = np.random.default_rng(seed)
    rows = []
    for _ in range(3 * n):  # rows touching ``width`` consecutive columns at most, as the window QP's do
        start = int(rng.integers(0, n))
        dense = rng.random() < 0.5
        cols = np.arange(start, min(start + width, n)) if dense else np.unique(rng.integers(start, min(start + width,
                                                                                                     n), 4))
        for _ in range(int(rng.integers(1, 6)) if dense else 1):
            rows.append(sp.csr_matrix((rng.normal(size=len(cols)), (np.zeros(len(cols), int), cols)), shape=(1, n)))
    A = sp.vstack(rows, format="csr")
    A.sort_indices()
    M = sp.random(n, n, density=0.2, random_state=rng, format="csr")
    P = sp.triu(sp.tril(M @ M.T, 2), -2)
    weights = rng.uniform(0.0, 2.0, A.shape[0])
    kd = max(row_span(A), 2)
    band = band_of(P, kd)
    add_gram_band(A.indptr, A.indices, A.data, weights, band)
    np.testing.assert_allclose(band, band_of(P + A.T @ sp.diags(weights) @ A, kd), atol=1e-12)


@pytest.mark.parametrize("backend", SPARSE_BACKENDS)
def test_interior_point_agrees_with_the_backends(backend):
    """Our interior-point method on the window QP of :func:`test_sparse_backends_agree_with_ours`."""
    rng = np.random.default_rng(3)
    qp = window_qp(_window(rng, 12, fixed=3), _smoothing(12), _limits(), H, 0.05)
    assert np.count_nonzero(qp.lower == qp.upper) == 3 * NV  # the fixed frames: equality rows
    ours = BandedInteriorPoint(IPMSettings(eps_primal=1e-8, eps_abs=1e-8, eps_rel=1e-8)).solve(qp)
    theirs = solve_with_qpsolvers(qp, backend, 1e-9)
    assert ours.converged and theirs.ok and ours.iterations < 40
    assert qp.violation(ours.x) < 1e-6
    assert abs(qp.objective(ours.x) - qp.objective(theirs.x)) <= 1e-5 * max(1.0, abs(qp.objective(theirs.x)))
    np.testing.assert_allclose(ours.x, theirs.x, atol=1e-3)


@settings(max_examples=15, deadline=None)
@given(SEEDS, st.integers(8, 60), st.integers(0, 4))
def test_admm_output_meets_the_limits(seed, frames, jumps):
    """Ours (our interior point where it does not settle) at the stage's tolerances, relinearised as the stage's
    Gauss–Newton does (two linearisations, more
    while the exact twist breaks its bounds, at most four) the output is within every limit: the margin
    (5 %) covers the solver's tolerance (1 %) and the yaw linearisation."""
    rng = np.random.default_rng(seed)
    data, limits = _window(rng, frames, jumps=jumps), _limits()
    q, solver = data.q_lin, TrajectorySolver("banded_admm", ADMMSettings(), fallback="banded_ipm")
    for iteration in range(4):
        data = WindowData(q, data.error, data.jacobian, data.weights, data.anchor, data.fixed)
        qp = window_qp(data, _smoothing(frames), limits, H, 0.05, 0.05 if iteration > 0 else None)
        result = solver.solve(qp, q.ravel())
        assert result.ok
        q = result.x.reshape(frames, NV)
        twist = base_twist(q, H)
        if iteration >= 1 and np.all(np.abs(np.diff(twist, axis=0)) <= limits.twist_rate * H):
            break
    body = slice(3, None)
    assert np.all(q[:, body] >= limits.lower[body]) and np.all(q[:, body] <= limits.upper[body])
    assert np.all(np.abs(np.diff(q[:, body], axis=0)) <= limits.velocity[body] * H)
    assert np.all(np.abs(np.diff(q[:, body], 2, axis=0)) <= limits.acceleration[body] * H * H)
    twist = base_twist(q, H)
    assert np.all(np.abs(twist) <= limits.twist)  # exact twist: the yaw linearisation stays within the margin
    assert np.all(np.abs(np.diff(twist, axis=0)) <= limits.twist_rate * H)


def test_interior_point_gives_up_early_on_an_infeasible_qp():
    """A window QP with one joint also held above its upper position limit (the balance rows of a bend the body
    cannot balance): reported unsolved by the stall rule, long before the iteration cap; the same QP without that
    row converges."""
    rng = np.random.default_rng(3)
    qp = window_qp(_window(rng, 12, fixed=3), _smoothing(12), _limits(), H, 0.05)
    column = 8 * NV + 5  # a body joint of a free frame, |q| ≤ 1
    row = sp.csc_matrix(([1.0], ([0], [column])), shape=(1, qp.n))
    A = sp.vstack([qp.A, row], format="csc")
    infeasible = SparseQP(qp.P, qp.q, A, np.r_[qp.lower, 1.5], np.r_[qp.upper, np.inf])
    settings = IPMSettings(max_iter=60)
    stuck = BandedInteriorPoint(settings).solve(infeasible)
    assert not stuck.converged and stuck.primal_residual > settings.stall_violation
    assert settings.stall_after <= stuck.iterations < settings.max_iter
    assert BandedInteriorPoint(settings).solve(qp).converged


def test_a_backend_that_raises_is_a_failed_solve(monkeypatch):
    """A qpsolvers backend that raises on a window (as clarabel or osqp can on a degenerate QP) counts as one
    failed solve for the stage to handle, instead of ending the clip."""
    import qpsolvers

    def raises(*args, **kwargs):
        raise ValueError("the solver gave up")

    monkeypatch.setattr(qpsolvers, "solve_problem", raises)
    qp = window_qp(_window(np.random.default_rng(3), 12, fixed=3), _smoothing(12), _limits(), H, 0.05)
    solution = solve_with_qpsolvers(qp, "clarabel", 1e-9)
    assert not solution.ok and solution.x.shape == (qp.n,)


def _banded_qp(rng: np.random.Generator, n: int, width: int) -> tuple[SparseQP, np.ndarray]:
    """A random convex QP banded in the variables: rows on ``width`` consecutive columns (dense, as the balance
    rows) or a few scattered ones, two-sided, one-sided and equality rows, all feasible at a random ``x*``."""
    M = sp.random(n, n, density=0.3, random_state=rng, format="csr")
    P = sp.csc_matrix(sp.triu(sp.tril(M @ M.T, width), -width) + 0.1 * sp.identity(n))
    rows, m = [], 3 * n
    for k in range(m):
        start = int(rng.integers(0, n - width + 1))
        cols = np.arange(start, start + width) if k % 3 == 0 else np.unique(rng.integers(start, start + width, 3))
        rows.append(sp.csr_matrix((rng.normal(size=len(cols)), (np.zeros(len(cols), int), cols)), shape=(1, n)))
    A = sp.vstack(rows, format="csc")
    x_star = rng.normal(size=n)
    Ax = A @ x_star
    lower, upper = Ax - rng.uniform(0.0, 1.0, m), Ax + rng.uniform(0.0, 1.0, m)
    kind = rng.choice(4, m, p=[0.4, 0.25, 0.25, 0.1])  # 0: two-sided, 1: lower only, 2: upper only, 3: equality
    upper[kind == 1], lower[kind == 2] = np.inf, -np.inf
    lower[kind == 3] = upper[kind == 3] = Ax[kind == 3]
    return SparseQP(P, rng.normal(size=n) * 10.0, A, lower, upper), kind


def _ours_equal_to(qp: SparseQP, backend: str):
    """Our IPM's solution of ``qp`` at tight tolerances, asserted equal to ``backend``'s (minimiser and objective,
    penalties included) and within the hard rows."""
    ours = BandedInteriorPoint(IPMSettings(eps_primal=1e-8, eps_abs=1e-9, eps_rel=1e-9)).solve(qp)
    theirs = solve_with_qpsolvers(qp, backend, 1e-9)
    assert ours.converged and theirs.ok
    assert qp.violation(ours.x) < 1e-6
    assert abs(qp.objective(ours.x) - qp.objective(theirs.x)) <= 1e-6 * max(1.0, abs(qp.objective(theirs.x)))
    np.testing.assert_allclose(ours.x, theirs.x, atol=1e-4)
    return ours


@pytest.mark.parametrize("backend", ["clarabel", "piqp", "osqp"])
@settings(max_examples=6, deadline=None)
@given(seed=SEEDS, n=st.integers(10, 60), width=st.integers(2, 8))
def test_interior_point_agrees_with_the_backends_on_random_banded_qps(backend, seed, n, width):
    """Random banded QPs with every row kind (equality rows and one-sided rows of either side): the same minimiser
    and objective as the backend's (which reads ``l = −inf`` rows as inequalities, not equalities)."""
    qp, _ = _banded_qp(np.random.default_rng(seed), n, width)
    _ours_equal_to(qp, backend)


def _elastic(rng: np.random.Generator, qp: SparseQP, kind: np.ndarray, infeasible: bool) -> SparseQP:
    """``qp`` with penalties on ~40 % of its inequality rows; with ``infeasible``, a third of them shifted by 5 and
    a copy of one row asking for the opposite side (no point meets them all as hard rows)."""
    m = len(qp.lower)
    penalty = np.where((kind != 3) & (rng.random(m) < 0.4), rng.uniform(0.1, 50.0, m), 0.0)
    lower, upper, A = qp.lower.copy(), qp.upper.copy(), qp.A
    if infeasible:
        shift = np.where((penalty > 0) & (rng.random(m) < 0.3), 5.0, 0.0)
        lower, upper = lower + shift, upper + shift
        row = int(np.flatnonzero((penalty > 0) & np.isfinite(upper))[0])
        A = sp.vstack([A, A[row]], format="csc")  # the same row, above its upper bound by 1
        lower, upper, penalty = np.r_[lower, upper[row] + 1.0], np.r_[upper, np.inf], np.r_[penalty, 3.0]
    return SparseQP(qp.P, qp.q, A, lower, upper, penalty)


@pytest.mark.parametrize("backend", ["clarabel", "piqp"])
@settings(max_examples=6, deadline=None)
@given(seed=SEEDS, n=st.integers(10, 60), width=st.integers(2, 8), infeasible=st.booleans())
def test_elastic_interior_point_agrees_with_explicit_slacks(backend, seed, n, width, infeasible):
    """Random banded QPs with elastic rows — some that no point meets as hard rows — solved by ours (the slacks
    eliminated row by row) and by the backend with explicit slack variables: the same minimiser and objective
    (penalties included), the hard rows met."""
    rng = np.random.default_rng(seed)
    qp = _elastic(rng, *_banded_qp(rng, n, width), infeasible)
    ours = _ours_equal_to(qp, backend)
    if infeasible:
        assert qp.excess(ours.x)[qp.elastic].max() > 0.1  # the contradictory rows: violated by the solution


def test_admm_refuses_elastic_rows(cfg):
    """ADMM takes hard rows only: an elastic QP is refused with an error naming the fix, and so is a config that
    would hand it one (elastic balance rows with banded_admm)."""
    rng = np.random.default_rng(1)
    qp = _elastic(rng, *_banded_qp(rng, 12, 3), False)
    with pytest.raises(ValueError, match="banded_admm takes hard rows only"):
        BandedADMM(ADMMSettings()).solve(qp)
    with pytest.raises(ValueError, match="banded_admm takes hard rows only"):
        cfg.retarget.trajectory.replace(solver="banded_admm")
    assert cfg.retarget.trajectory.replace(solver="banded_admm", balance_penalty=0.0, effort_penalty=0.0).solver == \
        "banded_admm"


def test_an_elastic_qp_ours_does_not_settle_goes_to_the_fallback():
    """Our interior point capped at 2 iterations on an elastic QP: the fallback (clarabel, explicit slacks) answers,
    the solution records it, and it is the elastic minimiser."""
    rng = np.random.default_rng(2)
    qp = _elastic(rng, *_banded_qp(rng, 30, 4), True)
    x0 = rng.normal(size=qp.n)
    solution = TrajectorySolver("banded_ipm", ADMMSettings(eps_abs=1e-9), fallback="clarabel", ipm_max_iter=2).solve(
        qp, x0)
    assert solution.ok and solution.fell_back
    exact = BandedInteriorPoint(IPMSettings(eps_primal=1e-8, eps_abs=1e-9, eps_rel=1e-9)).solve(qp)
    np.testing.assert_allclose(solution.x, exact.x, atol=1e-4)


def test_elastic_rows_above_their_multipliers_are_exact():
    """Exact penalty: a penalty above the hard solution's largest multiplier gives the hard solution; one below
    it leaves that row violated."""
    rng = np.random.default_rng(5)
    qp, kind = _banded_qp(rng, 30, 4)
    exact = BandedInteriorPoint(IPMSettings(eps_primal=1e-9, eps_abs=1e-9, eps_rel=1e-9, max_iter=200))
    hard = exact.solve(qp)
    inequality = kind != 3
    largest = np.abs(hard.y[inequality]).max()
    assert hard.converged and largest > 1.0  # some inequality rows bind
    for factor, met in ((2.0, True), (0.5, False)):
        penalty = np.where(inequality, factor * largest, 0.0)
        elastic = exact.solve(SparseQP(qp.P, qp.q, qp.A, qp.lower, qp.upper, penalty))
        assert elastic.converged
        if met:
            np.testing.assert_allclose(elastic.x, hard.x, atol=1e-3)
            assert qp.excess(elastic.x).max() < 1e-6
        else:
            assert qp.excess(elastic.x).max() > 1e-3


@settings(max_examples=10, deadline=None)
@given(SEEDS, st.integers(10, 40), st.integers(2, 6), st.booleans())
def test_interior_point_step_solves_the_newton_system(seed, n, width, corrector):
    """One step of the compiled kernels (residuals, K, right-hand side, recovery) from an interior point solves
    the linearised KKT conditions of the scaled problem with elastic rows: ``P̂Δx + Âᵀ(Δz_u − Δz_l + Δy) = −r_d``,
    ``Δs_l = ÂΔx + Δv_l + r_l``, ``Δs_u = −ÂΔx + Δv_u + r_u`` (``Δv = 0`` on hard rows), ``z Δs + s Δz = c`` and
    ``w Δv + v Δw = c_v`` per side, ``Δw = −Δz`` (``z + w = ρ``) and ``ÂΔx + r_E = δ Δy``, with ``r_d`` the scaled
    dual residual ``P̂x + q̂ + Âᵀ(z_u − z_l + y)``."""
    rng = np.random.default_rng(seed)
    qp = _elastic(rng, *_banded_qp(rng, n, width), False)
    p, settings_ = _Scaled.of(qp), IPMSettings()
    csr, kind, m = (p.indptr, p.indices, p.data), p.kind, len(p.kind)
    x = rng.normal(size=n) * 0.1
    s_l, s_u, z_l, z_u, v_l, v_u, w_l, w_u = (np.empty(m) for _ in range(8))
    _start(*csr, p.lo, p.up, kind, p.rho, x, settings_.start_slack, s_l, s_u, z_l, z_u, v_l, v_u, w_l, w_u)
    for v in (s_l, s_u, v_l, v_u):  # an interior iterate: any positive slacks, multipliers with z + w = ρ
        v *= rng.uniform(0.1, 10.0, m)
    for z, w in ((z_l, w_l), (z_u, w_u)):
        z *= rng.uniform(0.1, 10.0, m)
        split = rng.uniform(0.05, 0.95, m)
        z[:] = np.where(kind & ELASTIC, split * p.rho, z)
        w[:] = np.where(kind & ELASTIC, p.rho - z, 0.0)
    y = np.where(kind & EQUAL, rng.normal(size=m), 0.0)
    sides = (s_l, s_u, z_l, z_u, v_l, v_u, w_l, w_u)
    inv_delta = np.where(kind & EQUAL, 1.0 / settings_.delta, 0.0)
    (Ax, r_l, r_u, r_e), r_d, Px = (np.zeros(m) for _ in range(4)), np.zeros(n), np.zeros(n)
    _residuals(*csr, p.P_band, p.q, p.lo, p.up, kind, p.D, p.E, x, s_l, s_u, z_l, z_u, y, v_l, v_u, w_l, w_u, Ax,
               r_l, r_u, r_e, r_d, Px)
    A = sp.csr_matrix((p.data, p.indices, p.indptr), shape=(m, n))
    P = sp.diags(p.D) @ qp.P @ sp.diags(p.D)
    np.testing.assert_allclose(r_d, P @ x + p.q + A.T @ (z_u - z_l + y), rtol=1e-10, atol=1e-10)
    band = np.empty_like(p.P_band, order="F")
    _system(p.P_band, *csr, kind, *sides, inv_delta, band)
    factor, info = lapack.dpbtrf(band, lower=1, overwrite_ab=1)
    assert info == 0
    sigma_mu = rng.uniform(0.0, 1.0) if corrector else 0.0
    affine = tuple(rng.normal(size=m) * 0.1 if corrector else np.zeros(m) for _ in range(9))  # an affine step
    targets, rhs = tuple(np.zeros(m) for _ in range(4)), np.zeros(n)
    _targets(kind, *sides, affine, sigma_mu, corrector, *targets)
    _rhs(*csr, kind, *sides, r_l, r_u, r_e, inv_delta, r_d, *targets, rhs)
    dx, _ = lapack.dpbtrs(factor, rhs, lower=1)
    step = tuple(np.zeros(m) for _ in range(9))
    alpha, _ = _recover(*csr, kind, dx, *sides, r_l, r_u, r_e, inv_delta, *targets, step)
    ds_l, ds_u, dz_l, dz_u, dy, dv_l, dv_u, dw_l, dw_u = step
    c_l, c_u, cv_l, cv_u = targets
    lo, up, eq, el = (kind & LOWER) > 0, (kind & UPPER) > 0, (kind & EQUAL) > 0, (kind & ELASTIC) > 0
    assert el.any()
    scale = max(1.0, np.abs(r_d).max())
    np.testing.assert_allclose(P @ dx + A.T @ (dz_u - dz_l + dy), -r_d, atol=1e-6 * scale)
    Adx = A @ dx
    np.testing.assert_allclose(ds_l[lo], (Adx + dv_l + r_l)[lo], atol=1e-9)
    np.testing.assert_allclose(ds_u[up], (-Adx + dv_u + r_u)[up], atol=1e-9)
    np.testing.assert_allclose((z_l * ds_l + s_l * dz_l)[lo], c_l[lo], atol=1e-9)
    np.testing.assert_allclose((z_u * ds_u + s_u * dz_u)[up], c_u[up], atol=1e-9)
    for side, (v, w, dv, dw, dz, cv) in ((lo, (v_l, w_l, dv_l, dw_l, dz_l, cv_l)), (up, (v_u, w_u, dv_u, dw_u, dz_u,
                                                                                      cv_u))):
        np.testing.assert_allclose((w * dv + v * dw)[side & el], cv[side & el], atol=1e-9)
        np.testing.assert_allclose(dw[side & el], -dz[side & el], atol=1e-12)
        assert np.all(dv[side & ~el] == 0.0)
    np.testing.assert_allclose(Adx[eq] + r_e[eq], settings_.delta * dy[eq], atol=1e-9)
    positive = [v + alpha * d for v, d in ((s_l, ds_l), (z_l, dz_l), (v_l, dv_l), (w_l, dw_l))]  # stays ≥ 0
    assert 0.0 < alpha <= 1.0 and all(np.all(v[lo & (el if k > 1 else True)] >= -1e-12) for k, v in
                                      enumerate(positive))
