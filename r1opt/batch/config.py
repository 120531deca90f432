"""The ``[batch]`` section: dataset-scale generation (``python -m r1opt.batch``)."""

from __future__ import annotations

from pydantic import Field, model_validator

from r1opt.section import Section


class BatchConfig(Section):
    """``[batch]``: dataset-scale generation (``python -m r1opt.batch``, paper §10.4)."""

    workers: int = Field(ge=1)  # default process count (``--workers``)
    min_frames: int = Field(ge=1)  # clips shorter than this (at [human] target_fps) are skipped ("length limit")
    max_frames: int = Field(ge=1)  # ... and longer than this
    exclude_suffixes: list[str]  # file-name endings that are not motions (AMASS ``_stagei.npz`` shape files)
    # endings tried, in order, for a manifest path given without one (AMASS stage-II, AMASS, BVH, human npz)
    manifest_suffixes: list[str] = Field(min_length=1)

    @model_validator(mode="after")
    def _frame_range(self) -> "BatchConfig":
        if self.max_frames < self.min_frames:
            raise ValueError(f"max_frames ({self.max_frames}) must be >= min_frames ({self.min_frames})")
        return self
