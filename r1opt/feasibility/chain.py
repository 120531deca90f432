"""The short-circuit screening chain (paper §8): COM → ZMP → self-collision/ground → optional rollout.

Layers run in ``[feasibility] layers`` order; the first layer whose failing-frame fraction exceeds
``failure_tolerance`` rejects the reference and the remaining layers are recorded as ``skipped`` (the
"first-failure" category of paper Table filter_summary). The report keeps every layer's counts, the
safety margin (``support_scale``), the tolerance, the code version, the config hash and the time taken.
"""

from __future__ import annotations

import time
from functools import cached_property

from r1opt.config import Config, stage_hash
from r1opt.feasibility.collision import CollisionLayer
from r1opt.feasibility.com import ComLayer
from r1opt.feasibility.result import LayerResult
from r1opt.feasibility.rollout import RolloutLayer
from r1opt.feasibility.trajectory import RobotTrajectory
from r1opt.feasibility.zmp import ZmpLayer
from r1opt.io import FeasibilityReport, Reference, code_version
from r1opt.kinematics import RobotModel
from r1opt.kinematics.mujoco_model import load_mujoco_model


class FeasibilityFilter:
    """Build the configured layers once (robot models, MuJoCo data) and screen any number of references."""

    def __init__(self, config: Config, robot: RobotModel | None = None):
        self.config = config
        self.settings = config.feasibility
        self._robot = robot
        self.config_hash = stage_hash(config, "filter")

    @cached_property
    def robot(self) -> RobotModel:
        return self._robot or RobotModel.full(self.config.robot.urdf)

    @cached_property
    def code_version(self) -> str:
        return code_version()

    @cached_property
    def layers(self) -> dict:
        s = self.settings
        needs_mujoco = {"collision", "rollout"} & set(s.layers)
        model = load_mujoco_model(self.config.robot.mjcf) if needs_mujoco else None
        build = {
            "com": lambda: ComLayer(s.support_scale, s.failure_tolerance),
            "zmp": lambda: ZmpLayer(s.support_scale, s.failure_tolerance, s.gravity),
            "collision": lambda: CollisionLayer(model, s.penetration_tolerance, s.failure_tolerance),
            "rollout": lambda: RolloutLayer(model, s.rollout, s.failure_tolerance),
        }
        return {name: build[name]() for name in s.layers}

    def run_layers(self, reference: Reference) -> list[LayerResult]:
        """Results of the layers up to and including the first failing one."""
        trajectory = None
        results = []
        for layer in self.layers.values():
            if layer.uses_trajectory:
                trajectory = trajectory or RobotTrajectory.from_reference(self.robot, reference)
                result = layer.check(trajectory)
            else:
                result = layer.check(reference)
            results.append(result)
            if not result.passed:
                break
        return results

    def screen(self, reference: Reference) -> FeasibilityReport:
        """Run the chain on one reference and build its report."""
        start = time.perf_counter()
        results = self.run_layers(reference)
        failed = next((r for r in results if not r.passed), None)
        skipped = [{"name": name, "status": "skipped", "reason": f"{name}: not run, {failed.name} rejected the clip"}
                   for name in list(self.layers)[len(results):]]
        reason = failed.reason if failed else f"all {reference.num_frames} frames pass {', '.join(self.layers)}"
        return FeasibilityReport(
            status="rejected" if failed else "passed", first_failure=failed.name if failed else None,
            reason=reason, num_frames=reference.num_frames, fps=reference.fps,
            layers=[r.to_dict() for r in results] + skipped, support_scale=self.settings.support_scale,
            failure_tolerance=self.settings.failure_tolerance, code_version=self.code_version,
            config_hash=self.config_hash, processing_time_s=time.perf_counter() - start,
            source=dict(reference.meta.get("source", {})))
