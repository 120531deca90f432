"""PPO training (rsl-rl ``OnPolicyRunner``) of the BaseDecode tracking policy and a one-pass evaluation rollout.

``train`` writes into the run folder the runner's checkpoints ``model_<it>.pt`` (atomically, loadable with
``torch.load(weights_only=True)``), its TensorBoard events, ``track.json`` (the run's meta — code version, config
hash, reference source — env steps per second and ``history``: per iteration the rollout's reward terms, errors,
episode length and fall rate, the learning rate, and the KL and entropy of each action group, base and body) and
``learning_curves.png`` (that history drawn). ``play`` rolls the deterministic policy out once from the
reference's first frame and returns the tracking errors; ``play_pd`` does the same with no policy (the PD replay
baseline: residual mode, zero action, so the servos get the reference joints and the reference base goes through the
planner's reactive law and the decoder); ``python -m r1opt.track --play CHECKPOINT|pd`` writes them as JSON.
"""

from __future__ import annotations

import io
import json
import math
import pickle
import tempfile
import time
from pathlib import Path

import numpy as np
import torch
from rsl_rl.runners import OnPolicyRunner

from r1opt.config import Config, stage_hash
from r1opt.errors import R1optError
from r1opt.io import Reference, atomic_write_bytes, code_version
from r1opt.track.backend import make_env
from r1opt.track.config import PPOConfig
from r1opt.track.curves import plot_learning_curves
from r1opt.track.env import NUM_ACTIONS, TrackingEnv
from r1opt.track.rewards import ContactCurriculum
from r1opt.track.vecenv import OBS_GROUP, TrackingVecEnv

RUN_META = "track.json"
CURVES = "learning_curves.png"
#: the action groups whose KL and entropy are logged: the 3 base dimensions, the 18 body ones
ACTION_GROUPS = {"base": slice(0, 3), "body": slice(3, NUM_ACTIONS)}


class CheckpointError(R1optError):
    """A checkpoint that cannot be loaded into the policy of this config; the message names the file."""


def runner_config(ppo: PPOConfig) -> dict:
    """The ``train_cfg`` dict of rsl-rl 6.1's ``OnPolicyRunner`` (algorithm, actor, critic, obs groups, logging)."""
    mlp = {"class_name": "MLPModel", "hidden_dims": list(ppo.hidden_dims), "activation": "elu",
           "obs_normalization": ppo.obs_normalization}
    return {
        "num_steps_per_env": ppo.steps_per_env, "save_interval": ppo.save_interval, "logger": "tensorboard",
        "obs_groups": {"actor": [OBS_GROUP], "critic": [OBS_GROUP]},
        "algorithm": {"class_name": "PPO", "num_learning_epochs": ppo.num_learning_epochs,
                      "num_mini_batches": ppo.num_mini_batches, "clip_param": ppo.clip_param, "gamma": ppo.discount,
                      "lam": ppo.gae_lambda, "value_loss_coef": ppo.value_loss_coef, "entropy_coef": ppo.entropy_coef,
                      "learning_rate": ppo.learning_rate, "max_grad_norm": ppo.max_grad_norm,
                      "schedule": ppo.schedule, "desired_kl": ppo.desired_kl},
        "actor": {**mlp, "distribution_cfg": {"class_name": "GaussianDistribution", "init_std": ppo.init_noise_std}},
        "critic": dict(mlp),
    }


def action_contract(config: Config) -> dict:
    """What a policy's 21 outputs mean — the decoding settings a checkpoint was trained with and must be played with —
    and whether its observation carries the previous action."""
    track = config.track
    return {"action_mode": track.action_mode, "residual_scale": track.residual_scale,
            "joint_limit_scale": track.joint_limit_scale, "base_offset_max": list(track.base_offset_max),
            "action_clip": track.action_clip, "policy_hz": track.policy_hz,
            "observe_previous_action": track.observe_previous_action,
            "base_scale": track.ppo.base_init_noise_std / track.ppo.init_noise_std}


