"""One entry point for every input format: dispatch, then resample and centre per ``[human]``."""

from __future__ import annotations

from pathlib import Path

from r1opt.config import Config
from r1opt.human.bvh import load_bvh
from r1opt.human.config import HumanConfig
from r1opt.human.errors import HumanInputError
from r1opt.human.human_file import load_human
from r1opt.human.motion import HumanMotion
from r1opt.human.npz import read_npz
from r1opt.human.preprocess import center_planar, resample
from r1opt.human.smplx import load_amass


def _read_resampled(path: Path, config: HumanConfig, body_model: str | Path | None, fps: float) -> HumanMotion:
    """The clip at ``fps``: ``.bvh`` -> BVH (FK only on the source frames resampling reads); ``.npz`` with a
    ``version`` key -> our human file; other ``.npz`` -> AMASS."""
    suffix = path.suffix.lower()
    if suffix == ".bvh":
        return load_bvh(path, config, fps)
    if suffix == ".npz":
        if "version" in read_npz(path, (), ("version",)):
            return resample(load_human(path), fps)
        return resample(load_amass(path, config, body_model), fps)
    raise HumanInputError(f"{path}: field '<file>': expected a .bvh, AMASS .npz or human .npz file, "
                          f"got suffix {suffix or '(none)'!r}")


def load_motion(path: str | Path, config: Config | HumanConfig, body_model: str | Path | None = None,
                fps: float | None = None, center: bool | None = None) -> HumanMotion:
    """Read any supported clip, resample it to ``fps`` (default ``[human] target_fps``) and, unless
    ``center`` (default ``[human] center``) is false, apply planar centering (paper §5.2)."""
    human = config.human if isinstance(config, Config) else config
    motion = _read_resampled(Path(path), human, body_model, fps or human.target_fps)
    return center_planar(motion) if (human.center if center is None else center) else motion
