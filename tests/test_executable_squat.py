"""A squat the robot can drive: the shipped pipeline's reference of the synthetic squat passes all four screening
layers, the MuJoCo rollout included, and it is the trajectory stage's effort rows that make it pass (without them
the torso servos cannot hold the folded torso: its gravity torque alone is beyond torso_joint2's 100 N m)."""

from __future__ import annotations

import pytest

from r1opt.feasibility.config import with_rollout
from r1opt.human.synthetic import make_synthetic_motion
from r1opt.pipeline import Pipeline


def _screened(cfg, effort: bool):
    config = with_rollout(cfg).override("retarget.trajectory.effort", effort)
    return Pipeline(config).run(make_synthetic_motion("squat", config=config.human)).report


@pytest.mark.parametrize("effort", [True, False])
def test_the_squat_reference_passes_the_rollout_only_with_the_effort_rows(cfg, effort):
    report = _screened(cfg, effort)
    layers = {layer["name"]: layer["status"] for layer in report.layers}
    if effort:
        assert report.passed, report.layers
        assert layers == {"com": "passed", "zmp": "passed", "collision": "passed", "rollout": "passed"}
    else:
        assert layers.get("rollout") == "failed"  # the ablation: the same clip, plain kinematics, falls
