"""The ``[qp]`` section: the differential-IK QP layer (``r1opt.qp``)."""

from __future__ import annotations

from typing import Literal

from pydantic import Field, field_validator

from r1opt.section import Section

PROXSUITE = "proxsuite"
#: every qpsolvers backend r1opt can send its problems to (:mod:`r1opt.qp.backends` holds their options)
QPSOLVERS_BACKENDS: tuple[str, ...] = ("daqp", "quadprog", "osqp", "piqp", "clarabel", "highs", "proxqp")
#: every valid ``qp.backend`` name
BACKENDS: tuple[str, ...] = (PROXSUITE,) + QPSOLVERS_BACKENDS


class QPConfig(Section):
    """``[qp]``: the differential-IK QP layer (``r1opt.qp``): backend, mode, damping, stopping rule."""

    backend: str  # "proxsuite" (persistent dense workspaces) or a qpsolvers name: one of BACKENDS
    mode: Literal["weighted", "hierarchical"]
    damping: float = Field(ge=0.0)  # λ of λ‖Δq‖²
    error_damping: float = Field(ge=0.0)  # μ of the Levenberg–Marquardt term μ·(Σ w‖e‖²)·‖Δq‖²
    # relative rank cut (QR pivot) below which a higher level leaves a direction free
    hierarchy_tolerance: float = Field(gt=0.0, lt=1.0)
    limit_gain: float = Field(gt=0.0, le=1.0)  # ConfigurationLimit: fraction of the distance to a bound per step
    max_iterations: int = Field(ge=1)  # step-and-integrate iterations per solve_ik call
    convergence_tolerance: float = Field(ge=0.0)  # stop once no level's error improves by more than this
    # what "improves" means: "weighted" = sqrt(Σ w‖e‖²) (the QP objective), "task_norms" = Σ ‖e_i‖ (GMR's loop)
    progress_metric: Literal["weighted", "task_norms"]
    backtracking_steps: int = Field(ge=0)  # step halvings tried when a full step makes the error worse
    stall_factor: float = Field(ge=1.0)  # κ: a step better by no more than κ·δ is kept and ends the solve
    # weighted mode: rounds of the exact box active-set solve tried before the backend (0 = always the backend)
    box_active_set_changes: int = Field(ge=0)
    solver_eps: float = Field(gt=0.0)  # absolute accuracy asked of every QP backend
    solver_max_iter: int = Field(ge=1)  # iteration cap passed to the backends that have one

    @field_validator("backend")
    @classmethod
    def _known_backend(cls, value: str) -> str:
        if value not in BACKENDS:
            raise ValueError(f"unknown backend {value!r}; valid backends: {', '.join(BACKENDS)}")
        return value
