"""Executability and robustness metrics of a retargeted clip (issue #11), next to the paper's fidelity table.

Per clip, with ``q_t`` the 18 body joints, ``ψ_t`` the base yaw, ``v_max`` the URDF speed limits and ``f`` the rate:

* largest one-frame joint step ``max_{t,j} |q_{t,j} − q_{t−1,j}|`` and the frames where some joint steps more than
  ``step_threshold`` (0.3 rad: a branch switch, ≈ 9 rad/s at 30 Hz);
* speed ratio ``max_{t,j} f |q_{t,j} − q_{t−1,j}| / v_max,j`` (≤ 1: drivable at the clip's own timing);
* base heading drift ``max_t |wrap((ψ_t − ψ_0) − (h_t − h_0))|``: the base's turn against the person's, ``h`` the
  heading of the root target (:func:`r1opt.retarget.heading.heading_yaw`; NaN when the targets lack the root);
* worst-side shoulder-relative error ``max_side ‖(p_j − p_shoulder) − (p*_j − p*_shoulder)‖`` of elbow and wrist,
  mean and max over frames;
* frames where a global arm seed won (``meta["per_frame"]["seeded_arms"]``, when the retargeter recorded it).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from r1opt.eval.metrics import LinkTrajectories, shoulder_relative_errors
from r1opt.io.raw import RawMotion
from r1opt.kinematics.planar import wrap_angle
from r1opt.retarget.heading import heading_yaw

#: a one-frame joint step above this is a branch switch (rad)
STEP_THRESHOLD = 0.3


@dataclass(frozen=True)
class Executability:
    """The robustness columns of one clip (units in the field names' comments)."""

    max_joint_step: float  # rad
    frames_step_over: int  # frames with some joint step > STEP_THRESHOLD
    max_speed_ratio: float  # max joint speed over its URDF limit
    base_heading_drift: float  # rad
    worst_elbow_mean: float  # m, worst side, mean over frames
    worst_wrist_mean: float  # m
    worst_elbow_max: float  # m, worst side, worst frame
    worst_wrist_max: float  # m
    seeded_frames: int  # frames where a global arm seed won

    def as_dict(self) -> dict[str, float]:
        return asdict(self)


def executability(raw: RawMotion, traj: LinkTrajectories, velocity_limits: np.ndarray, eval_links,
                  root_link: str = "base_link") -> Executability:
    """The metrics of the module docstring; ``velocity_limits`` (18,) of the body joints, ``eval_links`` the
    ``[eval]`` section (shoulder / elbow / wrist link lists)."""
    steps = np.abs(np.diff(raw.joint_pos, axis=0))
    step_max = steps.max(axis=1) if len(steps) else np.zeros(0)
    if root_link in traj.link_names:
        human_heading = heading_yaw(traj.target_rot[:, traj.column(root_link)])
        turn = (raw.base_pose[:, 2] - raw.base_pose[0, 2]) - (human_heading - human_heading[0])
        drift = float(np.abs(wrap_angle(turn)).max())
    else:  # targets without the root (another retargeter's): no heading to compare with
        drift = float("nan")
    elbow = shoulder_relative_errors(traj, eval_links.shoulder_links, eval_links.elbow_links).max(axis=1)
    wrist = shoulder_relative_errors(traj, eval_links.shoulder_links, eval_links.wrist_links).max(axis=1)
    seeded = raw.meta.get("per_frame", {}).get("seeded_arms")
    return Executability(
        max_joint_step=float(step_max.max(initial=0.0)),
        frames_step_over=int(np.count_nonzero(step_max > STEP_THRESHOLD)),
        max_speed_ratio=float((steps * raw.fps / velocity_limits).max(initial=0.0)),
        base_heading_drift=drift,
        worst_elbow_mean=float(elbow.mean()), worst_wrist_mean=float(wrist.mean()),
        worst_elbow_max=float(elbow.max()), worst_wrist_max=float(wrist.max()),
        seeded_frames=int(np.count_nonzero(np.asarray(seeded))) if seeded is not None else 0,
    )
