"""Typed configuration loaded from TOML (``configs/r1pro.toml``), validated on load.

Every section is a frozen pydantic model that forbids unknown fields, so a typo or a wrong type in
the file raises :class:`ConfigError` naming the file and the dotted field path. Relative paths in
the file are resolved against the file's own folder.
"""

from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, ValidationError, field_validator, model_validator

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

PROJECT_ROOT = Path(__file__).resolve().parents[1]
DEFAULT_CONFIG = PROJECT_ROOT / "configs" / "r1pro.toml"


class ConfigError(ValueError):
    """A configuration file that cannot be used; the message names the file and the field."""


class Section(BaseModel):
    """Base of every config section: immutable, strict types, no unknown fields."""

    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)


class RobotConfig(Section):
    """``[robot]``: the project's own R1 Pro model files."""

    urdf: Path
    mjcf: Path
    mesh_dir: Path | None = None  # official meshes (``<link>.STL``) for rendering, optional

    @field_validator("urdf", "mjcf", "mesh_dir", mode="before")
    @classmethod
    def _path_from_string(cls, value: Any) -> Any:
        return Path(value) if isinstance(value, str) else value


class QPConfig(Section):
    """``[qp]``: the differential-IK QP layer (``r1opt.qp``): backend, mode, damping, stopping rule."""

    backend: str  # "proxsuite" (persistent dense workspaces) or a qpsolvers name, see r1opt.qp.BACKENDS
    mode: Literal["weighted", "hierarchical"]
    damping: float = Field(ge=0.0)  # λ of λ‖Δq‖²
    error_damping: float = Field(ge=0.0)  # μ of the Levenberg–Marquardt term μ·(Σ w‖e‖²)·‖Δq‖²
    hierarchy_tolerance: float = Field(gt=0.0, lt=1.0)  # relative rank cut (QR pivot) below which a higher level leaves a direction free
    limit_gain: float = Field(gt=0.0, le=1.0)  # ConfigurationLimit: fraction of the distance to a bound per step
    dt: float = Field(gt=0.0)  # step duration (s) that turns velocity limits into step bounds
    max_iterations: int = Field(ge=1)  # step-and-integrate iterations per solve_ik call
    convergence_tolerance: float = Field(ge=0.0)  # stop once no level's error improves by more than this
    # what "improves" means: "weighted" = sqrt(Σ w‖e‖²) (the QP objective), "task_norms" = Σ ‖e_i‖ (GMR's loop)
    progress_metric: Literal["weighted", "task_norms"]
    backtracking_steps: int = Field(ge=0)  # step halvings tried when a full step makes the error worse
    stall_factor: float = Field(ge=1.0)  # κ: a step better by no more than κ·δ is kept and ends the solve
    # weighted mode: rounds of the exact box active-set solve tried before the backend (0 = always the backend)
    box_active_set_changes: int = Field(ge=0)
    solver_eps: float = Field(gt=0.0)  # absolute accuracy asked of every QP backend
    solver_max_iter: int = Field(ge=1)  # iteration cap passed to the backends that have one


