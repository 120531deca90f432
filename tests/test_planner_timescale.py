"""TOPP-RA time scaling: untouched when feasible, limits at every sample, same geometric path, slowdown cap."""

from __future__ import annotations

import numpy as np
import pytest
import toppra

from r1opt.kinematics import BODY_JOINTS
from r1opt.planner import TimeScaler, WheelGeometry, reference_twist
from r1opt.planner.timescale import base_twist_path_terms

FPS = 30.0


@pytest.fixture(scope="module")
def geometry(full_robot):
    return WheelGeometry.from_model(full_robot)


@pytest.fixture(scope="module")
def body_velocity_limit(full_robot):
    return full_robot.velocity_limits()[[full_robot.joint_v_index(name) for name in BODY_JOINTS]]


@pytest.fixture(scope="module")
def scaler(cfg, geometry, body_velocity_limit):
    return TimeScaler(cfg.planner, geometry, body_velocity_limit)


def _clip(speed: float, seconds: float = 4.0, arm_rate: float = 0.0):
    t = np.arange(int(seconds * FPS)) * (1.0 / FPS)
    base = np.c_[speed * t, 0.3 * np.sin(t), 0.4 * t]
    joints = np.zeros((len(t), 18))
    joints[:, 5] = 0.2 * np.sin(arm_rate * t)
    return base, joints


def test_a_feasible_clip_is_left_untouched(scaler):
    base, joints = _clip(speed=0.5)
    result = scaler.scale(base, joints, FPS)
    assert not result.retimed and result.feasible and result.slowdown == 1.0
    assert result.base_pose is base and result.joint_pos is joints
    assert np.all(result.time_scale == 1.0)


def test_too_fast_a_clip_is_slowed_within_every_limit(scaler, cfg, geometry, body_velocity_limit):
    base, joints = _clip(speed=2.0, arm_rate=6.0)
    result = scaler.scale(base, joints, FPS)
    assert result.retimed and result.feasible and result.slowdown > 1.5
    grid = np.arange(len(base)) / FPS
    path = toppra.SplineInterpolator(grid, np.hstack([base, joints]))
    s, sd = result.path_time, result.time_scale
    twist_s, _ = base_twist_path_terms(path, s)
    twist = twist_s * sd[:, None]
    assert (np.abs(twist) <= np.array(cfg.planner.twist_max) * (1 + 1e-3)).all()
    body_velocity = path(s, 1)[:, 3:] * sd[:, None]
    assert (np.abs(body_velocity) <= body_velocity_limit * (1 + 1e-3)).all()
    wheel_rate = np.linalg.norm(geometry.contact_velocities(twist), axis=-1) / geometry.radius
    assert (wheel_rate <= cfg.planner.decoder.wheel_rate_max * (1 + 1e-3)).all()
    sampled = reference_twist(result.base_pose, 1.0 / FPS)  # what the planner will see, frame to frame
    accel = np.abs(np.diff(sampled[:-1], axis=0)) * FPS
    assert (accel <= np.array(cfg.planner.accel_max) * 1.05).all(), accel.max(axis=0)
    assert (sd <= 1.0 + 1e-9).all()


def test_the_geometric_path_is_preserved(scaler):
    base, joints = _clip(speed=2.0, arm_rate=6.0)
    result = scaler.scale(base, joints, FPS)
    assert result.retimed
    assert np.all(np.diff(result.path_time) >= -1e-12)
    assert result.path_time[0] == 0.0 and result.path_time[-1] == pytest.approx((len(base) - 1) / FPS, abs=1.0 / FPS)
    dense = toppra.SplineInterpolator(np.arange(len(base)) / FPS, np.hstack([base, joints]))(
        np.linspace(0.0, (len(base) - 1) / FPS, 20 * len(base)))
    retimed = np.hstack([result.base_pose, result.joint_pos])
    distance = np.min(np.linalg.norm(retimed[:, None, :] - dense[None, :, :], axis=-1), axis=1)
    assert distance.max() < 5e-3  # every new frame lies on the original path
    assert np.allclose(retimed[0], np.r_[base[0], joints[0]])
    duration = (len(result.base_pose) - 1) / FPS
    assert duration == pytest.approx(result.slowdown * (len(base) - 1) / FPS, abs=1.0 / FPS)


def test_fast_body_joints_alone_slow_the_clip(scaler, body_velocity_limit):
    base, joints = _clip(speed=0.3)
    joints[:, 0] = 1.5 * np.sin(4.0 * np.arange(len(base)) / FPS)  # torso joint at 6 rad/s > 2.5 rad/s
    result = scaler.scale(base, joints, FPS)
    assert result.retimed and result.slowdown > 1.5
    torso_rate = np.abs(np.diff(result.joint_pos[:, 0])) * FPS
    assert torso_rate.max() <= body_velocity_limit[0] * 1.02 < 6.0


