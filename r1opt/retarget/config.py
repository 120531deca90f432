"""The ``[retarget]`` sections: the per-sequence algorithm (paper Algorithm 1) and its task tables."""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from r1opt.retarget.trajectory.config import TrajectoryConfig
from r1opt.section import Section


class TaskConfig(Section):
    """One ``[[retarget.tasks]]`` row (paper Appendix A): a robot link tracking a scaled human joint.

    ``stage1`` / ``stage2`` are the ``(w_p, w_R)`` weight pairs of the two task tables; ``priority`` is
    the level in hierarchical mode (1 = highest). ``local_scale``: a triple is the three-axis shoulder
    scale from the root, a scalar (one-element list) the segment scale from ``parent`` (paper §6.2).
    ``rest_rotation`` (wxyz) is the link's world orientation when the human is in the canonical rest
    pose (T-pose): the target orientation is ``R_human · R_rest``.
    """

    link: str
    human: str
    human_scale: float = Field(gt=0.0)
    stage1: list[float] = Field(min_length=2, max_length=2)
    stage2: list[float] = Field(min_length=2, max_length=2)
    priority: int = Field(ge=1)
    rest_rotation: list[float] = Field(min_length=4, max_length=4)
    parent: str | None = None
    local_scale: list[float] | None = None
    arm: bool = False  # re-solved by the arm-only pass after the torso override (paper §7.3)

    @model_validator(mode="after")
    def _check(self) -> "TaskConfig":
        if self.local_scale is not None and len(self.local_scale) not in (1, 3):
            raise ValueError("local_scale must have 1 (segment scale) or 3 (shoulder x, y, z scale) entries")
        if self.parent is not None and (self.local_scale is None or len(self.local_scale) != 1):
            raise ValueError("a task with a parent needs a one-element local_scale")
        if min(self.stage1 + self.stage2) < 0:
            raise ValueError("task weights must be >= 0")
        return self


class SquatConfig(Section):
    """``[retarget.squat]``: continuous torso substitution (paper §7, eqs. of h_t, α, ρ, q_torso)."""

    h_mid: float  # m: pelvis–knee height at which the raw activation is 1/2
    sigma: float = Field(gt=0.0)  # m: sigmoid width
    ema_beta: float = Field(gt=0.0, le=1.0)  # α_t = β α_raw + (1 − β) α_{t−1}
    guard: float = Field(ge=0.0, lt=1.0)  # α_guard
    ramp: float = Field(gt=0.0)  # α_ramp: ρ = clip((α − α_guard) / α_ramp, 0, 1)
    torso_posture: list[float] = Field(min_length=3, max_length=3)  # q_squat_max of torso joints 1–3 (rad)
    # rad: a pelvis tilted further from vertical is not upright: no squat (α_raw = 0), and the yaw safeguard
    # ([retarget.yaw]) leaves its heading alone (cartwheels, lying down); the one upright threshold of the stage
    max_pelvis_tilt: float = Field(gt=0.0, le=3.1416)


class YawSafeguardConfig(Section):
    """``[retarget.yaw]``: keep global yaw in the base, not in torso_joint4 (paper §6.3).

    Only frames with an upright pelvis are corrected: the tilt bound is ``[retarget.squat] max_pelvis_tilt``.
    """

    enabled: bool
    max_torso_yaw: float = Field(ge=0.0)  # rad: |torso_joint4 − human chest-relative yaw| tolerated before correction
    in_ik: bool  # also bound torso_joint4 to the band inside the IK, so the arms follow the turned base


class PostureConfig(Section):
    """``[retarget.posture]``: joint-space regularisation in the lowest priority level (not in the paper).

    ``torso_weight`` pulls torso joints 1–3 toward upright (their null space under the frame tasks is two-
    dimensional and otherwise drifts), ``smoothness_weight`` pulls every body joint toward the previous
    frame's solution. QP weights per rad², on the scale of the (squared-cost) task weights.
    """

    torso_weight: float = Field(ge=0.0)
    smoothness_weight: float = Field(ge=0.0)