class HumanConfig(Section):
    """``[human]``: human motion input (``r1opt.human``, paper §5): rates, canonical body, BVH joint maps."""

    target_fps: float = Field(gt=0.0)  # resampling rate of every clip (paper §5.2: 30 Hz)
    center: bool  # planar centering: subtract the first-frame pelvis position (paper §5.2)
    canonical_beta: list[float]  # β_can of canonical-shape SMPL-X/SMPL-H FK (paper §5.1), zero-padded
    canonical_shape: bool  # paper §5.1: FK with β_can (BVH: canonical segment lengths); false = the clip's own (ablation)
    # canonical rest offset (m) of every non-root SMPL-X body joint from its parent, in the canonical
    # rest frame (facing +x, z up, left +y); its norm is the canonical segment length used for BVH
    canonical_offsets: dict[str, list[float]]
    rest_pelvis_height: float = Field(gt=0.0)  # pelvis height (m) of the canonical standing rest pose
    bvh_up_axis: Literal["x", "y", "z"]  # world up axis of BVH files (Y-up for CMU, LAFAN1, Mixamo)
    bvh_units: dict[str, float]  # candidate BVH length units: metres per file unit
    standing_height_range: list[float]  # [min, max] m of the ankle-to-head joint chain: identifies the BVH unit
    calibration_jump_deg: float = Field(gt=0.0)  # frame 0 is a calibration T-pose if a joint jumps this much to frame 1
    bvh_joint_maps: dict[str, dict[str, str]]  # map name -> {SMPL-X joint: BVH joint}; first complete match wins

    @field_validator("canonical_offsets")
    @classmethod
    def _offsets_cover_the_body(cls, value: dict[str, list[float]]) -> dict[str, list[float]]:
        from r1opt.human.motion import SMPLX_BODY_JOINTS

        expected = set(SMPLX_BODY_JOINTS[1:])
        if set(value) != expected:
            raise ValueError(f"expected one offset per non-root SMPL-X body joint; missing "
                             f"{sorted(expected - set(value))}, unknown {sorted(set(value) - expected)}")
        if any(len(v) != 3 for v in value.values()):
            raise ValueError("every offset must be a 3-vector [x, y, z] in metres")
        return value

    @field_validator("bvh_joint_maps")
    @classmethod
    def _maps_cover_the_body(cls, value: dict[str, dict[str, str]]) -> dict[str, dict[str, str]]:
        from r1opt.human.motion import SMPLX_BODY_JOINTS

        for name, mapping in value.items():
            if set(mapping) != set(SMPLX_BODY_JOINTS):
                raise ValueError(f"map '{name}' must name a BVH joint for each of the 22 SMPL-X body joints; "
                                 f"missing {sorted(set(SMPLX_BODY_JOINTS) - set(mapping))}, "
                                 f"unknown {sorted(set(mapping) - set(SMPLX_BODY_JOINTS))}")
        return value

    @field_validator("standing_height_range")
    @classmethod
    def _is_a_range(cls, value: list[float]) -> list[float]:
        if len(value) != 2 or not 0.0 < value[0] < value[1]:
            raise ValueError("expected [min, max] with 0 < min < max")
        return value


def _array_to_tuple(value: Any) -> Any:
    """TOML arrays arrive as lists; fixed-length config vectors are tuples."""
    return tuple(value) if isinstance(value, list) else value


#: three positive numbers per planar base coordinate (v_x, v_y, ω) or (x, y, yaw), a TOML array
_Positive = Annotated[float, Field(gt=0.0)]
_NonNegative = Annotated[float, Field(ge=0.0)]
Positive3 = Annotated[tuple[_Positive, _Positive, _Positive], BeforeValidator(_array_to_tuple)]
NonNegative3 = Annotated[tuple[_NonNegative, _NonNegative, _NonNegative], BeforeValidator(_array_to_tuple)]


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
    decoder: DecoderConfig
    mpc: MpcConfig
    toppra: TimeScalingConfig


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
    max_pelvis_tilt: float = Field(gt=0.0, le=3.1416)  # rad: a pelvis tilted further is no squat (α_raw = 0)


class YawSafeguardConfig(Section):
    """``[retarget.yaw]``: keep global yaw in the base, not in torso_joint4 (paper §6.3)."""

    enabled: bool
    max_torso_yaw: float = Field(ge=0.0)  # rad: |torso_joint4 − human chest-relative yaw| tolerated before correction
    max_pelvis_tilt: float = Field(ge=0.0)  # rad: beyond this pelvis tilt headings are undefined; no correction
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


class SeedingConfig(Section):
    """``[retarget.seeding]``: global seeding of an arm that a local IK left far off or pinned at its limits."""

    enabled: bool = True
    error_threshold: float = Field(default=0.12, gt=0.0)  # m: worst shoulder-relative elbow/wrist error that triggers
    pinned_joints: int = Field(default=2, ge=1)  # or this many arm joints within limit_margin of a bound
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
    output_ema: float = Field(gt=0.0, le=1.0)  # weight of the new frame in the optional EMA of the saved sequence (1 = off)
    first_frame_rounds: int = Field(ge=1)  # frame 0 (from the neutral pose): solve calls per stage until converged
    tasks: list[TaskConfig] = Field(min_length=1)
    squat: SquatConfig
    yaw: YawSafeguardConfig
    posture: PostureConfig
    reroot: RerootConfig = RerootConfig()
    seeding: SeedingConfig = SeedingConfig()


