"""Dataset-scale generation (paper §10.4): discover or list clips, run retarget → plan → filter on each
(local process pool or Ray), resume finished clips, and summarise as the paper's Table filter_summary.

``python -m r1opt.batch INPUT_DIR -o OUT_DIR [--workers N] [--backend local|ray] [--manifest SET.toml]``.
"""

from r1opt._lazy import lazy_exports

_EXPORTS = {
    "clips": ["Clip", "ClipOutputs", "discover_clips"],
    "manifest": ["MotionEntry", "MotionSet", "load_motion_set", "resolve_entry"],
    "pipeline": ["run_batch"],
    "runner": ["run_jobs"],
    "summary": ["SummaryRow", "row_cells", "summarize", "to_csv", "to_markdown", "write_outputs"],
    "worker": ["ClipJob", "ClipRecord", "process_clip"],
}
__all__ = [name for names in _EXPORTS.values() for name in names]
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
