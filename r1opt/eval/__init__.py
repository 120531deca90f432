"""Retargeting metrics (paper §10.2), their tables and plots."""

from r1opt.eval.metrics import METRICS, LinkTrajectories, MetricSummary, link_trajectories, macro_average, motion_metrics

__all__ = ["METRICS", "LinkTrajectories", "MetricSummary", "link_trajectories", "macro_average", "motion_metrics"]
