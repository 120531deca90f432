"""Versioned file contracts and atomic writes."""

from r1opt.io.atomic import atomic_write_bytes, atomic_writer, code_version

__all__ = ["atomic_write_bytes", "atomic_writer", "code_version"]
