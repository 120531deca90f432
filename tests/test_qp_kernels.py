"""The compiled log3 / Jlog3 against Pinocchio's and against finite differences over the whole angle range
(small angles and near π included); the normal equations and level norms against their NumPy formulas on rows with
zero weights and zero entries. The other kernels are held by the QP tests (FD Jacobians of the frame tasks, weighted
step = damped least squares, box active set = quadprog / ProxSuite)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from hypothesis import given, settings
from hypothesis import strategies as st

from r1opt.qp import kernels

SEEDS = st.integers(0, 2**32 - 1)


def _rotation(rng: np.random.Generator, angle: float) -> np.ndarray:
    axis = rng.standard_normal(3)
    return pin.exp3(angle * axis / np.linalg.norm(axis))


@settings(max_examples=200, deadline=None)
@given(seed=SEEDS, angle=st.one_of(st.floats(0.0, 1e-3), st.floats(1e-3, 3.0), st.floats(0.0, 1e-12)))
def test_log3_and_jlog3_equal_pinocchio(seed, angle):
    R = _rotation(np.random.default_rng(seed), angle)
    log = kernels.log3(R)
    np.testing.assert_allclose(log, pin.log3(R), atol=1e-12)
    # Pinocchio's own series is off by ~1e-9 near 2e-4 rad
    np.testing.assert_allclose(kernels.jlog3(log), pin.Jlog3(R), atol=1e-8)


@settings(max_examples=50, deadline=None)
@given(seed=SEEDS, angle=st.one_of(st.floats(1e-6, 2e-2), st.floats(2e-2, 2.5)))
def test_jlog3_is_the_derivative_of_log3(seed, angle):
    """Jlog3 = ∂ log3(R exp(δ)) / ∂δ by central differences (at small angles more precisely than Pinocchio's)."""
    R = _rotation(np.random.default_rng(seed), angle)
    h = 1e-7
    numeric = np.column_stack([(kernels.log3(R @ pin.exp3(h * e)) - kernels.log3(R @ pin.exp3(-h * e))) / (2 * h)
                               for e in np.eye(3)])
    np.testing.assert_allclose(kernels.jlog3(kernels.log3(R)), numeric, atol=1e-8)


@settings(max_examples=200, deadline=None)
@given(seed=SEEDS, gap=st.one_of(st.floats(0.0, 1e-3), st.floats(1e-3, 0.2)))
def test_log3_near_pi_is_a_rotation_vector_of_r(seed, gap):
    """Near θ = π the axis comes from the symmetric part: exp3(log3(R)) = R and ‖log3(R)‖ = θ (the sign of the
    axis at exactly π is a free choice, so Pinocchio's vector may be the opposite one)."""
    R = _rotation(np.random.default_rng(seed), np.pi - gap)
    log = kernels.log3(R)
    np.testing.assert_allclose(pin.exp3(log), R, atol=1e-9)
    assert abs(np.linalg.norm(log) - (np.pi - gap)) < 1e-9
    if gap > 1e-6:  # away from the ambiguity the vector is Pinocchio's
        np.testing.assert_allclose(log, pin.log3(R), atol=1e-7)


def _sparse_rows(rng: np.random.Generator, rows: int, nv: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Task rows as a stack holds them: Jacobian columns that do not move a row's frame are 0, some weights are 0."""
    jacobian = rng.standard_normal((rows, nv)) * (rng.random((rows, nv)) < 0.6)
    weights = rng.random(rows) * 100.0 * (rng.random(rows) < 0.7)
    return jacobian, weights, rng.standard_normal(rows)


@settings(max_examples=100, deadline=None)
@given(seed=SEEDS, postures=st.integers(0, 2))
def test_normal_equations_equal_the_dense_formula(seed, postures):
    """``H = Aᵀ W A + diag(λ + Σ w_p)``, ``g = Aᵀ W e + Σ w_p e_p`` over a random subset of free columns: the
    compiled loop that skips zero weights and zero entries gives NumPy's products."""
    rng = np.random.default_rng(seed)
    nv, rows = 21, 48
    jacobian, weights, error = _sparse_rows(rng, rows, nv)
    posture_weights, posture_errors = rng.random((postures, nv)), rng.standard_normal((postures, nv))
    free = np.flatnonzero(rng.random(nv) < 0.7)
    H, g = kernels.normal_equations(jacobian, weights, error, posture_weights, posture_errors, 0.5, free)
    A = jacobian[:, free]
    expected_H = A.T @ (weights[:, None] * A) + np.diag(0.5 + posture_weights[:, free].sum(axis=0))
    expected_g = A.T @ (weights * error) + (posture_weights * posture_errors)[:, free].sum(axis=0)
    np.testing.assert_allclose(H, expected_H, rtol=1e-12, atol=1e-10)
    np.testing.assert_allclose(g, expected_g, rtol=1e-12, atol=1e-10)
    np.testing.assert_array_equal(H, H.T)


@settings(max_examples=100, deadline=None)
@given(seed=SEEDS, with_step=st.booleans())
def test_level_norms_equal_the_weighted_residual_per_level(seed, with_step):
    """``sqrt(Σ_{rows of k} w (e + J dq)²)`` per level, and without a step ``sqrt(Σ w e²)``."""
    rng = np.random.default_rng(seed)
    nv, rows, levels = 21, 40, 3
    jacobian, weights, error = _sparse_rows(rng, rows, nv)
    row_level = np.sort(rng.integers(0, levels, rows))
    dq = rng.standard_normal(nv) if with_step else np.zeros(0)
    residual = error + jacobian @ dq if with_step else error
    expected = np.sqrt(np.bincount(row_level, weights=weights * residual**2, minlength=levels))
    np.testing.assert_allclose(kernels.level_norms(weights, error, jacobian, dq, row_level, levels), expected,
                               rtol=1e-12, atol=1e-12)
