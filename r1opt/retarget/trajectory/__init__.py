"""The trajectory stage (issue 15): after the per-frame IK, one sparse QP over the clip within the robot's limits.

* :mod:`~r1opt.retarget.trajectory.problem` — the window QP: task tables linearised per frame, smoothing,
  joint and base limits;
* :mod:`~r1opt.retarget.trajectory.balance` — its COM and ZMP rows (the screen's support triangle);
* :mod:`~r1opt.retarget.trajectory.effort` — its joint-torque rows (optional);
* :mod:`~r1opt.retarget.trajectory.ipm` — our default solver: a primal–dual interior point on a banded Cholesky;
* :mod:`~r1opt.retarget.trajectory.admm` — our other solver: OSQP's ADMM with a banded Cholesky;
* :mod:`~r1opt.retarget.trajectory.backends` — ours or a sparse qpsolvers backend, by name;
* :mod:`~r1opt.retarget.trajectory.timescale` — the timing: the smallest slowdown within the limits;
* :mod:`~r1opt.retarget.trajectory.stage` — windows, Gauss–Newton iterations and the stage's report;
* :mod:`~r1opt.retarget.trajectory.config` — ``[retarget.trajectory]``.
"""

from r1opt._lazy import lazy_exports

_EXPORTS = {
    "admm": ["ADMMSettings", "BandedADMM", "BandedCholesky", "SparseQP"],
    "backends": ["SPARSE_BACKENDS", "TRAJECTORY_SOLVERS", "TrajectorySolver", "solve_with_qpsolvers"],
    "balance": ["BalanceLinearization", "SupportRegion"],
    "ipm": ["BandedInteriorPoint", "IPMSettings"],
    "config": ["TrajectoryConfig"],
    "stage": ["TrajectoryReport", "TrajectoryResult", "TrajectoryStage"],
}
__all__ = [name for names in _EXPORTS.values() for name in names]
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
