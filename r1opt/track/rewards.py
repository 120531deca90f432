"""Tracking reward of paper §12 and its staged wheel-contact curriculum.

With ``λ = 1/σ²`` (sigmas from ``[track.reward]``):

    r_base    = exp(−‖p − p_ref‖² / σ_p² − e_ψ² / σ_ψ²)
    r_joint   = 1/|J| Σ_{j∈J} exp(−(q_j − q_ref,j)² / σ_q²)          (J: the 18 body joints)
    r_focus   = 1/|J_f| Σ_{j∈J_f} exp(−(q_j − q_ref,j)² / σ_q²)      (J_f: ``focus_joints``)
    r_contact = −Σ_{i=1..3} 1[‖f_i‖ < f_min]  ∈ {0, −1, −2, −3}
    r         = s_dt (w_b r_base + w_j r_joint + w_f r_focus + w_c(k) r_contact),

    w_c(k) = 0 for k < ⌊s K⌋, else w_c       (s = ``contact_switch``, K iterations; the paper: 750 + 750),

with ``s_dt = Δt_policy`` when ``dt_scaled`` (how Isaac Lab's reward manager, the paper's trainer, weights its
terms), else 1. The terms are batched over leading axes, numpy or torch alike (one implementation for the CPU
and the MuJoCo Warp environments).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from r1opt.kinematics import BODY_JOINTS
from r1opt.kinematics.planar import array_module
from r1opt.track.action import Array
from r1opt.track.config import TrackRewardConfig


@dataclass(frozen=True)
class RewardTerms:
    """The four terms of one step (each a float) and the step's reward (their weighted sum, times ``s_dt``)."""

    base: float
    joint: float
    focus: float
    contact: float
    total: float


@dataclass(frozen=True)
class ContactCurriculum:
    """``w_c(k)``: zero before iteration ``⌊switch · iterations⌋``, ``weight`` from then on."""

    weight: float
    switch: float
    iterations: int

    def __call__(self, iteration: int) -> float:
        return self.weight if iteration >= int(self.switch * self.iterations) else 0.0


class TrackingReward:
    """Evaluates the reward terms from the tracking errors of one environment or a batch of them."""

    def __init__(self, config: TrackRewardConfig, dt: float):
        self.config = config
        self.scale = dt if config.dt_scaled else 1.0
        self.focus = np.array([BODY_JOINTS.index(name) for name in config.focus_joints])  # indexes torch too

    def components(self, position_error: Array, yaw_error: Array, joint_error: Array, contact_force: Array,
                   contact_weight: float) -> tuple[Array, Array, Array, Array, Array]:
        """``(r_base, r_joint, r_focus, r_contact, r)``, each (...), of ``position_error`` (..., 2) m, ``yaw_error``
        (...) rad (wrapped), ``joint_error`` (..., 18) rad, ``contact_force`` (..., 3) N per wheel, with
        ``contact_weight`` the curriculum's ``w_c(k)``."""
        cfg, xp = self.config, array_module(joint_error)
        base = xp.exp(-(position_error**2).sum(-1) / cfg.base_position_sigma**2 - yaw_error**2 / cfg.yaw_sigma**2)
        per_joint = xp.exp(-(joint_error**2) / cfg.joint_sigma**2)
        joint, focus = per_joint.mean(-1), per_joint[..., self.focus].mean(-1)
        contact = -(contact_force < cfg.contact_force_min).sum(-1)  # an integer count
        total = cfg.base_weight * base + cfg.joint_weight * joint + cfg.focus_weight * focus + contact_weight * contact
        return base, joint, focus, contact, self.scale * total

    def terms(self, position_error: Array, yaw_error: Array, joint_error: Array, contact_force: Array,
              contact_weight: float) -> tuple[Array, Array]:
        """The (..., 4) terms ``r_base, r_joint, r_focus, r_contact`` and the (...) reward (:meth:`components`)."""
        *terms, total = self.components(position_error, yaw_error, joint_error, contact_force, contact_weight)
        return array_module(terms[0]).stack([terms[0], terms[1], terms[2], terms[3] * 1.0], -1), total

    def __call__(self, position_error: Array, yaw_error: float, joint_error: Array, contact_force: Array,
                 contact_weight: float) -> RewardTerms:
        """:meth:`components` of one environment as floats."""
        return RewardTerms(*map(float, self.components(position_error, yaw_error, joint_error, contact_force,
                                                       contact_weight)))
