"""Exact-time resampling (paper §5.2) on analytic motions, and planar centering."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation, Slerp

from r1opt.human import SMPLX_BODY_JOINTS, HumanMotion, center_planar, resample
from r1opt.human.preprocess import ResamplePlan, slerp
from r1opt.human.skeleton import euler_to_wxyz

AXES = np.random.default_rng(0).normal(size=(22, 3))
AXES /= np.linalg.norm(AXES, axis=1, keepdims=True)
RATES = np.linspace(0.5, 3.0, 22)  # rad/s per joint


def analytic(t):
    """Positions linear in time and rotations at constant angular velocity: both interpolate exactly."""
    positions = np.array([0.3, -0.2, 1.0]) + np.arange(22)[None, :, None] * 0.01 + \
        t[:, None, None] * np.array([1.1, -0.4, 0.05])
    rotvec = t[:, None, None] * (RATES[:, None] * AXES)[None]
    rot = Rotation.from_rotvec(rotvec.reshape(-1, 3)).as_quat(scalar_first=True).reshape(len(t), 22, 4)
    return positions, rot


def motion_at(fps, frames):
    t = np.arange(frames) / fps
    p, q = analytic(t)
    return HumanMotion(fps=fps, joint_names=SMPLX_BODY_JOINTS, positions=p, rotations=q, source={"format": "test"})


def _angle(q1, q2):
    """Geodesic angle between wxyz quaternion arrays (robust near zero, sign-invariant)."""
    r1 = Rotation.from_quat(q1.reshape(-1, 4), scalar_first=True)
    r2 = Rotation.from_quat(q2.reshape(-1, 4), scalar_first=True)
    return (r1.inv() * r2).magnitude()


@pytest.mark.parametrize("src_fps, frames, fps", [(120.0, 241, 30.0), (100.0, 201, 30.0), (24.0, 49, 30.0),
                                                  (120.00048, 524, 30.0)])
def test_resampling_is_exact_on_analytic_motion(src_fps, frames, fps):
    out = resample(motion_at(src_fps, frames), fps)
    duration = (frames - 1) / src_fps
    assert out.num_frames == int(np.floor(duration * fps + 1e-9)) + 1
    t = np.arange(out.num_frames) / fps
    assert t[-1] <= duration + 1e-12
    p, q = analytic(t)
    np.testing.assert_allclose(out.positions, p, atol=1e-12)
    assert _angle(out.rotations, q).max() < 1e-9
    assert out.fps == fps and out.source["resampling"] == {
        "source_fps": src_fps, "fps": fps, "source_frames": frames, "frames": out.num_frames}


def test_slerp_takes_the_short_way_even_across_a_sign_flip():
    m = motion_at(10.0, 3)
    flipped = m.rotations.copy()
    flipped[1] *= -1.0  # same rotations, opposite hemisphere
    out = resample(HumanMotion(10.0, m.joint_names, m.positions, flipped), 40.0)
    t = np.arange(out.num_frames) / 40.0
    assert _angle(out.rotations, analytic(t)[1]).max() < 1e-9


def test_same_rate_is_the_identity_and_one_frame_survives():
    m = motion_at(30.0, 7)
    out = resample(m, 30.0)
    np.testing.assert_allclose(out.positions, m.positions, atol=1e-15)
    assert _angle(out.rotations, m.rotations).max() < 1e-12
    single = resample(motion_at(50.0, 1), 30.0)
    assert single.num_frames == 1 and single.fps == 30.0
    with pytest.raises(ValueError, match="positive target"):
        resample(m, 0.0)


def test_center_planar_subtracts_the_first_pelvis_position_only():
    m = motion_at(30.0, 5)
    out = center_planar(m)
    np.testing.assert_allclose(out.positions[0, 0], 0.0, atol=1e-15)
    np.testing.assert_allclose(out.positions - out.positions[:, :1], m.positions - m.positions[:, :1], atol=1e-15)
    np.testing.assert_allclose(out.positions[-1] - out.positions[0], m.positions[-1] - m.positions[0], atol=1e-15)
    assert out.source["centering_offset"] == pytest.approx(m.positions[0, 0].tolist())
    np.testing.assert_array_equal(out.rotations, m.rotations)


def test_repeated_processing_keeps_the_original_rate_and_offset():
    m = motion_at(120.0, 121)
    once = center_planar(resample(m, 30.0))
    twice = center_planar(resample(once, 15.0))
    assert twice.source["resampling"] == {"source_fps": 120.0, "fps": 15.0, "source_frames": 121, "frames": 16}
    np.testing.assert_allclose(twice.source["centering_offset"], m.positions[0, 0], atol=1e-12)
    np.testing.assert_allclose(twice.positions[-1] + twice.source["centering_offset"], m.positions[-1], atol=1e-12)


@settings(max_examples=40, deadline=None)
@given(order=st.sampled_from(["ZYX", "XYZ", "YXZ", "ZXY", "XZY", "YZX", "ZX", "Y"]),
       seed=st.integers(0, 2**31 - 1))
def test_euler_to_wxyz_matches_scipy(order, seed):
    degrees = np.random.default_rng(seed).uniform(-720, 720, (50, len(order)))
    ours = euler_to_wxyz(order, degrees)
    assert _angle(ours, Rotation.from_euler(order, degrees, degrees=True).as_quat(scalar_first=True)).max() < 1e-9
    np.testing.assert_allclose(np.linalg.norm(ours, axis=-1), 1.0, atol=1e-12)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), scale=st.sampled_from([1e-9, 1e-3, 1.0, 3.1]))
def test_slerp_matches_scipy(seed, scale):
    """Against scipy's Slerp, from tiny to nearly half-turn relative rotations and both quaternion signs."""
    rng = np.random.default_rng(seed)
    q0 = Rotation.random(64, random_state=seed)
    q1 = q0 * Rotation.from_rotvec(rng.normal(size=(64, 3)) * scale / np.sqrt(3))
    u = rng.uniform(0, 1, 64)
    flip = np.where(rng.uniform(size=(64, 1)) < 0.5, -1.0, 1.0)  # q and −q are the same rotation
    ours = slerp(q0.as_quat(scalar_first=True), flip * q1.as_quat(scalar_first=True), u)
    expected = [Slerp([0, 1], Rotation.concatenate([a, b]))(w).as_quat(scalar_first=True) for a, b, w in zip(q0, q1, u)]
    assert _angle(ours, np.array(expected)).max() < 1e-9


