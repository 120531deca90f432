"""Human motion input (paper §5): every format becomes one :class:`HumanMotion` (``DESIGN.md``).

``load_motion(path, config, body_model=None)`` reads a ``.bvh`` (CMU / LAFAN1 / Mixamo naming), an AMASS
SMPL-X or SMPL-H stage-II ``.npz`` (with the user's body model) or our own human ``.npz``, then
resamples to ``[human] target_fps`` and applies planar centering.
"""

from r1opt.human.bvh import load_bvh
from r1opt.human.demo import make_demo_motion
from r1opt.human.errors import HumanInputError
from r1opt.human.human_file import HUMAN_VERSION, load_human, save_human
from r1opt.human.load import load_motion
from r1opt.human.motion import SMPLX_BODY_JOINTS, HumanMotion
from r1opt.human.preprocess import center_planar, resample
from r1opt.human.smplx import BODY_MODEL_ENV, load_amass, load_body_model

__all__ = [
    "HumanMotion", "SMPLX_BODY_JOINTS", "HumanInputError", "load_motion", "make_demo_motion", "save_human",
    "load_human", "HUMAN_VERSION", "resample", "center_planar", "load_bvh", "load_amass", "load_body_model",
    "BODY_MODEL_ENV",
]
