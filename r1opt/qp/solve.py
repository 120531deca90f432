"""Step-and-integrate differential IK: ``q ← q ⊕ Δq`` until the task error stops improving.

Each iteration evaluates every task at ``q`` (one FK pass; none for the first where the robot's kinematics are
already at ``q``, e.g. from the previous solve on other tasks), solves one step (:mod:`r1opt.qp.step`),
integrates with ``pinocchio.integrate`` and compares errors with tolerance ``δ = qp.convergence_tolerance``
in the measure ``qp.progress_metric``: ``"weighted"``, per level ``ε_k = sqrt(Σ_{i∈k} w_i‖e_i‖²)`` (the QP
objective), or ``"task_norms"``, per level ``Σ_{i∈k} ‖e_i‖`` (GMR's measure: every task counts alike, so
the arms are not drowned by the base's large weights). Weighted mode judges the total (``sqrt(Σ_k ε_k²)``
or ``Σ_k``); hierarchical mode scans levels from the highest priority lexicographically — the first level
whose measure changed by more than ``δ`` decides.

1. The linear model first: if the predicted errors ``sqrt(Σ w‖e + JΔq‖²)`` are not better than the
   current ones, the step cannot help: stop (converged) without evaluating it.
2. Then the real errors at ``q ⊕ Δq``: better by more than ``κ δ`` (``κ = qp.stall_factor``): keep the
   step and continue; worse: halve the step and compare again (backtracking, at most
   ``qp.backtracking_steps`` halvings; a scaled step stays inside the limit box, which is convex and holds
   ``0``), and if still worse undo it and stop; better by no more than ``κ δ``, or no level changed by more
   than ``δ``: keep it and stop (converged) — Gauss–Newton steps shrink, so after a step that gained less
   than ``κ δ`` the next one would most likely gain less than ``δ``, and computing it is the cost saved.

At most ``qp.max_iterations`` steps. The returned ``q`` is never worse than the input in that order.
"""

from __future__ import annotations

import math
from typing import NamedTuple, Sequence

import numpy as np
import pinocchio as pin

from r1opt.kinematics import RobotModel
from r1opt.qp.backends import make_backend
from r1opt.qp.config import QPConfig
from r1opt.qp.limits import Limit, StepBox, default_limits
from r1opt.qp.problem import StackErrors, TaskStack, same_configuration
from r1opt.qp.step import StepSolver
from r1opt.qp.tasks import Task

_BETTER, _WORSE, _STALLED = 1, -1, 0


class IKResult(NamedTuple):  # immutable, and built in a fifth of a frozen dataclass's time: one a solve
    """Outcome of one :meth:`IKSolver.solve` call."""

    q: np.ndarray  # the new configuration (robot.data are left at this q)
    iterations: int  # steps solved (one QP step each; a step undone or not taken counts)
    converged: bool  # stopped because the error stopped improving, not at the iteration cap
    statuses: tuple[str, ...]  # backend status of every QP solved, in order (iteration-major, level-minor)
    fallbacks: int  # QPs that failed and were replaced by a damped least-squares / previous-level step
    task_names: tuple[str, ...]  # frame of each task, levels flattened in order
    errors: StackErrors  # the residuals and weights at q

    @property
    def task_errors(self) -> np.ndarray:
        """(T, 2) position error (m) and orientation error (rad) per task at q."""
        return self.errors.task_errors

    @property
    def level_errors(self) -> np.ndarray:
        """(K,) sqrt(Σ w‖e‖²) per level at q."""
        return self.errors.level_errors


def coordinate_mask(robot: RobotModel, free: Sequence[str]) -> np.ndarray:
    """Boolean (nv,) mask, True for the named coordinates (``x``, ``y``, ``yaw`` or joint names) that may move."""
    names = robot.coordinate_names
    unknown = sorted(set(free) - set(names))
    if unknown:
        raise ValueError(f"{robot.urdf}: unknown coordinates {unknown}; valid: {list(names)}")
    return np.isin(np.array(names), list(free))


def _compare(before: np.ndarray, after: np.ndarray, tolerance: float, lexicographic: bool, metric: str,
             better_by: float = 1.0) -> int:
    """Verdict on per-level measures (:meth:`TaskStack.progress`): lexicographic (hierarchical mode) or on
    the total (weighted mode): ``sqrt(Σ_k ε_k²)``, the objective the weighted QP minimises, or the plain sum
    of task norms. The first measure that changed by more than ``tolerance`` decides: worse, or better by
    more than ``better_by × tolerance`` (else stalled: better by too little to go on). Plain floats: K is tiny."""
    if lexicographic:
        pairs = zip(before.tolist(), after.tolist())
    elif metric == "weighted":
        pairs = ((math.hypot(*before.tolist()), math.hypot(*after.tolist())),)
    else:
        pairs = ((sum(before.tolist()), sum(after.tolist())),)
    for old, new in pairs:
        if old - new > tolerance:
            return _BETTER if old - new > better_by * tolerance else _STALLED
        if new - old > tolerance:
            return _WORSE
    return _STALLED


