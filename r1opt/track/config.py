"""The ``[track]`` sections: tracking environment, reward and PPO (paper §12)."""

from __future__ import annotations

from typing import Literal

from pydantic import Field, field_validator

from r1opt.section import Positive3, Section


class TrackRewardConfig(Section):
    """``[track.reward]``: the tracking reward of paper §12,
    ``r = w_b r_base + w_j r_joint + w_f r_focus + w_c(k) r_contact``.

    The exponential terms use ``λ = 1/σ²``: ``r_base = exp(−‖p − p_ref‖²/σ_p² − e_ψ²/σ_ψ²)``, ``r_joint`` and
    ``r_focus`` average ``exp(−(q_j − q_ref,j)²/σ_q²)`` over the body joints and over ``focus_joints``; each
    exponential is mixed with a Laplace twin at the scales ``fine_sigma`` (share ``fine_share``,
    :mod:`r1opt.track.rewards`), and ``w_a r_rate`` penalises the action rate.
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
    # σ^f (position m, yaw rad, joint rad) of the fine Laplace twin exp(−|e|/σ^f) of each tracking exponential
    # (r1opt.track.rewards)
    fine_sigma: Positive3
    fine_share: float = Field(ge=0.0, le=1.0)  # β: the Laplace twin's share of each tracking kernel; 0: the paper's
    action_rate_weight: float = Field(ge=0.0)  # w_a of r_rate = −‖ā_t − ā_{t−1}‖² (BeyondMimic's action_rate_l2)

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
    init_noise_std: float = Field(gt=0.0)  # initial action std of every policy dimension
    # the base's exploration std (Table training: base noise std): the base actions are scaled by
    # k = base_init_noise_std / init_noise_std, so the base's KL weighs like the body's (r1opt.track.action)
    base_init_noise_std: float = Field(gt=0.0)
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
    torch_threads: int = Field(ge=1)  # torch's intra-op threads for the policy and the updates
    actor_output_scale: float = Field(gt=0.0, le=1.0)  # the actor's output layer scaled at the start of training


class TrackConfig(Section):
    """``[track]``: the MuJoCo tracking environment and BaseDecode action (paper §9.3, §12).

    An episode terminates on a fall as the rollout layer defines one: ``[feasibility.rollout] max_tilt_deg``
    and ``max_base_error``.
    """

    policy_hz: float = Field(gt=0.0)  # action rate; the reference is read at the nearest frame of each step's time
    substeps: int = Field(ge=1)  # physics steps per action: the MuJoCo timestep is 1 / (policy_hz · substeps)
    num_envs: int = Field(ge=1)  # default environment count (``--envs``)
    episode_seconds: float = Field(gt=0.0)  # time-out; an episode also ends at the reference's last frame
    action_clip: float = Field(gt=0.0)  # ā = clip(a, ±action_clip)
    joint_limit_scale: float = Field(gt=0.0, le=1.0)  # γ of the directional joint-limit scaling
    base_offset_max: Positive3  # virtual base target offset (m, m, rad) at ā = ±1, in the reference base frame
    action_mode: Literal["residual", "absolute"]  # body targets: reference + residual, or the paper's around q_def
    residual_scale: float = Field(gt=0.0)  # σ_r (rad): residual mode's joint offset at ā = ±1
    # body servos: PD + the reference's inverse dynamics, the rollout layer's feed-forward (a per-frame target offset
    # (τ_ff + k_v q̇_ref) / k_p added to the decoded body target); false: pure PD (the ablation)
    feedforward: bool
    # the previous clipped action in the observation (the paper's, BeyondMimic's); false: that block is zeros
    observe_previous_action: bool
    threads: int = Field(ge=1)  # threads stepping the environments' physics in parallel (MuJoCo releases the GIL)
    # the physics engine: "mujoco" (CPU MuJoCo, one MjData per environment) or "warp" (MuJoCo Warp, N worlds on
    # the GPU, or the CPU for development; needs the ``gpu`` extra: r1opt.track.warp_env)
    backend: Literal["mujoco", "warp"]
    reward: TrackRewardConfig
    ppo: PPOConfig
