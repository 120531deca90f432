"""The ``[planner]`` sections: base twist, wheel decoder, MPC, TOPP-RA time scaling (paper §9)."""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from r1opt.section import NonNegative3, Positive3, Section


class DecoderConfig(Section):
    """``[planner.decoder]``: three-wheel inversion bounds and speed hysteresis (paper §9.2–9.3)."""

    s_on: float = Field(gt=0.0)  # m/s: a wheel's contact speed at or above which it steers (h = 1)
    s_off: float = Field(gt=0.0)  # m/s: at or below which its steering is held (h = 0)
    steer_rate_max: float = Field(gt=0.0)  # rad/s: |Δφ|/Δt bound (also capped by the URDF velocity limit)
    wheel_rate_max: float = Field(gt=0.0)  # rad/s: rolling-rate bound
    wheel_acc_max: float = Field(gt=0.0)  # rad/s²: |Δφ̇_roll|/Δt bound

    @model_validator(mode="after")
    def _hysteresis_order(self) -> "DecoderConfig":
        if self.s_off >= self.s_on:
            raise ValueError(f"s_off ({self.s_off}) must be below s_on ({self.s_on})")
        return self


class MpcConfig(Section):
    """``[planner.mpc]``: CasADi receding-horizon base-twist planner."""

    horizon: int = Field(ge=2)  # prediction steps N
    pose_weight: NonNegative3  # Q on (x, y, yaw) pose error
    twist_weight: NonNegative3  # R on base-frame twist error to the reference twist
    accel_weight: Positive3  # S on the twist change per second (keeps the problem strictly convex)
    solver: Literal["daqp", "proxqp", "osqp", "piqp", "highs"]  # CasADi conic plugin solving each step's QP
    sqp_iterations: int = Field(ge=1)  # Gauss-Newton SQP iterations per solve (1 = real-time iteration)
    replan_every: int = Field(ge=1)  # solve every k-th frame; the frames between apply the solution's next twists

    @model_validator(mode="after")
    def _check(self) -> "MpcConfig":
        if self.replan_every > self.horizon:
            raise ValueError(f"replan_every ({self.replan_every}) must not exceed the horizon ({self.horizon})")
        return self


class TimeScalingConfig(Section):
    """``[planner.toppra]``: TOPP-RA re-parameterisation of references the base cannot follow at speed."""

    body_acc_max: float = Field(gt=0.0)  # rad/s², every torso/arm joint
    max_slowdown: float = Field(ge=1.0)  # duration ratio beyond which a clip is marked infeasible
    tolerance: float = Field(ge=0.0)  # relative slack of the at-speed feasibility check
    base_cutoff_hz: float = Field(gt=0.0)  # zero-phase low-pass of the raw base judged against accel / wheel limits
    base_filter_order: int = Field(ge=1, le=8)  # Butterworth order of that low-pass (applied forwards and backwards)


class PlannerConfig(Section):
    """``[planner]``: base-twist planning (paper §9.1), decoder, MPC and time scaling."""

    kind: Literal["reactive", "mpc"]
    twist_max: Positive3  # |v_x|, |v_y| (m/s), |ω| (rad/s), base frame
    accel_max: Positive3  # |Δv_x|/Δt, |Δv_y|/Δt (m/s²), |Δω|/Δt (rad/s²)
    kp: NonNegative3  # feedback gains on the base-frame pose error (1/s)
    feedback_max: Positive3  # bound on each feedback term K_p·e (m/s, m/s, rad/s)
    lpf_cutoff_hz: float = Field(gt=0.0)  # first-order low-pass cutoff on the saturated twist
    wheel_twist_error_max: float = Field(gt=0.0)  # m/s: wheels' re-composed twist vs planned; slower time beyond
    decoder: DecoderConfig
    mpc: MpcConfig
    toppra: TimeScalingConfig
