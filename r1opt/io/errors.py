"""The error every file contract raises for a file that does not follow it, and the one wording of its checks."""

from r1opt.errors import R1optError


class ContractError(R1optError):
    """A file that does not follow its contract; the message names the file, the key and the expectation."""


def require(condition: bool, path: object, key: str, expected: str, got: object) -> None:
    """Raise :class:`ContractError` ``<path>: key '<key>': expected <expected>, got <got>`` unless ``condition``
    (every contract check of the raw, reference, GMR and mjlab files words its failure so)."""
    if not condition:
        raise ContractError(f"{path}: key '{key}': expected {expected}, got {got}")
