"""Retarget one human clip into the raw contract: :class:`Retargeter` output plus its ``meta``."""

from __future__ import annotations

import time

import numpy as np

from r1opt.config import Config, stage_hash
from r1opt.human.motion import HumanMotion
from r1opt.io.atomic import code_version
from r1opt.io.raw import RawMotion, RawTargets
from r1opt.retarget.retargeter import Retargeter, RetargetResult


def solver_name(cfg: Config) -> str:
    return f"{cfg.qp.backend}/{cfg.qp.mode}"


def to_raw(result: RetargetResult, motion: HumanMotion, cfg: Config, seconds: float) -> RawMotion:
    """The raw contract of a retargeted clip; ``meta`` holds provenance, timings and per-frame diagnostics."""
    T = result.num_frames
    meta = {
        "code_version": code_version(),
        "config_hash": stage_hash(cfg, "retarget"),
        "solver": solver_name(cfg),
        "arm_scaling": cfg.retarget.arm_scaling,
        "frames": T,
        "seconds": seconds,
        "frames_per_second": T / seconds if seconds > 0 else float("inf"),
        "stage_seconds": dict(result.timings),
        "squat_frames": int(np.count_nonzero(result.gate.active)),
        "qp_fallbacks": int(result.fallbacks.sum()),
        "per_frame": {
            "gate_height": result.gate.height, "gate_activation": result.gate.activation,
            "gate_override": result.gate.override, "task_errors": result.task_errors,
            "iterations": result.iterations, "fallbacks": result.fallbacks,
            "yaw_corrections": result.yaw_corrections, "seeded_arms": result.seeded_arms,
        },
        "seeded_frames": int(np.count_nonzero(result.seeded_arms)),
        "task_links": list(result.targets.link_names),
    }
    targets = RawTargets(result.targets.link_names, result.targets.poses())
    return RawMotion(result.fps, result.base_pose, result.joint_pos, dict(motion.source), meta, targets)


def retarget_motion(motion: HumanMotion, cfg: Config, progress: bool = False,
                    retargeter: Retargeter | None = None) -> RawMotion:
    """Run Algorithm 1 on a canonical, resampled, centred clip and package the raw contract."""
    retargeter = retargeter or Retargeter(cfg)
    start = time.perf_counter()
    result = retargeter.run(motion, progress=progress)
    return to_raw(result, motion, cfg, time.perf_counter() - start)
