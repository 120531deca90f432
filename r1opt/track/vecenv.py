"""The rsl-rl ``VecEnv`` adapter of :class:`~r1opt.track.env.TrackingEnv` (numpy, shared as CPU tensors) or of
:class:`~r1opt.track.warp_env.WarpTrackingEnv` (torch tensors on its device, passed through without copies).

Observations are a ``TensorDict`` with one group, ``"policy"``, used by both actor and critic. ``extras`` carry
``time_outs`` (time-limit ends, bootstrapped by PPO) and ``log`` (mean reward terms and tracking errors of the
step). The contact curriculum ``w_c(k)`` follows the iteration ``k = steps // steps_per_env`` of the runner.
:meth:`TrackingVecEnv.pop_iteration_stats` gives one iteration's means (reward and its terms, errors, the length
of the episodes that ended, the share of them that fell) for the learning curves.
"""

from __future__ import annotations

import numpy as np
import torch
from rsl_rl.env import VecEnv
from tensordict import TensorDict

from r1opt.track.env import NUM_ACTIONS, TrackingEnv
from r1opt.track.rewards import ContactCurriculum

OBS_GROUP = "policy"


class TrackingVecEnv(VecEnv):
    """``VecEnv`` over a :class:`TrackingEnv` or a ``WarpTrackingEnv``; the curriculum advances with the number of
    steps taken."""

    def __init__(self, env: TrackingEnv, curriculum: ContactCurriculum, steps_per_env: int, seed: int = 0):
        self.env = env
        self.curriculum = curriculum
        self.steps_per_env = steps_per_env
        self.num_envs = env.num_envs
        self.num_actions = NUM_ACTIONS
        self.max_episode_length = env.max_steps
        self.device = str(getattr(env, "device", "cpu"))
        self.cfg = env.config.track.model_dump()
        self.episode_length_buf = torch.zeros(self.num_envs, dtype=torch.long, device=self.device)
        self.steps = 0
        self._sums: dict[str, float] = {}  # per-step sums since :meth:`pop_iteration_stats`
        self._count = 0
        self._lengths: list[int] = []  # lengths of the episodes that ended since then
        self._falls = 0
        self._obs = self.wrap(env.reset(seed))

    @staticmethod
    def wrap(obs) -> TensorDict:
        return TensorDict({OBS_GROUP: torch.as_tensor(obs)}, batch_size=[obs.shape[0]])

    @property
    def iteration(self) -> int:
        return self.steps // self.steps_per_env

    def pop_iteration_stats(self) -> dict[str, float]:
        """Means since the last call (one training iteration's rollout) per environment step — reward, its four
        terms, base position / yaw error, joint RMSE — plus the mean length (steps) of the episodes that ended and
        the share of them that terminated (fell); then the tallies restart."""
        stats = {name: total / max(1, self._count) for name, total in self._sums.items()}
        stats["episode_length"] = float(np.mean(self._lengths)) if self._lengths else float("nan")
        stats["fall_rate"] = self._falls / len(self._lengths) if self._lengths else float("nan")
        self._sums, self._count, self._lengths, self._falls = {}, 0, [], 0
        return stats

    def _tally(self, result, done: np.ndarray) -> None:
        columns = {"reward": result.reward, "base_position_error_m": result.position_error,
                   "yaw_error_rad": result.yaw_error, "joint_rmse_rad": result.joint_rmse,
                   **{f"r_{name}": result.terms[:, k] for k, name in enumerate(("base", "joint", "focus", "contact"))}}
        for name, values in columns.items():
            self._sums[name] = self._sums.get(name, 0.0) + float(values.sum())
        self._count += self.num_envs
        self._lengths += self.episode_length_buf[torch.as_tensor(done)].tolist()
        self._falls += int(result.terminated.sum())

    def get_observations(self) -> TensorDict:
        return self._obs

    def step(self, actions: torch.Tensor) -> tuple[TensorDict, torch.Tensor, torch.Tensor, dict]:
        self.env.contact_weight = self.curriculum(self.iteration)
        result = self.env.step(actions.detach())  # the CPU env takes it as a numpy array
        self.steps += 1
        done = result.terminated | result.timed_out
        self.episode_length_buf += 1
        self._tally(result, done)
        self.episode_length_buf[torch.as_tensor(done)] = 0
        self._obs = self.wrap(result.obs)
        terms = result.terms.mean(0)
        log = {"/reward/base": terms[0], "/reward/joint": terms[1], "/reward/focus": terms[2],
               "/reward/contact": terms[3], "/error/base_position_m": result.position_error.mean(),
               "/error/joint_rmse_rad": result.joint_rmse.mean(), "/curriculum/contact_weight": self.env.contact_weight}
        extras = {"time_outs": torch.as_tensor(result.timed_out), "log": {k: float(v) for k, v in log.items()}}
        return self._obs, torch.as_tensor(result.reward).float(), torch.as_tensor(done), extras
