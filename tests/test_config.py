"""Config loading: typed sections, errors that name the file and the field."""

from __future__ import annotations

import tomllib
from pathlib import Path

import pytest
import tomli_w

from r1opt.config import DEFAULT_CONFIG, ConfigError, config_hash, load_config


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
    changed = cfg.model_copy(update={"robot": cfg.robot.model_copy(update={"mesh_dir": tmp_path})})
    assert config_hash(changed) != config_hash(cfg)
