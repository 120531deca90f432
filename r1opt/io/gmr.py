"""GMR's robot-motion pickle of the Galaxea R1 Pro (``galaxea_r1pro``), both ways.

GMR (YanjieZe/GMR) saves a clip as a pickled dict ``fps``, ``root_pos (T,3)``, ``root_rot (T,4)``,
``dof_pos (T,n)``, ``local_body_pos`` and ``link_body_list`` (``None`` from its single-clip scripts) by splitting
each frame's MuJoCo ``qpos`` of its robot model at 3 and 7::

    root_pos = qpos[0:3],    root_rot = qpos[3:7][[1, 2, 3, 0]],    dof_pos = qpos[7:]

(the reorder turns a free joint's wxyz quaternion into xyzw). GMR's R1 Pro model
(``assets/galaxea_r1pro/r1_pro.xml``) has no free joint: its base is planar, and its 27 coordinates are
:data:`GMR_R1PRO_QPOS` — ``base_x, base_y, base_yaw``, the three wheel modules (steer, wheel), torso 1..4,
left arm 1..7, right arm 1..7 (no grippers). So, as GMR writes them for this robot, ``root_pos`` is
``(x, y, yaw)`` of the base (there is no height coordinate: the base stays on the floor),
``root_rot`` is ``(wheel1, steer2, wheel2, steer1)`` — not a quaternion — and ``dof_pos (T, 20)`` is
``steer3, wheel3`` then the 18 body joints in r1opt's own order (:data:`~r1opt.kinematics.BODY_JOINTS`).
GMR's viewer writes ``root_rot`` back into ``qpos[3:7]`` as stored, so there the first four wheel
coordinates show permuted; the base and the body joints are exact.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from r1opt.io.errors import require
from r1opt.kinematics.joints import BODY_JOINTS, ROLL_JOINTS, STEER_JOINTS

#: the 27 ``qpos`` coordinates of GMR's ``galaxea_r1pro`` MuJoCo model, in its order
GMR_R1PRO_QPOS: tuple[str, ...] = (
    "base_x", "base_y", "base_yaw",
    *(name for pair in zip(STEER_JOINTS, ROLL_JOINTS) for name in pair),
    *BODY_JOINTS,
)
#: the keys GMR's scripts write
GMR_KEYS: tuple[str, ...] = ("fps", "root_pos", "root_rot", "dof_pos", "local_body_pos", "link_body_list")
_ROOT_ROT_ORDER = [1, 2, 3, 0]  # GMR's wxyz -> xyzw reorder of qpos[3:7]
_NUM_DOF = len(GMR_R1PRO_QPOS) - 7
_BODY = np.array([GMR_R1PRO_QPOS.index(n) for n in BODY_JOINTS])
_WHEELS = np.array([GMR_R1PRO_QPOS.index(n) for n in STEER_JOINTS + ROLL_JOINTS])


@dataclass(frozen=True)
class GmrMotion:
    """One R1 Pro clip in GMR's coordinates: ``qpos (T, 27)`` in :data:`GMR_R1PRO_QPOS` order."""

    fps: float
    qpos: np.ndarray

    @property
    def base_pose(self) -> np.ndarray:
        """(T, 3) x, y, yaw."""
        return self.qpos[:, :3]

    @property
    def body_pos(self) -> np.ndarray:
        """(T, 18) in ``BODY_JOINTS`` order."""
        return self.qpos[:, _BODY]

    @property
    def wheel_pos(self) -> np.ndarray:
        """(T, 6) steering 1..3 then rolling 1..3 (``WHEEL_JOINTS`` order)."""
        return self.qpos[:, _WHEELS]

    @classmethod
    def from_joints(cls, fps: float, base_pose: np.ndarray, body_pos: np.ndarray,
                    wheel_pos: np.ndarray | None = None) -> "GmrMotion":
        """From (T, 3) base poses, (T, 18) body joints and optionally (T, 6) wheel joints (else 0, their default)."""
        qpos = np.zeros((len(base_pose), len(GMR_R1PRO_QPOS)))
        qpos[:, :3], qpos[:, _BODY] = base_pose, body_pos
        if wheel_pos is not None:
            qpos[:, _WHEELS] = wheel_pos
        return cls(float(fps), qpos)

    def to_dict(self) -> dict:
        """The pickled dict exactly as GMR's ``scripts/smplx_to_robot.py`` writes it."""
        return {"fps": self.fps, "root_pos": self.qpos[:, :3].copy(), "root_rot": self.qpos[:, 3:7][:, _ROOT_ROT_ORDER],
                "dof_pos": self.qpos[:, 7:].copy(), "local_body_pos": None, "link_body_list": None}


def is_gmr_motion(data: object) -> bool:
    """A dict with GMR's ``root_pos``/``root_rot``/``dof_pos`` and no r1opt ``version``."""
    return isinstance(data, dict) and "version" not in data and {"root_pos", "root_rot", "dof_pos"} <= data.keys()


def _array(data: dict, key: str, columns: int, path, T: int | None = None, note: str = "") -> np.ndarray:
    arr = np.asarray(data[key])
    rows = "T>=1" if T is None else str(T)
    shaped = arr.dtype.kind in "fiu" and arr.ndim == 2 and arr.shape[1] == columns and len(arr) >= 1 \
        and (T is None or len(arr) == T)
    require(shaped, path, key, f"a numeric array of shape ({rows}, {columns}){note}", f"{arr.dtype} {arr.shape}")
    require(bool(np.isfinite(arr).all()), path, key, "finite values", "NaN or inf")
    return arr.astype(float)


def parse_gmr(data: dict, path) -> GmrMotion:
    """Check a GMR robot-motion dict of the R1 Pro and rebuild its ``qpos`` (inverse of :meth:`GmrMotion.to_dict`)."""
    fps = data.get("fps")
    if isinstance(fps, np.ndarray) and fps.size == 1:
        fps = fps.item()
    require(isinstance(fps, (int, float, np.number)) and np.isfinite(fps) and fps > 0, path, "fps",
            "a positive number", repr(fps))
    root_pos = _array(data, "root_pos", 3, path)
    T = len(root_pos)
    root_rot = _array(data, "root_rot", 4, path, T)
    dof = _array(data, "dof_pos", _NUM_DOF, path, T,
                 f" (GMR's galaxea_r1pro model: {', '.join(GMR_R1PRO_QPOS[7:])})")
    qpos = np.empty((T, len(GMR_R1PRO_QPOS)))
    qpos[:, :3], qpos[:, 7:] = root_pos, dof
    qpos[:, 3:7][:, _ROOT_ROT_ORDER] = root_rot
    return GmrMotion(float(fps), qpos)
