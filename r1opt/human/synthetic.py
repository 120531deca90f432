"""Synthetic clips of the behaviours a local IK gets wrong (issue #11), made by our own code.

Each clip stands in place (no walk, no turn) and eases between key poses
with :func:`r1opt.human.demo.key_pose_rotations`, so positions and rotations are consistent by construction:

* ``bend``: two bends from the waist, the chest's and then the pelvis's own x-axis past the vertical (legs vertical);
* ``overhead``: both arms raised sideways from rest to straight overhead, held, lowered, then raised forward
  to overhead and lowered (the corner where the shoulder and elbow limits meet);
* ``squat``: a deep squat (pelvis down ~0.4 m, knees forward, arms reaching forward) and standing up;
* ``drink``: a standing gesture, the right hand to the mouth twice, the pelvis swaying ±1.5 cm / ±1° with 2 mm /
  0.3° of frame-to-frame jitter (a still person whose base must stay still).

``python -m r1opt.retarget --demo bend`` retargets one (``--demo`` alone: the demo clip of
:mod:`r1opt.human.demo`); :func:`builtin_motion` makes any of them by name.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy.spatial.transform import Rotation

from r1opt.errors import R1optError
from r1opt.human.config import HumanConfig
from r1opt.human.demo import _HANG, _pose, _rot, _ry, clip_times, key_pose_rotations, make_demo_motion, standing_motion
from r1opt.human.motion import HumanMotion

KeyPoses = list[tuple[float, dict[str, Rotation]]]


def _bend_keys() -> KeyPoses:
    """Two bends from the waist, each swaying ±3° in yaw: the pelvis pitched 40° with the spine curled 60° more (the
    chest's x-axis past the vertical), then the pelvis itself bobbing between 88° and 96°."""
    def bent(pitch: float, curl: float, yaw: float) -> dict[str, Rotation]:
        return _pose(pelvis=_rot("z", yaw) * _ry(pitch), left_hip=_ry(-pitch), right_hip=_ry(-pitch),
                     spine1=_ry(curl / 3), spine2=_ry(curl / 3), spine3=_ry(curl / 3),
                     left_shoulder=_rot("x", -_HANG - 10), right_shoulder=_rot("x", _HANG + 10))
    stand = _pose()
    return [(0.0, stand), (0.06, stand), (0.2, bent(40, 60, 3)), (0.3, bent(40, 66, -3)), (0.4, stand),
            (0.6, bent(88, 10, 3)), (0.7, bent(96, 10, -3)), (0.8, bent(88, 10, 3)), (0.95, stand), (1.0, stand)]


def _overhead_keys() -> KeyPoses:
    stand = _pose()
    side_up = _pose(left_shoulder=_rot("x", 80), right_shoulder=_rot("x", -80))
    front_up = _pose(left_shoulder=_rot("y", -170) * _rot("x", -_HANG),
                     right_shoulder=_rot("y", -170) * _rot("x", _HANG))
    return [(0.0, stand), (0.08, stand), (0.3, side_up), (0.4, side_up), (0.55, stand), (0.8, front_up),
            (0.9, front_up), (1.0, stand)]


def _squat_keys() -> KeyPoses:
    stand = _pose()
    squat = _pose(pelvis=_ry(25), left_hip=_ry(-85), right_hip=_ry(-85), left_knee=_ry(120), right_knee=_ry(120),
                  left_ankle=_ry(-60), right_ankle=_ry(-60), spine2=_ry(5),
                  left_shoulder=_rot("z", -80), right_shoulder=_rot("z", 80))
    return [(0.0, stand), (0.15, stand), (0.45, squat), (0.6, squat), (0.9, stand), (1.0, stand)]


def _drink_keys() -> KeyPoses:
    """Standing, the right hand brought to the mouth (a cup) twice and lowered."""
    stand = _pose()
    cup = _pose(right_shoulder=_rot("z", 40) * _rot("x", _HANG - 10), right_elbow=_rot("z", 130))
    return [(0.0, stand), (0.1, stand), (0.3, cup), (0.4, cup), (0.55, stand), (0.7, cup), (0.8, cup), (0.95, stand),
            (1.0, stand)]


def _standing_sway(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A standing person's pelvis sway: ±1.5 cm at 0.3 Hz and ±1° of yaw at 0.2 Hz, plus 2 mm / 0.3° of seeded
    frame-to-frame jitter (the mocap noise a still base must not follow)."""
    rng = np.random.default_rng(7)
    xy = 0.015 * np.stack([np.sin(2 * np.pi * 0.3 * t), np.sin(2 * np.pi * 0.23 * t + 1.0)], axis=1)
    yaw = np.radians(1.0) * np.sin(2 * np.pi * 0.2 * t)
    return xy + rng.normal(0.0, 0.002, xy.shape), yaw + rng.normal(0.0, np.radians(0.3), yaw.shape)


SYNTHETIC_CLIPS: dict[str, tuple[Callable[[], KeyPoses], float, str]] = {
    "bend": (_bend_keys, 10.0, "bend-from-waist_chest-past-vertical_pelvis-pitch-96"),
    "overhead": (_overhead_keys, 8.0, "arms-sideways-overhead_arms-forward-overhead"),
    "squat": (_squat_keys, 5.0, "deep-squat_stand"),
    "drink": (_drink_keys, 8.0, "stand-swaying_hand-to-mouth-twice"),
}
#: clips whose pelvis sways in place (the others stand exactly still)
_SWAYING = ("drink",)


def make_synthetic_motion(name: str, fps: float = 30.0, config: HumanConfig | None = None,
                          center: bool = True) -> HumanMotion:
    """The synthetic clip ``name`` (a key of :data:`SYNTHETIC_CLIPS`) at ``fps``, facing +x, standing at the origin."""
    if name not in SYNTHETIC_CLIPS:
        raise R1optError(f"built-in clip {name!r}: expected one of {list(BUILTIN_CLIPS)}")
    keys, seconds, action = SYNTHETIC_CLIPS[name]
    t = clip_times(fps, seconds)
    local = key_pose_rotations(t / t[-1], keys())
    source = {"format": "demo", "clip": name, "dataset": "r1opt-synthetic", "subject": "synthetic", "action": action,
              "path": "", "seconds": float(seconds), "rest_pose": "T-pose"}
    xy, yaw = _standing_sway(t) if name in _SWAYING else (np.zeros((len(t), 2)), np.zeros(len(t)))
    return standing_motion(local, xy, yaw, fps, source, config, center)


#: names of every built-in clip: the demo and the synthetic ones
BUILTIN_CLIPS: tuple[str, ...] = ("demo", *SYNTHETIC_CLIPS)


def builtin_motion(name: str, fps: float = 30.0, config: HumanConfig | None = None, center: bool = True) -> HumanMotion:
    """A built-in clip by name (:data:`BUILTIN_CLIPS`): ``"demo"`` or a synthetic one."""
    if name == "demo":
        return make_demo_motion(fps=fps, config=config, center=center)
    return make_synthetic_motion(name, fps=fps, config=config, center=center)
