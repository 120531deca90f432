"""The ``[feasibility]`` sections: the screening chain (paper §8) and its MuJoCo rollout layer."""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal

from pydantic import Field, field_validator

from r1opt.section import Section

if TYPE_CHECKING:
    from r1opt.config import Config


class RolloutConfig(Section):
    """``[feasibility.rollout]``: the optional MuJoCo dynamics layer (paper §8, layer 4), PD tracking of the reference.

    The fall criterion of every MuJoCo simulation of a reference: the tracking environment (``[track]``)
    terminates an episode on the same two bounds.
    """

    max_tilt_deg: float = Field(gt=0.0)  # a frame fails once the base z axis leans this far from world z (a fall)
    max_base_error: float = Field(gt=0.0)  # m: ... or once the simulated base is this far (xy) from the reference base
    # position servos take PD + the reference's inverse dynamics, u = q_ref + (τ_ff + k_v q̇_ref) / k_p (within
    # forcerange); false: pure PD, u = q_ref (ablation)
    feedforward: bool = True


FeasibilityLayer = Literal["com", "zmp", "collision", "rollout"]


class FeasibilityConfig(Section):
    """``[feasibility]``: the short-circuit screening chain (paper §8, §10.4) and its sequence decision."""

    layers: list[FeasibilityLayer] = Field(min_length=1)  # run in this order; the first failing layer stops the chain
    # safety margin: the wheel-contact triangle is scaled about its centroid by this factor before the COM/ZMP
    # tests, P' = c + s (P − c); 1.0 is the full triangle (the paper's "100 % margin" screening), 0.8 keeps 80 %
    support_scale: float = Field(gt=0.0, le=1.0)
    failure_tolerance: float = Field(ge=0.0, lt=1.0)  # fraction of failing frames a layer tolerates (paper: 0)
    gravity: float = Field(gt=0.0)  # m/s² of the cart-table / centroidal ZMP
    penetration_tolerance: float = Field(ge=0.0)  # m: contact depth ignored by the collision layer (solver noise)
    rollout: RolloutConfig

    @field_validator("layers")
    @classmethod
    def _unique(cls, value: list[str]) -> list[str]:
        if len(set(value)) != len(value):
            raise ValueError(f"each layer may appear once, got {value}")
        return value


def with_rollout(config: Config) -> Config:
    """``config`` with the MuJoCo rollout appended to ``[feasibility] layers`` (``--rollout`` of filter and batch)."""
    layers = config.feasibility.layers
    if "rollout" in layers:
        return config
    return config.override("feasibility.layers", [*layers, "rollout"])