class EvalConfig(Section):
    """``[eval]``: the link groups of the paper's metrics table (§10.2, Table gmr_baseline)."""

    torso_links: list[str] = Field(min_length=1)  # ground-referenced torso error, averaged over these
    shoulder_links: list[str] = Field(min_length=1)  # left, right
    elbow_links: list[str] = Field(min_length=1)  # same sides and order as shoulder_links
    wrist_links: list[str] = Field(min_length=1)

    @model_validator(mode="after")
    def _sides(self) -> "EvalConfig":
        if not len(self.shoulder_links) == len(self.elbow_links) == len(self.wrist_links):
            raise ValueError("shoulder_links, elbow_links and wrist_links must list the same sides")
        return self


_Unit = Annotated[float, Field(ge=0.0, le=1.0)]
RGBA = Annotated[tuple[_Unit, _Unit, _Unit, _Unit], BeforeValidator(_array_to_tuple)]
_Byte = Annotated[int, Field(ge=0, le=255)]
RGB8 = Annotated[tuple[_Byte, _Byte, _Byte], BeforeValidator(_array_to_tuple)]


class ViewConfig(Section):
    """``[view]``: offscreen rendering of robot and human (``r1opt.view``): image, camera, overlay geometry."""

    width: int = Field(ge=16, le=4096)  # px of one rendered frame (one cell of a contact sheet)
    height: int = Field(ge=16, le=4096)
    fps: float = Field(gt=0.0)  # video frame rate; frames are picked from the clip by time
    multisamples: int = Field(ge=0, le=16)  # offscreen MSAA samples (0: fastest on a software renderer)
    primitive_slices: int = Field(ge=3)  # tessellation of spheres, capsules, cylinders (MuJoCo vis.quality.numslices)
    primitive_stacks: int = Field(ge=1)  # (vis.quality.numstacks)
    camera_distance: float = Field(gt=0.0)  # m from the look-at point, which follows the base
    camera_elevation: float = Field(ge=-90.0, le=90.0)  # deg (negative: looking down)
    camera_azimuth: float  # deg, world frame (fixed: the base moves through a still view direction)
    lookat_height: float = Field(ge=0.0)  # m above the floor of the followed point
    headlight_ambient: float = Field(ge=0.0, le=1.0)  # the camera's headlight (the MJCF's sun points straight down)
    headlight_diffuse: float = Field(ge=0.0, le=1.0)
    human_offset: float  # m along the camera's right: the human skeleton beside the robot (0: overlaid)
    bone_radius: float = Field(gt=0.0)  # m
    joint_radius: float = Field(gt=0.0)  # m
    triad_length: float = Field(gt=0.0)  # m, each axis of a target triad
    triad_radius: float = Field(gt=0.0)  # m
    squat_marker_radius: float = Field(gt=0.0)  # m
    squat_marker_height: float = Field(ge=0.0)  # m above the base origin
    human_rgba: RGBA  # bones
    joint_rgba: RGBA  # human joints
    squat_rgba: RGBA  # the marker shown while the squat gate ρ > 0
    text_rgb: RGB8  # frame index / time label, 0–255
    font_size: int = Field(ge=6)  # px of the label at [view] height (scaled with the rendered height)


class RolloutConfig(Section):
    """``[feasibility.rollout]``: the optional MuJoCo dynamics layer (paper §8, layer 4), PD tracking of the reference."""

    max_tilt_deg: float = Field(gt=0.0)  # a frame fails once the base z axis leans this far from world z (a fall)
    max_base_error: float = Field(gt=0.0)  # m: ... or once the simulated base is this far (xy) from the reference base


FeasibilityLayer = Literal["com", "zmp", "collision", "rollout"]


class FeasibilityConfig(Section):
    """``[feasibility]``: the short-circuit screening chain (paper §8, §10.4) and its sequence decision."""

    layers: list[FeasibilityLayer] = Field(min_length=1)  # run in this order; the first failing layer stops the chain
    # safety margin: the wheel-contact triangle is scaled about its centroid by this factor before the COM/ZMP
    # tests, P' = c + s (P − c); 1.0 is the full triangle (the paper's "100 % margin" screening), 0.8 keeps 80 %
    support_scale: float = Field(gt=0.0, le=1.0)
    failure_tolerance: float = Field(ge=0.0, lt=1.0)  # fraction of failing frames a layer tolerates (paper: 0)
    gravity: float = Field(gt=0.0)  # m/s² of the cart-table / centroidal ZMP
    penetration_tolerance: float = Field(ge=0.0)  # m: contact depth ignored by the collision layer (solver noise)
    rollout: RolloutConfig

    @field_validator("layers")
    @classmethod
    def _unique(cls, value: list[str]) -> list[str]:
        if len(set(value)) != len(value):
            raise ValueError(f"each layer may appear once, got {value}")
        return value


