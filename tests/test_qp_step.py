"""The step QPs on random IK-shaped problems: weighted = damped least squares, lexicographic hierarchy,
limits at every level, every backend on the same problem, failures replaced by a counted fallback."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from r1opt.qp import BACKENDS, TASK_ROWS, FrameTask, QPSolution, StepBox, StepSolver, TaskStack, make_backend
from r1opt.qp.step import BOX_ACTIVE_SET, box_active_set
from r1opt.section import ConfigError

NV = 21
SEEDS = st.integers(0, 2**32 - 1)
FEW = settings(max_examples=25, deadline=None)


def _stack(rng: np.random.Generator, tasks_per_level: tuple[int, ...], zero_weight_rows: bool = False) -> TaskStack:
    """A task stack filled with random Jacobians, residuals and weights (no robot needed)."""
    levels = [[FrameTask(f"l{k}t{i}", 1.0, 1.0) for i in range(n)] for k, n in enumerate(tasks_per_level)]
    stack = TaskStack(levels, NV)
    stack.jacobian[:] = rng.standard_normal(stack.jacobian.shape)
    stack.error[:] = rng.standard_normal(stack.error.shape)
    stack.weights[:] = rng.uniform(0.5, 10.0, stack.weights.shape)
    if zero_weight_rows:
        stack.weights[rng.random(stack.weights.shape) < 0.3] = 0.0
    return stack


def _solver(cfg, **changes) -> StepSolver:
    """A step solver that always calls its backend (the box active-set shortcut off) unless told otherwise."""
    config = cfg.qp.replace(**{"box_active_set_changes": 0} | changes)
    return StepSolver(config, make_backend(config))


def _unbounded() -> tuple[np.ndarray, np.ndarray]:
    return np.full(NV, -np.inf), np.full(NV, np.inf)


def _box(rng: np.random.Generator, half_width: float) -> tuple[np.ndarray, np.ndarray]:
    lower = -rng.uniform(0.2, 1.0, NV) * half_width
    upper = rng.uniform(0.2, 1.0, NV) * half_width
    lower[:3], upper[:3] = -np.inf, np.inf  # the base is unbounded, as on the robot
    return lower, upper


def _weighted_residual(stack: TaskStack, block: slice, x: np.ndarray) -> float:
    r = stack.jacobian[block] @ x + stack.error[block]
    return float(np.sqrt(stack.weights[block] @ r**2))


@FEW
@given(seed=SEEDS, damping=st.floats(1e-2, 2.0), zero_rows=st.booleans())
def test_weighted_unconstrained_equals_damped_least_squares(cfg, seed, damping, zero_rows):
    rng = np.random.default_rng(seed)
    stack = _stack(rng, (2, 3), zero_weight_rows=zero_rows)
    step = _solver(cfg, mode="weighted", damping=damping, error_damping=0.0).solve(stack, *_unbounded(), None)
    W = np.diag(stack.weights)
    J, e = stack.jacobian, stack.error
    expected = -np.linalg.solve(J.T @ W @ J + damping * np.eye(NV), J.T @ W @ e)
    assert step.fallbacks == 0
    np.testing.assert_allclose(step.dq, expected, atol=1e-7, rtol=1e-6)


@FEW
@given(seed=SEEDS)
def test_error_damping_adds_lm_term(cfg, seed):
    rng = np.random.default_rng(seed)
    stack = _stack(rng, (2,))
    lam, mu = 0.1, 0.01
    step = _solver(cfg, mode="weighted", damping=lam, error_damping=mu).solve(stack, *_unbounded(), None)
    W = np.diag(stack.weights)
    J, e = stack.jacobian, stack.error
    total = lam + mu * float(e @ W @ e)
    expected = -np.linalg.solve(J.T @ W @ J + total * np.eye(NV), J.T @ W @ e)
    np.testing.assert_allclose(step.dq, expected, atol=1e-7, rtol=1e-6)


def _first_levels(stack: TaskStack, depth: int) -> TaskStack:
    """The same problem with only its first ``depth`` levels."""
    levels, start = [], 0
    for block in stack.level_rows[:depth]:
        count = (block.stop - block.start) // TASK_ROWS
        levels.append(stack.tasks[start : start + count])
        start += count
    truncated = TaskStack(levels, NV)
    rows = truncated.jacobian.shape[0]
    for name in ("jacobian", "error", "weights"):
        getattr(truncated, name)[:] = getattr(stack, name)[:rows]
    return truncated


@FEW
@given(seed=SEEDS, zero_rows=st.booleans())
def test_hierarchy_lower_levels_do_not_change_higher_residuals(cfg, seed, zero_rows):
    """Levels of 6, 6 and 12 rows in 21 coordinates, conflicting, with limits: adding level k+1 leaves
    the rows (so the residual) of every level <= k where the shorter hierarchy put them."""
    rng = np.random.default_rng(seed)
    stack = _stack(rng, (1, 1, 2), zero_weight_rows=zero_rows)
    lower, upper = _box(rng, 1.0)
    exact = _solver(cfg, mode="hierarchical", backend="quadprog")  # the hierarchy's property, not a solver's accuracy
    full = exact.solve(stack, lower, upper, None)
    assume(full.fallbacks == 0)  # quadprog fails on a rare draw (seed 80895: level 3): a solver's, not the property's
    for depth in (1, 2):
        partial = exact.solve(_first_levels(stack, depth), lower, upper, None).dq
        for block in stack.level_rows[:depth]:
            moved = stack.jacobian[block] @ (full.dq - partial)
            assert np.abs(moved[stack.weights[block] > 0]).max(initial=0.0) <= 1e-6
            assert _weighted_residual(stack, block, full.dq) == pytest.approx(
                _weighted_residual(stack, block, partial), abs=1e-6)


def test_weighted_mode_lets_lower_tasks_degrade_the_top_one(cfg):
    """The contrast that makes the hierarchy test meaningful: merged into one QP, level 0 gets worse."""
    rng = np.random.default_rng(7)
    stack = _stack(rng, (1, 1, 2))
    lower, upper = _unbounded()
    top = stack.level_rows[0]
    top_only = _solver(cfg, mode="weighted").solve(_first_levels(stack, 1), lower, upper, None).dq
    merged = _solver(cfg, mode="weighted").solve(stack, lower, upper, None).dq
    hierarchical = _solver(cfg, mode="hierarchical").solve(stack, lower, upper, None).dq
    r_alone = _weighted_residual(stack, top, top_only)
    assert _weighted_residual(stack, top, merged) > r_alone + 1e-3
    assert _weighted_residual(stack, top, hierarchical) == pytest.approx(r_alone, abs=1e-6)


def test_hierarchy_stops_when_no_freedom_is_left(cfg):
    rng = np.random.default_rng(4)
    stack = _stack(rng, (4, 1))  # 24 rows fix all 21 coordinates
    step = _solver(cfg, mode="hierarchical").solve(stack, *_unbounded(), None)
    assert len(step.statuses) == 1
    top_only = _solver(cfg, mode="hierarchical").solve(_first_levels(stack, 1), *_unbounded(), None).dq
    np.testing.assert_allclose(step.dq, top_only, atol=1e-9)


@FEW
@given(seed=SEEDS, mode=st.sampled_from(["weighted", "hierarchical"]), width=st.floats(0.01, 0.5))
def test_limits_hold_at_every_level(cfg, seed, mode, width):
    rng = np.random.default_rng(seed)
    stack = _stack(rng, (1, 1, 1))
    lower, upper = _box(rng, width)
    for depth in (1, 2, 3):
        dq = _solver(cfg, mode=mode).solve(_first_levels(stack, depth), lower, upper, None).dq
        assert np.all(dq >= lower - 1e-8) and np.all(dq <= upper + 1e-8)


def test_free_coordinates_select_columns(cfg):
    rng = np.random.default_rng(3)
    stack = _stack(rng, (2,))
    free = np.arange(7, 14)
    lower, upper = _unbounded()
    step = _solver(cfg, mode="weighted").solve(stack, lower[free], upper[free], free)
    W = np.diag(stack.weights)
    J, e = stack.jacobian[:, free], stack.error
    expected = -np.linalg.solve(J.T @ W @ J + cfg.qp.damping * np.eye(free.size), J.T @ W @ e)
    np.testing.assert_allclose(step.dq, expected, atol=1e-7, rtol=1e-6)


@pytest.mark.parametrize("mode", ["weighted", "hierarchical"])
def test_every_backend_returns_the_same_solution(cfg, mode):
    """A well-conditioned problem with active bounds: all backends agree with ProxSuite to 1e-6."""
    rng = np.random.default_rng(11)
    stack = _stack(rng, (1, 2))
    lower, upper = _box(rng, 0.05)
    solutions = {}
    for backend in BACKENDS:
        step = _solver(cfg, mode=mode, backend=backend).solve(stack, lower, upper, None)
        assert step.fallbacks == 0, (backend, step.statuses)
        solutions[backend] = step.dq
    reference = solutions["proxsuite"]
    assert np.sum(np.isclose(reference, lower) | np.isclose(reference, upper)) >= 2  # bounds are active
    for backend, dq in solutions.items():
        np.testing.assert_allclose(dq, reference, atol=1e-6, err_msg=backend)


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), width=st.floats(0.01, 2.0))
def test_box_active_set_equals_the_backend(cfg, seed, width):
    """The exact box active-set step is the QP's solution: quadprog's (an exact active-set method too) to 1e-8,
    ProxSuite's to its 1e-6 accuracy (it stops on residuals, so ill-conditioned steps differ by ~3e-7)."""
    rng = np.random.default_rng(seed)
    stack = _stack(rng, (1, 2))
    lower, upper = _box(rng, width)
    fast = _solver(cfg, mode="weighted", box_active_set_changes=50).solve(stack, lower, upper, None)
    # it may cycle and hand over (1 in ~2,000 here): then the backend solved it
    assume(fast.statuses == (BOX_ACTIVE_SET,))
    for backend, tolerance in (("quadprog", 1e-8), ("proxsuite", 1e-6)):
        reference = _solver(cfg, mode="weighted", backend=backend).solve(stack, lower, upper, None).dq
        np.testing.assert_allclose(fast.dq, reference, atol=tolerance, err_msg=backend)
    assert (fast.dq >= lower - 1e-12).all() and (fast.dq <= upper + 1e-12).all()


