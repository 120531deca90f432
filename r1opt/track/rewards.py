"""Tracking reward of paper §12 and its staged wheel-contact curriculum.

With ``λ = 1/σ²`` (sigmas from ``[track.reward]``), each exponential of the paper is mixed with a fine Laplace
twin at the scales ``σ^f = fine_sigma`` (position m, yaw rad, joint rad), of error magnitudes ``a_k``, in the share
``β = fine_share`` (0: the paper's terms):

    K(a)      = (1 − β) exp(−Σ_k a_k² / σ_k²) + β exp(−Σ_k a_k / σ^f_k)
    r_base    = K(‖p − p_ref‖, |e_ψ|)                                  (σ_p, σ_ψ; σ^f_p, σ^f_ψ)
    r_joint   = 1/|J| Σ_{j∈J} K(|q_j − q_ref,j|)                       (σ_q; σ^f_q; J: the 18 body joints)
    r_focus   = 1/|J_f| Σ_{j∈J_f} K(|q_j − q_ref,j|)                   (J_f: ``focus_joints``)
    r_contact = −Σ_{i=1..3} 1[‖f_i‖ < f_min]  ∈ {0, −1, −2, −3}
    r_rate    = −‖ā_t − ā_{t−1}‖²                                     (the clipped actions of two steps)
    r         = s_dt (w_b r_base + w_j r_joint + w_f r_focus + w_c(k) r_contact + w_a r_rate),

The paper's Gaussians alone (σ 0.25 m, 0.3 rad) change by almost nothing at the errors a servo-driven replay already
reaches (≈ 1–2 mrad, 6–8 mm: ``1 − exp(−(0.002/0.3)²) = 4·10⁻⁵``), so PPO's advantages carried no signal there; a
fine Gaussian twin (σ^f 4 mrad) still let the policy's joints wander off the reference where the PD replay's error
is below a mrad (its slope ``2 e / σ²`` vanishes at e = 0), while the Laplace twin pulls back with the slope
``1 / σ^f`` at any error; the coarse halves still pull back from errors of 0.1 rad. BeyondMimic sizes each tracking
σ to the errors it has to resolve, and penalises the action rate (``action_rate_l2``, weight −0.1): ``r_rate``.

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

#: the terms' names, in the order of :meth:`TrackingReward.terms`'s columns
TERM_NAMES = ("base", "joint", "focus", "contact", "rate")


@dataclass(frozen=True)
class RewardTerms:
    """The five terms of one step (each a float) and the step's reward (their weighted sum, times ``s_dt``)."""

    base: float
    joint: float
    focus: float
    contact: float
    rate: float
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

    def kernel(self, errors: tuple[Array, ...], sigma: tuple[float, ...], fine: tuple[float, ...]) -> Array:
        """``K(a) = (1 − β) exp(−Σ_k a_k²/σ_k²) + β exp(−Σ_k a_k/σ^f_k)`` of error magnitudes ``a_k ≥ 0`` (each
        (...)), ``β = fine_share``."""
        xp, share = array_module(errors[0]), self.config.fine_share
        gauss = sum((a / v) ** 2 for a, v in zip(errors, sigma))
        laplace = sum(a / v for a, v in zip(errors, fine))
        return (1.0 - share) * xp.exp(-gauss) + share * xp.exp(-laplace)

    def components(self, position_error: Array, yaw_error: Array, joint_error: Array, contact_force: Array,
                   action_change: Array, contact_weight: float) -> tuple[Array, Array, Array, Array, Array, Array]:
        """``(r_base, r_joint, r_focus, r_contact, r_rate, r)``, each (...), of ``position_error`` (..., 2) m,
        ``yaw_error`` (...) rad (wrapped), ``joint_error`` (..., 18) rad, ``contact_force`` (..., 3) N per wheel,
        ``action_change`` (..., 21) ``ā_t − ā_{t−1}``, with ``contact_weight`` the curriculum's ``w_c(k)``."""
        cfg = self.config
        fine_position, fine_yaw, fine_joint = cfg.fine_sigma
        xp = array_module(joint_error)
        base = self.kernel((xp.sqrt((position_error**2).sum(-1)), abs(yaw_error)),
                           (cfg.base_position_sigma, cfg.yaw_sigma), (fine_position, fine_yaw))
        per_joint = self.kernel((abs(joint_error),), (cfg.joint_sigma,), (fine_joint,))
        joint, focus = per_joint.mean(-1), per_joint[..., self.focus].mean(-1)
        contact = -(contact_force < cfg.contact_force_min).sum(-1)  # an integer count
        rate = -(action_change**2).sum(-1)
        total = (cfg.base_weight * base + cfg.joint_weight * joint + cfg.focus_weight * focus
                 + contact_weight * contact + cfg.action_rate_weight * rate)
        return base, joint, focus, contact, rate, self.scale * total

    def terms(self, position_error: Array, yaw_error: Array, joint_error: Array, contact_force: Array,
              action_change: Array, contact_weight: float) -> tuple[Array, Array]:
        """The (..., 5) terms ``r_base, r_joint, r_focus, r_contact, r_rate`` and the (...) reward
        (:meth:`components`)."""
        *terms, total = self.components(position_error, yaw_error, joint_error, contact_force, action_change,
                                        contact_weight)
        terms[3] = terms[3] * 1.0  # the integer count as a float column
        return array_module(terms[0]).stack(terms, -1), total

    def __call__(self, position_error: Array, yaw_error: float, joint_error: Array, contact_force: Array,
                 action_change: Array, contact_weight: float) -> RewardTerms:
        """:meth:`components` of one environment as floats."""
        return RewardTerms(*map(float, self.components(position_error, yaw_error, joint_error, contact_force,
                                                       action_change, contact_weight)))
