"""The feasibility report contract (JSON, one per screened clip), written by ``r1opt.filter`` and ``r1opt.batch``.

Keys: ``contract`` (``"r1opt.feasibility/1"``); ``status`` — ``passed`` (every layer within tolerance),
``rejected`` (a layer failed; ``first_failure`` names it) or ``failed`` (never screened: unreadable input,
QP/planner error, length limit; ``first_failure`` names the stage); ``reason`` (human-readable);
``num_frames``, ``fps``; ``layers`` (per layer: name, status passed/failed/skipped, passed and failed frame
counts, failure indices, reason, metrics); ``support_scale`` (the safety margin), ``failure_tolerance``,
``code_version``, ``config_hash``, ``processing_time_s`` (the screening; from ``r1opt.batch``, the whole clip from
loading to report); ``source`` (dataset, subject, action, path);
``batch`` (the batch runner's record of the input file and outputs, empty from ``r1opt.filter``).
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Literal

from r1opt.io.atomic import atomic_write_bytes
from r1opt.io.errors import ContractError, require
from r1opt.io.reference import json_value

REPORT_VERSION = "r1opt.feasibility/1"
ReportStatus = Literal["passed", "rejected", "failed"]
_STATUSES = ("passed", "rejected", "failed")


@dataclass(frozen=True)
class FeasibilityReport:
    """A clip's screening verdict (see the module docstring for every field)."""

    status: ReportStatus
    first_failure: str | None
    reason: str
    num_frames: int
    fps: float
    layers: list[dict]
    support_scale: float
    failure_tolerance: float
    code_version: str
    config_hash: str
    processing_time_s: float
    source: dict = field(default_factory=dict)
    batch: dict = field(default_factory=dict)

    @property
    def passed(self) -> bool:
        return self.status == "passed"

    def to_json(self) -> str:
        return json.dumps({"contract": REPORT_VERSION, **asdict(self)}, indent=1, sort_keys=True, default=json_value)


def save_report(path: str | Path, report: FeasibilityReport) -> None:
    """Write the report atomically as JSON."""
    atomic_write_bytes(path, report.to_json().encode())


def load_report(path: str | Path) -> FeasibilityReport:
    """Read and check a report: the contract tag, a known status and every field."""
    path = Path(path)
    try:
        data = json.loads(path.read_text())
    except FileNotFoundError:
        raise ContractError(f"{path}: file not found") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ContractError(f"{path}: not a readable JSON report ({exc})") from None
    tag = data.pop("contract", None) if isinstance(data, dict) else f"a JSON {type(data).__name__}"
    require(tag == REPORT_VERSION, path, "contract", repr(REPORT_VERSION), repr(tag))
    require(data.get("status") in _STATUSES, path, "status", f"one of {_STATUSES}", repr(data.get("status")))
    try:
        return FeasibilityReport(**data)
    except TypeError as exc:
        raise ContractError(f"{path}: keys: expected the fields of FeasibilityReport ({exc})") from None