class TrackRunner(OnPolicyRunner):
    """``OnPolicyRunner`` whose checkpoints are written atomically, carry the :func:`action_contract` and the
    training history so far (for ``--resume``), and are read back without unpickling code."""

    def __init__(self, env: TrackingVecEnv, train_cfg: dict, log_dir: str | None, contract: dict):
        super().__init__(env, train_cfg, log_dir=log_dir, device=env.device)
        self.contract = contract
        self.history: list[dict[str, float]] = []

    def save(self, path: str, infos: dict | None = None) -> None:
        saved = self.alg.save()
        saved["iter"] = self.current_learning_iteration
        saved["infos"] = {**(infos or {}), "action_contract": self.contract, "history": self.history}
        buffer = io.BytesIO()
        torch.save(saved, buffer)
        atomic_write_bytes(path, buffer.getvalue())
        self.logger.save_model(path, self.current_learning_iteration)

    def load(self, path: str, load_cfg: dict | None = None, strict: bool = True, map_location: str | None = None):
        try:
            loaded = torch.load(path, weights_only=True, map_location=map_location or "cpu")
            self.alg.load(loaded, load_cfg, strict)
        except FileNotFoundError:
            raise CheckpointError(f"{path}: checkpoint not found") from None
        except (RuntimeError, KeyError, TypeError, ValueError, OSError, EOFError, pickle.UnpicklingError) as exc:
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
            raise CheckpointError(f"{path}: not an r1opt.track PPO checkpoint for this config "
                                  f"(expected rsl-rl actor/critic state dicts; {first})") from None
        contract = (loaded.get("infos") or {}).get("action_contract")
        if contract is None:
            raise CheckpointError(f"{path}: records no action contract (a checkpoint of an older r1opt.track)")
        if contract != self.contract:
            differing = sorted(k for k in self.contract if contract.get(k) != self.contract[k])
            trained = ", ".join(f"{k} {contract.get(k)!r}" for k in differing)
            wanted = ", ".join(f"{k} {self.contract[k]!r}" for k in differing)
            raise CheckpointError(f"{path}: trained with {trained}; this config decodes {wanted}")
        if loaded.get("iter") is not None:
            self.current_learning_iteration = loaded["iter"]
        return loaded.get("infos")


def action_group_stats(old_mean: torch.Tensor, old_std: torch.Tensor, mean: torch.Tensor,
                       std: torch.Tensor) -> dict[str, float]:
    """``kl_<group>`` and ``entropy_<group>`` for each of :data:`ACTION_GROUPS`, from (B, 21) Gaussian parameters:
    the KL from the old policy to the new, averaged over the batch, and the new policy's entropy (batch mean),
    each summed over the group's dimensions. Per dimension ``KL = log(σ'/σ) + (σ² + (μ − μ')²) / (2σ'²) − ½`` and
    ``H = ½ log(2πe σ'²)``."""
    kl = torch.log(std / old_std) + (old_std**2 + (old_mean - mean) ** 2) / (2 * std**2) - 0.5
    entropy = 0.5 * torch.log(2 * math.pi * math.e * std**2)
    stats = {}
    for name, dims in ACTION_GROUPS.items():
        stats[f"kl_{name}"] = float(kl[:, dims].sum(dim=1).mean())
        stats[f"entropy_{name}"] = float(entropy[:, dims].sum(dim=1).mean())
    return stats


def shrink_actor_output(runner: OnPolicyRunner, factor: float) -> None:
    """Scale the actor's output layer by ``factor``: the untrained policy's mean action is then near zero, so a
    residual-mode run starts from the PD replay instead of random joint offsets (an MLP's initial outputs are ~0.3)."""
    with torch.no_grad():
        layer = [m for m in runner.alg.get_policy().mlp.modules() if isinstance(m, torch.nn.Linear)][-1]
        layer.weight.mul_(factor)
        layer.bias.mul_(factor)


