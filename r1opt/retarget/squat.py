"""Continuous torso substitution for bending and squatting (paper §7).

* folding signal  ``h_t = p^h_{pelvis,z} − ½ (p^h_{lknee,z} + p^h_{rknee,z})``          (§7.1)
* raw activation  ``α^raw_t = 1 / (1 + exp((h_t − h_mid) / σ))``                        (§7.2),
  and 0 where the pelvis tilts more than ``max_pelvis_tilt`` from the vertical (ours: an inverted or
  lying pelvis — a cartwheel, a roll — also brings the knees level with it, and is no squat)
* EMA             ``α_t = β α^raw_t + (1 − β) α_{t−1}``, ``α_0 = α^raw_0``
* guard and ramp  ``ρ_t = clip((α_t − α_guard) / α_ramp, 0, 1)``
* torso override  ``q^torso_t = (1 − ρ_t) q^IK_t + ρ_t q^squat_max``  (torso joints 1–3, §7.3)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from r1opt.human.motion import HumanMotion
from r1opt.kinematics.planar import low_pass
from r1opt.retarget.config import SquatConfig


@dataclass(frozen=True)
class SquatGate:
    """The gate values of a clip: folding height, raw and filtered activation, override weight ρ."""

    height: np.ndarray  # h_t (T,)
    raw: np.ndarray  # α^raw_t
    activation: np.ndarray  # α_t
    override: np.ndarray  # ρ_t

    @classmethod
    def from_motion(cls, motion: HumanMotion, cfg: SquatConfig) -> "SquatGate":
        z = motion.positions[:, :, 2]
        h = z[:, motion.index("pelvis")] - 0.5 * (z[:, motion.index("left_knee")] + z[:, motion.index("right_knee")])
        raw = 1.0 / (1.0 + np.exp(np.clip((h - cfg.h_mid) / cfg.sigma, -60.0, 60.0)))
        raw[pelvis_tilt(motion) > cfg.max_pelvis_tilt] = 0.0
        alpha = low_pass(raw, cfg.ema_beta)
        rho = np.clip((alpha - cfg.guard) / cfg.ramp, 0.0, 1.0)
        return cls(h, raw, alpha, rho)

    @property
    def active(self) -> np.ndarray:
        """Frames where the override applies (α_t > α_guard, Algorithm 1 line 9)."""
        return self.override > 0.0


def pelvis_tilt(motion: HumanMotion) -> np.ndarray:
    """(T,) angle (rad) between the pelvis z-axis and the world vertical."""
    R = motion.rotation_matrices[:, motion.index("pelvis")]
    return np.arccos(np.clip(R[:, 2, 2], -1.0, 1.0))


def blend_torso(q_torso_ik: np.ndarray, rho: float, posture: np.ndarray) -> np.ndarray:
    """``(1 − ρ) q^IK + ρ q^squat_max`` for torso joints 1–3."""
    return (1.0 - rho) * q_torso_ik + rho * posture
