"""Human motion input (paper §5): every format becomes one :class:`HumanMotion` (``DESIGN.md``).

``load_motion(path, config, body_model=None)`` reads a ``.bvh`` (CMU / LAFAN1 / Mixamo naming), an AMASS
SMPL-X or SMPL-H stage-II ``.npz`` (with the user's body model) or our own human ``.npz``, then
resamples to ``[human] target_fps`` and applies planar centering.
"""

from r1opt._lazy import lazy_exports

_EXPORTS = {
    "bvh": ["load_bvh"],
    "demo": ["make_demo_motion"],
    "errors": ["HumanInputError"],
    "human_file": ["HUMAN_VERSION", "load_human", "save_human"],
    "load": ["load_motion"],
    "motion": ["SMPLX_BODY_JOINTS", "HumanMotion"],
    "preprocess": ["center_planar", "resample"],
    "smplx": ["BODY_MODEL_ENV", "load_amass", "load_body_model"],
}
__all__ = [name for names in _EXPORTS.values() for name in names]
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
