"""Morphology-aware retargeting (paper §6–§7, Algorithm 1) on the hierarchical QP layer."""

from r1opt._lazy import lazy_exports

_EXPORTS = {
    "pipeline": ["retarget_motion", "to_raw"],
    "retargeter": ["RetargetResult", "Retargeter"],
    "squat": ["SquatGate", "blend_torso"],
    "targets": ["TargetSequence", "build_targets"],
}
__all__ = [name for names in _EXPORTS.values() for name in names]
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
