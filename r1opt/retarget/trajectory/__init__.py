"""The trajectory stage (issue 15): after the per-frame IK, one sparse QP over the clip within the robot's limits.

* :mod:`~r1opt.retarget.trajectory.problem` — the window QP: task tables linearised per frame, smoothing,
  joint and base limits;
* :mod:`~r1opt.retarget.trajectory.admm` — our solver: OSQP's ADMM with a banded Cholesky;
* :mod:`~r1opt.retarget.trajectory.backends` — ours or a sparse qpsolvers backend, by name;
* :mod:`~r1opt.retarget.trajectory.timescale` — the timing: the smallest slowdown within the limits;
* :mod:`~r1opt.retarget.trajectory.stage` — windows, Gauss–Newton iterations and the stage's report.
"""

from r1opt.retarget.trajectory.admm import ADMMSettings, BandedADMM, BandedCholesky, SparseQP
from r1opt.retarget.trajectory.backends import SPARSE_BACKENDS, TRAJECTORY_SOLVERS, TrajectorySolver, solve_with_qpsolvers
from r1opt.retarget.trajectory.config import TrajectoryConfig
from r1opt.retarget.trajectory.stage import TrajectoryReport, TrajectoryResult, TrajectoryStage

__all__ = [
    "ADMMSettings", "BandedADMM", "BandedCholesky", "SPARSE_BACKENDS", "SparseQP", "TRAJECTORY_SOLVERS",
    "TrajectoryConfig", "TrajectoryReport", "TrajectoryResult", "TrajectorySolver", "TrajectoryStage",
    "solve_with_qpsolvers",
]
