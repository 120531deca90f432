"""The ``[eval]`` section: link groups of the retargeting metrics (paper §10.2)."""

from __future__ import annotations

from pydantic import Field, model_validator

from r1opt.section import Section


class EvalConfig(Section):
    """``[eval]``: the link groups of the paper's metrics table (§10.2, Table gmr_baseline)."""

    torso_links: list[str] = Field(min_length=1)  # ground-referenced torso error, averaged over these
    shoulder_links: list[str] = Field(min_length=1)  # left, right
    elbow_links: list[str] = Field(min_length=1)  # same sides and order as shoulder_links
    wrist_links: list[str] = Field(min_length=1)

    @model_validator(mode="after")
    def _sides(self) -> "EvalConfig":
        if not len(self.shoulder_links) == len(self.elbow_links) == len(self.wrist_links):
            raise ValueError("shoulder_links, elbow_links and wrist_links must list the same sides")
        return self
