"""Layer 3 (paper §8): self-collision and ground penetration from MuJoCo kinematics and contact checks.

At every frame's configuration, ``mj_kinematics`` places the primitive collision geoms of the project's
MJCF and ``mj_collision`` returns its contacts. The model decides what is checked (see the MJCF):

* **self-collision** — every contact between two robot geoms; such contacts come only from the MJCF's
  explicit ``<pair>`` list (arms and grippers against the trunk, the torso and each other), since robot
  geoms do not collide with one another by ``contype``/``conaffinity``;
* **ground penetration** — a contact of the floor with any robot geom other than a wheel (wheels rest on
  the floor by design).

A frame fails when a contact is deeper than ``penetration_tolerance`` (``dist < −tol``).
"""

from __future__ import annotations

import mujoco
import numpy as np

from r1opt.feasibility.mujoco_state import MujocoStates
from r1opt.feasibility.result import LayerResult
from r1opt.io import Reference
from r1opt.kinematics import WHEEL_LINKS

FLOOR_GEOM = "floor"


class RobotContacts:
    """Classifies the contacts of an ``MjData`` (after ``mj_collision``) into self-collision and ground penetration."""

    def __init__(self, model: mujoco.MjModel):
        self.model = model
        self.floor = model.geom(FLOOR_GEOM).id
        self.wheel_geom = np.isin(model.geom_bodyid, [model.body(name).id for name in WHEEL_LINKS])

    def classify(self, geoms: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Masks of the contacts ``geoms`` (n, 2) that are self-collisions and that are ground penetrations."""
        on_floor = (geoms == self.floor).any(axis=1)
        robot_geom = np.where(geoms[:, 0] == self.floor, geoms[:, 1], geoms[:, 0])
        return ~on_floor, on_floor & ~self.wheel_geom[robot_geom]

    def names(self, pair: np.ndarray) -> str:
        return " / ".join(self.model.geom(int(g)).name for g in pair)

    def depths(self, data: mujoco.MjData) -> tuple[float, float, str]:
        """Deepest self-collision and ground-penetration depths (m, ≥ 0) and the deepest counted pair's geom names."""
        geoms = data.contact.geom[: data.ncon]
        depth = -data.contact.dist[: data.ncon]
        self_hit, ground = self.classify(geoms)
        if not (ground | self_hit).any():
            return 0.0, 0.0, ""
        deepest = int(np.argmax(np.where(ground | self_hit, depth, -np.inf)))
        deepest_pair = self.names(geoms[deepest])
        return float(depth[self_hit].max(initial=0.0)), float(depth[ground].max(initial=0.0)), deepest_pair


class CollisionLayer:
    """Self-collision and ground-penetration contacts of the MJCF at each reference frame."""

    name = "collision"
    uses_trajectory = False  # checks the Reference (MuJoCo states), not a RobotTrajectory

    def __init__(self, model: mujoco.MjModel, penetration_tolerance: float, tolerance: float):
        self.model = model
        self.data = mujoco.MjData(model)
        self.states = MujocoStates(model)
        self.robot_contacts = RobotContacts(model)
        self.penetration_tolerance = penetration_tolerance
        self.tolerance = tolerance

    def contacts(self, qpos: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Every contact of every frame ``qpos`` (T, nq) (``mj_kinematics`` + ``mj_collision``): its geom pair
        (n, 2), depth ``−dist`` (n,) and frame (n,). Only the copy is per frame; the classification is not."""
        geoms, depth, frame = [], [], []
        for t, q in enumerate(qpos):
            self.data.qpos[:] = q
            mujoco.mj_kinematics(self.model, self.data)
            mujoco.mj_collision(self.model, self.data)
            n = self.data.ncon
            geoms.append(np.array(self.data.contact.geom[:n]))
            depth.append(-self.data.contact.dist[:n])
            frame.append(np.full(n, t))
        return np.concatenate(geoms).reshape(-1, 2), np.concatenate(depth), np.concatenate(frame)

    def check(self, reference: Reference) -> LayerResult:
        qpos = self.states.reference_qpos(reference)
        geoms, depth, frame = self.contacts(qpos)
        self_hit, ground = self.robot_contacts.classify(geoms)
        self_depth, ground_depth = np.zeros(len(qpos)), np.zeros(len(qpos))  # per frame, deepest counted (≥ 0)
        np.maximum.at(self_depth, frame[self_hit], depth[self_hit])
        np.maximum.at(ground_depth, frame[ground], depth[ground])
        tol = self.penetration_tolerance
        failed = (self_depth > tol) | (ground_depth > tol)
        worst = int(np.argmax(np.maximum(self_depth, ground_depth)))
        counted = np.flatnonzero((self_hit | ground) & (frame == worst))
        pair = self.robot_contacts.names(geoms[counted[np.argmax(depth[counted])]]) if counted.size else ""
        kinds = [kind for kind, depth in (("self-collision", self_depth), ("ground penetration", ground_depth))
                 if (depth > tol).any()]
        reason = (f"{' and '.join(kinds)}; deepest {max(self_depth[worst], ground_depth[worst]):.3f} m "
                  f"({pair}) at frame {worst}")
        metrics = {"self_collision_frames": int((self_depth > tol).sum()),
                   "ground_penetration_frames": int((ground_depth > tol).sum()),
                   "max_self_depth_m": float(self_depth.max()), "max_ground_depth_m": float(ground_depth.max())}
        return LayerResult.from_mask(self.name, failed, self.tolerance, reason, metrics)
