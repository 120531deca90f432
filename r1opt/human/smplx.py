"""AMASS SMPL-X / SMPL-H stage-II ``.npz`` -> :class:`HumanMotion` with canonical-shape FK (paper §5.1).

Joints exactly as SMPL-X computes them, with the user's body model (``v_template (V,3)``,
``shapedirs (V,3,B)``, ``J_regressor (J,V)``, ``kintree_table (2,J)``)::

    J_rest(β) = J_regressor · (v_template + shapedirs · β)
    R_j = R_p(j) · exp(θ_j),    x_j = x_p(j) + R_p(j) · (J_rest,j − J_rest,p(j)),    x_0 = J_rest,0 + τ

evaluated with the canonical shape ``β ← β_can`` (``[human] canonical_beta``, zero-padded; the clip's
own β is kept in ``source["betas"]``). Only the 22 body joints are computed (their parents are body
joints). AMASS worlds are z-up already, so positions are kept as they are; the SMPL body frame
(x left, y up, z forward) is turned into the canonical one (x forward, y left, z up):
``R_can = R_j · Cᵀ`` with ``C = [[0,0,1],[1,0,0],[0,1,0]]``. A body standing upright facing +x in the
zero pose (root orientation ``C``) thus has the identity for every joint.

Clips are read with ``allow_pickle=False``, and only the keys needed are loaded. The body model is an
``.npz`` or an official ``.pkl``, or a folder from which the clip's model kind and gender pick the file
(:mod:`r1opt.human.body_files`).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from r1opt.human.body_files import KIND_OF_JOINTS, gender_of, pick_body_model, read_body_model
from r1opt.human.config import HumanConfig
from r1opt.human.errors import HumanInputError, require, require_frame_rate
from r1opt.human.motion import SMPLX_BODY_JOINTS, HumanMotion
from r1opt.human.npz import read_npz
from r1opt.human.skeleton import SMPLX_BODY_PARENTS, chain_fk, matrices_to_wxyz

BODY_MODEL_ENV = "R1OPT_BODY_MODEL"
#: SMPL body frame -> canonical frame (columns: images of the SMPL x, y, z axes)
SMPL_TO_CANONICAL = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
_NUM_BODY = len(SMPLX_BODY_JOINTS)
_JOINTS_OF_POSE_WIDTH = {165: 55, 156: 52}  # SMPL-X (body, jaw, eyes, hands), SMPL-H (body, hands)


def _float_array(data: dict, key: str, path: Path, shape: tuple, text: str) -> np.ndarray:
    """``data[key]`` as float64 after checking its shape (``None`` = any size) and finiteness."""
    arr = data[key]
    ok = arr.dtype.kind in "fiu" and arr.ndim == len(shape) and all(
        s is None or s == n for s, n in zip(shape, arr.shape))
    require(ok, path, key, f"a numeric array of shape {text}", f"{arr.dtype} {arr.shape}")
    require(bool(np.isfinite(arr).all()), path, key, "finite values", "NaN or inf")
    return arr.astype(np.float64, copy=False)


@dataclass(frozen=True)
class BodyModel:
    """The joint part of an SMPL-X/SMPL-H model: rest joints as a linear function of β."""

    path: Path
    joint_template: np.ndarray   # (J, 3) = J_regressor · v_template
    joint_shapedirs: np.ndarray  # (J, 3, B) = J_regressor · shapedirs
    parents: np.ndarray          # (J,) with -1 for the root

    @property
    def num_joints(self) -> int:
        return self.joint_template.shape[0]

    def rest_joints(self, betas: np.ndarray) -> np.ndarray:
        """``J_rest(β) = J_regressor · (v_template + shapedirs · β)`` (J, 3); β zero-padded to B."""
        B = self.joint_shapedirs.shape[2]
        betas = np.asarray(betas, dtype=float)
        require(betas.size <= B, self.path, "shapedirs", f"at least {betas.size} shape components", B)
        return self.joint_template + self.joint_shapedirs[:, :, :betas.size] @ betas


def body_model_spec(path: str | Path | None) -> Path:
    """``path``, or ``$R1OPT_BODY_MODEL`` when ``path`` is ``None``: a body-model file or a folder of them."""
    if path is None:
        path = os.environ.get(BODY_MODEL_ENV)
        if not path:
            raise HumanInputError(f"<body model>: field '--body-model': expected a body-model .npz / .pkl or a "
                                  f"folder of them (or ${BODY_MODEL_ENV}) to read an AMASS clip, got none")
    return Path(path)


def load_body_model(path: str | Path | None) -> BodyModel:
    """Read a body-model ``.npz`` or ``.pkl`` (``path``, or ``$R1OPT_BODY_MODEL`` when ``path`` is ``None``)."""
    path = body_model_spec(path)
    require(not path.is_dir(), path, "--body-model", "a body-model file (a folder is searched per clip: "
            "load_amass)", "a folder")
    data = read_body_model(path, ("v_template", "shapedirs", "J_regressor", "kintree_table"))
    v_template = _float_array(data, "v_template", path, (None, 3), "(V, 3)")
    V = v_template.shape[0]
    shapedirs = _float_array(data, "shapedirs", path, (V, 3, None), f"({V}, 3, B)")
    regressor = _float_array(data, "J_regressor", path, (None, V), f"(J, {V})")
    J = regressor.shape[0]
    kintree = data["kintree_table"]
    require(kintree.dtype.kind in "iu" and kintree.shape == (2, J), path, "kintree_table",
            f"an integer array of shape (2, {J})", f"{kintree.dtype} {kintree.shape}")
    parents = kintree[0].astype(np.int64)
    parents[0] = -1
    require(J >= _NUM_BODY and tuple(parents[:_NUM_BODY]) == SMPLX_BODY_PARENTS, path, "kintree_table",
            f"the SMPL-X body tree {SMPLX_BODY_PARENTS} in its first {_NUM_BODY} joints", tuple(parents[:_NUM_BODY]))
    joint_shapedirs = (regressor @ shapedirs.reshape(V, -1)).reshape(J, 3, -1)  # one BLAS product
    return BodyModel(path=path, joint_template=regressor @ v_template, joint_shapedirs=joint_shapedirs,
                     parents=parents)


@dataclass(frozen=True)
class AmassClip:
    """The parts of an AMASS stage-II file the FK needs."""

    path: Path
    fps: float
    root_orient: np.ndarray  # (T, 3) axis-angle
    pose_body: np.ndarray    # (T, 63) axis-angle of joints 1..21
    trans: np.ndarray        # (T, 3) m
    betas: np.ndarray        # (B,)
    model_joints: int        # 55 (SMPL-X) or 52 (SMPL-H)
    gender: str


def _frame_rate(data: dict, path: Path) -> float:
    key = next((k for k in ("mocap_frame_rate", "mocap_framerate") if k in data), None)
    require(key is not None, path, "mocap_frame_rate", "present (or mocap_framerate)", "missing")
    return require_frame_rate(data[key], path, key)


def read_amass(path: str | Path) -> AmassClip:
    """Read an AMASS SMPL-X (N/G: ``root_orient`` + ``pose_body``, or ``poses (T,165)``) or legacy
    SMPL-H (``poses (T,156)``, ``mocap_framerate``) stage-II file; stage-I shape files are refused."""
    path = Path(path)
    require(not path.name.endswith("_stagei.npz"), path, "<file>",
            "an AMASS stage-II motion file", "a stage-I (shape only) file")
    data = read_npz(path, ("trans",), ("root_orient", "pose_body", "poses", "betas", "gender",
                                        "mocap_frame_rate", "mocap_framerate"))
    trans = _float_array(data, "trans", path, (None, 3), "(T>=1, 3)")
    T = trans.shape[0]
    require(T >= 1, path, "trans", "at least one frame", 0)
    if "root_orient" in data and "pose_body" in data:
        root = _float_array(data, "root_orient", path, (T, 3), f"({T}, 3)")
        body = _float_array(data, "pose_body", path, (T, 63), f"({T}, 63)")
        joints = 55
    else:
        require("poses" in data, path, "poses", "present (or root_orient + pose_body)", "missing")
        poses = _float_array(data, "poses", path, (T, None), f"({T}, 165) or ({T}, 156)")
        require(poses.shape[1] in _JOINTS_OF_POSE_WIDTH, path, "poses", f"({T}, 165) SMPL-X or ({T}, 156) SMPL-H",
                poses.shape)
        root, body, joints = poses[:, :3], poses[:, 3:3 * _NUM_BODY], _JOINTS_OF_POSE_WIDTH[poses.shape[1]]
    betas = _float_array(data, "betas", path, (None,), "(B,)") if "betas" in data else np.zeros(0)
    raw = data.get("gender")
    gender = raw.item() if raw is not None and raw.shape == () and raw.dtype.kind in "US" else "unknown"
    gender = gender.decode(errors="replace") if isinstance(gender, bytes) else str(gender)
    fps = _frame_rate(data, path)
    return AmassClip(path=path, fps=fps, root_orient=root, pose_body=body, trans=trans, betas=betas,
                     model_joints=joints, gender=gender)


def amass_to_motion(clip: AmassClip, model: BodyModel, config: HumanConfig) -> HumanMotion:
    """Canonical-shape body FK of an AMASS clip (paper eq. 1), in the canonical rotation convention."""
    require(model.num_joints == clip.model_joints, model.path, "J_regressor",
            f"{clip.model_joints} joints ({'SMPL-X' if clip.model_joints == 55 else 'SMPL-H'}) for {clip.path}",
            model.num_joints)
    T = clip.trans.shape[0]
    axis_angle = np.concatenate([clip.root_orient, clip.pose_body], axis=1).reshape(T * _NUM_BODY, 3)
    local = Rotation.from_rotvec(axis_angle).as_matrix().reshape(T, _NUM_BODY, 3, 3)
    beta = np.array(config.canonical_beta) if config.canonical_shape else clip.betas
    rest = model.rest_joints(beta)[:_NUM_BODY]
    offsets = rest - rest[[max(p, 0) for p in SMPLX_BODY_PARENTS]]
    positions, world = chain_fk(local, offsets, rest[0] + clip.trans, SMPLX_BODY_PARENTS)
    kind = "smplx" if clip.model_joints == 55 else "smplh"
    source = {
        "format": f"amass-{kind}", "path": str(clip.path), "dataset": clip.path.parent.parent.name,
        "subject": clip.path.parent.name, "action": clip.path.stem, "gender": clip.gender,
        "betas": clip.betas.tolist(), "beta_canonical": list(config.canonical_beta) if config.canonical_shape else None,
        "body_model": str(model.path),
    }
    return HumanMotion(fps=clip.fps, joint_names=SMPLX_BODY_JOINTS, positions=positions,
                       rotations=matrices_to_wxyz(world @ SMPL_TO_CANONICAL.T), source=source)


def load_amass(path: str | Path, config: HumanConfig, body_model: str | Path | None = None) -> HumanMotion:
    """Read an AMASS clip and run canonical-shape FK with the user's body model (at the clip's rate): a file, or
    a folder holding the model of the clip's kind (SMPL-X / SMPL-H) and gender."""
    clip = read_amass(path)
    spec = body_model_spec(body_model)
    if spec.is_dir():
        spec = pick_body_model(spec, KIND_OF_JOINTS[clip.model_joints], gender_of(clip.gender, clip.path), clip.path)
    return amass_to_motion(clip, load_body_model(spec), config)
