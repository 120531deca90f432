"""The differential-IK QP layer: frame tasks, joint limits, weighted / hierarchical QPs on ProxSuite.

Per call, the step ``Δq`` solves (paper §3, eq. of the IK objective; DESIGN.md "The IK")::

    min_Δq  Σ_i w_i ‖J_i Δq + e_i‖² + λ ‖Δq‖²   s.t. joint position and velocity limits,

either in one QP (``qp.mode = "weighted"``) or level by level (``"hierarchical"``: each level is solved
in the null space of the higher levels' task rows, so it never changes their residual; limits hold at
every level), then ``q ← q ⊕ Δq`` until the error stops improving (:mod:`r1opt.qp.solve`).
Conventions: ``e(q ⊕ Δq) ≈ e + J Δq``, world-frame residuals ``e = [p − p*; log3(R R*ᵀ)]`` (see
:class:`FrameTask`), ``Δq = v·dt``.

Use from the retargeter::

    robot = RobotModel.ik(cfg.robot.urdf)
    tasks = {link: FrameTask(link, w_p, w_R) for link, (w_p, w_R) in stage1.items()}
    solver = IKSolver(robot, cfg.qp)                       # workspaces live for the whole sequence
    arms = coordinate_mask(robot, LEFT_ARM_JOINTS + RIGHT_ARM_JOINTS)
    for frame in frames:
        for link, task in tasks.items():
            task.set_target_pose(position[link], wxyz[link])    # per-frame targets
        result = solver.solve(q, [list(tasks.values())])         # warm start: q of the previous frame
        for link, task in tasks.items():
            task.set_weights(*stage2[link])                      # switch to stage-2 weights in place
        result = solver.solve(result.q, [list(tasks.values())])
        ...
        result = solver.solve(q_blend, [arm_tasks], free=arms)  # arm-only re-IK, base and torso frozen
        q = result.q

Tasks follow one protocol (:class:`Task`: ``rows``, ``weights``, ``fill(robot, q, e, J)``); a new task is one
class in one file (:class:`ComTask`), while frame tasks run in one compiled batch and posture tasks as a diagonal.

Backends: ``qp.backend`` is ``"proxsuite"`` (dense ProxQP, persistent warm-started workspaces) or any
name in :data:`QPSOLVERS_BACKENDS`; :data:`BACKENDS` lists every valid name. A QP that fails never
raises: its step falls back to damped least squares and :attr:`IKResult.fallbacks` counts it. QPs that
an exact solve settles without a backend (``qp.box_active_set_changes > 0``: the box active set, or a
hierarchy level whose unconstrained minimiser violates nothing) never reach it. The per-iteration
arithmetic (task rows, normal equations, box active set, task norms) runs in compiled kernels
(:mod:`r1opt.qp.kernels`, numba).
"""

from r1opt._lazy import lazy_exports

_EXPORTS = {
    "backends": ["BACKENDS", "QPSOLVERS_BACKENDS", "ProxsuiteBackend", "QPBackend", "QPSolution", "QpsolversBackend",
        "make_backend"],
    "limits": ["ConfigurationLimit", "CoordinateBand", "Limit", "StepBox", "VelocityLimit", "default_limits"],
    "problem": ["QPProblem", "TaskRows", "TaskStack"],
    "solve": ["IKResult", "IKSolver", "coordinate_mask", "solve_ik"],
    "step": ["Step", "StepSolver", "damped_least_squares"],
    "tasks": ["TASK_ROWS", "FrameTask", "FrameTaskBatch", "PostureTask", "Task"],
    "com_task": ["ComTask"],
}
__all__ = [name for names in _EXPORTS.values() for name in names]
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
