"""The GMR solver stack as a baseline: mink + daqp on MuJoCo, with GMR's per-frame iteration loop.

Runs on exactly the targets r1opt solved for (the raw contract's ``targets``), on the project's MJCF
with its free joint replaced by the same planar base (slide x, slide y, hinge yaw) and the wheel and
gripper joints removed, so both solvers move the same 21 coordinates.

GMR's loop per frame, for each task table: solve ``mink.solve_ik`` and integrate with the model
timestep while the summed task error drops by more than ``improvement`` (at most ``max_iter`` extra
iterations), damping 0.5, configuration limits.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import mink
import mujoco
import numpy as np

from r1opt.config import Config
from r1opt.kinematics import BODY_JOINTS, GRIPPER_JOINTS, WHEEL_JOINTS
from r1opt.retarget.targets import TargetSequence


def planar_base_model(mjcf: str) -> mujoco.MjModel:
    """The MJCF with coordinates x, y, yaw + the 18 body joints (nq = nv = 21)."""
    spec = mujoco.MjSpec.from_file(str(mjcf))
    spec.delete(spec.joint("floating_base"))
    for name in WHEEL_JOINTS + GRIPPER_JOINTS:
        spec.delete(spec.joint(name))
    for actuator in list(spec.actuators):
        spec.delete(actuator)
    base = spec.body("base_link")
    base.add_joint(name="base_x", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[1, 0, 0])
    base.add_joint(name="base_y", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[0, 1, 0])
    base.add_joint(name="base_yaw", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 0, 1])
    model = spec.compile()
    assert model.nq == model.nv == 21
    return model


@dataclass(frozen=True)
class MinkRun:
    """Output of the baseline: configurations in the r1opt order (T, 21), wall and CPU (process) time."""

    q: np.ndarray
    seconds: float
    iterations: np.ndarray
    cpu_seconds: float


class MinkRetargeter:
    """GMR-style two-table IK with mink on the planar-base MJCF."""

    def __init__(self, cfg: Config, damping: float = 0.5, max_iter: int = 10, improvement: float = 1e-3):
        self.model = planar_base_model(cfg.robot.mjcf)
        self.configuration = mink.Configuration(self.model)
        self.cfg, self.damping, self.max_iter, self.improvement = cfg, damping, max_iter, improvement
        self.tables = [
            {t.link: mink.FrameTask(t.link, "body", position_cost=getattr(t, s)[0], orientation_cost=getattr(t, s)[1],
                                    lm_damping=1.0)
             for t in cfg.retarget.tasks}
            for s in ("stage1", "stage2")
        ]
        self.limits = [mink.ConfigurationLimit(self.model)]
        names = ["base_x", "base_y", "base_yaw", *BODY_JOINTS]
        self.qpos_index = np.array([self.model.joint(n).qposadr[0] for n in names])

    def _error(self, tasks) -> float:
        return float(sum(np.linalg.norm(task.compute_error(self.configuration)) for task in tasks))

    def _solve_table(self, tasks) -> int:
        dt = self.model.opt.timestep
        iterations = 0
        error = self._error(tasks)
        while True:
            velocity = mink.solve_ik(self.configuration, tasks, dt, "daqp", self.damping, limits=self.limits)
            self.configuration.integrate_inplace(velocity, dt)
            iterations += 1
            next_error = self._error(tasks)
            if error - next_error <= self.improvement or iterations > self.max_iter:
                return iterations
            error = next_error

    def run(self, targets: TargetSequence, q0: np.ndarray) -> MinkRun:
        T = targets.positions.shape[0]
        qpos = np.zeros(self.model.nq)
        qpos[self.qpos_index] = q0
        self.configuration.update(qpos)
        out, iterations = np.empty((T, 21)), np.zeros(T, int)
        start, cpu_start = time.perf_counter(), time.process_time()
        for t in range(T):
            for tasks in self.tables:
                for k, link in enumerate(targets.link_names):
                    rotation = mink.SO3.from_matrix(targets.rotations[t, k])
                    pose = mink.SE3.from_rotation_and_translation(rotation, targets.positions[t, k])
                    tasks[link].set_target(pose)
                iterations[t] += self._solve_table(list(tasks.values()))
            out[t] = self.configuration.q[self.qpos_index]
        return MinkRun(out, time.perf_counter() - start, iterations, time.process_time() - cpu_start)
