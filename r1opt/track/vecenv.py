"""The rsl-rl ``VecEnv`` adapter of :class:`~r1opt.track.env.TrackingEnv` (torch tensors on the CPU).

Observations are a ``TensorDict`` with one group, ``"policy"``, used by both actor and critic. ``extras`` carry
``time_outs`` (time-limit ends, bootstrapped by PPO) and ``log`` (mean reward terms and tracking errors of the
step). The contact curriculum ``w_c(k)`` follows the iteration ``k = steps // steps_per_env`` of the runner.
"""

from __future__ import annotations

import torch
from rsl_rl.env import VecEnv
from tensordict import TensorDict

from r1opt.track.env import NUM_ACTIONS, TrackingEnv
from r1opt.track.rewards import ContactCurriculum

OBS_GROUP = "policy"


class TrackingVecEnv(VecEnv):
    """``VecEnv`` over a :class:`TrackingEnv`; the curriculum advances with the number of steps taken."""

    def __init__(self, env: TrackingEnv, curriculum: ContactCurriculum, steps_per_env: int, seed: int = 0):
        self.env = env
        self.curriculum = curriculum
        self.steps_per_env = steps_per_env
        self.num_envs = env.num_envs
        self.num_actions = NUM_ACTIONS
        self.max_episode_length = env.max_steps
        self.device = "cpu"
        self.cfg = env.config.track.model_dump()
        self.episode_length_buf = torch.zeros(self.num_envs, dtype=torch.long)
        self.steps = 0
        self.reward_sum, self.reward_count = 0.0, 0  # per-step reward since :meth:`pop_mean_reward`
        self._obs = self.wrap(env.reset(seed))

    @staticmethod
    def wrap(obs) -> TensorDict:
        return TensorDict({OBS_GROUP: torch.from_numpy(obs)}, batch_size=[obs.shape[0]])

    @property
    def iteration(self) -> int:
        return self.steps // self.steps_per_env

    def pop_mean_reward(self) -> float:
        """Mean per-step reward since the last call (one training iteration's rollout), and restart the tally."""
        mean = self.reward_sum / max(1, self.reward_count)
        self.reward_sum, self.reward_count = 0.0, 0
        return mean

    def get_observations(self) -> TensorDict:
        return self._obs

    def step(self, actions: torch.Tensor) -> tuple[TensorDict, torch.Tensor, torch.Tensor, dict]:
        self.env.contact_weight = self.curriculum(self.iteration)
        result = self.env.step(actions.detach().cpu().double().numpy())
        self.steps += 1
        done = result.terminated | result.timed_out
        self.episode_length_buf += 1
        self.episode_length_buf[torch.from_numpy(done)] = 0
        self._obs = self.wrap(result.obs)
        self.reward_sum += float(result.reward.sum())
        self.reward_count += self.num_envs
        terms = result.terms.mean(axis=0)
        log = {"/reward/base": terms[0], "/reward/joint": terms[1], "/reward/focus": terms[2],
               "/reward/contact": terms[3], "/error/base_position_m": result.position_error.mean(),
               "/error/joint_rmse_rad": result.joint_rmse.mean(), "/curriculum/contact_weight": self.env.contact_weight}
        extras = {"time_outs": torch.from_numpy(result.timed_out), "log": {k: float(v) for k, v in log.items()}}
        return self._obs, torch.from_numpy(result.reward).float(), torch.from_numpy(done), extras
