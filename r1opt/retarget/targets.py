"""IK targets from the human motion: scale table and shoulder-rooted arm chain (paper §6.2).

For every task row of the config, per frame (vectorised over all frames):

* root: ``p*_root = s_root · p^h_root`` (the pelvis, scale 1.0 in Appendix A);
* pelvis-rooted (the default transform, and every target in the ``uniform`` ablation):
  ``p*_j = p*_root + s_j (p^h_j − p^h_root)``;
* three-axis shoulder scale (``local_scale`` triple), in the person's heading frame ``H = R_z(h_t)``
  (:func:`motion_heading`: defined whatever the pelvis pitch and roll):
  ``p*_j = p*_root + H diag(s) Hᵀ (p^h_j − p^h_root)``;
* arm chain (``parent`` set): ``p*_j = p*_π(j) + s_j (p^h_j − p^h_π(j))``, π(elbow) = shoulder,
  π(wrist) = elbow.

Orientations: ``R*_j = R^h_j · R_rest,j`` where ``R_rest`` is the link's orientation when the human is
in the canonical rest pose (every human global rotation is then the identity); the root (the planar base,
which can only turn about z) gets ``R*_root = H · R_rest``: the person's heading, not the pelvis's pitch and roll.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from r1opt.human.motion import HumanMotion
from r1opt.human.skeleton import matrices_to_wxyz, wxyz_to_matrices
from r1opt.retarget.config import RetargetConfig, TaskConfig
from r1opt.retarget.heading import sequence_heading
from r1opt.section import ConfigError


@dataclass(frozen=True)
class TargetSequence:
    """Targets of every task link over a clip: positions (T, L, 3), rotation matrices (T, L, 3, 3)."""

    link_names: tuple[str, ...]
    positions: np.ndarray
    rotations: np.ndarray

    def poses(self) -> np.ndarray:
        """(T, L, 7): position + wxyz quaternion, the ``targets`` array of the raw contract."""
        return np.concatenate([self.positions, matrices_to_wxyz(self.rotations)], axis=-1)


def motion_heading(motion: HumanMotion) -> np.ndarray:
    """(T,) the person's continuous heading: :func:`r1opt.retarget.heading.sequence_heading` of pelvis and chest."""
    R = motion.rotation_matrices
    return sequence_heading(R[:, motion.index("pelvis")], R[:, motion.index("spine3")])


def _ordered(tasks: list[TaskConfig]) -> list[TaskConfig]:
    """Tasks with every parent before its children (the arm chain is a tree over human joints)."""
    by_human = {t.human: t for t in tasks}
    done: dict[int, TaskConfig] = {}  # by identity (comparing pydantic models field by field cost 0.5 ms a clip)
    def visit(task: TaskConfig, trail: tuple[str, ...]) -> None:
        if id(task) in done:
            return
        if task.parent is not None:
            if task.parent not in by_human:
                raise ConfigError(f"retarget.tasks: parent {task.parent!r} of {task.link!r} "
                                  "is not a task's human joint")
            if task.parent in trail:
                raise ConfigError(f"retarget.tasks: parent cycle through {task.parent!r}")
            visit(by_human[task.parent], trail + (task.human,))
        done[id(task)] = task
    for task in tasks:
        visit(task, ())
    return list(done.values())


def build_targets(motion: HumanMotion, cfg: RetargetConfig) -> TargetSequence:
    """Target positions and orientations of every task link, for every frame of ``motion``."""
    P = motion.positions
    R = motion.rotation_matrices
    root = motion.index(cfg.root_human)
    root_task = next((t for t in cfg.tasks if t.human == cfg.root_human), None)
    p_root = P[:, root] * (root_task.human_scale if root_task else 1.0)
    heading = Rotation.from_euler("z", motion_heading(motion)[:, None]).as_matrix()  # H_t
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
    rest = dict(zip((t.link for t in cfg.tasks), wxyz_to_matrices(np.array([t.rest_rotation for t in cfg.tasks]))))
    def orientation(task: TaskConfig) -> np.ndarray:  # the planar base's: the heading alone
        return (heading if task.human == cfg.root_human else R[:, motion.index(task.human)]) @ rest[task.link]
    return TargetSequence(
        link_names=tuple(t.link for t in cfg.tasks),
        positions=np.stack([positions[t.human] for t in cfg.tasks], axis=1),
        rotations=np.stack([orientation(t) for t in cfg.tasks], axis=1),
    )
