"""Body-model files as users hold them: one ``.npz`` or official ``.pkl``, or a folder picked by gender.

A file is read for the arrays the FK needs only: ``.npz`` with ``allow_pickle=False``; ``.pkl`` (SMPL-X's
``SMPLX_NEUTRAL.pkl``, the smplx package's SMPL-H ``SMPLH_MALE.pkl``; Python 2 pickles) through the restricted
unpickler admitting numpy arrays and scipy sparse matrices only (``J_regressor`` is a CSC matrix there and is
made dense). Chumpy objects (the original SMPL / MANO ``.pkl``) are refused with a message saying how to convert.

A folder is searched for the clip's model kind (``SMPLX`` / ``SMPLH``) and gender (neutral, male, female), in
the layouts the official releases and the smplx package use, ``.npz`` before ``.pkl``::

    DIR/SMPLX_NEUTRAL.npz   DIR/smplx/SMPLX_NEUTRAL.pkl   DIR/smplh/male/model.npz   DIR/male/model.npz
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy import sparse

from r1opt.human.errors import HumanInputError, require
from r1opt.human.npz import read_npz
from r1opt.io.pickles import UnsafePickleError, safe_loads

GENDERS = ("neutral", "male", "female")
#: model kind by its joint count
KIND_OF_JOINTS = {55: "SMPL-X", 52: "SMPL-H"}


def gender_of(raw: str, clip: Path) -> str:
    """A clip's ``gender`` field as one of :data:`GENDERS` (``unknown`` / absent → neutral)."""
    gender = raw.strip().lower()
    gender = "neutral" if gender in ("", "unknown") else gender
    require(gender in GENDERS, clip, "gender", f"one of {GENDERS}", repr(raw))
    return gender


def candidates(folder: Path, kind: str, gender: str) -> list[Path]:
    """Where a folder may hold the ``kind`` (SMPL-X / SMPL-H) model of ``gender``, in search order."""
    tag = kind.replace("-", "")  # SMPLX / SMPLH
    stem = f"{tag}_{gender.upper()}"
    return [folder / sub / f"{stem}.{ext}" for ext in ("npz", "pkl") for sub in ("", tag.lower())] + [
        folder / tag.lower() / gender / "model.npz", folder / gender / "model.npz"]


def pick_body_model(folder: Path, kind: str, gender: str, clip: Path) -> Path:
    """The first of :func:`candidates` that exists, else an error naming every path looked for."""
    found = next((path for path in candidates(folder, kind, gender) if path.is_file()), None)
    if found is None:
        looked = ", ".join(str(p.relative_to(folder)) for p in candidates(folder, kind, gender))
        raise HumanInputError(f"{folder}: field '--body-model': expected the {kind} {gender} body model for {clip} "
                              f"(gender '{gender}'), got none of: {looked}")
    return found


def _read_pickle(path: Path, keys: tuple[str, ...]) -> dict[str, np.ndarray]:
    try:
        data = safe_loads(path.read_bytes(), sparse=True, encoding="latin1")
    except FileNotFoundError:
        raise HumanInputError(f"{path}: field '<file>': expected an existing file, got no such file") from None
    except UnsafePickleError as exc:
        raise HumanInputError(f"{path}: field '<file>': expected numpy arrays and scipy sparse matrices only, "
                              f"got {exc}") from None
    except Exception as exc:  # any unpickling failure: a damaged or foreign file
        raise HumanInputError(f"{path}: field '<file>': expected a readable body-model pickle, got {exc!r}") from None
    require(isinstance(data, dict), path, "<file>", "a pickled dict of arrays", type(data).__name__)
    out = {}
    for key in keys:
        require(key in data, path, key, "present", "missing")
        value = data[key]
        out[key] = value.toarray() if sparse.issparse(value) else np.asarray(value)
        require(out[key].dtype.kind != "O", path, key, "a numeric array", f"{type(value).__name__}")
    return out


def read_body_model(path: Path, keys: tuple[str, ...]) -> dict[str, np.ndarray]:
    """The ``keys`` arrays of a body-model ``.npz`` or ``.pkl`` (dense)."""
    if path.suffix.lower() == ".pkl":
        return _read_pickle(path, keys)
    return read_npz(path, keys)
