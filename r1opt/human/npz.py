"""Reading ``.npz`` inputs safely: ``allow_pickle=False``, only the keys asked for, one clear error."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from r1opt.human.errors import HumanInputError, require
from r1opt.io.npz import NPZ_READ_ERRORS


def read_npz(path: Path, required: tuple[str, ...], optional: tuple[str, ...] = ()) -> dict[str, np.ndarray]:
    """The ``required`` (and present ``optional``) arrays of an ``.npz``, nothing else, never unpickled.

    A missing file, a non-archive, a truncated or corrupt member, an object (pickled) array or a
    missing required key raises :class:`HumanInputError` naming the file and the key.
    """
    try:
        archive = np.load(path, allow_pickle=False)
        require(isinstance(archive, np.lib.npyio.NpzFile), path, "<file>", "an .npz archive", "an .npy array")
        with archive:
            for key in required:
                require(key in archive.files, path, key, "present", "missing")
            return {key: archive[key] for key in required + optional if key in archive.files}
    except HumanInputError:
        raise
    except FileNotFoundError:
        raise HumanInputError(f"{path}: field '<file>': expected an existing file, got no such file") from None
    except NPZ_READ_ERRORS as exc:
        raise HumanInputError(f"{path}: field '<file>': expected a readable .npz archive, got {exc!r}") from None