class _FixedBox:
    """A limit whose step box does not depend on q (the Limit protocol: ``a_lo − 0 q ≤ Δq ≤ a_hi − 0 q``)."""

    def __init__(self, lower: np.ndarray, upper: np.ndarray):
        self._affine = (lower, upper, np.zeros_like(lower))

    def affine(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return self._affine


@FEW
@given(seed=SEEDS)
def test_the_warm_started_box_step_equals_the_cold_active_set(cfg, seed):
    """``solve_in_box`` (box, normal equations and active set in one compiled call, the active set started from the
    previous step's) gives the cold active set's step on a run of problems whose active sets differ, some with a
    bound the previous step held turned infinite, over all or some free coordinates."""
    rng = np.random.default_rng(seed)
    warm = _solver(cfg, mode="weighted", box_active_set_changes=50)
    cold = _solver(cfg, mode="weighted", box_active_set_changes=50)
    q = rng.standard_normal(NV)
    for width in (0.05, 2.0, 0.01, 0.3, 0.02):
        stack = _stack(rng, (1, 2))
        lower, upper = _box(rng, width)
        lower[rng.random(NV) < 0.2], upper[rng.random(NV) < 0.2] = -np.inf, np.inf
        free = None if rng.random() < 0.5 else np.flatnonzero(rng.random(NV) < 0.7)
        step = warm.solve_in_box(stack, StepBox([_FixedBox(lower, upper)], NV), q, free)
        columns = slice(None) if free is None else free
        reference = cold.solve(stack, lower[columns], upper[columns], free)
        assume(reference.statuses == (BOX_ACTIVE_SET,))  # the cold start may cycle (rarely) and hand over
        assert step.statuses == (BOX_ACTIVE_SET,)
        np.testing.assert_allclose(step.dq, reference.dq, rtol=0.0, atol=1e-10)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), width=st.floats(0.01, 2.0))
