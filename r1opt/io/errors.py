"""The error every file contract raises for a file that does not follow it."""


class ContractError(ValueError):
    """A file that does not follow its contract; the message names the file, the key and the expectation."""
