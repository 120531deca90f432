"""The root of every user-facing error: bad input files, bad configs, unusable data.

A command-line entry point catches :class:`R1optError` only (one line, exit status 2), so any other
exception is a programming bug and keeps its traceback. Messages name the file, the field or key,
and what was expected; :func:`one_line` bounds what a message quotes from the input.
"""

from __future__ import annotations

MAX_MESSAGE = 300  # characters of one error line


class R1optError(ValueError):
    """A user-facing error (bad file, bad config, infeasible input); its message is one line."""


def one_line(text: object, limit: int = MAX_MESSAGE) -> str:
    """``text`` on one line of at most ``limit`` characters (a quoted input is cut with ``…``)."""
    flat = " ".join(str(text).split())
    return flat if len(flat) <= limit else flat[: limit - 1] + "…"
