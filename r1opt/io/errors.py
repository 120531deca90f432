"""The error every file contract raises for a file that does not follow it."""

from r1opt.errors import R1optError


class ContractError(R1optError):
    """A file that does not follow its contract; the message names the file, the key and the expectation."""
