"""A synthetic demo clip made by our own code: walk a curve, reach, bend, squat, stand up.

The skeleton is the 22-joint SMPL-X body tree with the canonical rest offsets of the config
(``[human.canonical_offsets]``: adult proportions, pelvis 0.95 m, shoulders 1.40 m). The rest pose is
the **T-pose** standing at the origin, facing +x, z up, left = +y; there every global rotation is the
identity (the canonical convention). Each frame sets local joint rotations and runs the chain FK of
:mod:`r1opt.human.skeleton`, so positions and global rotations are consistent by construction.

Timeline (fractions of ``seconds``): walking an arc of radius 2.5 m turning left, speed ramped up and
down, heading (pelvis yaw) along the direction of travel, legs and arms swinging with the gait; then
both arms reach forward, the left arm sideways; the torso bends forward at the hips; a squat (pelvis
drops ~0.4 m, knees fold forward, arms forward); standing up. The pelvis height keeps the lower ankle
at its rest height, so the supporting foot stays on the floor.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from r1opt.config import load_config
from r1opt.human.config import HumanConfig
from r1opt.human.motion import SMPLX_BODY_JOINTS, HumanMotion
from r1opt.human.preprocess import center_planar
from r1opt.human.skeleton import SMPLX_BODY_PARENTS, chain_fk, matrices_to_wxyz

_J = {name: i for i, name in enumerate(SMPLX_BODY_JOINTS)}
_WALK_END = 0.40          # fraction of the clip spent walking
_ARC_RADIUS = 2.5         # m, walking path (turning left)
_WALK_SPEED = 1.0         # m/s at full gait
_STRIDE_HZ = 0.9          # gait cycles per second at full speed
_HANG = 80.0              # deg: arms hanging from the T-pose (10 deg abduction)


def _rot(axis: str, deg) -> Rotation:
    """Rotation(s) about one body axis by ``deg`` (a number or an array of angles)."""
    deg = np.asarray(deg, dtype=float)
    return Rotation.from_euler(axis, deg if deg.ndim == 0 else deg[:, None], degrees=True)


def _ry(deg) -> Rotation:
    return _rot("y", deg)


def _pose(**joint_rotations: Rotation) -> dict[str, Rotation]:
    """A key pose: local rotations of the named joints (others identity); arms hang by default."""
    pose = {"left_shoulder": _rot("x", -_HANG),
            "right_shoulder": _rot("x", _HANG)}
    pose.update(joint_rotations)
    return pose


def _key_poses() -> list[tuple[float, dict[str, Rotation]]]:
    """(time fraction, pose) after the walk; the pelvis entry holds only pitch (yaw is added later)."""
    stand = _pose()
    forward = _pose(left_shoulder=_rot("z", -90),
                    right_shoulder=_rot("z", 90))
    side = _pose(left_shoulder=_rot("x", -10))
    bend = _pose(pelvis=_ry(35), left_hip=_ry(-35), right_hip=_ry(-35),
                 spine1=_ry(10), spine2=_ry(10), spine3=_ry(10))
    squat = _pose(pelvis=_ry(25), left_hip=_ry(-85), right_hip=_ry(-85), left_knee=_ry(120),
                  right_knee=_ry(120), left_ankle=_ry(-60), right_ankle=_ry(-60), spine2=_ry(5),
                  left_shoulder=_rot("z", -80),
                  right_shoulder=_rot("z", 80))
    return [(_WALK_END, stand), (0.46, forward), (0.52, forward), (0.57, side), (0.62, stand),
            (0.68, bend), (0.72, bend), (0.77, stand), (0.85, squat), (0.91, squat), (0.98, stand),
            (1.0, stand)]


def _eased_slerp(times: np.ndarray, key_times: np.ndarray, keys: Rotation) -> Rotation:
    """Slerp between key rotations with smoothstep easing inside each segment (zero velocity at keys)."""
    seg = np.clip(np.searchsorted(key_times, times, side="right") - 1, 0, len(key_times) - 2)
    u = np.clip((times - key_times[seg]) / (key_times[seg + 1] - key_times[seg]), 0.0, 1.0)
    eased = key_times[seg] + (3 * u**2 - 2 * u**3) * (key_times[seg + 1] - key_times[seg])
    return Slerp(key_times, keys)(eased)


def _walk(t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Planar path (T, 2), heading (T,), gait phase (T,) and gait amplitude in [0, 1] for times ``t`` (s)."""
    t_end = t[-1]
    ramp = np.clip(np.minimum(t / 1.0, (t_end - t) / 1.0), 0.0, 1.0)
    gait = 3 * ramp**2 - 2 * ramp**3
    dt = np.diff(t, prepend=t[0])
    arc = np.cumsum(_WALK_SPEED * gait * dt)
    phase = np.cumsum(2 * np.pi * _STRIDE_HZ * gait * dt)
    heading = arc / _ARC_RADIUS
    path = np.stack([_ARC_RADIUS * np.sin(heading), _ARC_RADIUS * (1 - np.cos(heading))], axis=1)
    return path, heading, phase, gait


