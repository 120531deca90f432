"""The R1 Pro on Pinocchio: FK, frame placements, world-aligned frame Jacobians, COM, limits.

Two variants are built from the project's URDF, both with a planar base root joint
(prismatic x, prismatic y, revolute yaw about z, composed; world-frame coordinates):

* :meth:`RobotModel.ik` — the reduced IK model, base ``x, y, yaw`` + the 18 body joints
  (``nq = nv = 21``, order :data:`IK_COORDS`); wheels and grippers are locked at zero;
* :meth:`RobotModel.full` — the same plus the 3 steering and 3 rolling joints (continuous rolling
  joints take ``nq = 2``, so ``nq = 30, nv = 27``); grippers are locked.

Frame Jacobians are ``LOCAL_WORLD_ALIGNED``: rows 0–2 map ``v`` to the world-frame linear velocity of
the frame origin, rows 3–5 to its world-frame angular velocity, ``[ṗ; ω] = J(q) v``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin

from r1opt.errors import MissingFileError, ModelError
from r1opt.kinematics.joints import (
    BODY_JOINTS,
    GRIPPER_JOINTS,
    IK_COORDS,
    ROLL_JOINTS,
    STEER_JOINTS,
    WHEEL_JOINTS,
    WHEEL_LINKS,
)

BASE_JOINT = "base"
_WORLD_ALIGNED = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def _planar_base_joint() -> pin.JointModelComposite:
    """Root joint with coordinates (x, y, yaw): PX ∘ PY ∘ RZ, so nq = nv = 3 and q integrates by addition."""
    joint = pin.JointModelComposite(pin.JointModelPX())
    joint.addJoint(pin.JointModelPY())
    joint.addJoint(pin.JointModelRZ())
    return joint


class RobotModel:
    """One Pinocchio model of the R1 Pro with its data; call :meth:`update` before frame queries."""

    def __init__(self, model: pin.Model, urdf: Path, wheel_radius: float):
        self.model = model
        self.data = model.createData()
        self.urdf = urdf
        self.wheel_radius = wheel_radius
        self._frame_ids: dict[str, int] = {}
        self.updated_q: np.ndarray | None = None  # the configuration of the last update()
        self._placement_rows: np.ndarray | None = None
        self._frame_supports: dict[str, np.ndarray] = {}
        self._wheel_frames = [self.frame_id(name) for name in WHEEL_LINKS] if self.has_wheels else []

    # ----- construction -------------------------------------------------------------------
    @classmethod
    def ik(cls, urdf: str | Path) -> "RobotModel":
        """Reduced IK model: base (x, y, yaw) + 18 body joints, nq = nv = 21, order ``IK_COORDS``."""
        robot = cls._build(Path(urdf), locked=WHEEL_JOINTS + GRIPPER_JOINTS)
        assert robot.coordinate_names == IK_COORDS, robot.coordinate_names
        return robot

    @classmethod
    def full(cls, urdf: str | Path) -> "RobotModel":
        """Full model: base + steering + rolling + body joints (grippers locked)."""
        return cls._build(Path(urdf), locked=GRIPPER_JOINTS)

    @classmethod
    def _build(cls, urdf: Path, locked: tuple[str, ...]) -> "RobotModel":
        if not urdf.is_file():
            raise MissingFileError(f"{urdf}: robot URDF not found")
        full = pin.buildModelFromUrdf(str(urdf), _planar_base_joint(), BASE_JOINT)
        missing = [name for name in locked if not full.existJointName(name)]
        if missing:
            raise ModelError(f"{urdf}: joints {missing} expected by r1opt are missing")
        lock_ids = [full.getJointId(name) for name in locked]
        model = pin.buildReducedModel(full, lock_ids, pin.neutral(full))
        return cls(model, urdf, _wheel_radius(full, urdf))

    # ----- structure ------------------------------------------------------------------------
    @property
    def nq(self) -> int:
        return self.model.nq

    @property
    def nv(self) -> int:
        return self.model.nv

    @property
    def has_wheels(self) -> bool:
        return self.model.existJointName(STEER_JOINTS[0])

    @property
    def coordinate_names(self) -> tuple[str, ...]:
        """Name of each velocity coordinate: ``x, y, yaw``, then the actuated joints in model order."""
        names = ["x", "y", "yaw"]
        for jid in range(2, self.model.njoints):
            names.extend([self.model.names[jid]] * self.model.joints[jid].nv)
        return tuple(names)

    def joint_q_index(self, name: str) -> int:
        """Index in ``q`` of a 1-DoF joint's coordinate (the cos entry for a continuous joint)."""
        return self.model.joints[self.model.getJointId(name)].idx_q

    def joint_v_index(self, name: str) -> int:
        """Index in ``v`` of a joint's velocity coordinate."""
        return self.model.joints[self.model.getJointId(name)].idx_v

    def frame_id(self, name: str) -> int:
        """Id of the frame of a URDF link (BODY frame) or of any other named frame."""
        fid = self._frame_ids.get(name)
        if fid is None:
            if not self.model.existFrame(name):
                raise ModelError(f"{self.urdf}: no link or frame named {name!r}")
            body = pin.FrameType.BODY
            fid = (self.model.getFrameId(name, body) if self.model.existFrame(name, body)
                   else self.model.getFrameId(name))
            self._frame_ids[name] = fid
        return fid

    def frame_support(self, name: str) -> np.ndarray:
        """(nv,) boolean mask of the coordinates that move a frame: those of every joint from the root to its parent
        joint (cached per frame)."""
        support = self._frame_supports.get(name)
        if support is None:
            model = self.model
            support = np.zeros(model.nv, dtype=bool)
            for joint in model.supports[model.frames[self.frame_id(name)].parentJoint][1:]:  # [0] is the universe
                start = model.joints[joint].idx_v
                support[start : start + model.joints[joint].nv] = True
            self._frame_supports[name] = support
        return support

    @property
    def link_names(self) -> tuple[str, ...]:
        """Every URDF link, in model order."""
        return tuple(f.name for f in self.model.frames if f.type == pin.FrameType.BODY)

    @property
    def total_mass(self) -> float:
        return float(sum(inertia.mass for inertia in self.model.inertias))

    # ----- configurations -----------------------------------------------------------------
    def neutral(self) -> np.ndarray:
        return pin.neutral(self.model)

    def configuration(self, base_pose, body, steer=None, roll=None) -> np.ndarray:
        """``q`` in model order from the DESIGN orders: base (x, y, yaw), body (18), steer (3), roll angles (3)."""
        q = self.neutral()
        q[:3] = base_pose
        for name, value in zip(BODY_JOINTS, np.asarray(body, dtype=float)):
            q[self.joint_q_index(name)] = value
        if self.has_wheels:
            for name, value in zip(STEER_JOINTS, np.zeros(3) if steer is None else steer):
                q[self.joint_q_index(name)] = value
            for name, angle in zip(ROLL_JOINTS, np.zeros(3) if roll is None else roll):
                i = self.joint_q_index(name)
                q[i : i + 2] = np.cos(angle), np.sin(angle)
        return q

    def position_limits(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper bounds on ``q``; ±inf for the base and for continuous joints."""
        lower = self.model.lowerPositionLimit.copy()
        upper = self.model.upperPositionLimit.copy()
        lower[:3], upper[:3] = -np.inf, np.inf
        for name in ROLL_JOINTS if self.has_wheels else ():
            i = self.joint_q_index(name)
            lower[i : i + 2], upper[i : i + 2] = -np.inf, np.inf
        return lower, upper

    def velocity_limits(self) -> np.ndarray:
        """Joint speed bounds on ``v`` from the URDF; inf for the base and the rolling joints."""
        limit = self.model.velocityLimit.copy()
        limit[:3] = np.inf
        for name in ROLL_JOINTS if self.has_wheels else ():
            limit[self.joint_v_index(name)] = np.inf
        return limit

    # ----- kinematics ---------------------------------------------------------------------
    def update(self, q: np.ndarray) -> None:
        """FK, frame placements and joint Jacobians at ``q`` (one pass; Jacobian queries are then cheap)."""
        pin.computeJointJacobians(self.model, self.data, q)
        pin.updateFramePlacements(self.model, self.data)
        self.updated_q = np.array(q, dtype=float)

    def placement_rows(self) -> np.ndarray:
        """(frames, 12) view of the frame placements ``data.oMf`` (row ``f``: frame ``f``'s rotation column-major, then
        its translation), which :meth:`update` refills in place; built once.

        ``data.oMf`` is a ``std::vector`` of SE3 (a 3×3 and a 3-vector of doubles, 96 bytes, no padding): the view
        spans it from the first element's rotation, and every element's rotation and translation, as Pinocchio shows
        them, are checked to sit where the view puts them (a ModelError otherwise)."""
        if self._placement_rows is None:
            placements = self.data.oMf
            first = placements[0].rotation
            rows = np.lib.stride_tricks.as_strided(first, shape=(len(placements), 12),
                                                   strides=(12 * first.itemsize, first.itemsize))
            for row, placement in zip(rows, placements):
                rotation, translation = placement.rotation, placement.translation
                if (rotation.ctypes.data != row.ctypes.data or rotation.strides != (8, 24)
                        or translation.ctypes.data != row[9:].ctypes.data or translation.strides != (8,)):
                    raise ModelError(f"{self.urdf}: Pinocchio's frame placements (data.oMf) are not 12 doubles each "
                                     "(column-major rotation, translation); this Pinocchio build is not supported")
            self._placement_rows = rows
        return self._placement_rows

    def frame_placement(self, name: str) -> pin.SE3:
        """World placement of a frame (after :meth:`update`)."""
        return self.data.oMf[self.frame_id(name)]

    def frame_position(self, name: str) -> np.ndarray:
        """World position (3,) of a frame (after :meth:`update`): a view of :meth:`placement_rows`, no SE3 built."""
        return self.placement_rows()[self.frame_id(name), 9:]

    def frame_pose(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """World position (3,) and orientation as a wxyz quaternion (4,) of a frame (after :meth:`update`)."""
        placement = self.frame_placement(name)
        x, y, z, w = pin.Quaternion(placement.rotation).coeffs()
        return placement.translation.copy(), np.array([w, x, y, z])

    def frame_jacobian(self, name: str) -> np.ndarray:
        """(6, nv) world-aligned Jacobian ``[ṗ; ω] = J v`` of a frame (after :meth:`update`)."""
        return pin.getFrameJacobian(self.model, self.data, self.frame_id(name), _WORLD_ALIGNED)

    def com(self, q: np.ndarray) -> np.ndarray:
        """Centre of mass (3,) in world: ``c = Σ m_i c_i / Σ m_i``."""
        return pin.centerOfMass(self.model, self.data, q).copy()

    def com_jacobian(self, q: np.ndarray) -> np.ndarray:
        """(3, nv) COM Jacobian, ``ċ = J_c v``."""
        return pin.jacobianCenterOfMass(self.model, self.data, q).copy()

    def wheel_contact_points(self) -> np.ndarray:
        """(3, 3) world contact points: each wheel centre minus one radius along world z (after :meth:`update`)."""
        ids = self._wheel_frames or [self.frame_id(name) for name in WHEEL_LINKS]
        centres = np.array([self.data.oMf[fid].translation for fid in ids])
        return centres - np.array([0.0, 0.0, self.wheel_radius])

    def support_polygon(self) -> np.ndarray:
        """(3, 2) world xy of the three wheel contacts, counter-clockwise (after :meth:`update`)."""
        return counter_clockwise(self.wheel_contact_points()[:, :2])


def counter_clockwise(xy: np.ndarray) -> np.ndarray:
    """(..., n, 2) polygon vertices sorted counter-clockwise by their angle about the centroid."""
    centre = xy.mean(axis=-2, keepdims=True)
    angle = np.arctan2(xy[..., 1] - centre[..., 1], xy[..., 0] - centre[..., 0])
    return np.take_along_axis(xy, np.argsort(angle, axis=-1)[..., None], axis=-2)


def _wheel_radius(model: pin.Model, urdf: Path) -> float:
    """Radius of the wheel collision cylinders in the URDF (all three must agree)."""
    geometry = pin.buildGeomFromUrdf(model, str(urdf), pin.GeometryType.COLLISION)
    radii = {
        round(float(g.geometry.radius), 9)
        for g in geometry.geometryObjects
        if model.frames[g.parentFrame].name in WHEEL_LINKS and hasattr(g.geometry, "radius")
    }
    if len(radii) != 1:
        raise ModelError(f"{urdf}: expected one cylinder radius for the wheels {WHEEL_LINKS}, found {sorted(radii)}")
    return radii.pop()
