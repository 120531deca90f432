"""``TrackingEnv``: N MuJoCo copies of the R1 Pro tracking one reference with the BaseDecode action (paper §12).

One ``MjModel``, one ``MjData`` per environment (CPU). Each policy step decodes the 21-D action of every
environment (:class:`~r1opt.track.action.BaseDecode`; residual mode targets the reference joints of the frame the
step ends on; with ``track.feedforward`` the body targets are shifted by that frame's servo feed-forward offset
``(τ_ff + k_v q̇_ref) / k_p``, :func:`servo_offsets`, as the rollout layer drives its servos), ramps the body
servos' targets linearly from the previous step's to the new ones over ``substeps`` physics steps of
``1 / (policy_hz · substeps)`` s, ``u_s = u_{t−1} + (s / n) (u_t − u_{t−1})``, s = 1..n (the rollout layer's
first-order hold: a target held for the whole step makes the servos lag the reference by about a frame, a PD
replay error ∝ q̇_ref that the ramp cut from 11 to 1.8 mrad RMS on the demo) and holds the steering and rolling
commands (the decoder rate-limits them; ramped as well, a wheel of a PD-replayed walk lost the floor on 12 of 40
steps), stepped on ``track.threads`` threads (``mj_step`` releases the GIL), and advances the reference by
``fps / policy_hz`` frames.

* **reset** (reference-state initialisation): a random frame ``f`` of the reference (``0 ≤ f < T − 1``); the
  robot takes that frame's MuJoCo state (:class:`~r1opt.feasibility.mujoco_state.MujocoStates`: base on the
  floor, joints and velocities of the reference), the decoder the frame's wheel commands, the actuators the
  frame's reference targets (the first step's body ramp starts there).
* **observation** (float32, :data:`OBS_SIZE`): phase ``f / (T − 1)``; body joint positions, their reference,
  body joint velocities, their reference (18 each); steering angles and rolling rates (3 each); the base-frame
  pose error to the reference ``[R(ψ)ᵀ (p_ref − p); wrap(ψ_ref − ψ)]``; the base-frame twist; gravity in the
  base frame; the previous (clipped) action (21; zeros unless ``track.observe_previous_action``: observed, it let
  PPO's noisy updates grow a feedback of the previous noisy action into the next one, ∂a_t/∂ā_{t−1} of spectral
  radius 0.004 → 0.2 → 0.85 after 0, 50, 100 iterations, which integrates the exploration noise: the walk's joint
  RMSE rose from 1.3 to 4 mrad as the training reward fell).
* **termination**: a fall as the rollout layer defines it (:class:`~r1opt.feasibility.fall.FallTest` on
  ``[feasibility.rollout]``: base tilt above ``max_tilt_deg``, anything but a wheel in the floor, a non-finite
  state, base xy error above ``max_base_error``). BeyondMimic's tracking task ends an episode on the anchor
  body's height error (0.25 m) and orientation error (0.8 rad; the 15° tilt here is stricter) and on an end
  effector's height error (0.25 m), and penalises undesired contacts; a wheeled base has no feet to replace, so
  any other body on the floor is a fall;
  **time-out**: the reference's last frame or ``episode_seconds``. A finished environment is reset at once.

Each step reads every environment's state once (:class:`Tracking`: frame, base reading, pose and joint errors);
the observation, reward, termination and the next step's base decoding use that one reading.
"""

from __future__ import annotations

import math
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import mujoco
import numpy as np

from r1opt.config import Config
from r1opt.feasibility.fall import FallTest
from r1opt.feasibility.feedforward import PositionServos, feedforward_torques
from r1opt.io import Reference
from r1opt.kinematics import BODY_JOINTS, RobotModel
from r1opt.kinematics.mujoco_model import load_mujoco_model
from r1opt.kinematics.planar import pose_error
from r1opt.planner import ReactivePlanner, WheelDecoder, WheelGeometry
from r1opt.track.action import BaseDecode, BaseState, DirectionalScaling, ResidualJoints
from r1opt.track.observation import observation_vector, reference_frame
from r1opt.track.rewards import RewardTerms, TrackingReward
from r1opt.track.sim import BaseReading, RobotSensors

NUM_ACTIONS = 21
OBS_SIZE = 1 + 4 * 18 + 3 + 3 + 3 + 3 + 3 + NUM_ACTIONS
NB = len(BODY_JOINTS)


