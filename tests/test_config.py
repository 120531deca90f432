"""Config loading: typed sections, errors that name the file and the field."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
import tomli_w
import tomllib

from r1opt.config import DEFAULT_CONFIG, ConfigError, config_hash, load_config, stage_hash


def _write_variant(tmp_path: Path, edit) -> Path:
    """The default config with one edit applied (relative paths then point nowhere; only validation runs)."""
    data = tomllib.loads(DEFAULT_CONFIG.read_text())
    edit(data)
    path = tmp_path / "bad.toml"
    path.write_text(tomli_w.dumps(data))
    return path


def test_default_config_loads_with_resolved_paths(cfg):
    assert cfg.robot.urdf.is_absolute() and cfg.robot.urdf.is_file()
    assert cfg.robot.mjcf.is_file()


def test_unknown_field_names_field_and_file(tmp_path):
    path = _write_variant(tmp_path, lambda d: d["robot"].update(urdff="x.urdf"))
    with pytest.raises(ConfigError, match=r"bad\.toml.*unknown field 'robot\.urdff'"):
        load_config(path)


def test_ill_typed_field_names_field_and_file(tmp_path):
    path = _write_variant(tmp_path, lambda d: d["robot"].update(urdf=3))
    with pytest.raises(ConfigError, match=r"bad\.toml.*field 'robot\.urdf'"):
        load_config(path)


def test_missing_section_is_named(tmp_path):
    path = _write_variant(tmp_path, lambda d: d.pop("robot"))
    with pytest.raises(ConfigError, match=r"missing field 'robot'"):
        load_config(path)


def test_unreadable_files(tmp_path):
    with pytest.raises(ConfigError, match="not found"):
        load_config(tmp_path / "absent.toml")
    broken = tmp_path / "broken.toml"
    broken.write_text("[robot\nurdf = ")
    with pytest.raises(ConfigError, match=r"broken\.toml: not valid TOML"):
        load_config(broken)


def test_config_hash_is_portable_and_sensitive(tmp_path, cfg):
    assert config_hash(cfg) == config_hash(load_config())
    changed = cfg.override("robot.mesh_dir", tmp_path)
    assert config_hash(changed) != config_hash(cfg)


@pytest.mark.parametrize("fields, message", [
    ({"mode": "bogus"}, r"config override: field 'mode': Input should be 'weighted' or 'hierarchical'"),
    ({"damping": -1.0}, r"field 'damping': Input should be greater than or equal to 0"),
    ({"dampng": 1.0}, r"unknown field 'dampng'"),
    ({"max_iterations": "3"}, r"field 'max_iterations'"),  # strict: no string-to-int coercion
])
def test_bad_override_is_refused_naming_the_field(cfg, fields, message):
    with pytest.raises(ConfigError, match=message):
        cfg.qp.replace(**fields)


def test_dotted_override_revalidates_the_whole_section(cfg):
    changed = cfg.override("planner.mpc.horizon", 30)
    assert changed.planner.mpc.horizon == 30 and cfg.planner.mpc.horizon != 30  # the original is untouched
    assert changed.planner.mpc.solver == cfg.planner.mpc.solver
    with pytest.raises(ConfigError, match=r"replan_every .* must not exceed the horizon"):  # a cross-field rule
        cfg.override("planner.mpc.replan_every", cfg.planner.mpc.horizon + 1)
    with pytest.raises(ConfigError, match=r"unknown section 'plannr'"):
        cfg.override("plannr.kind", "mpc")
    with pytest.raises(ConfigError, match=r"field 'planner.mpc.horzon'"):  # the dotted path of the bad field
        cfg.override("planner.mpc.horzon", 30)


def test_load_config_imports_no_numerical_library():
    code = ("import sys; from r1opt.config import load_config; load_config(); "
            "print(' '.join(m for m in ('pinocchio', 'numba', 'scipy', 'mujoco', 'torch', 'casadi', 'proxsuite') "
            "if m in sys.modules))")
    loaded = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                            cwd=Path(__file__).resolve().parents[1]).stdout.split()
    assert loaded == []


def test_stage_hashes_follow_only_the_sections_a_stage_reads(cfg):
    stages = ("retarget", "plan", "filter", "batch", "track")
    before = {stage: stage_hash(cfg, stage) for stage in stages}
    assert len(set(before.values())) == len(stages)
    changed = {
        "view.width": (320, set()),
        "eval.torso_links": (["base_link"], set()),
        "track.num_envs": (2, {"track"}),
        "batch.min_frames": (11, {"batch"}),
        "feasibility.rollout.max_tilt_deg": (20.0, {"filter", "batch", "track"}),
        "planner.kind": ("mpc", {"plan", "filter", "batch"}),
        "qp.damping": (0.25, {"retarget", "plan", "filter", "batch"}),
    }
    for path, (value, expected) in changed.items():
        after = cfg.override(path, value)
        assert {s for s in stages if stage_hash(after, s) != before[s]} == expected, path
