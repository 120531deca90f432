"""What every screening layer returns (paper §8): frame counts, failure indices, a reason, the decision."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np


@dataclass(frozen=True)
class LayerResult:
    """One layer's verdict on one reference.

    ``passed`` is the layer's sequence-level decision: ``failed_frames ≤ tolerance · (passed + failed)``
    (``[feasibility] failure_tolerance``). ``reason`` is human-readable and names the first failing frame
    and the worst value; ``metrics`` holds the layer's numbers (worst margin, depth, …).
    """

    name: str
    passed_frames: int
    failed_frames: int
    failure_indices: tuple[int, ...]
    reason: str
    passed: bool
    metrics: dict = field(default_factory=dict)

    @classmethod
    def from_mask(cls, name: str, failed: np.ndarray, tolerance: float, reason: str,
                  metrics: dict | None = None) -> "LayerResult":
        """Result of a per-frame failure mask (T,); ``reason`` explains a failure (ignored when none failed)."""
        indices = tuple(int(i) for i in np.flatnonzero(failed))
        total = len(failed)
        passed = len(indices) <= tolerance * total
        if not indices:
            text = f"{name}: all {total} frames pass"
        else:
            text = (f"{name}: {len(indices)}/{total} frames fail (first {indices[0]}); {reason}"
                    + ("" if passed else f"; more than the tolerated {tolerance:.1%}"))
        return cls(name, total - len(indices), len(indices), indices, text, passed, metrics or {})

    def to_dict(self) -> dict:
        return {**asdict(self), "failure_indices": list(self.failure_indices),
                "status": "passed" if self.passed else "failed"}
