"""Dataset-scale generation (paper §10.4): discover or list clips, run retarget → plan → filter on each
(local process pool or Ray), resume finished clips, and summarise as the paper's Table filter_summary.

``python -m r1opt.batch INPUT_DIR -o OUT_DIR [--workers N] [--backend local|ray] [--manifest SET.toml]``.
"""

from r1opt.batch.clips import Clip, ClipOutputs, discover_clips
from r1opt.batch.manifest import MotionEntry, MotionSet, load_motion_set, resolve_entry
from r1opt.batch.pipeline import run_batch
from r1opt.batch.runner import run_jobs
from r1opt.batch.summary import SummaryRow, row_cells, summarize, to_csv, to_markdown, write_outputs
from r1opt.batch.worker import ClipJob, ClipRecord, process_clip

__all__ = [
    "Clip", "ClipOutputs", "discover_clips", "MotionEntry", "MotionSet", "load_motion_set", "resolve_entry",
    "run_jobs", "SummaryRow", "row_cells", "summarize", "to_csv", "to_markdown", "write_outputs", "ClipJob", "ClipRecord",
    "process_clip", "run_batch",
]
