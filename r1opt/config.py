"""Typed configuration loaded from TOML (``configs/r1pro.toml``), validated on load.

Every section is a frozen pydantic model that forbids unknown fields, so a typo or a wrong type in
the file raises :class:`ConfigError` naming the file and the dotted field path. Relative paths in
the file are resolved against the file's own folder.
"""

from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

PROJECT_ROOT = Path(__file__).resolve().parents[1]
DEFAULT_CONFIG = PROJECT_ROOT / "configs" / "r1pro.toml"


class ConfigError(ValueError):
    """A configuration file that cannot be used; the message names the file and the field."""


class Section(BaseModel):
    """Base of every config section: immutable, strict types, no unknown fields."""

    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)


class RobotConfig(Section):
    """``[robot]``: the project's own R1 Pro model files."""

    urdf: Path
    mjcf: Path
    mesh_dir: Path | None = None  # official meshes (``<link>.STL``) for rendering, optional

    @field_validator("urdf", "mjcf", "mesh_dir", mode="before")
    @classmethod
    def _path_from_string(cls, value: Any) -> Any:
        return Path(value) if isinstance(value, str) else value


class QPConfig(Section):
    """``[qp]``: the differential-IK QP layer (``r1opt.qp``): backend, mode, damping, stopping rule."""

    backend: str  # "proxsuite" (persistent dense workspaces) or a qpsolvers name, see r1opt.qp.BACKENDS
    mode: Literal["weighted", "hierarchical"]
    damping: float = Field(ge=0.0)  # λ of λ‖Δq‖²
    error_damping: float = Field(ge=0.0)  # μ of the Levenberg–Marquardt term μ·(Σ w‖e‖²)·‖Δq‖²
    hierarchy_tolerance: float = Field(gt=0.0)  # how far a higher level's linearised rows may move (m or rad)
    limit_gain: float = Field(gt=0.0, le=1.0)  # ConfigurationLimit: fraction of the distance to a bound per step
    dt: float = Field(gt=0.0)  # step duration (s) that turns velocity limits into step bounds
    max_iterations: int = Field(ge=1)  # step-and-integrate iterations per solve_ik call
    convergence_tolerance: float = Field(ge=0.0)  # stop once no level's error improves by more than this
    solver_eps: float = Field(gt=0.0)  # absolute accuracy asked of every QP backend
    solver_max_iter: int = Field(ge=1)  # iteration cap passed to the backends that have one


class Config(Section):
    """The whole file: one field per section."""

    robot: RobotConfig
    qp: QPConfig


def _resolve_paths(section: BaseModel, base: Path) -> BaseModel:
    updates = {}
    for name, value in section:
        if isinstance(value, Path) and not value.is_absolute():
            updates[name] = (base / value).resolve()
        elif isinstance(value, BaseModel):
            updates[name] = _resolve_paths(value, base)
    return section.model_copy(update=updates)


def _describe(err: dict) -> str:
    field = ".".join(str(p) for p in err["loc"])
    if err["type"] == "extra_forbidden":
        return f"unknown field '{field}'"
    if err["type"] == "missing":
        return f"missing field '{field}'"
    return f"field '{field}': {err['msg']} (got {err.get('input')!r})"


def parse_config(data: dict, source: str | Path) -> Config:
    """Validate a parsed TOML mapping; ``source`` names the file in error messages."""
    try:
        config = Config.model_validate(data)
    except ValidationError as exc:
        problems = "; ".join(_describe(e) for e in exc.errors())
        raise ConfigError(f"{source}: {problems}") from None
    return _resolve_paths(config, Path(source).resolve().parent)


def load_config(path: str | Path | None = None) -> Config:
    """Read and validate a config file (default ``configs/r1pro.toml`` of this checkout)."""
    path = Path(path) if path is not None else DEFAULT_CONFIG
    try:
        data = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise ConfigError(f"{path}: config file not found") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: not valid TOML: {exc}") from None
    return parse_config(data, path)


def _portable(value: Any) -> Any:
    """Paths inside this checkout relative to it, so a config hashes the same in every clone."""
    if isinstance(value, dict):
        return {k: _portable(v) for k, v in value.items()}
    if isinstance(value, Path) and value.is_relative_to(PROJECT_ROOT):
        return str(value.relative_to(PROJECT_ROOT))
    return str(value) if isinstance(value, Path) else value


def config_hash(config: Config) -> str:
    """Short SHA-256 of the validated config, recorded in every output's ``meta``."""
    text = json.dumps(_portable(config.model_dump()), sort_keys=True, default=list)
    return hashlib.sha256(text.encode()).hexdigest()[:16]
