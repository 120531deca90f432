"""Layer 4, optional and most expensive (paper §8): a MuJoCo dynamics rollout of the reference.

The robot starts at frame 0's state on the floor and the MJCF's actuators track the reference: position
servos (PD) on the torso, arm and steering joints take ``joint_pos``, velocity servos on the rolling joints
take the decoder's ``wheel_rate``; each reference frame holds its command for ``n = round(1 / (fps Δt_sim))``
physics steps of ``1 / (fps n)`` s, so simulated and reference time agree (n steps of the MJCF's own Δt_sim
would drift by up to a half step per frame: 2 % at 30 fps and 2 ms). The base moves only through the wheel–floor
contacts. Frame ``t`` fails when the robot falls — the base tilt ``θ = arccos(1 − 2 (q_x² + q_y²))`` (angle of
the base z axis from world z) exceeds ``max_tilt_deg``, or a body other than the wheels touches the floor (a torso
the servos cannot hold up) —
or when the simulated base is farther than ``max_base_error`` (xy) from the reference base
(:class:`~r1opt.feasibility.fall.FallTest`, the tracking environment's termination too). The robot
cannot get up: after a fall the rollout stops and every later frame fails.
"""

from __future__ import annotations

import copy

import mujoco
import numpy as np

from r1opt.feasibility.collision import RobotContacts
from r1opt.feasibility.config import RolloutConfig
from r1opt.feasibility.fall import FallTest
from r1opt.feasibility.mujoco_state import MujocoStates
from r1opt.feasibility.result import LayerResult
from r1opt.io import Reference
from r1opt.kinematics import ACTIVE_JOINTS, ROLL_JOINTS


class RolloutLayer:
    """PD tracking of the reference in MuJoCo; fails on a fall or on losing the base trajectory."""

    name = "rollout"
    uses_trajectory = False  # checks the Reference (MuJoCo states), not a RobotTrajectory

    def __init__(self, model: mujoco.MjModel, config: RolloutConfig, tolerance: float):
        self.model = copy.deepcopy(model)  # its own copy: simulate() sets the timestep per reference
        self.base_timestep = float(model.opt.timestep)
        self.data = mujoco.MjData(self.model)
        self.states = MujocoStates(self.model)
        self.config = config
        self.tolerance = tolerance
        self.actuator = np.array([self.model.actuator(name).id for name in ACTIVE_JOINTS])
        self.rolling = np.isin(ACTIVE_JOINTS, ROLL_JOINTS)
        self.contacts = RobotContacts(self.model)
        self.fall = FallTest.from_config(config)

    def commands(self, reference: Reference) -> np.ndarray:
        """(T, nu) actuator commands: joint targets for position servos, rolling rates for the wheel servos."""
        ctrl = np.zeros((reference.num_frames, self.model.nu))
        ctrl[:, self.actuator[~self.rolling]] = reference.joint_pos[:, ~self.rolling]
        ctrl[:, self.actuator[self.rolling]] = reference.wheel_rate
        return ctrl

    def simulate(self, reference: Reference) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per frame after its physics steps: base tilt (rad), base xy error (m) and whether the robot is
        down (fallen over or lying on the floor); frames after a fall are down with inf tilt and error."""
        model, data = self.model, self.data
        self.states.set_state(data, self.states.reference_qpos(reference)[0], self.states.reference_qvel(reference)[0])
        substeps = max(1, round(1.0 / (reference.fps * self.base_timestep)))
        model.opt.timestep = 1.0 / (reference.fps * substeps)  # exactly one frame per `substeps` steps: no drift
        ctrl = self.commands(reference)
        base = self.states.base_qpos
        T = reference.num_frames
        tilt, error, down = np.full(T, np.inf), np.full(T, np.inf), np.ones(T, dtype=bool)
        for t in range(T):
            data.ctrl[:] = ctrl[t]
            mujoco.mj_step(model, data, nstep=substeps)
            tilt[t] = self.states.tilt(data.qpos)
            error[t] = np.linalg.norm(data.qpos[base : base + 2] - reference.base_pose[t, :2])
            down[t] = self.fall.down(tilt[t], self.contacts.depths(data)[1], bool(np.isfinite(data.qpos).all()))
            if down[t]:
                break
        return tilt, error, down

    def check(self, reference: Reference) -> LayerResult:
        tilt, error, down = self.simulate(reference)
        lost = self.fall.lost(error)
        first = int(np.argmax(down | lost))
        if down[first]:
            reason = (f"the robot falls (tilt {np.degrees(tilt[first]):.1f} deg, a body on the floor or tilt > "
                      f"{self.config.max_tilt_deg:g} deg) at frame {first}")
        else:
            reason = (f"the base drifts {error[first]:.2f} m (> {self.config.max_base_error:g} m) from the reference "
                      f"at frame {first}")
        finite = np.isfinite(tilt)
        metrics = {"max_tilt_deg": float(np.degrees(tilt[finite].max(initial=0.0))),
                   "max_base_error_m": float(error[finite].max(initial=0.0)), "simulated_frames": int(finite.sum())}
        return LayerResult.from_mask(self.name, down | lost, self.tolerance, reason, metrics)
