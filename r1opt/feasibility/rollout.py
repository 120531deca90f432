"""Layer 4, optional and most expensive (paper §8): a MuJoCo dynamics rollout of the reference.

The robot starts at frame 0's state on the floor and the MJCF's actuators track the reference: position
servos on the torso, arm and steering joints take ``joint_pos`` with the reference's inverse dynamics as
feed-forward (``feedforward = true``, :mod:`r1opt.feasibility.feedforward`: target
``u = q_ref + (τ_ff + k_v q̇_ref) / k_p``, so the servo force is ``clamp(τ_ff + k_p e + k_v ė, forcerange)``),
or pure PD ``u = q_ref`` (``feedforward = false``, the ablation: it holds a load only by lagging it); velocity
servos on the rolling joints take the decoder's ``wheel_rate``. From frame ``t − 1`` to frame ``t`` the
commands ramp linearly (first-order hold: a held target would jump by ``q̇ / fps`` every frame, a force step
of ``k_p q̇ / fps``) over ``n = round(1 / (fps Δt_sim))`` physics steps of ``1 / (fps n)`` s, so simulated and
reference time agree (n steps of the MJCF's own Δt_sim would drift by up to a half step per frame: 2 % at
30 fps and 2 ms). The base moves only through the wheel–floor
contacts. Frame ``t`` fails when the robot falls — the base tilt ``θ = arccos(1 − 2 (q_x² + q_y²))`` (angle of
the base z axis from world z) exceeds ``max_tilt_deg``, or a body other than the wheels touches the floor (a torso
the servos cannot hold up) —
or when the simulated base is farther than ``max_base_error`` (xy) from the reference base
(:class:`~r1opt.feasibility.fall.FallTest`, the tracking environment's termination too). The robot
cannot get up: after a fall the rollout stops and every later frame fails. Metrics add the largest position
servo force as a fraction of its ``forcerange`` (``max_servo_load``, 1.0 = saturated, over every physics step)
and the servo that reached it, and the reference's own demand ``max |τ_ff| / limit`` (``max_feedforward_load``;
above 1 no controller within the effort limits can track it, and a failure's reason names the joint and frame).
"""

from __future__ import annotations

import copy

import mujoco
import numpy as np

