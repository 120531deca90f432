"""Both base planners on synthetic clips, the demo clip and the CMU clips: tracking distance and bounds."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.ndimage import gaussian_filter1d
from scipy.spatial.transform import Rotation

from r1opt.io import RawMotion
from r1opt.planner import MpcPlanner, ReactivePlanner, integrate_twist, plan_reference, reference_twist
from tests.conftest import CMU_BVH

FPS = 30.0
DT = 1.0 / FPS
#: stated tracking distance of the planned base from its (time-scaled) reference
MAX_POSITION_ERROR = 0.05  # m
MAX_YAW_ERROR = 0.05  # rad


def synthetic_base(kind: str, seconds: float = 6.0) -> np.ndarray:
    """(T, 3) planar base paths within the planner limits: the shapes a retargeter produces."""
    t = np.arange(int(seconds * FPS)) * DT
    ease = 0.5 - 0.5 * np.cos(np.pi * t / seconds)  # 0 → 1 with zero speed at both ends
    if kind == "line":
        return np.c_[2.0 * ease, 0.5 * ease, np.zeros_like(t)]
    if kind == "arc":
        angle = 1.5 * ease
        return np.c_[1.5 * np.sin(angle), 1.5 * (1.0 - np.cos(angle)), angle]
    if kind == "reversal":
        x = 1.0 * np.sin(np.pi * t / seconds * 2.0)
        return np.c_[x, 0.2 * x, np.zeros_like(t)]
    if kind == "spin":
        return np.c_[np.zeros_like(t), np.zeros_like(t), 1.5 * np.pi * ease]  # 1.2 rad/s peak
    if kind == "stop_and_go":
        steps = np.clip(np.floor(t / 1.5) + np.clip((t % 1.5) / 0.75, 0.0, 1.0), 0.0, None)
        smooth = np.convolve(np.pad(steps, 7, mode="edge"), np.ones(15) / 15, mode="valid")
        return np.c_[0.6 * smooth, 0.3 * np.sin(0.5 * smooth), 0.2 * smooth]
    raise ValueError(kind)


CLIPS = ("line", "arc", "reversal", "spin", "stop_and_go")


def base_from_human(motion, smoothing_s: float = 0.2) -> np.ndarray:
    """A plausible retargeter base: pelvis x, y and heading (yaw of its forward axis), smoothed over
    ``smoothing_s`` (Gaussian σ) as the retargeter's yaw safeguard / EMA would, removing the gait sway."""
    pelvis = motion.joint_names.index("pelvis")
    forward = Rotation.from_quat(motion.rotations[:, pelvis][:, [1, 2, 3, 0]]).apply([1.0, 0.0, 0.0])
    yaw = np.unwrap(np.arctan2(forward[:, 1], forward[:, 0]))
    base = np.c_[motion.positions[:, pelvis, :2], yaw]
    return gaussian_filter1d(base, smoothing_s * motion.fps, axis=0, mode="nearest")


def _planners(cfg):
    return {"reactive": ReactivePlanner(cfg.planner, DT), "mpc": MpcPlanner(cfg.planner, DT)}


@pytest.fixture(scope="module")
def planners(cfg):
    return _planners(cfg)


def test_reference_twist_integrates_back_to_the_poses():
    pose = synthetic_base("arc")
    twist = reference_twist(pose, DT)
    rebuilt = [pose[0]]
    for xi in twist[:-1]:
        rebuilt.append(integrate_twist(rebuilt[-1], xi, DT))
    assert np.abs(np.array(rebuilt) - pose).max() < 1e-12


def test_reference_twist_is_in_the_base_frame():
    t = np.arange(30) * DT
    sideways = np.c_[np.zeros_like(t), 0.5 * t, np.full_like(t, np.pi / 2)]  # facing +y, moving +y
    assert np.allclose(reference_twist(sideways, DT), [0.5, 0.0, 0.0])


@pytest.mark.parametrize("clip", CLIPS)
@pytest.mark.parametrize("kind", ("reactive", "mpc"))
def test_planner_tracks_synthetic_clips(planners, clip, kind):
    pose = synthetic_base(clip)
    plan = planners[kind].plan(pose, reference_twist(pose, DT))
    error = plan.tracking_error(pose)
    assert error["max_position_error_m"] < MAX_POSITION_ERROR, error
    assert error["max_yaw_error_rad"] < MAX_YAW_ERROR, error