def group_statistics(runner: OnPolicyRunner) -> dict[str, float]:
    """:func:`action_group_stats` of the last update: the rollout's stored policy against the updated one on the
    rollout's observations."""
    actor, storage = runner.alg.get_policy(), runner.alg.storage
    old_mean, old_std = (p.flatten(0, 1) for p in storage.distribution_params)
    with torch.no_grad():
        mean = actor(storage.observations.flatten(0, 1))
        std = actor.distribution.std_param.clamp(*actor.distribution.std_range).expand_as(mean)
    return action_group_stats(old_mean, old_std, mean, std)


def make_vecenv(reference: Reference, config: Config, num_envs: int, iterations: int, seed: int) -> TrackingVecEnv:
    reward, ppo = config.track.reward, config.track.ppo
    curriculum = ContactCurriculum(reward.contact_weight, reward.contact_switch, iterations)
    return TrackingVecEnv(make_env(reference, config, num_envs, seed), curriculum, ppo.steps_per_env, seed)


def run_meta(reference: Reference, config: Config) -> dict:
    return {"code_version": code_version(), "config_hash": stage_hash(config, "track"),
            "source": reference.meta.get("source", {}), "reference_frames": reference.num_frames}


def latest_checkpoint(run_dir: Path) -> Path:
    """The run folder's ``model_<it>.pt`` of the highest iteration."""
    checkpoints = sorted(Path(run_dir).glob("model_*.pt"), key=lambda p: int(p.stem.split("_")[1]))
    if not checkpoints:
        raise CheckpointError(f"{run_dir}: no model_<iteration>.pt checkpoint to resume from")
    return checkpoints[-1]


def train(reference: Reference, config: Config, run_dir: Path, iterations: int, num_envs: int,
          seed: int = 0, resume: bool = False) -> dict:
    """Train for ``iterations`` PPO iterations on ``num_envs`` environments; returns (and writes) ``track.json``.
    With ``resume`` the run continues from the run folder's last checkpoint (policy, optimiser, normaliser,
    history) to ``iterations`` in all."""
    torch.manual_seed(seed)
    torch.set_num_threads(config.track.ppo.torch_threads)
    vecenv = make_vecenv(reference, config, num_envs, iterations, seed)
    runner = TrackRunner(vecenv, runner_config(config.track.ppo), str(run_dir), action_contract(config))
    history = runner.history
    if resume:
        infos = runner.load(str(latest_checkpoint(run_dir)))
        history += infos.get("history", [])
        vecenv.steps = (runner.current_learning_iteration + 1) * vecenv.steps_per_env  # the curriculum's iteration
    else:
        shrink_actor_output(runner, config.track.ppo.actor_output_scale)

    def record(runner: OnPolicyRunner, it: int, loss: dict, stats: dict) -> None:
        groups = group_statistics(runner)
        stats.update({f"Policy/{key}": value for key, value in groups.items()})  # into TensorBoard
        history.append({**vecenv.pop_iteration_stats(), **groups, "learning_rate": runner.alg.learning_rate})

    runner.iteration_callbacks.append(record)
    start, first_step = time.perf_counter(), vecenv.steps
    try:
        runner.learn(iterations - len(history))
    finally:
        vecenv.env.close()
    seconds = time.perf_counter() - start
    summary = {**run_meta(reference, config), "iterations": iterations, "num_envs": num_envs, "seed": seed,
               "env_steps": vecenv.steps * num_envs, "wall_s": seconds,
               "env_steps_per_s_with_updates": (vecenv.steps - first_step) * num_envs / seconds,
               "mean_step_reward": [row["reward"] for row in history], "history": history,
               "checkpoint": f"model_{runner.current_learning_iteration}.pt"}
    atomic_write_bytes(run_dir / RUN_META, json.dumps(summary, indent=2).encode())
    plot_learning_curves(history, run_dir / CURVES)
    return summary


