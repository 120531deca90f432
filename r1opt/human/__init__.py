"""Human motion input (paper §5): every format becomes one :class:`HumanMotion` (``DESIGN.md``)."""

from r1opt.human.demo import make_demo_motion
from r1opt.human.errors import HumanInputError
from r1opt.human.human_file import HUMAN_VERSION, load_human, save_human
from r1opt.human.motion import SMPLX_BODY_JOINTS, HumanMotion
from r1opt.human.preprocess import center_planar, resample

__all__ = [
    "HumanMotion", "SMPLX_BODY_JOINTS", "HumanInputError", "make_demo_motion", "save_human", "load_human",
    "HUMAN_VERSION", "resample", "center_planar",
]
