"""Reading ``.npz`` archives without unpickling, and what numpy raises on a damaged one."""

from __future__ import annotations

import tokenize
import zipfile
import zlib
from pathlib import Path

import numpy as np

#: what numpy raises on a missing, truncated or corrupt archive or member (a corrupt ``.npy`` header reaches its
#: literal parser and the tokenizer: SyntaxError, tokenize.TokenError), an object array, or a missing key
NPZ_READ_ERRORS = (OSError, EOFError, ValueError, zipfile.BadZipFile, zlib.error, KeyError, SyntaxError,
                   tokenize.TokenError)


def open_npz(path: Path) -> np.lib.npyio.NpzFile:
    """``np.load(path, allow_pickle=False)``, which must be an archive: a bare ``.npy`` raises ValueError."""
    archive = np.load(path, allow_pickle=False)
    if not isinstance(archive, np.lib.npyio.NpzFile):
        raise ValueError(f"an .npy array ({type(archive).__name__}), not an .npz archive")
    return archive