def _with_mpc(cfg, **changes):
    return cfg.planner.replace(mpc=cfg.planner.mpc.replace(**changes))


@pytest.mark.parametrize("kind, replan_every", [("reactive", 1), ("mpc:proxqp", 1), ("mpc:osqp", 1), ("mpc:daqp", 1),
                                                ("mpc:daqp", 4)])
def test_planners_respect_every_bound_on_a_reference_beyond_them(cfg, kind, replan_every):
    t = np.arange(90) * DT
    pose = np.c_[3.0 * t, np.sin(4.0 * t), 3.0 * np.sin(2.0 * t)]  # 3 m/s and 6 rad/s: far past the limits
    pose[45:, 0] -= 2.0  # and a position step
    planner = ReactivePlanner(cfg.planner, DT) if kind == "reactive" else \
        MpcPlanner(_with_mpc(cfg, solver=kind[4:], replan_every=replan_every), DT)
    plan = planner.plan(pose, reference_twist(pose, DT))
    assert plan.planner == kind
    twist_max, accel_max = np.array(cfg.planner.twist_max), np.array(cfg.planner.accel_max)
    assert (np.abs(plan.twist) <= twist_max + 1e-9).all()
    assert (np.abs(np.diff(plan.twist, axis=0)) / DT <= accel_max + 1e-9).all()


@pytest.mark.parametrize("clip", CLIPS)
def test_mpc_replanning_every_few_frames_still_tracks(cfg, clip):
    pose = synthetic_base(clip)
    plan = MpcPlanner(_with_mpc(cfg, replan_every=3), DT).plan(pose, reference_twist(pose, DT))
    error = plan.tracking_error(pose)
    assert error["max_position_error_m"] < MAX_POSITION_ERROR, error
    assert error["max_yaw_error_rad"] < MAX_YAW_ERROR, error


def test_more_sqp_iterations_solve_the_nonlinear_problem(cfg):
    """Gauss-Newton iterations from the same warm start converge: a third changes the twists less than a second."""
    pose = synthetic_base("arc")
    twists = [MpcPlanner(_with_mpc(cfg, sqp_iterations=k), DT).plan(pose, reference_twist(pose, DT)).twist
              for k in (1, 2, 3)]
    assert np.abs(twists[2] - twists[1]).max() < np.abs(twists[1] - twists[0]).max()


def test_mpc_solves_each_step_fast_enough_to_report(planners):
    pose = synthetic_base("arc")
    plan = planners["mpc"].plan(pose, reference_twist(pose, DT))
    assert plan.planner.startswith("mpc:") and np.isfinite(plan.step_seconds).all() and (plan.step_seconds > 0).all()


def _assert_tracks(reference):
    tracking = reference.meta["tracking"]
    assert reference.meta["time_scaling"]["feasible"], reference.meta["time_scaling"]
    assert tracking["max_position_error_m"] < MAX_POSITION_ERROR, tracking
    assert tracking["max_yaw_error_rad"] < MAX_YAW_ERROR, tracking


@pytest.mark.parametrize("kind", ("reactive", "mpc"))
def test_planners_track_the_demo_clip(cfg, full_robot, kind):
    from r1opt.human import make_demo_motion

    motion = make_demo_motion(fps=FPS, config=cfg.human)
    raw = RawMotion(FPS, base_from_human(motion), np.zeros((motion.positions.shape[0], 18)), {"dataset": "demo"})
    _assert_tracks(plan_reference(raw, cfg, kind, robot=full_robot))


@pytest.mark.parametrize("kind", ("reactive", "mpc"))
def test_planners_track_the_cmu_clips(cfg, full_robot, kind):
    if not CMU_BVH.is_dir():
        pytest.skip(f"CMU clips not found at {CMU_BVH} (../shared beside the checkout)")
    from r1opt.human import resample
    from r1opt.human.bvh import load_bvh

    clips = sorted(CMU_BVH.glob("*.bvh"))
    assert clips
    for path in clips:
        motion = resample(load_bvh(path, cfg.human), FPS)
        raw = RawMotion(FPS, base_from_human(motion), np.zeros((motion.positions.shape[0], 18)), {"path": path.name})
        _assert_tracks(plan_reference(raw, cfg, kind, robot=full_robot))


