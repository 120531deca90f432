"""``WarpTrackingEnv``: the tracking env of :mod:`r1opt.track.env` over N MuJoCo Warp worlds (``track.backend =
"warp"``), with observations, action decoding, rewards and terminations as torch operations over the worlds.

The physics is ``mujoco_warp`` (the ``gpu`` extra: ``mujoco-warp``, ``warp-lang``) on one warp device: a CUDA GPU
when there is one, else the CPU (for development: the first step compiles the kernels, tens of seconds). Its state
arrays are torch tensors on the same memory (``wp.to_torch``), so actions come in and observations go out as
tensors on that device with no copy, and rsl-rl trains on them there (:class:`~r1opt.track.vecenv.TrackingVecEnv`).

The maths is the CPU env's, one implementation of each: :class:`~r1opt.track.action.BaseDecode`,
:class:`~r1opt.track.rewards.TrackingReward`, :func:`~r1opt.track.sim.base_motion` and
:mod:`r1opt.track.observation` run on (N, ·) tensors (float32, warp's precision). What is the backend's own:

* **floor contacts**: the contact forces of every active contact (``mujoco_warp.contact_force``, contact frame,
  as ``mj_contactForce``), the norm of the force part summed per (world, wheel) for the contacts of a wheel geom
  with the floor; the deepest floor penetration of any other geom per world (the fall test's input);
* **reset**: ``mujoco_warp.reset_data`` on the finished worlds (as ``mj_resetData``), then the reference frame's
  ``qpos`` / ``qvel``; the frame is drawn with a torch generator (``seed``), uniform in ``[0, T − 1)``.

On a CUDA device warp launches on torch's current stream, so that the torch maths and the physics are ordered
without host synchronisation. The CUDA path has not run yet (no GPU where this was written: the tests and
``benchmarks/bench_track_warp.py`` ran on the CPU device); capturing the substeps as a CUDA graph, as mjlab does,
is not done.
"""

from __future__ import annotations

import contextlib
from types import ModuleType

import numpy as np

from r1opt.config import Config
from r1opt.errors import R1optError
from r1opt.feasibility.fall import FallTest
from r1opt.io import Reference
from r1opt.kinematics import BODY_JOINTS, RobotModel
from r1opt.kinematics.mujoco_model import load_mujoco_model
from r1opt.kinematics.planar import pose_error
from r1opt.planner import DecoderState
from r1opt.track.action import BaseState
from r1opt.track.env import NUM_ACTIONS, StepResult, build_decoder, servo_offsets
from r1opt.track.observation import observation_vector, reference_frame
from r1opt.track.rewards import TrackingReward
from r1opt.track.sim import RobotSensors, base_motion

NB = len(BODY_JOINTS)
#: contact and constraint rows allocated per world (the R1 Pro on the floor: 3-6 wheel contacts of 4 pyramid rows,
#: joint limits; a fall adds body contacts)
CONTACTS_PER_WORLD, CONSTRAINTS_PER_WORLD = 32, 256


class BackendError(R1optError):
    """The configured physics backend cannot run here (its package is missing)."""


def load_warp() -> tuple[ModuleType, ModuleType]:
    """``(warp, mujoco_warp)``, or a :class:`BackendError` naming the config key and the extra to install."""
    try:
        import mujoco_warp
        import warp
    except ImportError as error:
        raise BackendError(f'track.backend = "warp" needs the mujoco-warp package, not importable here ({error}); '
                           f'install the gpu extra (pip install -e ".[gpu]") or set track.backend = "mujoco"') from None
    return warp, mujoco_warp


