"""Tracking reward of paper §12 and its staged wheel-contact curriculum.

With ``λ = 1/σ²`` (sigmas from ``[track.reward]``), each exponential of the paper is the mean of itself and its
fine twin at the sigmas ``σ^f = fine_sigma`` (position m, yaw rad, joint rad; ``σ^f = σ``: the paper's terms):

    E(x; σ)   = exp(−Σ_k x_k / σ_k²),     K(x) = ½ [E(x; σ) + E(x; σ^f)]
    r_base    = K(‖p − p_ref‖², e_ψ²)                                  (σ_p, σ_ψ; σ^f_p, σ^f_ψ)
    r_joint   = 1/|J| Σ_{j∈J} K((q_j − q_ref,j)²)                      (σ_q; σ^f_q; J: the 18 body joints)
    r_focus   = 1/|J_f| Σ_{j∈J_f} K((q_j − q_ref,j)²)                  (J_f: ``focus_joints``)
    r_contact = −Σ_{i=1..3} 1[‖f_i‖ < f_min]  ∈ {0, −1, −2, −3}
    r_rate    = −‖ā_t − ā_{t−1}‖²                                     (the clipped actions of two steps)
    r         = s_dt (w_b r_base + w_j r_joint + w_f r_focus + w_c(k) r_contact + w_a r_rate),

The paper's σ (0.25 m, 0.3 rad) give a gradient ``2 e / σ²`` of almost nothing at the errors a servo-driven replay
already reaches (≈ 1–2 mrad, 6–8 mm: ``1 − exp(−(0.002/0.3)²) = 4·10⁻⁵``), so PPO's advantages carried no signal
there; the fine twins do, and the coarse halves still pull back from errors of 0.1 rad. BeyondMimic sizes each
tracking σ to the errors it has to resolve, and penalises the action rate (``action_rate_l2``, weight −0.1):
``r_rate``.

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

    @staticmethod
    def kernel(squared_errors: tuple[Array, ...], sigma: tuple[float, ...], fine: tuple[float, ...]) -> Array:
        """``K(x) = ½ [exp(−Σ_k x_k/σ_k²) + exp(−Σ_k x_k/(σ^f_k)²)]`` of squared errors ``x_k`` (each (...))."""
        xp = array_module(squared_errors[0])
        coarse = sum(x / v**2 for x, v in zip(squared_errors, sigma))
        twin = sum(x / v**2 for x, v in zip(squared_errors, fine))
        return 0.5 * (xp.exp(-coarse) + xp.exp(-twin))

    def components(self, position_error: Array, yaw_error: Array, joint_error: Array, contact_force: Array,
                   action_change: Array, contact_weight: float) -> tuple[Array, Array, Array, Array, Array, Array]:
        """``(r_base, r_joint, r_focus, r_contact, r_rate, r)``, each (...), of ``position_error`` (..., 2) m,
        ``yaw_error`` (...) rad (wrapped), ``joint_error`` (..., 18) rad, ``contact_force`` (..., 3) N per wheel,
        ``action_change`` (..., 21) ``ā_t − ā_{t−1}``, with ``contact_weight`` the curriculum's ``w_c(k)``."""
        cfg = self.config
        fine_position, fine_yaw, fine_joint = cfg.fine_sigma
        base = self.kernel(((position_error**2).sum(-1), yaw_error**2), (cfg.base_position_sigma, cfg.yaw_sigma),
                           (fine_position, fine_yaw))
        per_joint = self.kernel((joint_error**2,), (cfg.joint_sigma,), (fine_joint,))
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
