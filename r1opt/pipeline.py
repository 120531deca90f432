"""One clip through the stages of one config: human motion → raw → reference → feasibility report.

``Pipeline(config)`` owns every stage, each built once on first use and kept for any number of clips: the
:class:`~r1opt.retarget.Retargeter` (IK model, QP workspaces, compiled kernels), the
:class:`~r1opt.planner.ReferencePlanner` (full model, decoder geometry, TOPP-RA constraints, base planners)
and the :class:`~r1opt.feasibility.FeasibilityFilter` (screening layers, MuJoCo model); the planner and the
filter share one full robot model. :meth:`Pipeline.run` takes a clip through the stages up to ``until``;
the CLIs (``retarget``, ``plan``, ``filter``), the batch worker and the benchmarks all use it::

    pipeline = Pipeline(load_config())
    result = pipeline.run(motion)            # .raw, .reference, .report, .timings (s per stage)

A reference the planner marks infeasible (slowdown beyond ``planner.toppra.max_slowdown``) is not screened:
``run`` raises :class:`InfeasibleTiming` in stage ``plan``, after ``on_output`` has received the reference.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

from r1opt.config import Config
from r1opt.errors import R1optError

if TYPE_CHECKING:  # the stages import Pinocchio, SciPy, MuJoCo: loaded with the stage, not with this module
    from r1opt.feasibility import FeasibilityFilter
    from r1opt.human import HumanMotion
    from r1opt.io import FeasibilityReport, RawMotion, Reference
    from r1opt.kinematics import RobotModel
    from r1opt.planner import ReferencePlanner
    from r1opt.retarget import Retargeter
    from r1opt.retarget.trajectory import TrajectoryStage

Stage = Literal["retarget", "plan", "filter"]
#: the stages in data-flow order; ``run(motion, until=stage)`` stops after ``stage``
STAGES: tuple[Stage, ...] = ("retarget", "plan", "filter")
#: what running every stage imports (their lazy imports included: ``scipy.signal`` by the low-pass filters):
#: preloaded once by the batch's fork server (:mod:`r1opt.batch.runner`) rather than by every worker
STAGE_MODULES: tuple[str, ...] = (
    "r1opt.human.load", "r1opt.retarget.pipeline", "r1opt.retarget.trajectory.stage", "r1opt.planner.pipeline",
    "r1opt.feasibility.chain", "r1opt.io.reference", "r1opt.io.report", "scipy.signal",
)


class InfeasibleTiming(R1optError):
    """The planner could not bring the clip within the base / wheel / joint limits (TOPP-RA slowdown too large)."""


@dataclass
class PipelineResult:
    """What :meth:`Pipeline.run` produced: each stage's output up to ``until`` (else None) and its seconds."""

    raw: RawMotion
    reference: Reference | None = None
    report: FeasibilityReport | None = None
    timings: dict[str, float] = field(default_factory=dict)  # stage -> wall seconds


def timing_problem(reference: Reference, max_slowdown: float) -> str | None:
    """Why a reference is infeasible at its timing — its time scaling, or the trajectory stage before it
    (``meta.raw_meta.trajectory``), marked it so — or None. The stage slows a clip by at most ``max_slowdown``, and what
    it outputs beyond that breaks the limits by one-frame steps the planner's frame derivatives (central differences)
    need not see."""
    timing = reference.meta.get("time_scaling", {})
    stage = reference.meta.get("raw_meta", {}).get("trajectory", {})
    for who, marked, key in (("", timing, "slowdown"), ("the trajectory stage ", stage, "required_slowdown")):
        if marked.get("feasible") is False:
            return (f"{who}needs slowdown {marked.get(key, float('nan')):.3f} > planner.toppra.max_slowdown "
                    f"{max_slowdown} to respect the limits")
    return None


def require_feasible_timing(reference: Reference, max_slowdown: float) -> None:
    """Raise :class:`InfeasibleTiming` for a reference :func:`timing_problem` finds infeasible."""
    problem = timing_problem(reference, max_slowdown)
    if problem is not None:
        name = reference.meta.get("source", {}).get("relative_path", "clip")
        raise InfeasibleTiming(f"{name}: {problem}; not screened")