@dataclass(frozen=True)
class StepResult:
    """What :meth:`TrackingEnv.step` returns for all N environments (observations after auto-resets)."""

    obs: np.ndarray  # (N, OBS_SIZE) float32
    reward: np.ndarray  # (N,)
    terminated: np.ndarray  # (N,) bool: a fall, a lost base or a non-wheel floor contact
    timed_out: np.ndarray  # (N,) bool
    terms: np.ndarray  # (N, 5) r_base, r_joint, r_focus, r_contact, r_rate
    position_error: np.ndarray  # (N,) m, base xy
    yaw_error: np.ndarray  # (N,) rad, |wrapped|
    joint_rmse: np.ndarray  # (N,) rad, body joints
    tilt: np.ndarray  # (N,) rad, base tilt


@dataclass(frozen=True)
class Tracking:
    """One environment's state against its current reference frame, read once per step."""

    frame: int
    base: BaseReading
    pose_error: np.ndarray  # (3,) [R(ψ)ᵀ (p_ref − p); wrap(ψ_ref − ψ)], base frame
    joint_error: np.ndarray  # (18,) q − q_ref of the body joints


@dataclass
class _Episode:
    start: int  # reference frame of the reset
    steps: int  # policy steps since the reset
    tracking: Tracking | None = None  # the state read after the last step (or the reset)


def set_row(state: BaseState, i: int, fresh: BaseState) -> None:
    """Write one environment's base-decoding state ``fresh`` (each field (3,)) into row ``i`` of the batched
    ``state`` (each field (N, 3))."""
    for name in ("filtered", "applied"):
        getattr(state, name)[i] = getattr(fresh, name)
    for name in ("target", "steer", "rate", "moving"):
        getattr(state.wheels, name)[i] = getattr(fresh.wheels, name)


def build_decoder(config: Config, model: mujoco.MjModel, robot: RobotModel, body_qpos: np.ndarray) -> BaseDecode:
    """The BaseDecode pipeline for ``model``: limits and default pose from the MJCF, body mode, planner and decoder
    from config; the base action scale ``k = base_init_noise_std / init_noise_std``."""
    track, dt = config.track, 1.0 / config.track.policy_hz
    lower, upper = (bound.copy() for bound in model.jnt_range[[model.joint(n).id for n in BODY_JOINTS]].T)
    if track.action_mode == "absolute":
        body = DirectionalScaling(model.qpos0[body_qpos].copy(), lower, upper, track.joint_limit_scale)
    else:
        body = ResidualJoints(track.residual_scale, lower, upper)
    decoder = WheelDecoder(WheelGeometry.from_model(robot), config.planner.decoder, dt)
    return BaseDecode(body, np.array(track.base_offset_max), track.action_clip,
                      track.ppo.base_init_noise_std / track.ppo.init_noise_std, ReactivePlanner(config.planner, dt),
                      decoder)


def servo_offsets(model: mujoco.MjModel, sensors: RobotSensors, qpos_ref: np.ndarray, qvel_ref: np.ndarray,
                  fps: float, enabled: bool) -> np.ndarray:
    """(T, 18) per-frame offsets of the body servos' targets, ``u − q_ref = (τ_ff + k_v q̇_ref) / k_p``: the
    rollout layer's inverse-dynamics feed-forward (:mod:`r1opt.feasibility.feedforward`) along the reference states,
    added to whatever body target the action decodes to (``track.feedforward``; zeros when off: pure PD)."""
    if not enabled:
        return np.zeros((len(qpos_ref), NB))
    servos = PositionServos.of(model, sensors.actuator[:NB])
    tau_ff = feedforward_torques(model, servos, qpos_ref, qvel_ref, fps)
    return servos.targets(np.zeros_like(tau_ff), qvel_ref[:, servos.dof], tau_ff)


