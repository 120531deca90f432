"""Raw clip → reference: time scaling, base planning, wheel decoding and body FK (``DESIGN.md`` planner stage).

1. TOPP-RA time scaling of base + body joints when the clip breaks a limit at its own speed;
2. reference twist by forward differences, tracked by the ``reactive`` or ``mpc`` planner;
3. the planned twists decoded into steering angles and rolling rates;
4. FK of the full model at the planned base pose with the 24 active joints.

The reference's ``base_pose`` is the *planned* base (the integral of the commanded twists), so the
wheel commands, the base and the body states are one consistent motion; its distance to the raw
base is recorded in ``meta["tracking"]``.
"""

from __future__ import annotations

import time
from typing import Literal

import numpy as np

from r1opt.config import Config, config_hash
from r1opt.io import RawMotion, Reference, code_version
from r1opt.kinematics import BODY_JOINTS, RobotModel
from r1opt.planner.bodies import body_states, full_model_state
from r1opt.planner.decoder import WheelDecoder, WheelGeometry
from r1opt.planner.mpc import MpcPlanner
from r1opt.planner.reactive import ReactivePlanner
from r1opt.planner.timescale import TimeScaler
from r1opt.planner.twist import reference_twist, unwrap_pose, world_velocity

PlannerKind = Literal["reactive", "mpc"]


def make_planner(config: Config, dt: float, kind: PlannerKind | None = None) -> ReactivePlanner | MpcPlanner:
    """The base planner named by ``kind`` (default ``config.planner.kind``) for a clip at step ``dt``."""
    kind = kind or config.planner.kind
    return {"reactive": ReactivePlanner, "mpc": MpcPlanner}[kind](config.planner, dt)


def _timed(seconds: dict, name: str, function, *args):
    start = time.perf_counter()
    result = function(*args)
    seconds[name] = time.perf_counter() - start
    return result


def plan_reference(raw: RawMotion, config: Config, kind: PlannerKind | None = None,
                   robot: RobotModel | None = None) -> Reference:
    """Plan the base of a raw clip, decode its wheels and build the reference (see the module docstring)."""
    robot = robot or RobotModel.full(config.robot.urdf)
    geometry = WheelGeometry.from_model(robot)
    dt = 1.0 / raw.fps
    seconds: dict[str, float] = {}
    body_velocity_limit = robot.velocity_limits()[[robot.joint_v_index(name) for name in BODY_JOINTS]]
    scaler = TimeScaler(config.planner, geometry, body_velocity_limit)
    scaling = _timed(seconds, "time_scaling_s", scaler.scale, unwrap_pose(raw.base_pose), raw.joint_pos, raw.fps)
    target_twist = reference_twist(scaling.base_pose, dt)
    planner = _timed(seconds, "planner_build_s", make_planner, config, dt, kind)
    plan = _timed(seconds, "planner_s", planner.plan, scaling.base_pose, target_twist)
    decoder = WheelDecoder(geometry, config.planner.decoder, dt)
    wheels = _timed(seconds, "decoder_s", decoder.decode, plan.twist)
    joint_pos = np.hstack([scaling.joint_pos, wheels.steer, wheels.roll_angle(dt)])
    joint_vel = np.hstack([np.gradient(scaling.joint_pos, dt, axis=0) if len(joint_pos) > 1 else np.zeros((1, 18)),
                           np.gradient(wheels.steer, dt, axis=0) if len(joint_pos) > 1 else np.zeros((1, 3)),
                           wheels.rate])
    start = time.perf_counter()
    q, v = full_model_state(robot, plan.pose, world_velocity(plan.pose, plan.twist), joint_pos, joint_vel)
    bodies = body_states(robot, q, v, robot.link_names)
    seconds["body_fk_s"] = time.perf_counter() - start
    seconds["planner_step_mean_s"] = float(plan.step_seconds.mean())
    seconds["planner_step_max_s"] = float(plan.step_seconds.max())
    meta = {
        "code_version": code_version(), "config_hash": config_hash(config), "planner": plan.planner,
        "timings": seconds, "source": raw.source, "raw_meta": raw.meta,
        "time_scaling": scaling.summary(), "tracking": plan.tracking_error(scaling.base_pose),
    }
    return Reference(
        fps=raw.fps, joint_pos=joint_pos, joint_vel=joint_vel, body_names=bodies.names,
        body_pos_w=bodies.pos_w, body_quat_w=bodies.quat_w, body_lin_vel_w=bodies.lin_vel_w,
        body_ang_vel_w=bodies.ang_vel_w, base_pose=plan.pose, base_twist=plan.twist, steer_angle=wheels.steer,
        wheel_rate=wheels.rate, time_scale=scaling.time_scale, meta=meta,
    )