class WarpTrackingEnv:
    """N MuJoCo Warp worlds tracking ``reference``; torch tensors in and out on :attr:`device` (see the module
    docstring). The interface of :class:`~r1opt.track.env.TrackingEnv` that training uses: ``reset``, ``step``,
    ``close``, ``num_envs``, ``max_steps``, ``contact_weight``, ``config``."""

    def __init__(self, reference: Reference, config: Config, num_envs: int, seed: int = 0,
                 robot: RobotModel | None = None, device: str | None = None):
        wp, self.mjw = load_warp()
        import torch

        self.wp, self.torch = wp, torch
        track = config.track
        self.reference, self.config, self.num_envs = reference, config, num_envs
        model = load_mujoco_model(config.robot.mjcf)
        model.opt.timestep = 1.0 / (track.policy_hz * track.substeps)
        self.sensors = sensors = RobotSensors(model)
        self.wp_device = wp.get_device(device)
        self.device = torch.device(wp.device_to_torch(self.wp_device))
        with wp.ScopedDevice(self.wp_device):
            self.mjw_model = self.mjw.put_model(model)
            self.mjw_data = self.mjw.make_data(model, nworld=num_envs, nconmax=CONTACTS_PER_WORLD,
                                               njmax=CONSTRAINTS_PER_WORLD)
            self._contact_ids = wp.array(np.arange(self.mjw_data.naconmax, dtype=np.int32), dtype=int)
            self._contact_force = wp.zeros(self.mjw_data.naconmax, dtype=wp.spatial_vector)
        d = self.mjw_data
        self.qpos, self.qvel, self.ctrl = wp.to_torch(d.qpos), wp.to_torch(d.qvel), wp.to_torch(d.ctrl)
        self._geoms, self._worlds = wp.to_torch(d.contact.geom), wp.to_torch(d.contact.worldid)
        self._dist = wp.to_torch(d.contact.dist)
        self._nacon, self._forces = wp.to_torch(d.nacon), wp.to_torch(self._contact_force)
        tensor, states = self.tensor, sensors.states
        self.qpos_ref, self.qvel_ref = (tensor(states.reference_qpos(reference)),
                                        tensor(states.reference_qvel(reference)))
        self.ref = {name: tensor(getattr(reference, name)) for name in
                    ("base_pose", "base_twist", "joint_pos", "joint_vel", "steer_angle", "wheel_rate")}
        self.servo_offset = tensor(servo_offsets(model, sensors, states.reference_qpos(reference),
                                                 states.reference_qvel(reference), reference.fps, track.feedforward))
        robot = robot if robot is not None else RobotModel.full(config.robot.urdf)
        self.decode = build_decoder(config, model, robot, sensors.joint_qpos[:NB]).to(tensor)
        self.reward = TrackingReward(track.reward, 1.0 / track.policy_hz)
        self.fall = FallTest.from_config(config.feasibility.rollout)
        self.index = {name: torch.as_tensor(np.asarray(value), device=self.device) for name, value in (
            ("joint_q", sensors.joint_qpos[:NB]), ("joint_v", sensors.joint_dof[:NB]),
            ("steer_q", sensors.joint_qpos[NB : NB + 3]), ("wheel_v", sensors.joint_dof[NB + 3 :]),
            ("body_u", sensors.actuator[:NB]), ("steer_u", sensors.actuator[NB : NB + 3]),
            ("wheel_u", sensors.actuator[NB + 3 :]), ("wheel_of_geom", sensors.wheel_of_geom))}
        self.substeps = track.substeps
        self.frames_per_step = reference.fps / track.policy_hz
        self.max_steps = max(1, round(track.episode_seconds * track.policy_hz))
        self.contact_weight = 0.0  # w_c(k), set by the trainer's curriculum
        self.generator = torch.Generator(device=self.device).manual_seed(seed)
        n = num_envs
        self.start = torch.zeros(n, dtype=torch.long, device=self.device)
        self.steps = torch.zeros(n, dtype=torch.long, device=self.device)
        self.action = torch.zeros(n, NUM_ACTIONS, device=self.device)
        self.observe_action = float(track.observe_previous_action)  # 0: the observation's action block is zeros
        self.body_from = self.ctrl[:, self.index["body_u"]]  # the body servo targets before this step's
        self.base_state = self.decode.initial_state(*(torch.zeros(n, 3, device=self.device) for _ in range(3)))

    def tensor(self, value) -> object:
        """A float32 tensor of ``value`` on the env's device (the precision of the warp state)."""
        return self.torch.as_tensor(np.asarray(value), dtype=self.torch.float32, device=self.device)

    def warp_scope(self) -> contextlib.ExitStack:
        """The context of every warp launch: the env's device and, on CUDA, torch's current stream."""
        wp, scope = self.wp, contextlib.ExitStack()
        scope.enter_context(wp.ScopedDevice(self.wp_device))
        if self.wp_device.is_cuda:
            scope.enter_context(wp.ScopedStream(wp.stream_from_torch(self.torch.cuda.current_stream(self.device))))
        return scope

    def close(self) -> None:
        """Nothing to stop (the worlds live as long as the env)."""

    @property
    def last_frame(self) -> int:
        return self.reference.num_frames - 1

    def frame(self, ahead: int = 0):
        """(N,) reference frames after ``steps + ahead`` policy steps (:func:`reference_frame`)."""
        return reference_frame(self.start, self.steps + ahead, self.frames_per_step, self.last_frame).long()

    # ----- reset -------------------------------------------------------------------------------------------
    def reset(self, seed: int | None = None, frame: int | None = None):
        """Reset every world (at ``frame``, or at random frames drawn from ``seed``); (N, OBS_SIZE) observations."""
        if seed is not None:
            self.generator.manual_seed(seed)
        self.reset_where(self.torch.ones(self.num_envs, dtype=self.torch.bool, device=self.device), frame)
        return self.observations()

    def reset_where(self, mask, frame: int | None = None) -> None:
        """Reference-state initialisation of the worlds where ``mask`` (N,) holds, at ``frame`` or at frames drawn
        uniformly in ``[0, T − 1)``."""
        torch, n = self.torch, self.num_envs
        if frame is None:
            drawn = torch.randint(0, max(1, self.last_frame), (n,), generator=self.generator, device=self.device)
        else:
            drawn = torch.full((n,), int(frame), dtype=torch.long, device=self.device)
        with self.warp_scope():
            self.mjw.reset_data(self.mjw_model, self.mjw_data, reset=self.wp.from_torch(mask))
        rows = mask[:, None]
        self.qpos.copy_(torch.where(rows, self.qpos_ref[drawn], self.qpos))
        self.qvel.copy_(torch.where(rows, self.qvel_ref[drawn], self.qvel))
        self.start = torch.where(mask, drawn, self.start)
        self.steps = torch.where(mask, 0, self.steps)
        self.action = torch.where(rows, 0.0, self.action)
        ref, index = self.ref, self.index
        for name, value in (("body_u", ref["joint_pos"][drawn, :NB] + self.servo_offset[drawn]),
                            ("steer_u", ref["steer_angle"][drawn]), ("wheel_u", ref["wheel_rate"][drawn])):
            self.ctrl[:, index[name]] = torch.where(rows, value, self.ctrl[:, index[name]])  # the frame's targets
        fresh = self.decode.initial_state(ref["base_twist"][drawn], ref["steer_angle"][drawn], ref["wheel_rate"][drawn])
        old = self.base_state
        wheels = DecoderState(*(torch.where(rows, getattr(fresh.wheels, k), getattr(old.wheels, k))
                                for k in ("target", "steer", "rate", "moving")))
        self.base_state = BaseState(torch.where(rows, fresh.filtered, old.filtered),
                                    torch.where(rows, fresh.applied, old.applied), wheels)

    # ----- readings ----------------------------------------------------------------------------------------
    def read_base(self, frame):
        """(pose (N, 3), twist (N, 3), gravity (N, 3), tilt (N,)) of the bases, ψ unwrapped near the reference's
        heading at ``frame`` (:func:`~r1opt.track.sim.base_motion`)."""
        torch, b, d = self.torch, self.sensors.base_qpos, self.sensors.base_dof
        q, v = self.qpos, self.qvel
        yaw, vx, vy, gravity, tilt = base_motion(torch, q[:, b + 3], q[:, b + 4], q[:, b + 5], q[:, b + 6],
                                                 v[:, d], v[:, d + 1], self.ref["base_pose"][frame, 2])
        pose = torch.stack([q[:, b], q[:, b + 1], yaw], -1)
        return pose, torch.stack([vx, vy, v[:, d + 5]], -1), torch.stack(gravity, -1), tilt

    def floor_contacts(self):
        """(N, 3) norm of the floor's contact force on each wheel (N), summed over its contacts, and (N,) the deepest
        floor penetration by any other geom (m, ≥ 0: the fall test's input)."""
        torch, n = self.torch, self.num_envs
        with self.warp_scope():
            self.mjw.contact_force(self.mjw_model, self.mjw_data, self._contact_ids, False, self._contact_force)
        geoms, worlds = self._geoms.long(), self._worlds.long()
        floor = self.sensors.contacts.floor
        active = torch.arange(len(worlds), device=self.device) < self._nacon[0]
        on_floor = active & ((geoms[:, 0] == floor) | (geoms[:, 1] == floor))
        other = torch.where(geoms[:, 0] == floor, geoms[:, 1], geoms[:, 0]).clamp(min=0)
        wheel = self.index["wheel_of_geom"][other]
        on_wheel = on_floor & (wheel >= 0)
        slot = torch.where(on_wheel, worlds * 3 + wheel, 3 * n)  # the last slot gathers everything else
        force = torch.zeros(3 * n + 1, device=self.device).index_add_(0, slot, self._forces[:, :3].norm(dim=-1))
        depth = torch.zeros(n + 1, device=self.device).scatter_reduce_(
            0, torch.where(on_floor & (wheel < 0), worlds, n), -self._dist, reduce="amax")
        return force[:-1].reshape(n, 3), depth[:-1]

    def observations(self, base=None):
        """(N, OBS_SIZE) float32 observations (:func:`~r1opt.track.observation.observation_vector`); ``base``: the
        :meth:`read_base` of the current state when already taken."""
        f, ref, index = self.frame(), self.ref, self.index
        pose, twist, gravity, _ = self.read_base(f) if base is None else base
        phase = (f / max(1, self.last_frame)).float()[:, None]
        return observation_vector(
            phase, self.qpos[:, index["joint_q"]], ref["joint_pos"][f, :NB], self.qvel[:, index["joint_v"]],
            ref["joint_vel"][f, :NB], self.qpos[:, index["steer_q"]], self.qvel[:, index["wheel_v"]],
            pose_error(ref["base_pose"][f], pose, self.torch), twist, gravity, self.action * self.observe_action)

    # ----- step --------------------------------------------------------------------------------------------
    def command(self, actions) -> None:
        """Decode (N, 21) ``actions`` and write the actuator targets of every world."""
        f, target, ref, index = self.frame(), self.frame(ahead=1), self.ref, self.index
        pose = self.read_base(f)[0]
        command, self.base_state = self.decode(actions, ref["base_pose"][f], ref["base_twist"][f],
                                               ref["joint_pos"][target, :NB], pose, self.base_state)
        self.action = command.action
        self.body_from = self.ctrl[:, index["body_u"]]  # (advanced indexing: a copy)
        self.ctrl[:, index["body_u"]] = command.body + self.servo_offset[target]
        self.ctrl[:, index["steer_u"]] = command.steer
        self.ctrl[:, index["wheel_u"]] = command.rate

    def physics(self) -> None:
        """``substeps`` physics steps of every world, the body servo targets ramped linearly from
        :attr:`body_from` to the step's (the CPU env's first-order hold)."""
        body = self.index["body_u"]
        start, end = self.body_from, self.ctrl[:, body]
        with self.warp_scope():
            for s in range(1, self.substeps + 1):
                self.ctrl[:, body] = start + (s / self.substeps) * (end - start)
                self.mjw.step(self.mjw_model, self.mjw_data)
        self.steps += 1

    def step(self, actions) -> StepResult:
        """One policy step of every world; finished ones are reset (their observation is the new episode's)."""
        torch, previous = self.torch, self.action
        self.command(torch.as_tensor(actions, device=self.device).float())
        self.physics()
        f, ref = self.frame(), self.ref
        base = self.read_base(f)
        pose, tilt = base[0], base[3]
        position_error = ref["base_pose"][f, :2] - pose[:, :2]
        yaw_error = pose_error(ref["base_pose"][f], pose, torch)[:, 2]
        joints = self.qpos[:, self.index["joint_q"]] - ref["joint_pos"][f, :NB]
        position = position_error.norm(dim=-1)
        finite = torch.isfinite(self.qpos).all(-1)
        forces, ground_depth = self.floor_contacts()
        terminated = self.fall.down(tilt, ground_depth, finite) | self.fall.lost(position)
        terms, reward = self.reward.terms(position_error, yaw_error, joints, forces, self.action - previous,
                                          self.contact_weight)
        terms, reward = torch.where(finite[:, None], terms, 0.0), torch.where(finite, reward, 0.0)
        timed_out = ~terminated & ((f >= self.last_frame) | (self.steps >= self.max_steps))
        done = terminated | timed_out
        if bool(done.any()):  # (reset_data's kernels visit every world: skipped on the steps where none ended)
            self.reset_where(done)
            base = None
        obs = self.observations(base)
        return StepResult(obs, reward, terminated, timed_out, terms, position, yaw_error.abs(),
                          joints.square().mean(-1).sqrt(), tilt)
