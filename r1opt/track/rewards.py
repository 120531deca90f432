"""Tracking reward of paper §12 and its staged wheel-contact curriculum.

With ``λ = 1/σ²`` (sigmas from ``[track.reward]``):

    r_base    = exp(−‖p − p_ref‖² / σ_p² − e_ψ² / σ_ψ²)
    r_joint   = 1/|J| Σ_{j∈J} exp(−(q_j − q_ref,j)² / σ_q²)          (J: the 18 body joints)
    r_focus   = 1/|J_f| Σ_{j∈J_f} exp(−(q_j − q_ref,j)² / σ_q²)      (J_f: ``focus_joints``)
    r_contact = −Σ_{i=1..3} 1[‖f_i‖ < f_min]  ∈ {0, −1, −2, −3}
    r         = s_dt (w_b r_base + w_j r_joint + w_f r_focus + w_c(k) r_contact),

    w_c(k) = 0 for k < ⌊s K⌋, else w_c       (s = ``contact_switch``, K iterations; the paper: 750 + 750),

with ``s_dt = Δt_policy`` when ``dt_scaled`` (how Isaac Lab's reward manager, the paper's trainer, weights its
terms), else 1.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from r1opt.kinematics import BODY_JOINTS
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
    """Evaluates :class:`RewardTerms` from the tracking errors of one environment."""

    def __init__(self, config: TrackRewardConfig, dt: float):
        self.config = config
        self.scale = dt if config.dt_scaled else 1.0
        self.focus = np.array([BODY_JOINTS.index(name) for name in config.focus_joints])

    def __call__(self, position_error: np.ndarray, yaw_error: float, joint_error: np.ndarray,
                 contact_force: np.ndarray, contact_weight: float) -> RewardTerms:
        """``position_error`` (2,) m, ``yaw_error`` rad (wrapped), ``joint_error`` (18,) rad, ``contact_force``
        (3,) N per wheel, ``contact_weight`` the curriculum's ``w_c(k)``."""
        cfg = self.config
        base = float(np.exp(-np.dot(position_error, position_error) / cfg.base_position_sigma**2
                            - yaw_error**2 / cfg.yaw_sigma**2))
        per_joint = np.exp(-np.square(joint_error) / cfg.joint_sigma**2)
        joint, focus = float(per_joint.mean()), float(per_joint[self.focus].mean())
        contact = -float(np.count_nonzero(contact_force < cfg.contact_force_min))
        total = cfg.base_weight * base + cfg.joint_weight * joint + cfg.focus_weight * focus + contact_weight * contact
        return RewardTerms(base, joint, focus, contact, self.scale * total)
