"""The root of every user-facing error: bad input files, bad configs, unusable data.

A command-line entry point catches :class:`R1optError` only (one line, exit status 2), so any other
exception is a programming bug and keeps its traceback. Messages name the file, the field or key,
and what was expected; :func:`one_line` bounds what a message quotes from the input.
"""

from __future__ import annotations

import functools
import sys
from collections.abc import Callable
from typing import Any

MAX_MESSAGE = 300  # characters of one error line


class R1optError(ValueError):
    """A user-facing error (bad file, bad config, infeasible input); its message is one line."""


def one_line(text: object, limit: int = MAX_MESSAGE) -> str:
    """``text`` on one line of at most ``limit`` characters (a quoted input is cut with ``…``)."""
    flat = " ".join(str(text).split())
    return flat if len(flat) <= limit else flat[: limit - 1] + "…"


class MissingFileError(R1optError, FileNotFoundError):
    """A file or folder the user named (on the command line or in the config) does not exist."""


class ModelError(R1optError):
    """A robot model file (URDF / MJCF) that lacks what r1opt needs; the message names the file and the part."""


def print_error(exc: BaseException) -> None:
    """``error: <message>`` on stderr, one line of at most :data:`MAX_MESSAGE` characters."""
    print(one_line(f"error: {exc}"), file=sys.stderr)


def command(main: Callable[..., int]) -> Callable[..., int]:
    """A CLI entry point that reports an :class:`R1optError` as one line on stderr and exits with status 2;
    any other exception is a bug and keeps its traceback."""
    @functools.wraps(main)
    def run(*args: Any, **kwargs: Any) -> int:
        try:
            return main(*args, **kwargs)
        except R1optError as exc:
            print_error(exc)
            return 2
    return run