def test_beyond_the_maximum_slowdown_the_clip_is_infeasible(scaler, cfg):
    base, joints = _clip(speed=6.0)
    result = scaler.scale(base, joints, FPS)
    assert not result.feasible and not result.retimed
    assert result.slowdown > cfg.planner.toppra.max_slowdown
    assert result.base_pose is base


def _walk(seconds: float = 6.0, seed: int = 0):
    """A walking base: 0.8 m/s forward, the pelvis's ±0.15 rad step-to-step yaw sway at 0.9 Hz, and ±0.01 rad
    frame-to-frame jitter of the retargeter: at 30 Hz its yaw accelerations reach ~30 rad/s² (bound 3)."""
    t = np.arange(int(seconds * FPS)) / FPS
    jitter = np.random.default_rng(seed).uniform(-0.01, 0.01, len(t))
    base = np.c_[0.8 * t, np.zeros_like(t), 0.15 * np.sin(2 * np.pi * 0.9 * t) + jitter]
    return base, np.zeros((len(t), 18))


def _scaler_with(cfg, geometry, body_velocity_limit, **toppra):
    planner = cfg.planner.replace(toppra=cfg.planner.toppra.replace(**toppra))
    return TimeScaler(planner, geometry, body_velocity_limit)


def test_a_walk_is_judged_on_its_filtered_base(scaler, cfg, geometry, body_velocity_limit):
    base, joints = _walk()
    accel = np.abs(np.diff(reference_twist(base, 1.0 / FPS)[:-1, 2])) * FPS
    assert accel.max() > 5 * cfg.planner.accel_max[2]
    raw_judged = _scaler_with(cfg, geometry, body_velocity_limit, base_cutoff_hz=FPS, max_slowdown=100.0)
    assert raw_judged.scale(base, joints, FPS).slowdown > 2.0  # the raw base's jitter alone makes it crawl
    result = scaler.scale(base, joints, FPS)
    assert result.feasible and result.slowdown < 1.6
    filtered = scaler.filtered(base, FPS)
    assert np.abs(filtered - base)[:, 2].max() < 0.05  # the sway itself is kept: only its harmonics and the jitter go
    assert np.abs(filtered - base)[:, :2].max() < 1e-3


def test_limits_hold_on_the_filtered_base_at_every_sample(scaler, cfg, geometry):
    base, joints = _walk(seed=1)
    result = scaler.scale(base, joints, FPS)
    assert result.retimed
    grid = np.arange(len(base)) / FPS
    path = toppra.SplineInterpolator(grid, np.hstack([base, scaler.filtered(base, FPS)]))
    s = result.path_time
    assert np.allclose(path(s)[:, 3:], result.filtered_base)
    # the frames' own twists (what the planner sees, frame to frame; the constraints' derivatives at the gridpoints
    # are the frames' finite differences, not the spline's, which overshoot on a jittery yaw)
    for base_pose, name in ((result.base_pose, "raw"), (result.filtered_base, "filtered")):
        twist = reference_twist(base_pose, 1.0 / FPS)
        assert (np.abs(twist) <= np.array(cfg.planner.twist_max) * (1 + 1e-3)).all(), name
    wheel_rate = np.linalg.norm(geometry.contact_velocities(twist), axis=-1) / geometry.radius
    assert (wheel_rate <= cfg.planner.decoder.wheel_rate_max * (1 + 1e-3)).all()
    sampled = reference_twist(result.filtered_base, 1.0 / FPS)
    accel = np.abs(np.diff(sampled[:-1], axis=0)) * FPS
    assert (accel <= np.array(cfg.planner.accel_max) * 1.05).all(), accel.max(axis=0)


def test_too_short_a_clip_is_not_filtered(scaler):
    base, _ = _walk(seconds=0.3)
    assert scaler.filtered(base, FPS) is base


# ----- the wheel constraint binding (twist and acceleration bounds lifted, so only the wheels limit the base) -------
def _wheel_only_scaler(cfg, geometry, body_velocity_limit):
    planner = cfg.planner.replace(twist_max=(100.0, 100.0, 100.0), accel_max=(1e4, 1e4, 1e4))
    return TimeScaler(planner, geometry, body_velocity_limit)


def _sampled_wheels(geometry, base_pose: np.ndarray):
    """Per-frame rolling rates and rolling accelerations of a sampled base, by finite differences of its frames
    (independent of the constraint's path derivatives)."""
    twist = reference_twist(base_pose, 1.0 / FPS)[:-1]
    rate = np.linalg.norm(geometry.contact_velocities(twist), axis=-1) / geometry.radius
    return rate, np.abs(np.diff(rate, axis=0)) * FPS


