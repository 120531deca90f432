"""The batch runner on a folder mixing good clips, a truncated file and a NaN file; resume; manifests; Ray."""

from __future__ import annotations

import csv
import dataclasses
import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from r1opt.batch import Clip, ClipJob, ClipOutputs, discover_clips, load_motion_set, process_clip, run_batch
from r1opt.batch.__main__ import main as batch_main
from r1opt.batch.clips import select_clips
from r1opt.human import make_demo_motion, save_human
from r1opt.io import ContractError, load_raw, load_reference, load_report
from r1opt.pipeline import Pipeline

SHARED = Path(__file__).resolve().parents[2] / "shared"
CMU_CLIP = SHARED / "motions" / "cmu_bvh" / "02_01.bvh"
MANIFESTS = Path(__file__).resolve().parents[1] / "manifests"
GOOD = ("demo/s1/static.npz", "demo/s1/walk.npz")
BAD = ("broken/nan.npz", "broken/truncated.npz")


def write_inputs(root: Path, cfg) -> list[str]:
    """Two short demo clips (one standing still), a truncated and a NaN file, an AMASS shape file to ignore,
    and a real CMU BVH clip when ../shared is present. Returns the relative paths that must be processed."""
    demo = make_demo_motion(config=cfg.human)  # 14 s: its first 40 frames walk at a speed the planner can time
    walk = dataclasses.replace(demo, positions=demo.positions[:40], rotations=demo.rotations[:40])
    static = dataclasses.replace(demo, positions=np.repeat(demo.positions[:1], 30, axis=0),
                                 rotations=np.repeat(demo.rotations[:1], 30, axis=0))
    save_human(root / GOOD[0], static)
    save_human(root / GOOD[1], walk)
    positions = walk.positions.copy()
    positions[5, 3] = np.nan
    save_human(root / BAD[0], dataclasses.replace(walk, positions=positions))
    data = (root / GOOD[1]).read_bytes()
    (root / BAD[1]).write_bytes(data[: len(data) // 2])
    (root / "demo" / "s1" / "neutral_stagei.npz").write_bytes(b"shape file")
    (root / "demo" / "notes.txt").write_text("not a clip")
    inputs = [*GOOD, *BAD]
    if CMU_CLIP.is_file():
        (root / "CMU" / "02").mkdir(parents=True)
        shutil.copy(CMU_CLIP, root / "CMU" / "02" / CMU_CLIP.name)
        inputs.append(f"CMU/02/{CMU_CLIP.name}")
    return sorted(inputs)


@pytest.fixture(scope="module")
def dataset(tmp_path_factory, cfg):
    root = tmp_path_factory.mktemp("datasets")
    return root, write_inputs(root, cfg)


@pytest.fixture(scope="module")
def first_run(dataset, cfg, tmp_path_factory):
    root, _ = dataset
    out = tmp_path_factory.mktemp("out")
    clips = discover_clips(root, cfg.batch.exclude_suffixes)
    return out, run_batch(clips, out, cfg, workers=2, progress=False)


def _manifest(out: Path) -> dict:
    return json.loads((out / "manifest.json").read_text())


def test_discovery_finds_motions_only(dataset, cfg):
    root, inputs = dataset
    clips = discover_clips(root, cfg.batch.exclude_suffixes)
    assert [c.relpath for c in clips] == inputs
    assert {c.dataset for c in clips} >= {"demo", "broken"}
    with pytest.raises(FileNotFoundError, match="nowhere"):
        discover_clips(root / "nowhere", cfg.batch.exclude_suffixes)


def test_every_input_appears_in_the_manifest(first_run, dataset):
    out, records = first_run
    manifest = _manifest(out)
    assert [c["path"] for c in manifest["clips"]] == dataset[1]
    assert manifest["totals"]["inputs"] == len(dataset[1])
    assert sum(v for k, v in manifest["totals"].items() if k != "inputs") == len(dataset[1])
    assert manifest["config_hash"] and manifest["code_version"].startswith("r1opt")


def _complete_outputs(out: Path, path: str, record) -> None:
    outputs = ClipOutputs.of(Clip(path, None), out)
    raw, reference, report = load_raw(outputs.raw), load_reference(outputs.reference), load_report(outputs.report)
    assert raw.num_frames >= 1 and reference.num_frames == report.num_frames == record.frames
    assert report.batch["relative_path"] == path and set(report.batch["outputs"]) == {"raw", "reference", "report"}
    assert reference.meta["source"]["relative_path"] == path
    # the raw clip's per-frame arrays are stored once, in the raw file the reference names
    assert (outputs.reference.parent / reference.meta["raw_file"]).resolve() == outputs.raw.resolve()
    assert "per_frame" in raw.meta and "per_frame" not in reference.meta["raw_meta"]
    assert reference.meta["raw_meta"]["solver"] == raw.meta["solver"]


def test_good_clips_have_complete_outputs(first_run, cfg):
    out, records = first_run
    by_path = {r.path: r for r in records}
    for path in GOOD:
        record = by_path[path]
        assert record.status in ("passed", "rejected"), record.reason
        _complete_outputs(out, path, record)
        layers = load_report(out / record.outputs["report"]).layers
        assert {layer["name"] for layer in layers} == set(cfg.feasibility.layers)
    assert by_path[GOOD[0]].status == "passed" and by_path[GOOD[0]].category is None


def test_a_real_cmu_clip_goes_through(first_run):
    """The CMU clip is retargeted and planned; it is screened unless the planner marks its timing infeasible."""
    out, records = first_run
    cmu = [r for r in records if r.path.startswith("CMU/")]
    if not cmu:
        pytest.skip(f"CMU clip not found at {CMU_CLIP} (../shared is absent)")
    record = cmu[0]
    _complete_outputs(out, record.path, record)
    assert record.status in ("passed", "rejected") or (record.first_failure == "plan" and "slowdown" in record.reason)


def test_a_clip_the_planner_cannot_time_is_recorded_unscreened(dataset, cfg, tmp_path):
    root, _ = dataset
    # without the trajectory stage, which would cut the motion to the limits at the clip's own timing
    tight = cfg.override("planner.toppra.max_slowdown", 1.0).override("retarget.trajectory.enabled", False)
    record = process_clip(ClipJob(Clip(GOOD[1], root / GOOD[1]), tmp_path, tight))
    assert record.status == "failed" and record.first_failure == "plan" and record.category == "skip"
    assert "max_slowdown" in record.reason and set(record.outputs) == {"raw", "reference", "report"}
    assert load_report(tmp_path / record.outputs["report"]).layers == []


def test_bad_clips_carry_their_reason(first_run):
    out, records = first_run
    by_path = {r.path: r for r in records}
    nan, cut = by_path[BAD[0]], by_path[BAD[1]]
    assert nan.status == cut.status == "failed" and nan.category == cut.category == "skip"
    assert "nan.npz" in nan.reason and "positions" in nan.reason and "finite" in nan.reason
    assert "truncated.npz" in cut.reason and nan.first_failure == cut.first_failure == "load"
    assert load_report(out / "broken" / "nan.report.json").status == "failed"
    assert not (out / "broken" / "nan.ref.npz").exists()


def test_summary_table_counts_every_input(first_run, dataset):
    out, records = first_run
    with open(out / "summary.csv") as handle:
        rows = {row["Dataset"]: row for row in csv.DictReader(handle)}
    total = rows["Total"]
    assert int(total["Input"]) == len(dataset[1])
    assert int(total["Pass"]) == sum(r.status == "passed" for r in records)
    broken = rows["broken"]
    assert broken["Input"] == "2" and broken["Pass"] == "0" and broken["Dominant rejection"] == "skip"
    categories = [c for c in total if c.startswith("first failure")]
    assert sum(int(total[c]) for c in categories) + int(total["Pass"]) == len(dataset[1])
    markdown = (out / "summary.md").read_text()
    assert "| Total |" in markdown and markdown.count("\n") == len(rows) + 2


def test_second_run_skips_finished_clips(first_run, dataset, cfg):
    out, records = first_run
    root, _ = dataset
    stamps = {p: p.stat().st_mtime_ns for p in out.rglob("*.ref.npz")}
    again = run_batch(discover_clips(root, cfg.batch.exclude_suffixes), out, cfg, workers=1, progress=False)
    assert all(r.resumed for r in again)
    assert [(r.path, r.status, r.reason) for r in again] == [(r.path, r.status, r.reason) for r in records]
    assert {p: p.stat().st_mtime_ns for p in out.rglob("*.ref.npz")} == stamps


def test_a_changed_input_config_or_lost_output_is_redone(dataset, cfg, tmp_path):
    root, _ = dataset
    shutil.copy(root / GOOD[0], tmp_path / "clip.npz")
    clip = Clip("demo/clip.npz", tmp_path / "clip.npz")
    out = tmp_path / "out"
    run = lambda config: process_clip(ClipJob(clip, out, config)).resumed  # noqa: E731 -- in-process, no pool
    assert process_clip(ClipJob(clip, out, cfg)).status == "passed"
    assert run(cfg)
    unread = cfg.override("view.width", 320).override("track.num_envs", 2).override("eval.torso_links", ["base_link"])
    assert run(unread)  # the batch reads neither [view], [track] nor [eval]
    other = cfg.override("feasibility.support_scale", 0.5)
    assert not run(other) and run(other)
    (out / "demo" / "clip.ref.npz").unlink()
    assert not run(other)
    with open(tmp_path / "clip.npz", "ab") as handle:
        handle.write(b"\0")  # a changed input (size) is redone; the zip still reads
    assert not run(other) and run(other)


@pytest.mark.parametrize("count, n", [(0, 3), (1, 3), (7, 3), (8, 4), (5, 8)])
def test_shards_partition_the_clips(count, n):
    clips = [Clip(f"d/{k:02d}.npz", None) for k in range(count)]
    shards = [select_clips(clips, (k, n)) for k in range(1, n + 1)]
    assert sorted(c.relpath for s in shards for c in s) == [c.relpath for c in clips]  # each clip exactly once
    assert max(map(len, shards)) - min(map(len, shards)) <= 1
    assert select_clips(clips, (1, n), limit=1) == shards[0][:1] and select_clips(clips, limit=2) == clips[:2]


def test_a_shard_run_resumes_and_writes_its_own_manifest(first_run, dataset, cfg, capsys):
    out, records = first_run
    root, _ = dataset
    assert batch_main([str(root), "-o", str(out), "--shard", "2/2", "--limit", "1", "--workers", "1",
                       "--no-progress"]) == 0
    shard = json.loads((out / "manifest.shard-2-of-2.json").read_text())
    assert [c["path"] for c in shard["clips"]] == [records[1].path] and shard["clips"][0]["resumed"]
    assert shard["shard"] == [2, 2] and shard["limit"] == 1
    assert "shard" not in _manifest(out)  # the whole run's manifest is untouched
    capsys.readouterr()
    with pytest.raises(SystemExit):
        batch_main([str(root), "-o", str(out), "--shard", "3/2"])
    assert "1 <= K <= N" in capsys.readouterr().err


def test_motion_set_manifests_of_the_paper():
    au, b15 = load_motion_set(MANIFESTS / "A-U.toml"), load_motion_set(MANIFESTS / "B1-B5.toml")
    assert [e.id for e in au.entries] == [chr(c) for c in range(ord("A"), ord("U") + 1)]
    assert [e.id for e in b15.entries] == [f"B{k}" for k in range(1, 6)]
    for entry in au.entries + b15.entries:
        assert not entry.path.startswith("/") and entry.path.split("/")[0] in (
            "ACCAD", "BMLmovi", "BMLrub", "CMU", "GRAB", "HDM05", "KIT", "WEIZMANN", "Eyes_Japan_Dataset")
    assert dict(zip([e.id for e in au.entries], [e.path for e in au.entries]))["O"] == "CMU/13/13_07"


def test_batch_runs_exactly_a_named_set(dataset, cfg, tmp_path, capsys):
    root, _ = dataset
    amass = tmp_path / "amass"
    (amass / "GRAB" / "s2").mkdir(parents=True)
    shutil.copy(root / GOOD[0], amass / "GRAB" / "s2" / "apple_eat_1_stageii.npz")
    shutil.copy(root / GOOD[0], amass / "GRAB" / "s2" / "not_in_the_set.npz")
    manifest = tmp_path / "set.toml"
    manifest.write_text(
        'name = "pair"\n[[motion]]\nid = "B"\npath = "GRAB/s2/apple_eat_1"\nframes = [0, 20]\n'
        '[[motion]]\nid = "X"\npath = "CMU/13/13_07"\n')
    out = tmp_path / "out"
    assert batch_main([str(amass), "-o", str(out), "--manifest", str(manifest), "--workers", "1", "--no-progress"]) == 0
    clips = _manifest(out)["clips"]
    assert [(c["label"], c["path"], c["status"]) for c in clips] == [
        ("B", "GRAB/s2/apple_eat_1_stageii.npz", "passed"), ("X", "CMU/13/13_07", "missing")]
    assert clips[0]["frames"] == 20 and "no input file" in clips[1]["reason"]
    assert "Total" in capsys.readouterr().out


@pytest.mark.parametrize("text, key", [
    ('name = "x"\n[[motion]]\nid = "A"\npath = "../A/b"\n', "path"),
    ('name = "x"\n[[motion]]\nid = "A"\npath = "A/b"\nframes = [5, 2]\n', "frames"),
    ('name = "x"\n[[motion]]\nid = "A"\npath = "A/b"\nspeed = 2\n', "unknown keys"),
    ('name = "x"\n[[motion]]\nid = "A"\npath = "A/b"\n[[motion]]\nid = "A"\npath = "A/c"\n', "unique"),
])
def test_bad_manifests_name_the_file_and_key(tmp_path, text, key):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ContractError, match=rf"bad.toml.*{key}"):
        load_motion_set(path)


def test_ray_backend_gives_the_same_manifest(first_run, dataset, cfg, tmp_path):
    pytest.importorskip("ray", reason="ray is not installed (optional extra r1opt[cluster])")
    out, records = first_run
    root, _ = dataset
    ray_records = run_batch(discover_clips(root, cfg.batch.exclude_suffixes), tmp_path, cfg, workers=2,
                            backend="ray", progress=False)
    strip = lambda rs: [(r.path, r.status, r.first_failure, r.reason, r.frames, r.outputs) for r in rs]  # noqa: E731
    assert strip(ray_records) == strip(records)
    assert _manifest(tmp_path)["backend"] == "ray"


def test_a_clip_killed_mid_way_is_redone(dataset, cfg, tmp_path, monkeypatch):
    root, _ = dataset
    clip = Clip(GOOD[0], root / GOOD[0])

    def killed(*args, **kwargs):
        raise KeyboardInterrupt  # like a SIGINT / kill between the raw and the reference

    monkeypatch.setattr(Pipeline, "plan", killed)
    with pytest.raises(KeyboardInterrupt):
        process_clip(ClipJob(clip, tmp_path, cfg))
    outputs = ClipOutputs.of(clip, tmp_path)
    assert outputs.raw.is_file() and not outputs.report.exists() and not outputs.reference.exists()
    assert not any(p.name.endswith(".tmp") for p in tmp_path.rglob("*"))
    monkeypatch.undo()
    record = process_clip(ClipJob(clip, tmp_path, cfg))
    assert not record.resumed and record.status == "passed" and outputs.report.is_file()


def die_on_crash_clips(job):
    """A worker function that kills its process for clips named ``crash*`` (as a segfault would)."""
    import os

    from r1opt.batch.worker import ClipRecord

    if job.clip.relpath.startswith("crash"):
        os._exit(1)
    return ClipRecord(job.clip.relpath, "d", "", "passed", None, None, "", 1, 0.0, False, {})


def missing_stage_modules(job):
    """A worker function recording which stage modules its process had not imported when the clip arrived."""
    import sys

    from r1opt.batch.worker import ClipRecord
    from r1opt.pipeline import STAGE_MODULES

    missing = [name for name in STAGE_MODULES if name not in sys.modules]
    return ClipRecord(job.clip.relpath, "d", "", "passed", None, None, ",".join(missing), 1, 0.0, False, {})


def test_local_workers_start_with_the_stage_modules_imported(cfg, tmp_path):
    """Forked from the fork server that imported them once (a wrong name in STAGE_MODULES is silently skipped by
    the server: it would show up here), not each importing them."""
    from r1opt.batch.runner import _local, worker_context

    if worker_context().get_start_method() != "forkserver":
        pytest.skip("no fork server on this platform: workers are spawned")
    jobs = [ClipJob(Clip(n, tmp_path / n), tmp_path, cfg) for n in ("a", "b", "c")]
    assert [record.reason for _, record in _local(jobs, 2, missing_stage_modules)] == ["", "", ""]


def test_clip_records_carry_the_worker_cpu_time(first_run):
    out, records = first_run
    processed = [c for c in _manifest(out)["clips"] if c["input_frames"] > 0]
    assert processed and all(0.0 < c["cpu_time_s"] for c in processed)


def test_largest_inputs_are_handed_out_first(cfg, tmp_path):
    from r1opt.batch.runner import _local

    sizes = {"a": 10, "b": 300, "c": 0, "d": 20}
    for name, size in sizes.items():
        (tmp_path / name).write_bytes(b"x" * size)
    jobs = [ClipJob(Clip(n, tmp_path / n), tmp_path, cfg) for n in sizes]
    finished = [k for k, _ in _local(jobs, 1, die_on_crash_clips)]  # one worker: clips finish in the order given
    assert [jobs[k].clip.relpath for k in finished] == ["b", "d", "a", "c"]


def test_a_dying_worker_loses_only_the_clips_in_flight(cfg, tmp_path):
    from r1opt.batch.runner import _local

    names = ["a", "b", "crash1", "c", "d", "e"]
    jobs = [ClipJob(Clip(n, tmp_path / n), tmp_path, cfg) for n in names]
    records = dict(_local(jobs, 1, die_on_crash_clips))
    assert sorted(records) == list(range(len(names)))
    statuses = [records[k].status for k in range(len(names))]
    assert statuses == ["passed", "passed", "failed", "passed", "passed", "passed"]
    assert records[2].first_failure == "worker" and "BrokenProcessPool" in records[2].reason


def test_a_rerun_that_fails_early_leaves_no_stale_outputs(dataset, cfg, tmp_path, monkeypatch):
    """A clip redone (--force) that now fails at planning keeps its new raw but not the old reference."""
    root, _ = dataset
    clip = Clip(GOOD[0], root / GOOD[0])
    assert process_clip(ClipJob(clip, tmp_path, cfg)).status == "passed"
    outputs = ClipOutputs.of(clip, tmp_path)
    assert outputs.reference.is_file()

    def broken(*args, **kwargs):
        raise ValueError("planner broke")

    monkeypatch.setattr(Pipeline, "plan", broken)
    record = process_clip(ClipJob(clip, tmp_path, cfg, force=True))
    assert record.status == "failed" and record.first_failure == "plan"
    assert outputs.raw.is_file() and not outputs.reference.exists()
    assert set(record.outputs) == {"raw", "report"}
