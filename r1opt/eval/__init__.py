"""Retargeting metrics (paper §10.2), their tables and plots."""

from r1opt._lazy import lazy_exports

_EXPORTS = {
    "metrics": ["METRICS", "LinkTrajectories", "MetricSummary", "link_trajectories", "macro_average", "motion_metrics"],
}
__all__ = [name for names in _EXPORTS.values() for name in names]
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
