"""Morphology-aware retargeting (paper §6–§7, Algorithm 1) on the hierarchical QP layer."""

from r1opt.retarget.pipeline import retarget_motion, to_raw
from r1opt.retarget.retargeter import RetargetResult, Retargeter
from r1opt.retarget.squat import SquatGate, blend_torso
from r1opt.retarget.targets import TargetSequence, build_targets

__all__ = [
    "RetargetResult", "Retargeter", "SquatGate", "TargetSequence", "blend_torso",
    "build_targets", "retarget_motion", "to_raw",
]