class IKSolver:
    """Differential IK on one robot with one backend whose QP workspaces persist across calls.

    Keep one instance per sequence: task targets and weights are read at every call, ProxSuite
    workspaces are warm-started from the previous call's step, and the task stack of a given list of
    levels is allocated once. Reuse the same :class:`FrameTask` objects from call to call: stacks are
    keyed by task identity and kept for the solver's life.
    """

    def __init__(self, robot: RobotModel, config: QPConfig, limits: Sequence[Limit] | None = None):
        self.robot = robot
        self.config = config
        self.limits = list(default_limits(robot, config) if limits is None else limits)
        self._box = StepBox(self.limits, robot.nv)
        self.step_solver = StepSolver(config, make_backend(config))
        self._lexicographic = config.mode == "hierarchical"
        self._stacks: dict[tuple[tuple[int, ...], ...], TaskStack] = {}
        self._free_indices: dict[bytes, np.ndarray | None] = {}
        self._q_shape, self._v_shape = (robot.nq,), (robot.nv,)

    def stack(self, levels: Sequence[Sequence[Task]]) -> TaskStack:
        """The task stack of ``levels``, allocated on first use and kept (keyed by task identity). :meth:`solve` takes
        it in place of ``levels``: a caller solving the same levels every frame skips the lookup."""
        key = tuple(tuple(map(id, level)) for level in levels)
        stack = self._stacks.get(key)
        if stack is None:
            stack = self._stacks[key] = TaskStack(levels, self.robot.nv)
        return stack

    def _free_index(self, free: np.ndarray) -> np.ndarray | None:
        """The indices of a ``free`` mask (None when every coordinate is free), cached per mask."""
        key = free.tobytes()
        if key not in self._free_indices:
            self._free_indices[key] = None if free.all() else np.flatnonzero(free)
        return self._free_indices[key]

    def _evaluate(self, stack: TaskStack, q: np.ndarray, kinematics_at_q: bool = False) -> np.ndarray:
        if not kinematics_at_q:
            self.robot.update(q)
        stack.evaluate(self.robot, q)
        return stack.progress(self.config.progress_metric)

    def _backtrack(self, stack: TaskStack, q: np.ndarray, errors: np.ndarray, dq: np.ndarray):
        """``q ⊕ α Δq`` for α = 1, ½, ¼, … (``qp.backtracking_steps`` halvings) until it is not worse."""
        for halving in range(self.config.backtracking_steps + 1):
            q_next = pin.integrate(self.robot.model, q, dq * 0.5**halving if halving else dq)
            errors_next = self._evaluate(stack, q_next)
            verdict = _compare(errors, errors_next, self.config.convergence_tolerance, self._lexicographic,
                               self.config.progress_metric, better_by=self.config.stall_factor)
            if verdict != _WORSE:
                break
        return q_next, errors_next, verdict

    def solve(
        self, q: np.ndarray, levels: Sequence[Sequence[Task]] | TaskStack, free: np.ndarray | None = None,
        max_iterations: int | None = None,
    ) -> IKResult:
        """Iterate from ``q`` on the task ``levels`` (priority order; merged into one QP in weighted mode), or on the
        stack :meth:`stack` made of them.

        ``free``: optional boolean (nv,) mask of the coordinates that may move (:func:`coordinate_mask`);
        the others keep their value in ``q``. ``max_iterations``: this call's step cap (default ``qp.max_iterations``).
        """
        robot, config = self.robot, self.config
        q = np.array(q, dtype=float)
        if q.shape != self._q_shape or not math.isfinite(np.add.reduce(q)):  # an inf or NaN entry makes the sum one
            raise ValueError(f"solve_ik: q must be {robot.nq} finite numbers, got shape {q.shape}: {q}")
        if free is not None and (free.shape != self._v_shape or free.dtype != bool):
            raise ValueError(f"solve_ik: free must be a boolean mask of shape ({robot.nv},), "
                             f"got {free.dtype} {free.shape}")
        stack = levels if isinstance(levels, TaskStack) else self.stack(levels)
        free_index = None if free is None else self._free_index(free)
        stack.refresh()
        # the same q with the same targets (e.g. the next task table): reuse the rows, re-weighted; the kinematics
        # at q (e.g. the previous solve's, on other tasks): reuse the FK
        metric = config.progress_metric
        kinematics_at_q = same_configuration(robot.updated_q, q)
        errors = (stack.progress(metric) if kinematics_at_q and stack.is_evaluated_at(q)
                  else self._evaluate(stack, q, kinematics_at_q))
        if free_index is not None and free_index.size == 0:  # nothing may move
            return IKResult(q, 0, True, (), 0, stack.task_names, stack.snapshot())
        statuses: list[str] = []
        fallbacks, iterations, converged = 0, 0, False
        dq = np.zeros(robot.nv)
        self._box.refresh()
        cap = config.max_iterations if max_iterations is None else max_iterations
        while iterations < cap:
            iterations += 1
            step = self.step_solver.solve_in_box(stack, self._box, q, free_index)
            statuses.extend(step.statuses)
            fallbacks += step.fallbacks
            if free_index is None:
                dq = step.dq
            else:
                dq[free_index] = step.dq
            verdict = _compare(errors, stack.progress(metric, dq), config.convergence_tolerance, self._lexicographic,
                               metric)
            if verdict != _BETTER:
                converged = True
                break
            error_at_q = stack.error.copy()
            q_next, errors_next, verdict = self._backtrack(stack, q, errors, dq)
            if verdict == _WORSE:  # back to q: robot data and residuals (the rows are refilled next call)
                robot.update(q)
                stack.error[:] = error_at_q
                stack.evaluated_q = None
                converged = True
                break
            q, errors = q_next, errors_next
            if verdict == _STALLED:
                converged = True
                break
        return IKResult(
            q=q, iterations=iterations, converged=converged, statuses=tuple(statuses), fallbacks=fallbacks,
            task_names=stack.task_names, errors=stack.snapshot(),
        )


def solve_ik(
    robot: RobotModel,
    q: np.ndarray,
    levels: Sequence[Sequence[Task]],
    config: QPConfig,
    limits: Sequence[Limit] | None = None,
    free: np.ndarray | None = None,
) -> IKResult:
    """One-off :meth:`IKSolver.solve` (fresh workspaces: use an :class:`IKSolver` across frames)."""
    return IKSolver(robot, config, limits).solve(q, levels, free)