def _gait_rotations(phase: np.ndarray, gait: np.ndarray) -> dict[str, Rotation]:
    """Local rotations of the walking gait: hip flexion ±25°, knee flexion in swing, counter arm swing."""
    hip = 25.0 * gait * np.sin(phase)                           # left thigh forward for hip > 0
    knee_l = gait * (5 + 55 * np.maximum(0, np.cos(phase)) ** 2)
    knee_r = gait * (5 + 55 * np.maximum(0, -np.cos(phase)) ** 2)
    arm = 20.0 * gait * np.sin(phase)                           # left arm forward when right leg is
    hang_l = _rot("x", -_HANG)
    hang_r = _rot("x", _HANG)
    return {
        "left_hip": _ry(-hip), "right_hip": _ry(hip),
        "left_knee": _ry(knee_l), "right_knee": _ry(knee_r),
        "left_ankle": _ry(0.7 * (hip - knee_l)), "right_ankle": _ry(0.7 * (-hip - knee_r)),
        "left_shoulder": _ry(arm) * hang_l, "right_shoulder": _ry(-arm) * hang_r,
        "spine2": _rot("z", 6.0 * gait * np.sin(phase)),
    }


def make_demo_motion(fps: float = 30.0, seconds: float = 14.0, config: HumanConfig | None = None,
                     center: bool = True) -> HumanMotion:
    """The demo clip at ``fps`` for ``seconds``; centred as paper §5.2 unless ``center=False``.

    Uncentred, the rest pelvis stands at ``config.rest_pelvis_height`` above the floor (z = 0).
    """
    t = clip_times(fps, seconds)
    fraction = t / t[-1]
    walking = fraction < _WALK_END
    path, heading, phase, gait = _walk(t[walking])
    local = key_pose_rotations(fraction, _key_poses())
    for name, rot in _gait_rotations(phase, gait).items():
        local[walking, _J[name]] = rot.as_matrix()
    yaw = np.concatenate([heading, np.full((~walking).sum(), heading[-1])])
    xy = np.concatenate([path, np.repeat(path[-1:], (~walking).sum(), axis=0)])
    source = {"format": "demo", "dataset": "r1opt-demo", "subject": "synthetic",
              "action": "walk-arc_reach_bend_squat_stand", "path": "", "seconds": float(seconds), "rest_pose": "T-pose"}
    return standing_motion(local, xy, yaw, fps, source, config, center)


def clip_times(fps: float, seconds: float) -> np.ndarray:
    """Frame times ``k / fps`` of a clip of ``seconds``; at least two frames."""
    if not (fps > 0 and seconds * fps >= 2):
        raise ValueError(f"synthetic clip: expected fps > 0 and at least 2 frames, got {fps=}, {seconds=}")
    return np.arange(int(round(seconds * fps))) / fps


def key_pose_rotations(fraction: np.ndarray, keys: list[tuple[float, dict[str, Rotation]]]) -> np.ndarray:
    """(T, 22, 3, 3) local rotations eased between key poses at clip fractions; before the first key the
    first pose is held (:func:`_eased_slerp`)."""
    local = np.tile(np.eye(3), (len(fraction), len(SMPLX_BODY_JOINTS), 1, 1))
    key_times = np.array([k for k, _ in keys])
    later = fraction >= key_times[0]
    for name, j in _J.items():
        key_rot = Rotation.concatenate([pose.get(name, Rotation.identity()) for _, pose in keys])
        local[later, j] = _eased_slerp(fraction[later], key_times, key_rot).as_matrix()
    return local


def standing_motion(local: np.ndarray, xy: np.ndarray, yaw: np.ndarray, fps: float, source: dict,
                    config: HumanConfig | None = None, center: bool = True) -> HumanMotion:
    """Chain FK of local rotations (T, 22, 3, 3) with the pelvis turned by ``yaw`` (T,) about z and placed at
    ``xy`` (T, 2), lifted so that the lower ankle stays at its rest height (the supporting foot on the floor)."""
    config = config or load_config().human
    offsets = np.array([[0.0, 0.0, 0.0]] + [config.canonical_offsets[n] for n in SMPLX_BODY_JOINTS[1:]])
    local = local.copy()
    local[:, 0] = Rotation.from_euler("z", yaw[:, None]).as_matrix() @ local[:, 0]
    root = np.zeros((len(local), 3))
    root[:, :2] = xy
    positions, world = chain_fk(local, offsets, root, SMPLX_BODY_PARENTS)
    rest_ankle = config.rest_pelvis_height + offsets[[1, 4, 7], 2].sum()
    lowest_ankle = positions[:, [_J["left_ankle"], _J["right_ankle"]], 2].min(axis=1)
    positions[:, :, 2] += (rest_ankle - lowest_ankle)[:, None]
    motion = HumanMotion(fps=float(fps), joint_names=SMPLX_BODY_JOINTS, positions=positions,
                         rotations=matrices_to_wxyz(world), source=source)
    return center_planar(motion) if center else motion
