"""Raw clip → reference: time scaling, base planning, wheel decoding and body FK (``DESIGN.md`` planner stage).

1. TOPP-RA time scaling of base + body joints when the clip breaks a limit at its own speed (the base's
   acceleration and wheel limits judged on its low-passed version, ``timescale.py``), and once more where the
   decoded wheels (step 3) would not realise the planned twist within ``planner.wheel_twist_error_max``
   (``slip.py``: slower time where a wheel still turns), then steps 2–3 again (up to :data:`SLIP_PASSES` times);
2. reference twist of the (re-timed) raw base by forward differences, tracked by the ``reactive`` or
   ``mpc`` planner;
3. the planned twists decoded into steering angles and rolling rates, the steering targets chosen over the
   whole clip (``lookahead``, :mod:`r1opt.planner.steering`: no swing by π at speed that a slower frame allows);
4. FK of the full model (the MJCF, ``bodies.py``) at the planned base pose with the 24 active joints.

The reference's ``base_pose`` is the *planned* base (the integral of the commanded twists), so the
wheel commands, the base and the body states are one consistent motion; its distance to the raw
base is recorded in ``meta["tracking"]``, how closely the wheels realise the planned twist in
``meta["wheel_twist_error"]`` (:func:`~r1opt.planner.decoder.recomposition_error`).
"""

from __future__ import annotations

import time
from typing import Literal

import numpy as np

from r1opt.config import Config, stage_hash
from r1opt.io import RawMotion, Reference, code_version
from r1opt.io.raw import meta_summary
from r1opt.kinematics import BODY_JOINTS, RobotModel
from r1opt.planner.bodies import BodyKinematics
from r1opt.planner.decoder import WheelCommands, WheelDecoder, WheelGeometry, recomposition_error
from r1opt.planner.mpc import MpcPlanner
from r1opt.planner.reactive import ReactivePlanner
from r1opt.planner.slip import slip_speed_bounds
from r1opt.planner.timescale import TimeScaler, TimeScaling
from r1opt.planner.twist import reference_twist, unwrap_pose, world_velocity

PlannerKind = Literal["reactive", "mpc"]

#: slip re-timings at most per clip: a re-timed, re-planned swing can still lag (01_03 after one pass: 0.051 m/s
#: against wheel_twist_error_max 0.04)
SLIP_PASSES = 3


def make_planner(config: Config, dt: float, kind: PlannerKind | None = None) -> ReactivePlanner | MpcPlanner:
    """The base planner named by ``kind`` (default ``config.planner.kind``) for a clip at step ``dt``."""
    kind = kind or config.planner.kind
    return {"reactive": ReactivePlanner, "mpc": MpcPlanner}[kind](config.planner, dt)


def _timed(seconds: dict, name: str, function, *args):
    start = time.perf_counter()
    result = function(*args)
    seconds[name] = time.perf_counter() - start
    return result