def test_a_base_too_fast_for_the_wheels_rolls_at_their_rate_and_acceleration(cfg, geometry, body_velocity_limit):
    decoder = cfg.planner.decoder
    speed = 1.5 * decoder.wheel_rate_max * geometry.radius  # 1.5x what the wheels can roll
    t = np.arange(int(3.0 * FPS)) / FPS
    base, joints = np.c_[speed * t, np.zeros_like(t), np.zeros_like(t)], np.zeros((len(t), 18))
    result = _wheel_only_scaler(cfg, geometry, body_velocity_limit).scale(base, joints, FPS)
    assert result.retimed and result.feasible and result.slowdown > 1.4
    rate, acceleration = _sampled_wheels(geometry, result.filtered_base)
    assert rate.max() <= decoder.wheel_rate_max * 1.02
    assert rate.max() >= decoder.wheel_rate_max * 0.95  # the bound binds: the re-timing is not needlessly slow
    assert acceleration.max() <= decoder.wheel_acc_max * 1.1  # from rest up to speed within the rolling acceleration


def test_fast_body_accelerations_are_slowed_to_the_acceleration_bound(scaler, cfg, body_velocity_limit):
    """An arm joint oscillating within its velocity limit but at 1.5x the body acceleration bound."""
    t = np.arange(int(3.0 * FPS)) / FPS
    joints = np.zeros((len(t), 18))
    omega = 1.5 * cfg.planner.toppra.body_acc_max / (0.8 * body_velocity_limit[5])  # A ω = 0.8 v_max, A ω² = 1.5 a_max
    joints[:, 5] = 0.8 * body_velocity_limit[5] / omega * np.sin(omega * t)
    base = np.c_[0.2 * t, np.zeros_like(t), np.zeros_like(t)]
    result = scaler.scale(base, joints, FPS)
    assert result.retimed and result.slowdown > 1.1
    acceleration = np.abs(np.diff(result.joint_pos[:, 5], 2)) * FPS**2
    assert acceleration.max() <= cfg.planner.toppra.body_acc_max * 1.1
    assert np.abs(np.diff(result.joint_pos[:, 5])).max() * FPS <= body_velocity_limit[5] * 1.02


def test_frames_within_the_limits_are_confirmed_at_their_own_timing(scaler, cfg, body_velocity_limit):
    """Bang-bang arm accelerations at 0.95 of the bound, frame to frame (what the trajectory stage outputs): the cubic
    spline through those frames overshoots the bound at the switching knots, the frames themselves do not."""
    T = 120
    acceleration = 0.95 * cfg.planner.toppra.body_acc_max * np.sign(np.sin(2 * np.pi * (np.arange(T) + 0.5) / 12.0))
    velocity = np.cumsum(acceleration) / FPS
    joints = np.zeros((T, 18))
    joints[:, 5] = np.cumsum(velocity - velocity.mean()) / FPS
    assert np.abs(np.diff(joints[:, 5])).max() * FPS < 0.9 * body_velocity_limit[5]
    assert np.abs(np.diff(joints[:, 5], 2)).max() * FPS**2 <= 0.96 * cfg.planner.toppra.body_acc_max
    spline = toppra.SplineInterpolator(np.arange(T) / FPS, joints)
    assert np.abs(spline(np.arange(T) / FPS, 2)[:, 5]).max() > 1.05 * cfg.planner.toppra.body_acc_max
    base = np.c_[0.3 * np.arange(T) / FPS, np.zeros(T), np.zeros(T)]
    result = scaler.scale(base, joints, FPS)
    assert not result.retimed and result.slowdown == 1.0


def test_a_raw_base_within_the_rate_bound_is_judged_itself(scaler):
    base, _ = _clip(speed=0.5)
    assert scaler.judged_base(base, FPS) is base
    walk, _ = _walk()
    assert np.array_equal(scaler.judged_base(walk, FPS), scaler.filtered(walk, FPS))


def test_a_clip_in_motion_is_retimed_without_a_run_up(scaler, body_velocity_limit):
    """A base at 1 m/s with an arm 5 % over its speed limit in the middle: the slowdown is about what the excess needs;
    from and to rest, ṡ would ramp at the base's acceleration bound for ~0.7 s at each end (+17 % on 8 s)."""
    t = np.arange(int(8.0 * FPS)) / FPS
    base = np.c_[1.0 * t, np.zeros_like(t), np.zeros_like(t)]
    joints = np.zeros((len(t), 18))
    bump = np.exp(-(((t - 4.0) / 0.4) ** 2))
    joints[:, 5] = np.cumsum(1.05 * body_velocity_limit[5] * bump) / FPS
    result = scaler.scale(base, joints, FPS)
    assert result.retimed and 1.0 < result.slowdown < 1.06
    assert result.time_scale[0] > 0.99 and result.time_scale[-1] > 0.99