def _loaded_runner(reference: Reference, config: Config, checkpoint: Path) -> TrackRunner:
    config = config.override("track.backend", "mujoco")  # one environment: played on the CPU whatever trained it
    vecenv = make_vecenv(reference, config, 1, config.track.ppo.iterations, 0)
    runner = TrackRunner(vecenv, runner_config(config.track.ppo), None, action_contract(config))
    runner.load(str(checkpoint))
    return runner


def export_onnx(reference: Reference, config: Config, checkpoint: Path, path: Path) -> None:
    """The checkpoint's deterministic actor — observation normaliser and MLP, ``obs`` (1, OBS_SIZE) float32 →
    ``actions`` (1, 21), the policy's action before the base scale ``k`` and the clip — as ONNX (rsl-rl's exporter,
    opset 18), written atomically to ``path`` as one file with its weights inside."""
    import onnx  # rsl-rl's dependency for its exporter

    runner = _loaded_runner(reference, config, checkpoint)
    with tempfile.TemporaryDirectory() as folder:
        runner.export_policy_to_onnx(folder, "policy.onnx")
        model = onnx.load(str(Path(folder) / "policy.onnx"))  # the weights, saved beside it, are read back in
        atomic_write_bytes(path, model.SerializeToString())  # one self-contained file


def play(reference: Reference, config: Config, checkpoint: Path) -> dict:
    """Roll the deterministic policy out once from frame 0 over the whole reference (no ``episode_seconds``
    time-out) until its last frame or a termination."""
    runner = _loaded_runner(reference, config, checkpoint)
    vecenv = runner.env
    policy = runner.get_inference_policy()

    def act(obs: np.ndarray) -> np.ndarray:
        with torch.inference_mode():
            return policy(vecenv.wrap(obs)).numpy()

    return {**run_meta(reference, config), "checkpoint": str(checkpoint), **_rollout(vecenv.env, act)}


def play_pd(reference: Reference, config: Config, env_class: type[TrackingEnv] = TrackingEnv) -> dict:
    """The PD replay baseline: the :func:`play` rollout with no policy, in residual mode with the zero action
    (``env_class``: another interface, e.g. :class:`~r1opt.track.evaluate.DirectWheelEnv`)."""
    config = config.override("track.action_mode", "residual")
    env = env_class(reference, config, 1, 0)
    return {**run_meta(reference, config), "checkpoint": "pd",
            **_rollout(env, lambda obs: np.zeros((1, NUM_ACTIONS)))}


def _rollout(env: TrackingEnv, act) -> dict:
    """One episode of environment 0 from frame 0 to the reference's end or a termination; its errors, the wheels
    pressing less than ``contact_force_min`` (mean count per step, share of steps with one) and the largest tilt."""
    env.contact_weight = env.config.track.reward.contact_weight
    env.max_steps = math.ceil(env.last_frame / env.frames_per_step) + 1
    env.reset_env(0, frame=0)
    obs, rows = env.observations(), []
    for _ in range(env.max_steps):
        result = env.step(act(obs))
        rows.append((result.position_error[0], result.yaw_error[0], result.joint_rmse[0], result.reward[0],
                     -result.terms[0, 3], result.tilt[0]))
        obs = result.obs
        if result.terminated[0] or result.timed_out[0]:
            break
    env.close()
    position, yaw, rmse, reward, unloaded, tilt = np.array(rows).T
    return {"steps": len(rows), "fell": bool(result.terminated[0]), "reached_end": bool(result.timed_out[0]),
            "base_position_error_m": {"mean": float(position.mean()), "max": float(position.max())},
            "yaw_error_rad": {"mean": float(yaw.mean()), "max": float(yaw.max())},
            "joint_rmse_rad": float(np.sqrt(np.mean(rmse**2))), "mean_step_reward": float(reward.mean()),
            "unloaded_wheels_mean": float(unloaded.mean()), "wheel_contact_loss_share": float(np.mean(unloaded > 0)),
            "max_tilt_deg": float(np.degrees(tilt.max()))}
