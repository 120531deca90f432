"""The one pipeline: every stage built once, run in data-flow order, the same outputs as each stage alone."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from r1opt.feasibility import FeasibilityFilter
from r1opt.human import make_demo_motion
from r1opt.io import load_raw, load_reference
from r1opt.pipeline import STAGES, InfeasibleTiming, Pipeline
from r1opt.plan import main as plan_main
from r1opt.planner import ReferencePlanner
from r1opt.retarget.__main__ import main as retarget_main


@pytest.fixture(scope="module")
def short(cfg):
    demo = make_demo_motion(config=cfg.human)
    return dataclasses.replace(demo, positions=demo.positions[:30], rotations=demo.rotations[:30])


def test_run_gives_each_stage_output_in_order(cfg, short):
    events = []
    result = Pipeline(cfg).run(short, on_start=lambda s: events.append(("start", s)),
                               on_output=lambda s, out: events.append(("output", s, type(out).__name__)))
    assert events == [("start", "retarget"), ("output", "retarget", "RawMotion"), ("start", "plan"),
                      ("output", "plan", "Reference"), ("start", "filter"), ("output", "filter", "FeasibilityReport")]
    assert set(result.timings) == set(STAGES) and all(s > 0 for s in result.timings.values())
    assert result.raw.num_frames == short.num_frames
    alone = ReferencePlanner(cfg).plan(result.raw)  # each stage built on its own gives the same outputs
    np.testing.assert_array_equal(result.reference.joint_pos, alone.joint_pos)
    np.testing.assert_array_equal(result.reference.base_pose, alone.base_pose)
    assert FeasibilityFilter(cfg).screen(alone).layers == result.report.layers


def test_stages_are_built_once_and_only_when_used(cfg, short):
    pipeline = Pipeline(cfg)
    first = pipeline.run(short, until="retarget")
    assert first.reference is None and first.report is None and set(first.timings) == {"retarget"}
    assert "retargeter" in vars(pipeline) and "planner" not in vars(pipeline) and "filter" not in vars(pipeline)
    retargeter = pipeline.retargeter
    pipeline.run(short, until="plan")
    assert pipeline.retargeter is retargeter and pipeline.planner.robot is pipeline.filter.robot


def test_an_infeasible_timing_is_not_screened(cfg, short):
    # without the trajectory stage, which would cut the motion to the limits at the clip's own timing
    tight = cfg.override("planner.toppra.max_slowdown", 1.0).override("retarget.trajectory.enabled", False)
    seen = []
    with pytest.raises(InfeasibleTiming, match="max_slowdown"):
        Pipeline(tight).run(short, on_output=lambda stage, out: seen.append(stage))
    assert seen == ["retarget", "plan"]  # the reference reached on_output (to be written) before the refusal


def test_a_clip_the_trajectory_stage_marks_infeasible_is_not_screened(cfg, short):
    # the stage slows by at most max_slowdown: a tighter one than the clip needs leaves it marked infeasible
    tight = cfg.override("planner.toppra.max_slowdown", 1.0).override("retarget.trajectory.speed_excess", 0.0)
    pipeline = Pipeline(tight)
    raw = pipeline.run(short, until="retarget").raw
    assert raw.meta["trajectory"]["required_slowdown"] > 1.0 and raw.meta["trajectory"]["feasible"] is False
    with pytest.raises(InfeasibleTiming, match="trajectory stage"):
        pipeline.run(short)


def test_retarget_cli_reference_is_the_plan_cli_reference(tmp_path):
    raw, ref, again = tmp_path / "demo.pkl", tmp_path / "demo.ref.npz", tmp_path / "again.ref.npz"
    assert retarget_main(["--demo", "-o", str(raw), "--reference", str(ref), "--no-progress"]) == 0
    assert plan_main([str(raw), "-o", str(again)]) == 0
    first, second = load_reference(ref), load_reference(again)
    np.testing.assert_array_equal(first.joint_pos, second.joint_pos)
    assert first.meta["config_hash"] == second.meta["config_hash"] != load_raw(raw).meta["config_hash"]
    assert first.meta["raw_file"] == second.meta["raw_file"] == raw.name  # where the per-frame arrays are