def _joint_states(scaling: TimeScaling, wheels: WheelCommands, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """(T, 24) joint positions (body, steer, roll angle) and velocities (central differences, rolling rate)."""
    joint_pos = np.hstack([scaling.joint_pos, wheels.steer, wheels.roll_angle(dt)])
    if len(joint_pos) > 1:
        moving = np.gradient(np.hstack([scaling.joint_pos, wheels.steer]), dt, axis=0)
    else:
        moving = np.zeros((1, joint_pos.shape[1] - 3))
    return joint_pos, np.hstack([moving, wheels.rate])


class ReferencePlanner:
    """The planner stage for one config and robot: models, decoder geometry and TOPP-RA constraints built
    once, then :meth:`plan` per clip (see the module docstring)."""

    def __init__(self, config: Config, robot: RobotModel | None = None, bodies: BodyKinematics | None = None):
        self.config = config
        self.robot = robot or RobotModel.full(config.robot.urdf)
        self.bodies = bodies or BodyKinematics.from_mjcf(config.robot.mjcf, self.robot.link_names)
        self.geometry = WheelGeometry.from_model(self.robot)
        limit = self.robot.velocity_limits()[[self.robot.joint_v_index(name) for name in BODY_JOINTS]]
        self.scaler = TimeScaler(config.planner, self.geometry, limit)
        self.code_version, self.config_hash = code_version(), stage_hash(config, "plan")
        self._planners: dict[tuple[str, float], ReactivePlanner | MpcPlanner] = {}

    def base_planner(self, dt: float, kind: PlannerKind | None = None) -> ReactivePlanner | MpcPlanner:
        """The base planner of ``kind`` at step ``dt``, built on first use (the MPC's CasADi functions take
        ~25 ms to build) and kept: planning a clip leaves no state in it."""
        key = (kind or self.config.planner.kind, dt)
        if key not in self._planners:
            self._planners[key] = make_planner(self.config, dt, key[0])
        return self._planners[key]

    def plan(self, raw: RawMotion, kind: PlannerKind | None = None) -> Reference:
        """Plan the base of a raw clip, decode its wheels and build the reference."""
        config, dt = self.config, 1.0 / raw.fps
        seconds: dict[str, float] = {}
        base = unwrap_pose(raw.base_pose)
        scaling = _timed(seconds, "time_scaling_s", self.scaler.scale, base, raw.joint_pos, raw.fps)
        planner = _timed(seconds, "planner_build_s", self.base_planner, dt, kind)
        plan = _timed(seconds, "planner_s", planner.plan, scaling.base_pose, reference_twist(scaling.base_pose, dt))
        decoder = WheelDecoder(self.geometry, config.planner.decoder, dt)
        wheels = _timed(seconds, "decoder_s", decoder.decode, plan.twist, None, True)
        start = time.perf_counter()
        bounds = None
        for _ in range(SLIP_PASSES):  # the wheels lag the twist: slower there, planned again (the bounds only tighten)
            more = slip_speed_bounds(self.geometry, wheels, plan.twist, scaling.path_time, scaling.time_scale, raw.fps,
                                     config.planner.wheel_twist_error_max, config.planner.decoder.s_on, raw.num_frames)
            if more is None:
                break
            bounds = more if bounds is None else np.minimum(bounds, more)
            slower = self.scaler.scale(base, raw.joint_pos, raw.fps, bounds)
            if not slower.feasible:
                break
            scaling = slower
            plan = planner.plan(scaling.base_pose, reference_twist(scaling.base_pose, dt))
            wheels = decoder.decode(plan.twist, None, True)
        seconds["slip_retiming_s"] = time.perf_counter() - start
        joint_pos, joint_vel = _joint_states(scaling, wheels, dt)
        states = _timed(seconds, "body_fk_s", self.bodies.states, plan.pose, world_velocity(plan.pose, plan.twist),
                        joint_pos, joint_vel)
        seconds["planner_step_mean_s"] = float(plan.step_seconds.mean())
        seconds["planner_step_max_s"] = float(plan.step_seconds.max())
        meta = {
            "code_version": self.code_version, "config_hash": self.config_hash, "planner": plan.planner,
            "timings": seconds, "source": raw.source, "raw_meta": meta_summary(raw.meta),
            "time_scaling": scaling.summary(), "tracking": plan.tracking_error(scaling.base_pose),
            "wheel_twist_error": recomposition_error(self.geometry, wheels, plan.twist, config.planner.decoder.s_on),
        }
        return Reference(
            fps=raw.fps, joint_pos=joint_pos, joint_vel=joint_vel, body_names=states.names,
            body_pos_w=states.pos_w, body_quat_w=states.quat_w, body_lin_vel_w=states.lin_vel_w,
            body_ang_vel_w=states.ang_vel_w, base_pose=plan.pose, base_twist=plan.twist, steer_angle=wheels.steer,
            wheel_rate=wheels.rate, time_scale=scaling.time_scale, meta=meta,
        )


def plan_reference(raw: RawMotion, config: Config, kind: PlannerKind | None = None,
                   robot: RobotModel | None = None, bodies: BodyKinematics | None = None) -> Reference:
    """Plan one raw clip (:class:`ReferencePlanner`; ``robot`` / ``bodies`` are loaded from the config when
    not given). To plan many clips, build one :class:`ReferencePlanner` and call its ``plan``."""
    return ReferencePlanner(config, robot, bodies).plan(raw, kind)
