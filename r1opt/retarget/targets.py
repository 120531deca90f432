"""IK targets from the human motion: scale table and shoulder-rooted arm chain (paper §6.2).

For every task row of the config, per frame (vectorised over all frames):

* root: ``p*_root = s_root · p^h_root`` (the pelvis, scale 1.0 in Appendix A);
* pelvis-rooted (the default transform, and every target in the ``uniform`` ablation):
  ``p*_j = p*_root + s_j (p^h_j − p^h_root)``;
* three-axis shoulder scale (``local_scale`` triple), in the pelvis heading frame ``H`` (its yaw):
  ``p*_j = p*_root + H diag(s) Hᵀ (p^h_j − p^h_root)``;
* arm chain (``parent`` set): ``p*_j = p*_π(j) + s_j (p^h_j − p^h_π(j))``, π(elbow) = shoulder,
  π(wrist) = elbow.

Orientations: ``R*_j = R^h_j · R_rest,j`` where ``R_rest`` is the link's orientation when the human is
in the canonical rest pose (every human global rotation is then the identity).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from r1opt.retarget.config import RetargetConfig, TaskConfig
from r1opt.human.motion import HumanMotion
from r1opt.human.skeleton import matrices_to_wxyz, wxyz_to_matrices


@dataclass(frozen=True)
class TargetSequence:
    """Targets of every task link over a clip: positions (T, L, 3), rotation matrices (T, L, 3, 3)."""

    link_names: tuple[str, ...]
    positions: np.ndarray
    rotations: np.ndarray

    def poses(self) -> np.ndarray:
        """(T, L, 7): position + wxyz quaternion, the ``targets`` array of the raw contract."""
        return np.concatenate([self.positions, matrices_to_wxyz(self.rotations)], axis=-1)


def heading_yaw(R: np.ndarray) -> np.ndarray:
    """Yaw of the x-axis of rotation matrices (..., 3, 3) projected on the ground: ``atan2(R_10, R_00)``."""
    return np.arctan2(R[..., 1, 0], R[..., 0, 0])


def heading_rotations(rotations_wxyz: np.ndarray) -> np.ndarray:
    """(T, 3, 3) rotations about z by the yaw of each frame's x-axis projected on the ground."""
    yaw = heading_yaw(wxyz_to_matrices(rotations_wxyz))
    return Rotation.from_euler("z", yaw[:, None]).as_matrix()


def _ordered(tasks: list[TaskConfig]) -> list[TaskConfig]:
    """Tasks with every parent before its children (the arm chain is a tree over human joints)."""
    by_human = {t.human: t for t in tasks}
    done: list[TaskConfig] = []
    def visit(task: TaskConfig, trail: tuple[str, ...]) -> None:
        if task in done:
            return
        if task.parent is not None:
            if task.parent not in by_human:
                raise ValueError(f"retarget.tasks: parent {task.parent!r} of {task.link!r} is not a task's human joint")
            if task.parent in trail:
                raise ValueError(f"retarget.tasks: parent cycle through {task.parent!r}")
            visit(by_human[task.parent], trail + (task.human,))
        done.append(task)
    for task in tasks:
        visit(task, ())
    return done


def build_targets(motion: HumanMotion, cfg: RetargetConfig) -> TargetSequence:
    """Target positions and orientations of every task link, for every frame of ``motion``."""
    P = motion.positions
    R = wxyz_to_matrices(motion.rotations)
    root = motion.index(cfg.root_human)
    root_task = next((t for t in cfg.tasks if t.human == cfg.root_human), None)
    p_root = P[:, root] * (root_task.human_scale if root_task else 1.0)
    heading = heading_rotations(motion.rotations[:, root])
    positions: dict[str, np.ndarray] = {}
    for task in _ordered(cfg.tasks):
        j = motion.index(task.human)
        if cfg.arm_scaling == "uniform" or task.local_scale is None:
            p = p_root + task.human_scale * (P[:, j] - P[:, root])
        elif task.parent is not None:
            p = positions[task.parent] + task.local_scale[0] * (P[:, j] - P[:, motion.index(task.parent)])
        else:
            local = np.einsum("tji,tj->ti", heading, P[:, j] - P[:, root]) * task.local_scale
            p = p_root + np.einsum("tij,tj->ti", heading, local)
        positions[task.human] = p
    rest = {t.link: wxyz_to_matrices(np.asarray(t.rest_rotation)) for t in cfg.tasks}
    return TargetSequence(
        link_names=tuple(t.link for t in cfg.tasks),
        positions=np.stack([positions[t.human] for t in cfg.tasks], axis=1),
        rotations=np.stack([R[:, motion.index(t.human)] @ rest[t.link] for t in cfg.tasks], axis=1),
    )
