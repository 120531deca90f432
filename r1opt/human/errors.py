"""The one error every human-input loader raises for bad input."""

from __future__ import annotations

from pathlib import Path

from r1opt.io import ContractError


class HumanInputError(ContractError):
    """A human motion file that cannot be used; the message names the file, the field and the expectation."""


def require(condition: bool, path: str | Path, field: str, expected: str, got: object) -> None:
    """Raise :class:`HumanInputError` ``"<path>: field '<field>': expected <expected>, got <got>"`` unless ``condition``."""
    if not condition:
        raise HumanInputError(f"{path}: field '{field}': expected {expected}, got {got}")