def test_plans_start_on_the_first_reference_pose_with_its_saturated_twist(cfg, planners):
    """The base starts on the first reference pose and the filters on ``Sat(ξ_ref,0)`` (mutation trial: starting
    from the second frame survived)."""
    t = np.arange(30) * DT
    pose = np.c_[0.8 * t + 0.3, np.sin(t), 0.5 * t * t]
    twist = reference_twist(pose, DT)
    twist[0] = [3.0, 0.1, 0.2]  # beyond v_x's bound at the first frame, and unlike frame 1
    for kind, planner in planners.items():
        plan = planner.plan(pose, twist)
        assert np.array_equal(plan.pose[0], pose[0])
        assert np.isfinite(plan.step_seconds).all() and (plan.step_seconds >= 0).all()
    # the reactive law on the reference has no error at frame 0: its first twist is the filters' start
    first = np.clip(twist[0], -np.array(cfg.planner.twist_max), np.array(cfg.planner.twist_max))
    assert np.allclose(planners["reactive"].plan(pose, twist).twist[0], first, atol=1e-12)


def _winding_base(seconds: float = 15.0) -> np.ndarray:
    """0.6 m/s along world x while the base turns at 0.4 rad/s: seen from the base the direction of travel winds
    through 6 rad, more than the wheels' 2π of steering, at contact speeds of 0.47–0.73 m/s throughout."""
    t = np.arange(int(seconds * FPS)) * DT
    return np.c_[0.6 * t, np.zeros_like(t), 0.4 * t]


def test_the_clip_slows_down_where_the_wheels_cannot_follow_the_twist(cfg, full_robot):
    """Each wheel must swing by π at speed somewhere (no slower frame exists): planned as it is, the twist the wheels
    realise misses the planned one by ~0.15 m/s; the planner slows the time there instead, keeping the path."""
    raw = RawMotion(FPS, _winding_base(), np.zeros((int(15.0 * FPS), 18)), {"dataset": "winding"})
    reference = plan_reference(raw, cfg, robot=full_robot)
    error, scaling = reference.meta["wheel_twist_error"], reference.meta["time_scaling"]
    assert error["max_m_s"] <= 0.05 and scaling["retimed"] and 1.0 < scaling["slowdown"] < 1.3
    assert reference.meta["tracking"]["max_position_error_m"] < MAX_POSITION_ERROR
    slow = np.flatnonzero(reference.time_scale < 0.5)
    assert len(slow) > 0 and len(slow) < 0.2 * reference.num_frames  # slowed locally, not throughout
    as_planned = plan_reference(raw, cfg.override("planner.wheel_twist_error_max", 10.0), robot=full_robot)
    assert as_planned.meta["wheel_twist_error"]["max_m_s"] > 0.1
    assert not as_planned.meta["time_scaling"]["retimed"]


def test_slip_retiming_repeats_with_bounds_that_only_tighten(cfg, full_robot, monkeypatch):
    """A re-timed, re-planned swing can still lag (CMU 01_03 after one pass: 0.051 m/s against the 0.04 asked): the
    planner re-times again from the wheels it got, each time under the running minimum of every pass's bounds, and
    stops when they realise the twist (no bounds) or after ``SLIP_PASSES``."""
    import r1opt.planner.pipeline as pipeline

    raw = RawMotion(FPS, _winding_base(), np.zeros((int(15.0 * FPS), 18)), {"dataset": "winding"})
    T = raw.num_frames
    passes = [np.r_[np.ones(T // 2), np.full(T - T // 2, 0.8)], np.r_[np.full(T // 2, 0.9), np.ones(T - T // 2)]]
    handed, seen = iter(passes + [None]), []
    monkeypatch.setattr(pipeline, "slip_speed_bounds", lambda *args: next(handed))
    planner = pipeline.ReferencePlanner(cfg, full_robot)
    scale = planner.scaler.scale
    monkeypatch.setattr(planner.scaler, "scale", lambda *a, **k: seen.append(a[3] if len(a) > 3 else None) or
                        scale(*a, **k))
    planner.plan(raw)
    assert len(seen) == 3 and seen[0] is None  # the first scaling, then one per pass with bounds
    np.testing.assert_array_equal(seen[1], passes[0])
    np.testing.assert_array_equal(seen[2], np.minimum(passes[0], passes[1]))
    endless = iter([passes[0]] * 10)
    monkeypatch.setattr(pipeline, "slip_speed_bounds", lambda *args: next(endless))
    seen.clear()
    planner.plan(raw)
    assert len(seen) == 1 + pipeline.SLIP_PASSES