from r1opt.feasibility.collision import RobotContacts
from r1opt.feasibility.config import RolloutConfig
from r1opt.feasibility.fall import FallTest
from r1opt.feasibility.feedforward import PositionServos, feedforward_targets, feedforward_torques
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
        self.servos = PositionServos.of(self.model, self.actuator[~self.rolling])
        self.fall = FallTest.from_config(config)

    def reference_states(self, reference: Reference) -> tuple[np.ndarray, np.ndarray]:
        """(T, nq) positions and (T, nv) velocities of the MJCF at the reference's frames."""
        return self.states.reference_qpos(reference), self.states.reference_qvel(reference)

    def feedforward(self, reference: Reference, states: tuple[np.ndarray, np.ndarray] | None = None) -> np.ndarray:
        """(T, k) ``τ_ff``: the reference's inverse dynamics at each position servo's joint (``states``: its
        :meth:`reference_states` when already built)."""
        qpos, qvel = states or self.reference_states(reference)
        return feedforward_torques(self.model, self.servos, qpos, qvel, reference.fps)

    def commands(self, reference: Reference, states: tuple[np.ndarray, np.ndarray], tau_ff: np.ndarray) -> np.ndarray:
        """(T, nu) actuator commands: joint targets (+ ``τ_ff`` with ``feedforward``) for position servos, rolling
        rates for the wheel servos."""
        ctrl = np.zeros((reference.num_frames, self.model.nu))
        if self.config.feedforward:
            ctrl[:, self.servos.actuator] = feedforward_targets(self.model, self.servos, *states, tau_ff)
        else:
            ctrl[:, self.servos.actuator] = reference.joint_pos[:, ~self.rolling]
        ctrl[:, self.actuator[self.rolling]] = reference.wheel_rate
        return ctrl

    def simulate(self, reference: Reference, states: tuple[np.ndarray, np.ndarray],
                 tau_ff: np.ndarray) -> tuple[np.ndarray, ...]:
        """Per frame after its physics steps: base tilt (rad), base xy error (m), whether the robot is
        down (fallen over or lying on the floor); frames after a fall are down with inf tilt and error; and
        (T, k) the largest |force| / limit of each position servo over the frame's steps (0 after a fall).
        ``states`` are :meth:`reference_states`, ``tau_ff`` :meth:`feedforward` (used with ``feedforward = true``)."""
        model, data = self.model, self.data
        self.states.set_state(data, states[0][0], states[1][0])
        substeps = max(1, round(1.0 / (reference.fps * self.base_timestep)))
        model.opt.timestep = 1.0 / (reference.fps * substeps)  # exactly one frame per `substeps` steps: no drift
        ctrl = self.commands(reference, states, tau_ff)
        base = self.states.base_qpos
        T = reference.num_frames
        tilt, error, down = np.full(T, np.inf), np.full(T, np.inf), np.ones(T, dtype=bool)
        load = np.zeros((T, len(self.servos.actuator)))
        actuators = self.servos.actuator
        ramp = np.arange(1, substeps + 1)[:, None] / substeps
        for t in range(T):
            # frame 0 is the initial state; the commands ramp linearly from frame t - 1's to frame t's
            for command in ctrl[t - 1] + ramp * (ctrl[t] - ctrl[t - 1]) if t else ():
                data.ctrl[:] = command
                mujoco.mj_step(model, data)
                np.maximum(load[t], np.abs(data.actuator_force[actuators]), out=load[t])
            tilt[t] = self.states.tilt(data.qpos)
            error[t] = np.linalg.norm(data.qpos[base : base + 2] - reference.base_pose[t, :2])
            down[t] = self.fall.down(tilt[t], self.contacts.depths(data)[1], bool(np.isfinite(data.qpos).all()))
            if down[t]:
                break
        return tilt, error, down, load / self.servos.force_limit  # max |f| / limit = max (|f| / limit): limits > 0

    def check(self, reference: Reference) -> LayerResult:
        states = self.reference_states(reference)
        tau_ff = self.feedforward(reference, states)
        tilt, error, down, load = self.simulate(reference, states, tau_ff)
        lost = self.fall.lost(error)
        first = int(np.argmax(down | lost))
        if down[first]:
            reason = (f"the robot falls (tilt {np.degrees(tilt[first]):.1f} deg, a body on the floor or tilt > "
                      f"{self.config.max_tilt_deg:g} deg) at frame {first}")
        else:
            reason = (f"the base drifts {error[first]:.2f} m (> {self.config.max_base_error:g} m) from the reference "
                      f"at frame {first}")
        limit = self.servos.force_limit
        demand = np.abs(tau_ff) / limit
        if (demand > 1.0).any():
            t, j = np.unravel_index(demand.argmax(), demand.shape)
            start = int(np.argmax((demand > 1.0).any(axis=1)))
            reason += (f"; the reference itself needs {abs(tau_ff[t, j]):.0f} N m at {self.servo_name(j)} (limit "
                       f"{limit[j]:g}) at frame {t}, beyond an effort limit from frame {start}")
        finite = np.isfinite(tilt)
        metrics = {"max_tilt_deg": float(np.degrees(tilt[finite].max(initial=0.0))),
                   "max_base_error_m": float(error[finite].max(initial=0.0)), "simulated_frames": int(finite.sum()),
                   "max_servo_load": float(load.max()), "max_servo": self.servo_name(int(load.max(axis=0).argmax())),
                   "max_feedforward_load": float(demand.max(initial=0.0))}
        return LayerResult.from_mask(self.name, down | lost, self.tolerance, reason, metrics)

    def servo_name(self, j: int) -> str:
        return self.model.actuator(int(self.servos.actuator[j])).name
