"""The synthetic demo clip: proportions, FK consistency, canonical convention and the scripted motions."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from r1opt.config import load_config
from r1opt.human import SMPLX_BODY_JOINTS, make_demo_motion
from r1opt.human.skeleton import SMPLX_BODY_PARENTS

J = {n: i for i, n in enumerate(SMPLX_BODY_JOINTS)}


@pytest.fixture(scope="module")
def demo():
    return make_demo_motion(fps=30.0, seconds=14.0, center=False)


def _matrices(motion):
    return Rotation.from_quat(motion.rotations.reshape(-1, 4), scalar_first=True).as_matrix().reshape(
        motion.num_frames, len(motion.joint_names), 3, 3)


def test_rest_proportions_are_adult(demo):
    p = demo.positions[0]
    assert demo.joint_names == SMPLX_BODY_JOINTS and demo.fps == 30.0 and demo.num_frames == 420
    assert p[J["pelvis"], 2] == pytest.approx(0.95, abs=0.02)
    assert p[J["left_shoulder"], 2] == pytest.approx(1.40, abs=0.03)
    assert np.linalg.norm(p[J["left_elbow"]] - p[J["left_shoulder"]]) == pytest.approx(0.28, abs=0.01)
    assert np.linalg.norm(p[J["left_wrist"]] - p[J["left_elbow"]]) == pytest.approx(0.25, abs=0.01)


def test_positions_follow_rotations_through_the_fixed_offsets(demo):
    """x_j − x_p(j) = R_p(j) · o_j in every frame: global rotations are consistent with positions."""
    offsets = load_config().human.canonical_offsets
    R = _matrices(demo)
    for j in range(1, len(SMPLX_BODY_JOINTS)):
        p = SMPLX_BODY_PARENTS[j]
        bone = demo.positions[:, j] - demo.positions[:, p]
        expected = R[:, p] @ np.array(offsets[SMPLX_BODY_JOINTS[j]])
        np.testing.assert_allclose(bone, expected, atol=1e-9, err_msg=SMPLX_BODY_JOINTS[j])


def test_rotations_are_unit_and_left_is_plus_y_of_the_pelvis(demo):
    np.testing.assert_allclose(np.linalg.norm(demo.rotations, axis=-1), 1.0, atol=1e-12)
    R = _matrices(demo)[:, J["pelvis"]]
    for side, sign in (("left", 1.0), ("right", -1.0)):
        local = np.einsum("tba,tb->ta", R, demo.positions[:, J[f"{side}_hip"]] - demo.positions[:, J["pelvis"]])
        assert np.all(sign * local[:, 1] > 0.05)


def test_walk_heading_follows_the_curved_path(demo):
    R = _matrices(demo)[:, J["pelvis"]]
    velocity = np.gradient(demo.positions[:, J["pelvis"], :2], axis=0) * demo.fps
    moving = np.linalg.norm(velocity, axis=1) > 0.5
    assert moving.sum() > 60
    forward = R[moving, :2, 0]
    cosine = (forward * velocity[moving]).sum(1) / np.linalg.norm(forward, axis=1) / np.linalg.norm(
        velocity[moving], axis=1)
    assert cosine.min() > 0.99
    yaw = np.unwrap(np.arctan2(forward[:, 1], forward[:, 0]))
    assert yaw[-1] - yaw[0] > np.radians(60)  # an arc, not a line


def test_squat_drops_the_pelvis_and_folds_the_knees(demo):
    z = demo.positions[:, :, 2]
    assert z[0, J["pelvis"]] - z[:, J["pelvis"]].min() > 0.35
    fold = z[:, J["pelvis"]] - 0.5 * (z[:, J["left_knee"]] + z[:, J["right_knee"]])
    assert fold.min() < 0.6 * fold[0]
    squat = np.argmin(z[:, J["pelvis"]])
    knee_ahead = demo.positions[squat, J["left_knee"]] - demo.positions[squat, J["left_ankle"]]
    heading = _matrices(demo)[squat, J["pelvis"], :, 0]
    assert knee_ahead @ heading > 0.1  # knees fold forward
    assert np.allclose(z[-1, J["pelvis"]], z[0, J["pelvis"]], atol=0.02)  # stands up again


def test_torso_bends_forward_and_arms_reach(demo):
    R = _matrices(demo)
    spine_up = R[:, J["spine3"], :, 2]
    assert spine_up[:, 2].min() < np.cos(np.radians(45))  # trunk tilts more than 45 degrees
    reach = demo.positions[:, J["left_wrist"]] - demo.positions[:, J["left_shoulder"]]
    forward = np.einsum("tab,tb->ta", R[:, J["pelvis"]].transpose(0, 2, 1), reach)
    assert forward[:, 0].max() > 0.45 and forward[:, 1].max() > 0.45  # forward and sideways reaches


def test_feet_stay_on_or_above_the_floor(demo):
    ankles = demo.positions[:, [J["left_ankle"], J["right_ankle"]], 2]
    assert ankles.min(axis=1) == pytest.approx(0.07, abs=1e-9)


def test_centred_clip_starts_at_the_origin():
    motion = make_demo_motion(fps=20.0, seconds=3.0)
    np.testing.assert_allclose(motion.positions[0, J["pelvis"]], 0.0, atol=1e-12)
    assert motion.source["centering_offset"][2] == pytest.approx(0.95, abs=0.02)


def test_too_short_clip_is_refused():
    with pytest.raises(ValueError, match="at least 2 frames"):
        make_demo_motion(fps=30.0, seconds=0.01)