class BatchConfig(Section):
    """``[batch]``: dataset-scale generation (``python -m r1opt.batch``, paper §10.4)."""

    workers: int = Field(ge=1)  # default process count (``--workers``)
    min_frames: int = Field(ge=1)  # clips shorter than this (at [human] target_fps) are skipped ("length limit")
    max_frames: int = Field(ge=1)  # ... and longer than this
    exclude_suffixes: list[str]  # file-name endings that are not motions (AMASS ``_stagei.npz`` shape files)
    # endings tried, in order, for a manifest path given without one (AMASS stage-II, AMASS, BVH, human npz)
    manifest_suffixes: list[str] = Field(min_length=1)

    @model_validator(mode="after")
    def _frame_range(self) -> "BatchConfig":
        if self.max_frames < self.min_frames:
            raise ValueError(f"max_frames ({self.max_frames}) must be >= min_frames ({self.min_frames})")
        return self


class TrackRewardConfig(Section):
    """``[track.reward]``: the tracking reward of paper §12, ``r = w_b r_base + w_j r_joint + w_f r_focus + w_c(k) r_contact``.

    The exponential terms use ``λ = 1/σ²``: ``r_base = exp(−‖p − p_ref‖²/σ_p² − e_ψ²/σ_ψ²)``, ``r_joint`` and
    ``r_focus`` average ``exp(−(q_j − q_ref,j)²/σ_q²)`` over the body joints and over ``focus_joints``.
    """

    base_weight: float = Field(ge=0.0)  # w_b
    joint_weight: float = Field(ge=0.0)  # w_j
    focus_weight: float = Field(ge=0.0)  # w_f
    contact_weight: float = Field(ge=0.0)  # w_c in the curriculum's second stage
    contact_switch: float = Field(ge=0.0, le=1.0)  # fraction of the iterations after which w_c(k) = contact_weight
    base_position_sigma: float = Field(gt=0.0)  # σ_p (m)
    yaw_sigma: float = Field(gt=0.0)  # σ_ψ (rad)
    joint_sigma: float = Field(gt=0.0)  # σ_q (rad), every body joint
    contact_force_min: float = Field(gt=0.0)  # f_min (N): a wheel pressing less counts as off the floor
    focus_joints: list[str] = Field(min_length=1)  # J_focus, body joint names
    dt_scaled: bool  # the step's reward is r · Δt_policy (Isaac Lab's reward manager), else r as written

    @field_validator("focus_joints")
    @classmethod
    def _body_joints(cls, value: list[str]) -> list[str]:
        from r1opt.kinematics.joints import BODY_JOINTS

        unknown = sorted(set(value) - set(BODY_JOINTS))
        if unknown or len(set(value)) != len(value):
            raise ValueError(f"expected distinct body joints of {BODY_JOINTS}; unknown {unknown}")
        return value


class PPOConfig(Section):
    """``[track.ppo]``: rsl-rl PPO and actor-critic (paper Table training), passed to ``OnPolicyRunner``."""

    iterations: int = Field(ge=1)  # K: default training iterations (``--iterations``)
    steps_per_env: int = Field(ge=1)  # rollout length per iteration
    init_noise_std: float = Field(gt=0.0)  # initial action std of the 18 body dimensions
    base_init_noise_std: float = Field(gt=0.0)  # ... and of the 3 base dimensions (Table training: base noise std)
    learning_rate: float = Field(gt=0.0)
    entropy_coef: float = Field(ge=0.0)
    discount: float = Field(gt=0.0, le=1.0)  # γ of the return (not the joint-limit scale)
    gae_lambda: float = Field(ge=0.0, le=1.0)
    clip_param: float = Field(gt=0.0)
    value_loss_coef: float = Field(ge=0.0)
    num_learning_epochs: int = Field(ge=1)
    num_mini_batches: int = Field(ge=1)
    max_grad_norm: float = Field(gt=0.0)
    schedule: Literal["adaptive", "fixed"]  # learning rate: adapted to keep the KL near desired_kl, or fixed
    desired_kl: float = Field(gt=0.0)  # adaptive schedule target
    obs_normalization: bool  # running mean/std normalisation of the observations (actor and critic)
    hidden_dims: list[int] = Field(min_length=1)  # actor and critic MLP widths
    save_interval: int = Field(ge=1)  # iterations between checkpoints