@pytest.mark.parametrize("src_fps, frames, fps", [(120.00048, 524, 30.0), (100.0, 201, 30.0), (24.0, 49, 30.0)])
def test_a_plan_on_only_the_frames_it_reads_gives_the_same_motion(src_fps, frames, fps):
    """What the BVH loader does: compute only ``plan.frames()`` and apply the plan to those."""
    m = motion_at(src_fps, frames)
    full = resample(m, fps)
    plan = ResamplePlan.of(frames, src_fps, fps)
    read = plan.frames()
    assert len(read) <= min(frames, 2 * len(plan.u))
    positions, rotations = plan.on(read).apply(m.positions[read], m.rotations[read])
    np.testing.assert_array_equal(positions, full.positions)
    np.testing.assert_array_equal(rotations, full.rotations)


def test_rotation_matrices_are_those_of_the_motions_own_quaternions():
    m = motion_at(30.0, 12)
    expected = Rotation.from_quat(m.rotations.reshape(-1, 4), scalar_first=True).as_matrix().reshape(12, 22, 3, 3)
    np.testing.assert_allclose(m.rotation_matrices, expected, atol=1e-12)
    assert m.rotation_matrices is m.rotation_matrices  # converted once
    later = resample(m, 15.0)  # a new motion (dataclasses.replace) converts its own rotations, not the cached ones
    assert later.rotation_matrices.shape[0] == later.num_frames != m.num_frames
