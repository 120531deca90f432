"""Typed configuration loaded from TOML (``configs/r1pro.toml``, the one file users edit), validated on load.

Each stage owns its section in its own module (``r1opt/<stage>/config.py``: defaults, documented fields and
units); :class:`Config` is the whole file, one field per section. Every section is a frozen pydantic model
(:class:`~r1opt.section.Section`) that forbids unknown fields, so a typo or a wrong type in the file raises
:class:`ConfigError` naming the file and the dotted field path; changed copies come from
``section.replace(**fields)`` / ``config.override("qp.mode", value)``, validated the same way. Relative paths
in the file are resolved against the file's own folder. Importing this module loads no numerical library.
"""

from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ValidationError

from r1opt.batch.config import BatchConfig
from r1opt.eval.config import EvalConfig
from r1opt.feasibility.config import FeasibilityConfig, FeasibilityLayer, RolloutConfig
from r1opt.human.config import HumanConfig
from r1opt.kinematics.config import RobotConfig
from r1opt.planner.config import DecoderConfig, MpcConfig, PlannerConfig, TimeScalingConfig
from r1opt.qp.config import QPConfig
from r1opt.retarget.config import PostureConfig, RetargetConfig, SquatConfig, TaskConfig, YawSafeguardConfig
from r1opt.section import ConfigError, Section, describe
from r1opt.track.config import PPOConfig, TrackConfig, TrackRewardConfig
from r1opt.view.config import ViewConfig

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

PROJECT_ROOT = Path(__file__).resolve().parents[1]
DEFAULT_CONFIG = PROJECT_ROOT / "configs" / "r1pro.toml"

__all__ = [
    "PROJECT_ROOT", "DEFAULT_CONFIG", "STAGE_SECTIONS", "Config", "ConfigError", "Section", "config_hash",
    "load_config", "parse_config", "read_toml", "stage_hash",
    # the sections, re-exported for callers of the single-module layout; new code imports them from their stage
    "BatchConfig", "DecoderConfig", "EvalConfig", "FeasibilityConfig", "FeasibilityLayer", "HumanConfig",
    "MpcConfig", "PPOConfig", "PlannerConfig", "PostureConfig", "QPConfig", "RetargetConfig", "RobotConfig",
    "RolloutConfig", "SquatConfig", "TaskConfig", "TimeScalingConfig", "TrackConfig", "TrackRewardConfig",
    "ViewConfig", "YawSafeguardConfig",
]


class Config(Section):
    """The whole file: one field per section."""

    robot: RobotConfig
    qp: QPConfig
    human: HumanConfig
    planner: PlannerConfig
    retarget: RetargetConfig
    eval: EvalConfig
    feasibility: FeasibilityConfig
    batch: BatchConfig
    view: ViewConfig
    track: TrackConfig


def _resolve_paths(section: Section, base: Path) -> Section:
    updates: dict[str, Any] = {}
    for name, value in section:
        if isinstance(value, Path) and not value.is_absolute():
            updates[name] = (base / value).resolve()
        elif isinstance(value, Section):
            resolved = _resolve_paths(value, base)
            if resolved is not value:
                updates[name] = resolved
    return section.replace(**updates) if updates else section


def parse_config(data: dict, source: str | Path) -> Config:
    """Validate a parsed TOML mapping; ``source`` names the file in error messages."""
    try:
        config = Config.model_validate(data)
    except ValidationError as exc:
        raise ConfigError(f"{source}: {describe(exc)}") from None
    return _resolve_paths(config, Path(source).resolve().parent)


def read_toml(path: Path, what: str, error: type[ValueError]) -> dict:
    """Parse a TOML file; a missing or malformed file raises ``error`` naming the file (``what`` says which kind)."""
    try:
        return tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise error(f"{path}: {what} not found") from None
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{path}: not valid TOML: {exc}") from None


def load_config(path: str | Path | None = None) -> Config:
    """Read and validate a config file (default ``configs/r1pro.toml`` of this checkout)."""
    path = Path(path) if path is not None else DEFAULT_CONFIG
    return parse_config(read_toml(path, "config file", ConfigError), path)


def _portable(value: Any) -> Any:
    """Paths inside this checkout relative to it, so a config hashes the same in every clone."""
    if isinstance(value, dict):
        return {k: _portable(v) for k, v in value.items()}
    if isinstance(value, Path) and value.is_relative_to(PROJECT_ROOT):
        return str(value.relative_to(PROJECT_ROOT))
    return str(value) if isinstance(value, Path) else value


def _digest(data: dict) -> str:
    text = json.dumps(_portable(data), sort_keys=True, default=list)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def config_hash(config: BaseModel) -> str:
    """Short SHA-256 of the whole validated config (or one section): a batch run's provenance."""
    return _digest(config.model_dump())


_RETARGET = ("robot", "human", "qp", "retarget")
#: the sections each stage's output depends on: its own and its upstream stages' (data flows one way). A
#: stage's hash changes only with these, so editing ``[view]``, ``[eval]`` or ``[track]`` redoes no batch clip.
STAGE_SECTIONS: dict[str, tuple[str, ...]] = {
    "retarget": _RETARGET,
    "plan": (*_RETARGET, "planner"),
    "filter": (*_RETARGET, "planner", "feasibility"),
    "batch": (*_RETARGET, "planner", "feasibility", "batch"),  # [batch] sets the length limits of a clip's report
    "track": ("robot", "feasibility", "track"),  # a fall is [feasibility.rollout]'s; the reference is an input
}


def stage_hash(config: Config, stage: str) -> str:
    """Short SHA-256 of the sections ``stage`` reads (:data:`STAGE_SECTIONS`), recorded in its outputs' ``meta``."""
    if stage not in STAGE_SECTIONS:
        raise KeyError(f"stage_hash: unknown stage {stage!r}; stages: {', '.join(STAGE_SECTIONS)}")
    return _digest({name: getattr(config, name).model_dump() for name in STAGE_SECTIONS[stage]})
