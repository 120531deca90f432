"""Physics-based tracking (paper §12): MuJoCo environment, 21-D BaseDecode action, rewards, rsl-rl PPO.

``python -m r1opt.track REF.npz -o RUN_DIR`` trains; ``--play CHECKPOINT`` evaluates. The pieces:
:class:`BaseDecode` / :class:`DirectionalScaling` (action), :class:`TrackingReward` / :class:`ContactCurriculum`
(reward), :class:`TrackingEnv` (N MuJoCo environments, numpy), :class:`WarpTrackingEnv` (N MuJoCo Warp worlds,
torch: ``track.backend = "warp"``, the ``gpu`` extra), :func:`make_env` (the configured one) and
:class:`TrackingVecEnv` (rsl-rl adapter). Importing :mod:`r1opt.track.vecenv` or :mod:`r1opt.track.train` needs
the ``track`` extra (torch, rsl-rl).
"""

from r1opt._lazy import lazy_exports

_EXPORTS = {
    "action": ["BaseDecode", "DirectionalScaling"],
    "env": ["NUM_ACTIONS", "OBS_SIZE", "TrackingEnv"],
    "rewards": ["ContactCurriculum", "RewardTerms", "TrackingReward"],
    "backend": ["make_env"],
    "warp_env": ["WarpTrackingEnv"],
}
__all__ = [name for names in _EXPORTS.values() for name in names]
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
