"""The paper's reactive base planner: feed-forward twist plus bounded pose feedback (paper §9.1).

Per frame, with the base-frame pose error ``e_t`` of :func:`~r1opt.kinematics.planar.pose_error`,

    ξ*_t = ξ_ref,t + Sat(K_p e_t, f_max),
    ξ_t  = RateLimit(LPF(Sat(ξ*_t, ξ_max)), a_ξ,max Δt),

with ``Sat``, ``RateLimit`` and the first-order low-pass ``LPF`` (``y_t = y_{t−1} + α (u_t − y_{t−1})``,
``α = 1 − exp(−2π f_c Δt)``) of :mod:`r1opt.kinematics.planar`: ``Sat`` clips each component, ``RateLimit``
moves the output by at most ``a_ξ,max Δt`` per frame. The base then moves by ``ξ_t`` (Euler step) and the next
frame's error is measured from there. The base starts on the first reference pose and both filter
states start at ``Sat_ξ(ξ_ref,0)``, so a clip that starts in motion is not lagged.
"""

from __future__ import annotations

import math
import time

import numpy as np

from r1opt.kinematics.planar import low_pass_gain, low_pass_step, pose_error, rate_limit, saturate
from r1opt.planner.base_plan import BasePlan, TwistLimits
from r1opt.planner.config import PlannerConfig
from r1opt.planner.twist import euler_step


class ReactivePlanner:
    """Closed-loop feedback law of paper §9.1 run over a whole clip.

    The loop is a sequential recurrence (each error is measured from the pose the previous twist
    produced), so it runs on Python floats: an order of magnitude cheaper per step than on 3-element
    numpy arrays) with the float forms of :mod:`r1opt.kinematics.planar` and :func:`~r1opt.planner.twist.euler_step`.
    """

    def __init__(self, config: PlannerConfig, dt: float):
        self.limits = TwistLimits.from_config(config)
        self.kp = np.array(config.kp)
        self.feedback_max = np.array(config.feedback_max)
        self.alpha = low_pass_gain(config.lpf_cutoff_hz, dt)
        self.dt = dt
        self._kp, self._feedback_max = self.kp.tolist(), self.feedback_max.tolist()
        self._twist_max, self._step_max = self.limits.twist_max.tolist(), (self.limits.accel_max * dt).tolist()

    def twist_step(self, error: tuple[float, float, float], reference: list[float], filtered: list[float],
               applied: list[float]) -> tuple[list[float], list[float]]:
        """One step of ``ξ = RateLimit(LPF(Sat(ξ_ref + Sat(K_p e, f_max), ξ_max)), a_ξ,max Δt)``: the new
        (filtered, applied)."""
        alpha = self.alpha
        saturated = [saturate(r + saturate(k * e, f), m) for r, k, e, f, m in
                     zip(reference, self._kp, error, self._feedback_max, self._twist_max)]
        filtered = [low_pass_step(y, u, alpha) for y, u in zip(filtered, saturated)]
        applied = [rate_limit(a, y, d) for a, y, d in zip(applied, filtered, self._step_max)]
        return filtered, applied

    def plan(self, reference_pose: np.ndarray, reference_twist: np.ndarray) -> BasePlan:
        """Track (T, 3) reference poses (continuous yaw) with feed-forward (T, 3) base-frame twists."""
        T, dt = len(reference_pose), self.dt
        twist, pose = [], [reference_pose[0].tolist()]
        seconds = np.empty(T)
        filtered = applied = saturate(reference_twist[0], self.limits.twist_max).tolist()
        for t, (reference, feedforward) in enumerate(zip(reference_pose.tolist(), reference_twist.tolist())):
            start = time.perf_counter()
            error = pose_error(reference, pose[-1], math)
            filtered, applied = self.twist_step(error, feedforward, filtered, applied)
            twist.append(applied)
            if t + 1 < T:
                pose.append(euler_step(pose[-1], applied, dt))
            seconds[t] = time.perf_counter() - start
        return BasePlan(np.array(pose), np.array(twist), seconds, "reactive")
