"""Learning curves of a training run as one PNG: reward terms, episode length and falls, tracking errors, and the
KL / entropy of each action group, against the PPO iteration."""

from __future__ import annotations

import io
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from r1opt.io import atomic_write_bytes  # noqa: E402

#: panel title → the history keys drawn in it
PANELS = {
    "reward per step (terms unweighted)": ["reward", "r_base", "r_joint", "r_focus", "r_contact", "r_rate"],
    "episodes": ["episode_length", "fall_rate"],
    "tracking errors": ["base_position_error_m", "yaw_error_rad", "joint_rmse_rad"],
    "KL(old ‖ new) of the update": ["kl_base", "kl_body"],
    "entropy": ["entropy_base", "entropy_body"],
    "learning rate": ["learning_rate"],
}


def plot_learning_curves(history: list[dict[str, float]], path: Path) -> None:
    """Write the curves of ``history`` (one dict per iteration, keys of :data:`PANELS`) to ``path`` atomically."""
    figure, axes = plt.subplots(2, 3, figsize=(15, 8), constrained_layout=True)
    iterations = range(len(history))
    for axis, (title, keys) in zip(axes.ravel(), PANELS.items()):
        for key in keys:
            axis.plot(iterations, [row.get(key, float("nan")) for row in history], label=key)
        axis.set_title(title)
        axis.set_xlabel("iteration")
        axis.grid(alpha=0.3)
        axis.legend(fontsize=8)
    axes.ravel()[-1].set_yscale("log")
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=90)
    plt.close(figure)
    atomic_write_bytes(path, buffer.getvalue())