class TrackConfig(Section):
    """``[track]``: the MuJoCo tracking environment and BaseDecode action (paper §9.3, §12)."""

    policy_hz: float = Field(gt=0.0)  # action rate; the reference is read at the nearest frame of each step's time
    substeps: int = Field(ge=1)  # physics steps per action: the MuJoCo timestep is 1 / (policy_hz · substeps)
    num_envs: int = Field(ge=1)  # default environment count (``--envs``)
    episode_seconds: float = Field(gt=0.0)  # time-out; an episode also ends at the reference's last frame
    action_clip: float = Field(gt=0.0)  # ā = clip(a, ±action_clip)
    joint_limit_scale: float = Field(gt=0.0, le=1.0)  # γ of the directional joint-limit scaling
    base_offset_max: Positive3  # virtual base target offset (m, m, rad) at ā = ±1, in the reference base frame
    max_tilt_deg: float = Field(gt=0.0)  # termination: base z axis this far from world z
    max_base_error: float = Field(gt=0.0)  # termination: base xy this far (m) from the reference base
    reward: TrackRewardConfig
    ppo: PPOConfig


class Config(Section):
    """The whole file: one field per section."""

    robot: RobotConfig
    qp: QPConfig
    human: HumanConfig
    planner: PlannerConfig
    retarget: RetargetConfig
    eval: EvalConfig
    feasibility: FeasibilityConfig
    batch: BatchConfig
    view: ViewConfig
    track: TrackConfig


def _resolve_paths(section: BaseModel, base: Path) -> BaseModel:
    updates = {}
    for name, value in section:
        if isinstance(value, Path) and not value.is_absolute():
            updates[name] = (base / value).resolve()
        elif isinstance(value, BaseModel):
            updates[name] = _resolve_paths(value, base)
    return section.model_copy(update=updates)


def _describe(err: dict) -> str:
    field = ".".join(str(p) for p in err["loc"])
    if err["type"] == "extra_forbidden":
        return f"unknown field '{field}'"
    if err["type"] == "missing":
        return f"missing field '{field}'"
    return f"field '{field}': {err['msg']} (got {err.get('input')!r})"


def parse_config(data: dict, source: str | Path) -> Config:
    """Validate a parsed TOML mapping; ``source`` names the file in error messages."""
    try:
        config = Config.model_validate(data)
    except ValidationError as exc:
        problems = "; ".join(_describe(e) for e in exc.errors())
        raise ConfigError(f"{source}: {problems}") from None
    return _resolve_paths(config, Path(source).resolve().parent)


def read_toml(path: Path, what: str, error: type[ValueError]) -> dict:
    """Parse a TOML file; a missing or malformed file raises ``error`` naming the file (``what`` says which kind)."""
    try:
        return tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise error(f"{path}: {what} not found") from None
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{path}: not valid TOML: {exc}") from None


def load_config(path: str | Path | None = None) -> Config:
    """Read and validate a config file (default ``configs/r1pro.toml`` of this checkout)."""
    path = Path(path) if path is not None else DEFAULT_CONFIG
    return parse_config(read_toml(path, "config file", ConfigError), path)


def _portable(value: Any) -> Any:
    """Paths inside this checkout relative to it, so a config hashes the same in every clone."""
    if isinstance(value, dict):
        return {k: _portable(v) for k, v in value.items()}
    if isinstance(value, Path) and value.is_relative_to(PROJECT_ROOT):
        return str(value.relative_to(PROJECT_ROOT))
    return str(value) if isinstance(value, Path) else value


def config_hash(config: Config) -> str:
    """Short SHA-256 of the validated config, recorded in every output's ``meta``."""
    text = json.dumps(_portable(config.model_dump()), sort_keys=True, default=list)
    return hashlib.sha256(text.encode()).hexdigest()[:16]