class Pipeline:
    """The stages of one config (see the module docstring); not shared between threads."""

    def __init__(self, config: Config):
        self.config = config

    @cached_property
    def retargeter(self) -> Retargeter:
        from r1opt.retarget import Retargeter
        return Retargeter(self.config)

    @cached_property
    def trajectory(self) -> TrajectoryStage:
        from r1opt.retarget.trajectory import TrajectoryStage
        return TrajectoryStage(self.config, robot=self.retargeter.robot)

    @cached_property
    def full_robot(self) -> RobotModel:
        """The full model (wheels included), shared by the planner and the filter."""
        from r1opt.kinematics import RobotModel
        return RobotModel.full(self.config.robot.urdf)

    @cached_property
    def planner(self) -> ReferencePlanner:
        from r1opt.planner import ReferencePlanner
        return ReferencePlanner(self.config, robot=self.full_robot)

    @cached_property
    def filter(self) -> FeasibilityFilter:
        from r1opt.feasibility import FeasibilityFilter
        return FeasibilityFilter(self.config, robot=self.full_robot)

    def build(self, until: Stage = "filter") -> Pipeline:
        """Build the stages up to ``until`` now (models, compiled kernels) rather than inside the first clip."""
        trajectory = ("trajectory",) if self.config.retarget.trajectory.enabled else ()
        names = {"retarget": ("retargeter", *trajectory), "plan": ("planner",), "filter": ("filter",)}
        for stage in STAGES[: STAGES.index(until) + 1]:
            for name in names[stage]:
                getattr(self, name)
        return self

    def load(self, path: str | Path, body_model: str | Path | None = None) -> HumanMotion:
        """A clip of any supported format, resampled and centred per ``[human]`` (:func:`r1opt.human.load_motion`)."""
        from r1opt.human import load_motion
        return load_motion(path, self.config.human, body_model=body_model)

    def retarget(self, motion: HumanMotion, progress: bool = False) -> RawMotion:
        """Algorithm 1 on a canonical, resampled, centred clip, then the trajectory stage (``[retarget.trajectory]``,
        between the per-frame IK and the raw contract), packaged as the raw contract."""
        from r1opt.retarget import retarget_motion
        trajectory = self.trajectory if self.config.retarget.trajectory.enabled else None
        return retarget_motion(motion, self.config, progress=progress, retargeter=self.retargeter,
                               trajectory=trajectory)

    def plan(self, raw: RawMotion) -> Reference:
        """Time scaling, base plan, wheel decoding and body FK of a raw clip (``[planner] kind``)."""
        return self.planner.plan(raw)

    def screen(self, reference: Reference) -> FeasibilityReport:
        """The ``[feasibility]`` chain on a reference."""
        return self.filter.screen(reference)

    def run(self, motion: HumanMotion, until: Stage = "filter", progress: bool = False,
            on_start: Callable[[Stage], None] | None = None,
            on_output: Callable[[Stage, Any], None] | None = None) -> PipelineResult:
        """``motion`` through the stages up to ``until``. ``on_start(stage)`` is called as a stage begins (a
        failure then belongs to it), ``on_output(stage, output)`` with each stage's output (to write it)."""
        timings: dict[str, float] = {}

        def step(stage: Stage, function: Callable[[Any], Any], value: Any) -> Any:
            if on_start is not None:
                on_start(stage)
            start = time.perf_counter()
            output = function(value)
            timings[stage] = time.perf_counter() - start
            if on_output is not None:
                on_output(stage, output)
            return output

        raw = step("retarget", lambda m: self.retarget(m, progress), motion)
        result = PipelineResult(raw, timings=timings)
        if until == "retarget":
            return result
        result.reference = step("plan", self.plan, raw)
        if until == "plan":
            return result
        require_feasible_timing(result.reference, self.config.planner.toppra.max_slowdown)
        result.report = step("filter", self.screen, result.reference)
        return result
