"""The one error every human-input loader raises for bad input."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from r1opt.errors import one_line
from r1opt.io import ContractError


class HumanInputError(ContractError):
    """A human motion file that cannot be used; the message names the file, the field and the expectation."""


def require(condition: bool, path: str | Path, field: str, expected: str, got: object) -> None:
    """Unless ``condition``: raise :class:`HumanInputError` ``"<path>: field '<field>': expected …, got …"`` (the
    field and what was got, both read from the file, cut to 80 characters: the message stays one short line)."""
    if not condition:
        raise HumanInputError(f"{path}: field '{one_line(field, 80)}': expected {expected}, got {one_line(got, 80)}")


#: frame rates (Hz) a motion file may declare: beyond them a file is corrupt, not a capture
FRAME_RATE_RANGE = (0.1, 10000.0)


def require_frame_rate(value: object, path: str | Path, field: str) -> float:
    """``value`` as a float frame rate (Hz) inside :data:`FRAME_RATE_RANGE`, else :class:`HumanInputError`."""
    low, high = FRAME_RATE_RANGE
    arr = np.asarray(value)
    ok = arr.shape == () and arr.dtype.kind in "fiu" and bool(np.isfinite(arr)) and low <= float(arr) <= high
    require(ok, path, field, f"a frame rate in [{low}, {high}] Hz", repr(value))
    return float(arr)