def test_hierarchy_without_the_backend_equals_the_backend(cfg, seed, width):
    """Hierarchy levels solved without a backend (box active set at the top, the unconstrained minimiser
    below when it violates nothing) give the backend's step; the others still go to the backend."""
    rng = np.random.default_rng(seed)
    stack = _stack(rng, (1, 1, 1))
    lower, upper = _box(rng, width)
    exact = {"mode": "hierarchical", "backend": "quadprog"}  # an exact backend for the levels left to it
    fast = _solver(cfg, **exact, box_active_set_changes=50).solve(stack, lower, upper, None)
    reference = _solver(cfg, **exact).solve(stack, lower, upper, None)
    np.testing.assert_allclose(fast.dq, reference.dq, atol=1e-7)
    assume(fast.statuses[0] == BOX_ACTIVE_SET)  # the top level's active set may cycle (rarely) and hand over


def test_box_active_set_leaves_a_block_pivoting_cycle():
    """A box QP on which changing every wrong coordinate at once cycles for ever (found by search): after the block
    rounds the active set changes one coordinate a round (Murty's rule) and settles on the solution, the point where
    the KKT conditions hold (gradient 0 where free, pushing into the box where at a bound)."""
    H = np.array([[3.31, 1.42, -4.24], [1.42, 1.79, -2.68], [-4.24, -2.68, 6.31]])
    g = np.array([1.9, -3.0, -0.6])
    lower, upper = -np.ones(3), np.ones(3)
    x = box_active_set(H, g, lower, upper, max_changes=16)
    assert x is not None
    gradient = H @ x + g
    at_lower, at_upper = np.isclose(x, lower, atol=1e-12), np.isclose(x, upper, atol=1e-12)
    assert (x >= lower - 1e-12).all() and (x <= upper + 1e-12).all()
    assert (gradient[at_lower] >= -1e-12).all() and (gradient[at_upper] <= 1e-12).all()
    np.testing.assert_allclose(gradient[~(at_lower | at_upper)], 0.0, atol=1e-12)
    assert (at_lower | at_upper).any()  # the box holds it


