"""The window QP's assembly: the cost filled into its cached sparsity structure is the module's sum of squares, and
the constraint rows stacked from their fixed-width classes are the rows they stand for."""

from __future__ import annotations

import numpy as np
import pytest

from r1opt.retarget.trajectory.problem import NV, RobotLimits, Smoothing, WindowData, cost, window_qp
from r1opt.retarget.trajectory.rows import Rows, stack

H = 1.0 / 30.0


def _window(rng: np.random.Generator, frames: int, fixed: int) -> tuple[WindowData, Smoothing]:
    rows = 12
    q_lin = rng.normal(0.0, 0.3, (frames, NV))
    data = WindowData(q_lin, rng.normal(0.0, 0.05, (frames, rows)), rng.normal(size=(frames, rows, NV)),
                      rng.uniform(1.0, 10.0, (frames, rows)), q_lin + rng.normal(0.0, 0.1, q_lin.shape),
                      q_lin[:fixed] + 0.01)
    smoothing = Smoothing(rng.uniform(0.0, 2.0, (frames, NV)), 0.7, rng.uniform(0.0, 1e-4, NV),
                          rng.uniform(0.0, 1e-7, NV))
    return data, smoothing


def _sum_of_squares(data: WindowData, smoothing: Smoothing, x: np.ndarray) -> float:
    """The cost of the module docstring, term by term, at (N, 21) configurations ``x``."""
    task = np.einsum("nrc,nc->nr", data.jacobian, x - data.q_lin) + data.error
    total = np.sum(data.weights * task ** 2)
    total += np.sum(smoothing.anchor * (x - data.anchor) ** 2) + smoothing.levenberg * np.sum((x - data.q_lin) ** 2)
    for order, weight in ((2, smoothing.acceleration), (3, smoothing.jerk)):
        total += np.sum(weight * (np.diff(x, order, axis=0) / H ** order) ** 2)
    return float(total)


@pytest.mark.parametrize("frames", [1, 3, 9])
def test_cost_is_the_sum_of_squares(frames):
    """``½ xᵀPx + qᵀx`` differs from the sum of squares by a constant (the same at every ``x``), so both have the
    same minimiser: P's blocks, diagonal and difference couplings all sit where the structure puts them."""
    rng = np.random.default_rng(frames)
    data, smoothing = _window(rng, frames, 0)
    P, q = cost(data, smoothing, H)
    assert (abs(P - P.T) > 1e-9 * abs(P).max()).nnz == 0

    def quadratic(x):
        return 0.5 * x.ravel() @ (P @ x.ravel()) + q @ x.ravel()

    points = [rng.normal(0.0, 0.5, data.q_lin.shape) for _ in range(3)]
    offsets = [_sum_of_squares(data, smoothing, x) - quadratic(x) for x in points]
    scale = max(abs(_sum_of_squares(data, smoothing, x)) for x in points)
    np.testing.assert_allclose(offsets, offsets[0], atol=1e-9 * scale)


def test_rows_stack_into_the_matrix_they_stand_for():
    """Two classes of different widths, one scaled and elastic, stacked: each row's values at its columns, bounds
    and penalties alongside; hard rows alone have no penalties."""
    first = Rows(np.array([[0, 2], [1, 3]]), np.array([[1.0, -1.0], [2.0, 0.5]]), np.array([-1.0, 0.0]),
                 np.array([1.0, np.inf])).elastic(5.0).scaled(np.array([2.0, 4.0]))
    second = Rows.bounds(np.array([3]), np.array([0.5]), np.array([0.5]))
    A, lower, upper, penalty = stack([first, Rows.bounds(np.zeros(0, int), np.zeros(0), np.zeros(0)), second], 4)
    np.testing.assert_array_equal(penalty, [5.0, 5.0, 0.0])
    assert stack([second], 4)[3] is None
    np.testing.assert_array_equal(A.toarray(), [[0.5, 0.0, -0.5, 0.0], [0.0, 0.5, 0.0, 0.125], [0.0, 0.0, 0.0, 1.0]])
    np.testing.assert_array_equal(lower, [-0.5, 0.0, 0.5])
    np.testing.assert_array_equal(upper, [0.5, np.inf, 0.5])


def test_a_window_qp_holds_its_fixed_frames_and_limits():
    """The assembled rows of a window with fixed frames: the fixed values are equality rows, and a configuration
    at rest in the middle of the range satisfies every other row (speed, acceleration, position, twist)."""
    rng = np.random.default_rng(0)
    data, smoothing = _window(rng, 8, 3)
    lower, upper = np.full(NV, -np.inf), np.full(NV, np.inf)
    lower[3:], upper[3:] = -1.0, 1.0
    velocity, acceleration = np.full(NV, np.inf), np.full(NV, np.inf)
    velocity[3:], acceleration[3:] = 2.0, 30.0
    limits = RobotLimits(lower, upper, velocity, acceleration, np.array([1.0, 0.8, 1.5]), np.array([1.5, 1.5, 3.0]))
    rest = np.zeros((8, NV))
    data = WindowData(rest, data.error, data.jacobian, data.weights, data.anchor, rest[:3] + 0.0)
    qp = window_qp(data, smoothing, limits, H, 0.05, 0.05)
    values = qp.A @ rest.ravel()
    assert np.all(values >= qp.lower - 1e-12) and np.all(values <= qp.upper + 1e-12)
    moved = rest.copy()
    moved[1, 7] = 0.01  # a fixed frame off its value breaks its equality row
    values = qp.A @ moved.ravel()
    assert np.any(values < qp.lower - 1e-6) or np.any(values > qp.upper + 1e-6)