class RerootConfig(Section):
    """``[retarget.reroot]``: re-root the arm chains at a shoulder that misses its target (paper §7.3 beyond squats)."""

    enabled: bool = True
    start: float = Field(default=0.10, ge=0.0)  # m: shoulder miss at which re-rooting begins
    ramp: float = Field(default=0.05, gt=0.0)  # m: further miss over which its weight rises to 1
    # IK steps of the arm pass per frame: it starts from the frame's solution with targets moved a little
    iterations: int = Field(default=2, ge=1)
    # m: worst shoulder-relative elbow / wrist error of a chain at which the arm pass also runs (its shoulder on target)
    # and its orientation weights start to yield ...
    arm_start: float = Field(default=0.08, ge=0.0)
    arm_ramp: float = Field(default=0.05, gt=0.0)  # m: ... further error over which they fall to orientation_scale
    orientation_scale: float = Field(default=0.2, ge=0.0, le=1.0)  # the arm pass's w_R factor at full miss
    # its stopping tolerance on its own objective sqrt(Σ w‖e‖²) (w_p = 10²: 3e-3 is 0.3 mm of a position)
    tolerance: float = Field(default=3e-3, gt=0.0)


class SeedingConfig(Section):
    """``[retarget.seeding]``: global seeding of an arm that a local IK left far off or pinned at its limits
    (:mod:`r1opt.retarget.seeding`)."""

    enabled: bool = True
    error_threshold: float = Field(default=0.12, gt=0.0)  # m: worst shoulder-relative elbow/wrist error that triggers
    pinned_joints: int = Field(default=2, ge=1)  # ... with this many arm joints within limit_margin of a bound
    limit_margin: float = Field(default=0.02, ge=0.0)  # rad
    library_size: int = Field(default=2048, ge=1)  # samples of the arm's joint box (drawn once), ranked by their FK
    candidates: int = Field(default=3, ge=1)  # best-ranked samples refined by an arm-only IK per search
    refine_rounds: int = Field(default=3, ge=1)  # solve calls (qp.max_iterations steps each) per refinement
    min_gain: float = Field(default=0.03, ge=0.0)  # m: a seed must beat the current error by this much
    continuity: float = Field(default=0.05, ge=0.0)  # m per rad: cost of a seed's distance from the previous frame
    cooldown: int = Field(default=10, ge=0)  # frames without a search after a fruitless search or a reached goal


class RetargetConfig(Section):
    """``[retarget]``: the per-sequence algorithm (paper Algorithm 1) and its task tables."""

    root_human: str  # the human joint whose scaled position is the root of every target (pelvis)
    arm_scaling: Literal["shoulder_rooted", "uniform"]  # paper §6.2, or the pelvis-rooted ablation
    # "cost": the Appendix A numbers are mink/GMR task costs, which multiply the residual, so the QP
    # weight of ‖J v + e‖² is cost²; "quadratic": the numbers are the w_i of paper eq. 3 as written
    weight_semantics: Literal["cost", "quadratic"]
    frame_velocity_limit: bool  # bound |q_t − q_{t−1}| ≤ s·v_max / fps inside the IK (else TOPP-RA re-times later)
    # s: the fraction of the URDF speed limits the per-frame bound allows (headroom for a tracking controller)
    frame_velocity_scale: float = Field(default=0.85, gt=0.0, le=1.0)
    # weight of the new frame in the optional EMA of the saved sequence (1 = off)
    output_ema: float = Field(gt=0.0, le=1.0)
    first_frame_rounds: int = Field(ge=1)  # frame 0 (from the neutral pose): solve calls per stage until converged
    # later frames (warm-started): IK steps of the first table before the second converges
    stage1_iterations: int = Field(default=1, ge=1)
    tasks: list[TaskConfig] = Field(min_length=1)
    squat: SquatConfig
    yaw: YawSafeguardConfig
    posture: PostureConfig
    reroot: RerootConfig = RerootConfig()
    seeding: SeedingConfig = SeedingConfig()
    trajectory: TrajectoryConfig = TrajectoryConfig()  # the stage after the per-frame IK (r1opt.retarget.trajectory)