def test_box_active_set_gives_up_to_the_backend_when_it_has_not_settled():
    H, g = np.eye(3), np.array([-5.0, -5.0, -5.0])
    assert box_active_set(H, g, np.zeros(3), np.ones(3), max_changes=0) is None  # one round is not enough
    np.testing.assert_allclose(box_active_set(H, g, np.zeros(3), np.ones(3), max_changes=2), np.ones(3))
    assert box_active_set(-np.eye(3), g, np.zeros(3), np.ones(3), max_changes=5) is None  # not positive definite


def test_warm_started_workspace_gives_the_same_answer_as_a_fresh_one(cfg):
    rng = np.random.default_rng(5)
    lower, upper = _box(rng, 0.1)
    warm = _solver(cfg, mode="hierarchical")
    for _ in range(3):
        stack = _stack(rng, (1, 2))
        fresh = _solver(cfg, mode="hierarchical").solve(stack, lower, upper, None).dq
        np.testing.assert_allclose(warm.solve(stack, lower, upper, None).dq, fresh, atol=1e-6)


def test_unknown_backend_lists_the_valid_ones(cfg):
    with pytest.raises(ConfigError, match="field 'backend'.*unknown backend 'gurobi'.*proxsuite.*daqp.*quadprog.*osqp"):
        cfg.qp.replace(backend="gurobi")


class _FailingBackend:
    name = "failing"

    def solve(self, problem, slot=0):
        return QPSolution(None, False, "failed")


@pytest.mark.parametrize("mode", ["weighted", "hierarchical"])
def test_failed_qp_falls_back_to_clipped_damped_least_squares(cfg, mode):
    rng = np.random.default_rng(2)
    stack = _stack(rng, (1, 2))
    lower, upper = _box(rng, 0.05)
    config = cfg.qp.replace(mode=mode, box_active_set_changes=0)  # every QP goes to the backend
    step = StepSolver(config, _FailingBackend()).solve(stack, lower, upper, None)
    assert step.fallbacks == len(step.statuses) >= 1
    assert np.all(step.dq >= lower) and np.all(step.dq <= upper)
    rows = stack.level_rows[0] if mode == "hierarchical" else stack.all_rows
    J, e, W = stack.jacobian[rows], stack.error[rows], np.diag(stack.weights[rows])
    unclipped = -np.linalg.solve(J.T @ W @ J + cfg.qp.damping * np.eye(NV), J.T @ W @ e)
    np.testing.assert_allclose(step.dq, np.clip(unclipped, lower, upper), atol=1e-9)
    assert TASK_ROWS == 6
