"""``[retarget.trajectory]``: the trajectory stage after the per-frame IK (:mod:`r1opt.retarget.trajectory`)."""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from r1opt.section import Section


class TrajectoryConfig(Section):
    """One sparse QP over the clip in overlapping windows: Gauss–Newton on the stage-2 task table with
    smoothing terms and hard joint / base limits (:mod:`r1opt.retarget.trajectory.problem`)."""

    enabled: bool = True  # false (or ``--no-trajectory``): the per-frame IK's output is saved as it is
    # ours: banded_ipm (interior point; ADMM stalled on the balance rows) or banded_admm, or a qpsolvers reference
    solver: Literal["banded_admm", "banded_ipm", "osqp", "clarabel", "piqp", "highs"] = "banded_ipm"
    # where ours does not settle (banded_admm: within max_iter; banded_ipm: its stall rule or ipm_max_iter), the
    # window's QP goes to this backend (a QP no solver settles keeps the window's previous iterate)
    fallback_solver: Literal["banded_admm", "banded_ipm", "osqp", "clarabel", "piqp", "highs"] = "clarabel"
    outer_iterations: int = Field(default=1, ge=1)  # Gauss–Newton linearisations per window (2 changed nothing on bend)
    window_frames: int = Field(default=150, ge=8)  # frames per QP window
    window_overlap: int = Field(default=30, ge=0)  # frames a window solves past the ones it keeps (look-ahead)
    anchor_weight: float = Field(default=1.0, ge=0.0)  # a: body joints toward the per-frame IK solution (per rad²)
    gate_weight: float = Field(default=100.0, ge=0.0)  # + ρ_t × this on torso joints 1–3: the squat gate's torso held
    # the IK's arm pass in the QP ([retarget.reroot]; arms.py): elbow / wrist rows re-rooted at the shoulder, the
    # arms' orientation weights yielding from this much (m) below the pass's arm_start (measured after the pass)
    arm_pass: bool = True
    arm_yield_lead: float = Field(default=0.05, ge=0.0)
    yaw_trust_region: float = Field(default=0.05, gt=0.0)  # rad: |ψ − ψ̄| per linearisation after the first
    # rad: |q − q̄| of the body joints per linearisation after the first, with balance rows (their COM error
    # ~ ‖Δq‖² is amplified by κ/h² ≈ 50 in the ZMP: 01_03's torso moved 1.5 rad between linearisations)
    body_trust_region: float = Field(default=0.2, gt=0.0)
    levenberg: float = Field(default=1.0, gt=0.0)  # λ: trust region of each linearisation (per rad² or m²)
    acceleration_weight: float = Field(default=2e-5, ge=0.0)  # w_a of the body joints, per (rad/s²)²
    jerk_weight: float = Field(default=1e-6, ge=0.0)  # w_J of the body joints, per (rad/s³)²
    # base x, y, yaw acceleration weight: the base task's weight / (2π f_c)⁴ with f_c the planner's
    # planar cutoff (planner.toppra.base_cutoff_hz), so the base follows the pelvis below f_c only
    hold_still_base: bool = True  # a base whose wheels would move slower than planner.decoder.s_off is held still ...
    # ... on average over windows and runs this long (0.5 s: a pelvis yaw jitter of σ 0.03 rad still steered)
    hold_min_s: float = Field(default=1.0, ge=0.0)
    # balance rows (COM and ZMP inside the support triangle, [feasibility] support_scale; balance.py), inset (m)
    balance: bool = True
    com_inset: float = Field(default=0.01, ge=0.0)
    zmp_inset: float = Field(default=0.02, ge=0.0)
    # elastic balance and torque rows (an exact L1 penalty: min … + ρ·violation, so a QP is always feasible; 0: hard
    # rows), ρ per cm of COM / ZMP outside its inset triangle and per effort limit of torque beyond its bound;
    # above the rows' multipliers, so rows the body can meet are met exactly (see stage.py)
    balance_penalty: float = Field(default=1e3, ge=0.0)
    effort_penalty: float = Field(default=1e3, ge=0.0)
    # joint torques (inverse dynamics, linearised) within (1 − effort_margin) of the URDF effort (effort.py), rows
    # where |τ| at the linearisation point exceeds effort_select of it
    effort: bool = True
    effort_margin: float = Field(default=0.2, ge=0.0, lt=1.0)
    effort_select: float = Field(default=0.5, ge=0.0, le=1.0)
    max_step: float = Field(default=0.3, gt=0.0)  # rad per output frame, every joint (eval's step threshold)
    limit_margin: float = Field(default=0.05, ge=0.0, lt=0.5)  # m: limits are tightened to (1 − m)× in the QP
    retiming: Literal["piecewise", "uniform"] = "piecewise"  # too fast: slow down where it is, or the whole clip
    # the body's speed is judged below this frequency (the base's below the planner's base_cutoff_hz)
    retiming_cutoff_hz: float = Field(default=4.0, gt=0.0)
    retiming_window_s: float = Field(default=0.5, gt=0.0)  # s: a piecewise slowdown spreads and ramps over this
    speed_excess: float = Field(default=0.1, ge=0.0)  # the smoothed motion may exceed a limit by this before a slowdown
    eps_primal: float = Field(default=1e-2, gt=0.0)  # largest violation left, as a fraction of a limit (< limit_margin)
    eps_dual: float = Field(default=1e-3, gt=0.0)  # relative optimality (dual residual) accuracy of the QP solver
    # ADMM iteration cap per QP, then the fallback (01_03: 200 left 5 of 15 QPs to clarabel and took 1.6x the time)
    max_iter: int = Field(default=500, ge=1)
    # interior-point iterations per QP before it counts as unsolved (then without the body trust region: stage.py);
    # with elastic balance / torque rows converged QPs took <= 32 (05_06, whose rows at the per-frame IK's point ask
    # for metres), an infeasible one (hard rows only) all of them
    ipm_max_iter: int = Field(default=50, ge=1)

    @model_validator(mode="after")
    def _overlap(self) -> "TrajectoryConfig":
        if self.window_overlap >= self.window_frames // 2:
            raise ValueError(f"window_overlap ({self.window_overlap}) must be below half of window_frames "
                             f"({self.window_frames})")
        elastic = (self.balance and self.balance_penalty > 0) or (self.effort and self.effort_penalty > 0)
        if elastic and "banded_admm" in (self.solver, self.fallback_solver):
            raise ValueError("solver / fallback_solver banded_admm takes hard rows only: set balance_penalty and "
                             "effort_penalty to 0, or use banded_ipm or a qpsolvers backend")
        return self
