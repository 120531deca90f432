"""Inverse-dynamics feed-forward for the MJCF's position servos (PD + τ_ff, as a real joint controller runs).

A MuJoCo position actuator with gain ``k_p`` and damping ``k_v`` (``gainprm[0] = k_p``, ``biasprm[1:3] = (−k_p, −k_v)``)
produces ``τ = clamp(k_p (u − q) − k_v q̇, forcerange)``. A pure PD servo (``u = q_ref``) holds a load ``τ_g`` only with
the error ``q_ref − q = τ_g / k_p`` and damps the reference's own speed. Shifting the target

    u = q_ref + (τ_ff + k_v q̇_ref) / k_p      ⇒      τ = clamp(τ_ff + k_p (q_ref − q) + k_v (q̇_ref − q̇), forcerange)

gives PD on the tracking error plus the feed-forward, and MuJoCo still clamps the *total* servo force to the
actuator's ``forcerange`` (the URDF effort limit): no torque beyond it can appear. (MuJoCo also clamps ``u`` to
``ctrlrange``, here the joint range: a shift past it pushes into the joint limit, which the limit itself holds.)

``τ_ff(t)`` is the reference's inverse dynamics (``mujoco.mj_inverse``) at the servo's joint: the reference state
``(q, q̇)`` and ``q̈ = ∂q̇/∂t`` (central differences, :func:`numpy.gradient`), the base moving as the reference's
planar motion. Contacts and every other constraint are switched off in the inverse: the floor acts on the wheels
only, below every torso / arm joint, so those joints' torques are gravity + Coriolis + inertia with the base
accelerating as planned + the joint damping, ``τ_ff = [M(q) q̈ + c(q, q̇) − τ_passive(q, q̇)]_joint``, and the
inverse's contact forces (of a reference state that need not touch the floor exactly) would only add solver noise.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import mujoco
import numpy as np

from r1opt.errors import ModelError


@dataclass(frozen=True)
class PositionServos:
    """Gains and limits of a set of MuJoCo position actuators (joint transmission)."""

    actuator: np.ndarray  # (k,) actuator ids
    dof: np.ndarray  # (k,) dof address of each actuator's joint
    kp: np.ndarray  # (k,) N·m/rad
    kv: np.ndarray  # (k,) N·m·s/rad
    force_range: np.ndarray  # (k, 2) N·m, inf where the actuator is not force-limited

    @property
    def force_limit(self) -> np.ndarray:
        """(k,) the larger |bound| of each force range (N·m): the load's denominator."""
        return np.abs(self.force_range).max(axis=1)

    @classmethod
    def of(cls, model: mujoco.MjModel, actuator: np.ndarray) -> PositionServos:
        """Read ``gainprm`` / ``biasprm`` / ``forcerange``; an actuator that is not a position servo is an error."""
        actuator = np.asarray(actuator, dtype=int)
        kp, bias = model.actuator_gainprm[actuator, 0], model.actuator_biasprm[actuator, :3]
        bad = [model.actuator(int(a)).name for a, g, b, trn in zip(actuator, kp, bias, model.actuator_trntype[actuator])
               if trn != mujoco.mjtTrn.mjTRN_JOINT or g <= 0.0 or b[0] != 0.0 or b[1] != -g]
        if bad:
            raise ModelError(f"MJCF model: actuators {bad} are not joint position servos (gainprm[0] = kp > 0, "
                             "biasprm = (0, -kp, -kv)): no feed-forward can be folded into their targets")
        limited = model.actuator_forcelimited[actuator].astype(bool)
        force_range = np.where(limited[:, None], model.actuator_forcerange[actuator], [-np.inf, np.inf])
        dof = model.jnt_dofadr[model.actuator_trnid[actuator, 0]]
        return cls(actuator, dof, kp, -bias[:, 2], force_range)

    def targets(self, q_ref: np.ndarray, qd_ref: np.ndarray, tau_ff: np.ndarray) -> np.ndarray:
        """``u = q_ref + (τ_ff + k_v q̇_ref) / k_p`` (arrays (T, k)): PD on the tracking error + τ_ff."""
        return q_ref + (tau_ff + self.kv * qd_ref) / self.kp


def inverse_dynamics(model: mujoco.MjModel, qpos: np.ndarray, qvel: np.ndarray, fps: float) -> np.ndarray:
    """(T, nv) ``qfrc_inverse`` of a state sequence sampled at ``fps``, ``q̈ = ∂q̇/∂t`` by central differences
    (one-sided at the ends), with contacts and all other constraints disabled (see the module docstring)."""
    model = copy.deepcopy(model)
    model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONSTRAINT
    data = mujoco.MjData(model)
    qacc = np.gradient(qvel, 1.0 / fps, axis=0) if len(qvel) > 1 else np.zeros_like(qvel)
    force = np.empty_like(qvel)
    for t in range(len(qpos)):
        data.qpos[:], data.qvel[:], data.qacc[:] = qpos[t], qvel[t], qacc[t]
        mujoco.mj_inverse(model, data)
        force[t] = data.qfrc_inverse
    return force


def feedforward_torques(model: mujoco.MjModel, servos: PositionServos, qpos: np.ndarray, qvel: np.ndarray,
                        fps: float) -> np.ndarray:
    """(T, k) ``τ_ff`` of each servo along the reference states ``qpos`` / ``qvel`` (:func:`inverse_dynamics`)."""
    return inverse_dynamics(model, qpos, qvel, fps)[:, servos.dof]


def feedforward_targets(model: mujoco.MjModel, servos: PositionServos, qpos: np.ndarray, qvel: np.ndarray,
                        tau_ff: np.ndarray) -> np.ndarray:
    """(T, k) position-servo targets ``u = q_ref + (τ_ff + k_v q̇_ref) / k_p`` along the reference states."""
    q_ref = qpos[:, model.jnt_qposadr[model.actuator_trnid[servos.actuator, 0]]]
    return servos.targets(q_ref, qvel[:, servos.dof], tau_ff)
