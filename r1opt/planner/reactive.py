"""The paper's reactive base planner: feed-forward twist plus bounded pose feedback (paper §9.1).

Per frame, with the base-frame pose error ``e_t`` of :func:`~r1opt.planner.twist.pose_error`,

    ξ*_t = ξ_ref,t + clip(K_p e_t, ±f_max),
    ξ_t  = RateLimit(LPF(Sat_ξ(ξ*_t))),

where ``Sat_ξ`` clips each component to ``±ξ_max``, ``LPF`` is the first-order low-pass
``y_t = y_{t−1} + α (u_t − y_{t−1})`` with ``α = 1 − exp(−2π f_c Δt)``, and ``RateLimit`` moves the
output by at most ``a_ξ,max Δt`` per frame. The base then moves by ``ξ_t`` (Euler step) and the next
frame's error is measured from there. The base starts on the first reference pose and both filter
states start at ``Sat_ξ(ξ_ref,0)``, so a clip that starts in motion is not lagged.
"""

from __future__ import annotations

import time

import numpy as np

from r1opt.config import PlannerConfig
from r1opt.planner.base_plan import BasePlan, TwistLimits
from r1opt.planner.twist import integrate_twist, pose_error


class ReactivePlanner:
    """Closed-loop feedback law of paper §9.1 run over a whole clip."""

    def __init__(self, config: PlannerConfig, dt: float):
        self.limits = TwistLimits.from_config(config)
        self.kp = np.array(config.kp)
        self.feedback_max = np.array(config.feedback_max)
        self.alpha = 1.0 - np.exp(-2.0 * np.pi * config.lpf_cutoff_hz * dt)
        self.dt = dt

    def plan(self, reference_pose: np.ndarray, reference_twist: np.ndarray) -> BasePlan:
        """Track (T, 3) reference poses (continuous yaw) with feed-forward (T, 3) base-frame twists."""
        T = len(reference_pose)
        twist_max, step_max = self.limits.twist_max, self.limits.accel_max * self.dt
        pose = np.empty((T, 3))
        twist = np.empty((T, 3))
        seconds = np.empty(T)
        pose[0] = reference_pose[0]
        filtered = applied = np.clip(reference_twist[0], -twist_max, twist_max)
        for t in range(T):
            start = time.perf_counter()
            feedback = np.clip(self.kp * pose_error(reference_pose[t], pose[t]), -self.feedback_max, self.feedback_max)
            saturated = np.clip(reference_twist[t] + feedback, -twist_max, twist_max)
            filtered = filtered + self.alpha * (saturated - filtered)
            applied = applied + np.clip(filtered - applied, -step_max, step_max)
            twist[t] = applied
            if t + 1 < T:
                pose[t + 1] = integrate_twist(pose[t], applied, self.dt)
            seconds[t] = time.perf_counter() - start
        return BasePlan(pose, twist, seconds, "reactive")
