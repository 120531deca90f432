"""The rsl-rl ``VecEnv`` adapter of :class:`~r1opt.track.env.TrackingEnv` (numpy, shared as CPU tensors) or of
:class:`~r1opt.track.warp_env.WarpTrackingEnv` (torch tensors on its device, passed through without copies).

Observations are a ``TensorDict`` with one group, ``"policy"``, used by both actor and critic. ``extras`` carry
``time_outs`` (time-limit ends, bootstrapped by PPO) and ``log`` (mean reward terms and tracking errors of the
step). The contact curriculum ``w_c(k)`` follows the iteration ``k = steps // steps_per_env`` of the runner.
:meth:`TrackingVecEnv.pop_iteration_stats` gives one iteration's means (reward and its terms, errors, the length
of the episodes that ended, the share of them that fell) for the learning curves.
"""

from __future__ import annotations

import torch
from rsl_rl.env import VecEnv
from tensordict import TensorDict

from r1opt.track.env import NUM_ACTIONS, TrackingEnv
from r1opt.track.rewards import TERM_NAMES, ContactCurriculum

OBS_GROUP = "policy"
#: the per-step columns tallied for the learning curves: the reward, the errors, then the reward terms
TALLIES = ("reward", "base_position_error_m", "yaw_error_rad", "joint_rmse_rad", *(f"r_{n}" for n in TERM_NAMES))
#: their TensorBoard names (rsl-rl's logger averages them over the iteration)
LOG_KEYS = ("/reward/total", "/error/base_position_m", "/error/yaw_rad", "/error/joint_rmse_rad",
            *(f"/reward/{n}" for n in TERM_NAMES))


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
        self._restart_tallies()
        self._obs = self.wrap(env.reset(seed))

    def _restart_tallies(self) -> None:
        """Per-step sums of :data:`TALLIES`, the ended episodes' summed lengths, their count and falls: tensors on
        the env's device, read back (one host sync) only by :meth:`pop_iteration_stats`."""
        self._sums = torch.zeros(len(TALLIES), dtype=torch.float64, device=self.device)
        self._ended = torch.zeros(3, dtype=torch.float64, device=self.device)  # length sum, episodes, falls
        self._count = 0

    @staticmethod
    def wrap(obs) -> TensorDict:
        return TensorDict({OBS_GROUP: torch.as_tensor(obs)}, batch_size=[obs.shape[0]])

    @property
    def iteration(self) -> int:
        return self.steps // self.steps_per_env

    def pop_iteration_stats(self) -> dict[str, float]:
        """Means since the last call (one training iteration's rollout) per environment step — reward, its five
        terms, base position / yaw error, joint RMSE — plus the mean length (steps) of the episodes that ended and
        the share of them that terminated (fell); then the tallies restart."""
        sums, (length, ended, falls) = self._sums.tolist(), self._ended.tolist()
        stats = {name: total / max(1, self._count) for name, total in zip(TALLIES, sums)}
        stats["episode_length"] = length / ended if ended else float("nan")
        stats["fall_rate"] = falls / ended if ended else float("nan")
        self._restart_tallies()
        return stats

    def _tally(self, result, done: torch.Tensor) -> torch.Tensor:
        """Add the step to the tallies; returns its (N, len(TALLIES)) columns."""
        columns = [result.reward, result.position_error, result.yaw_error, result.joint_rmse]
        values = torch.cat([torch.stack([torch.as_tensor(c) for c in columns], -1), torch.as_tensor(result.terms)], -1)
        self._sums += values.sum(0)
        self._count += self.num_envs
        terminated = torch.as_tensor(result.terminated)
        self._ended += torch.stack([(self.episode_length_buf * done).sum(), done.sum(), terminated.sum()])
        return values

    def get_observations(self) -> TensorDict:
        return self._obs

    def step(self, actions: torch.Tensor) -> tuple[TensorDict, torch.Tensor, torch.Tensor, dict]:
        self.env.contact_weight = self.curriculum(self.iteration)
        result = self.env.step(actions.detach())  # the CPU env takes it as a numpy array
        self.steps += 1
        done = torch.as_tensor(result.terminated | result.timed_out)
        self.episode_length_buf += 1
        means = self._tally(result, done).mean(0)
        self.episode_length_buf.masked_fill_(done, 0)
        self._obs = self.wrap(result.obs)
        log = {key: means[k] for k, key in enumerate(LOG_KEYS)}
        log["/curriculum/contact_weight"] = self.env.contact_weight
        extras = {"time_outs": torch.as_tensor(result.timed_out), "log": log}  # tensors: no host sync a step
        return self._obs, torch.as_tensor(result.reward).float(), done, extras
