"""The ``[human]`` section: human motion input (``r1opt.human``, paper §5)."""

from __future__ import annotations

from typing import Literal

from pydantic import Field, field_validator

from r1opt.section import Section


class HumanConfig(Section):
    """``[human]``: human motion input (``r1opt.human``, paper §5): rates, canonical body, BVH joint maps."""

    target_fps: float = Field(gt=0.0)  # resampling rate of every clip (paper §5.2: 30 Hz)
    center: bool  # planar centering: subtract the first-frame pelvis position (paper §5.2)
    canonical_beta: list[float]  # β_can of canonical-shape SMPL-X/SMPL-H FK (paper §5.1), zero-padded
    # paper §5.1: FK with β_can (BVH: canonical segment lengths); false = the clip's own (ablation)
    canonical_shape: bool
    # canonical rest offset (m) of every non-root SMPL-X body joint from its parent, in the canonical
    # rest frame (facing +x, z up, left +y); its norm is the canonical segment length used for BVH
    canonical_offsets: dict[str, list[float]]
    rest_pelvis_height: float = Field(gt=0.0)  # pelvis height (m) of the canonical standing rest pose
    bvh_up_axis: Literal["x", "y", "z"]  # world up axis of BVH files (Y-up for CMU, LAFAN1, Mixamo)
    bvh_units: dict[str, float]  # candidate BVH length units: metres per file unit
    standing_height_range: list[float]  # [min, max] m of the ankle-to-head joint chain: identifies the BVH unit
    calibration_jump_deg: float = Field(gt=0.0)  # frame 0 is a calibration T-pose if a joint jumps this much to frame 1
    bvh_joint_maps: dict[str, dict[str, str]]  # map name -> {SMPL-X joint: BVH joint}; first complete match wins

    @field_validator("canonical_offsets")
    @classmethod
    def _offsets_cover_the_body(cls, value: dict[str, list[float]]) -> dict[str, list[float]]:
        from r1opt.human.motion import SMPLX_BODY_JOINTS

        expected = set(SMPLX_BODY_JOINTS[1:])
        if set(value) != expected:
            raise ValueError(f"expected one offset per non-root SMPL-X body joint; missing "
                             f"{sorted(expected - set(value))}, unknown {sorted(set(value) - expected)}")
        if any(len(v) != 3 for v in value.values()):
            raise ValueError("every offset must be a 3-vector [x, y, z] in metres")
        return value

    @field_validator("bvh_joint_maps")
    @classmethod
    def _maps_cover_the_body(cls, value: dict[str, dict[str, str]]) -> dict[str, dict[str, str]]:
        from r1opt.human.motion import SMPLX_BODY_JOINTS

        for name, mapping in value.items():
            if set(mapping) != set(SMPLX_BODY_JOINTS):
                raise ValueError(f"map '{name}' must name a BVH joint for each of the 22 SMPL-X body joints; "
                                 f"missing {sorted(set(SMPLX_BODY_JOINTS) - set(mapping))}, "
                                 f"unknown {sorted(set(mapping) - set(SMPLX_BODY_JOINTS))}")
        return value

    @field_validator("standing_height_range")
    @classmethod
    def _is_a_range(cls, value: list[float]) -> list[float]:
        if len(value) != 2 or not 0.0 < value[0] < value[1]:
            raise ValueError("expected [min, max] with 0 < min < max")
        return value