class TrackingEnv:
    """N environments tracking ``reference``; numpy in, numpy out (see :mod:`r1opt.track.vecenv` for torch)."""

    def __init__(self, reference: Reference, config: Config, num_envs: int, seed: int = 0,
                 robot: RobotModel | None = None):
        track = config.track
        self.reference, self.config, self.num_envs = reference, config, num_envs
        self.model = load_mujoco_model(config.robot.mjcf)
        self.model.opt.timestep = 1.0 / (track.policy_hz * track.substeps)
        self.data = [mujoco.MjData(self.model) for _ in range(num_envs)]
        self.sensors = RobotSensors(self.model)
        states = self.sensors.states
        self.qpos_ref, self.qvel_ref = states.reference_qpos(reference), states.reference_qvel(reference)
        self.servo_offset = servo_offsets(self.model, self.sensors, self.qpos_ref, self.qvel_ref, reference.fps,
                                          track.feedforward)
        robot = robot if robot is not None else RobotModel.full(config.robot.urdf)
        self.decode = build_decoder(config, self.model, robot, self.sensors.joint_qpos[:NB])
        self.reward = TrackingReward(track.reward, 1.0 / track.policy_hz)
        self.substeps = track.substeps
        self.ramp = np.arange(1, track.substeps + 1)[:, None] / track.substeps  # s / n, s = 1..n
        self.body_from = np.zeros((num_envs, NB))  # each env's body servo targets before this step's
        self.frames_per_step = reference.fps / track.policy_hz
        self.max_steps = max(1, round(track.episode_seconds * track.policy_hz))
        self.fall = FallTest.from_config(config.feasibility.rollout)  # a fall as the rollout layer defines it
        self.contact_weight = 0.0  # w_c(k), set by the trainer's curriculum
        self.rng = np.random.default_rng(seed)
        self.episodes: list[_Episode] = [None] * num_envs  # type: ignore[list-item]
        self.actions = np.zeros((num_envs, NUM_ACTIONS))  # each env's previous clipped action
        self.observe_action = float(track.observe_previous_action)  # 0: the observation's action block is zeros
        # the base decoding of all environments as one batch (N, 3) (:class:`~r1opt.track.action.BaseDecode`)
        self.base_state = self.decode.initial_state(*(np.zeros((num_envs, 3)) for _ in range(3)))
        threads = min(track.threads, num_envs)
        self._chunks = [chunk.tolist() for chunk in np.array_split(np.arange(num_envs), threads)]
        self._pool = ThreadPoolExecutor(threads, thread_name_prefix="track-physics") if threads > 1 else None

    def close(self) -> None:
        """Stop the physics threads."""
        if self._pool is not None:
            self._pool.shutdown()
            self._pool = None

    @property
    def last_frame(self) -> int:
        return self.reference.num_frames - 1

    def frame(self, i: int, ahead: int = 0) -> int:
        """Reference frame of environment ``i`` after ``steps + ahead`` policy steps: the nearest frame to that time,
        ties to the later one (Python's round() goes to even: 1.5 frames per step gave 0, 2, 3, 4, 6, ...)."""
        episode = self.episodes[i]
        return reference_frame(episode.start, episode.steps + ahead, self.frames_per_step, self.last_frame)

    # ----- reset -------------------------------------------------------------------------------------------
    def reset(self, seed: int | None = None, frame: int | None = None) -> np.ndarray:
        """Reset every environment (at ``frame``, or at random frames drawn from ``seed``); (N, OBS_SIZE)
        observations."""
        if seed is not None:
            self.rng = np.random.default_rng(seed)
        for i in range(self.num_envs):
            self.reset_env(i, frame)
        return self.observations()

    def reset_env(self, i: int, frame: int | None = None) -> None:
        """Reference-state initialisation of environment ``i`` at ``frame`` (default: uniform in ``[0, T − 1)``)."""
        ref = self.reference
        f = int(self.rng.integers(0, max(1, self.last_frame))) if frame is None else int(frame)
        self.sensors.set_state(self.data[i], self.qpos_ref[f], self.qvel_ref[f])
        set_row(self.base_state, i, self.decode.initial_state(ref.base_twist[f], ref.steer_angle[f],
                                                              ref.wheel_rate[f]))
        self.actions[i] = 0.0
        self.episodes[i] = _Episode(f, 0)
        self.episodes[i].tracking = self.track(i)
        self.write_ctrl(self.data[i], ref.joint_pos[f, :NB] + self.servo_offset[f], ref.steer_angle[f],
                        ref.wheel_rate[f])

    def write_ctrl(self, data: mujoco.MjData, body: np.ndarray, steer: np.ndarray, rate: np.ndarray) -> None:
        """The actuator targets: body servos, steering servos, rolling-rate servos."""
        s = self.sensors
        data.ctrl[s.actuator[:NB]] = body
        data.ctrl[s.actuator[NB : NB + 3]] = steer
        data.ctrl[s.actuator[NB + 3 :]] = rate

    # ----- observations and rewards ------------------------------------------------------------------------
    def track(self, i: int) -> Tracking:
        """Read environment ``i``'s state against its current reference frame (once per step: :meth:`step` keeps
        it in the episode for the observation, the reward and the next action's decoding)."""
        f, ref, data = self.frame(i), self.reference, self.data[i]
        base = self.sensors.base(data, float(ref.base_pose[f, 2]))
        joints = data.qpos[self.sensors.joint_qpos[:NB]] - ref.joint_pos[f, :NB]
        error = pose_error(ref.base_pose[f].tolist(), base.pose.tolist(), math)  # on floats: one pose
        return Tracking(f, base, np.array(error), joints)

    def observation(self, i: int) -> np.ndarray:
        """The observation vector of environment ``i`` in the state last read (see the module docstring)."""
        data, ref, s, episode = self.data[i], self.reference, self.sensors, self.episodes[i]
        tracking, f = episode.tracking, episode.tracking.frame
        return observation_vector(
            np.array([f / max(1, self.last_frame)]), data.qpos[s.joint_qpos[:NB]], ref.joint_pos[f, :NB],
            data.qvel[s.joint_dof[:NB]], ref.joint_vel[f, :NB], data.qpos[s.joint_qpos[NB : NB + 3]],
            data.qvel[s.joint_dof[NB + 3 :]], tracking.pose_error, tracking.base.twist, tracking.base.gravity,
            self.actions[i] * self.observe_action).astype(np.float32)

    def observations(self) -> np.ndarray:
        return np.stack([self.observation(i) for i in range(self.num_envs)])

    def evaluate(self, i: int) -> RewardTerms:
        """The reward terms of environment ``i``'s state last read. The base term takes the base-frame position
        error: ``‖R(ψ)ᵀ Δp‖ = ‖Δp‖``."""
        tracking = self.episodes[i].tracking
        forces, _ = self.sensors.floor_contacts(self.data[i])
        return self.reward(tracking.pose_error[:2], float(tracking.pose_error[2]), tracking.joint_error, forces,
                           np.zeros(NUM_ACTIONS), self.contact_weight)

    # ----- step --------------------------------------------------------------------------------------------
    def command(self, actions: np.ndarray) -> None:
        """Decode the (N, 21) ``actions`` as one batch (from the states last read) and write every environment's
        actuator targets."""
        ref, n = self.reference, self.num_envs
        f = np.array([episode.tracking.frame for episode in self.episodes])
        target = np.array([self.frame(i, ahead=1) for i in range(n)])
        pose = np.array([episode.tracking.base.pose for episode in self.episodes])
        command, self.base_state = self.decode(actions, ref.base_pose[f], ref.base_twist[f], ref.joint_pos[target, :NB],
                                               pose, self.base_state)
        self.actions = command.action
        body = command.body + self.servo_offset[target]
        for i, data in enumerate(self.data):
            self.write_ctrl(data, body[i], command.steer[i], command.rate[i])

    def _physics(self, envs: list[int]) -> None:
        model, body = self.model, self.sensors.actuator[:NB]
        for i in envs:
            data, start = self.data[i], self.body_from[i]
            for targets in start + self.ramp * (data.ctrl[body] - start):  # ends on the step's targets
                data.ctrl[body] = targets
                mujoco.mj_step(model, data)

    def physics(self) -> None:
        """``substeps`` physics steps of every environment, the body servo targets ramped from :attr:`body_from` to
        the step's; the chunks of environments on parallel threads."""
        if self._pool is None:
            self._physics(list(range(self.num_envs)))
        else:
            list(self._pool.map(self._physics, self._chunks))
        for episode in self.episodes:
            episode.steps += 1

    def step(self, actions: np.ndarray) -> StepResult:
        """One policy step of every environment; finished ones are reset (their observation is the new episode's).
        The decoding and the reward are batched over the environments; reading each one's state is a loop."""
        n, sensors, previous = self.num_envs, self.sensors, self.actions
        for i, data in enumerate(self.data):
            self.body_from[i] = data.ctrl[sensors.actuator[:NB]]
        self.command(np.asarray(actions, dtype=float))
        self.physics()
        forces, depth, finite = np.zeros((n, 3)), np.zeros(n), np.zeros(n, dtype=bool)
        for i, (episode, data) in enumerate(zip(self.episodes, self.data)):
            episode.tracking = self.track(i)
            forces[i], depth[i] = sensors.floor_contacts(data)
            finite[i] = np.isfinite(data.qpos).all()
        tracking = [episode.tracking for episode in self.episodes]
        error, joints = np.array([t.pose_error for t in tracking]), np.array([t.joint_error for t in tracking])
        tilt = np.array([t.base.tilt for t in tracking])
        position, yaw = np.hypot(error[:, 0], error[:, 1]), np.abs(error[:, 2])
        terminated = self.fall.down(tilt, depth, finite) | self.fall.lost(position)
        terms, reward = self.reward.terms(error[:, :2], error[:, 2], joints, forces, self.actions - previous,
                                          self.contact_weight)
        terms[~finite], reward[~finite] = 0.0, 0.0
        frames, steps = np.array([t.frame for t in tracking]), np.array([e.steps for e in self.episodes])
        timed_out = ~terminated & ((frames >= self.last_frame) | (steps >= self.max_steps))
        for i in np.flatnonzero(terminated | timed_out):
            self.reset_env(int(i))
        rmse = np.sqrt(np.mean(joints**2, axis=-1))
        return StepResult(self.observations(), reward, terminated, timed_out, terms, position, yaw, rmse, tilt)
