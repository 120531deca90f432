"""QP backends: one call ``solve(problem, slot) -> QPSolution`` on the dense problem of :mod:`r1opt.qp.problem`.

* ``proxsuite``: ProxSuite's dense ProxQP with one workspace per ``(slot, n, n_in)`` kept alive for the
  life of the backend and warm-started from its previous result (``slot`` names the hierarchy level,
  so each level warm-starts from its own last solution, frame after frame); a workspace whose solve
  failed is dropped, so a failure never poisons the next warm start;
* every qpsolvers backend (:data:`QPSOLVERS_BACKENDS`) on the same matrices, ``l ≤ C x ≤ u`` sent as
  ``G = [C; −C]``, ``h = [u; −l]`` (infinite sides dropped).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Protocol

import numpy as np
import scipy.sparse as sp
from proxsuite import proxqp

from r1opt.qp.config import BACKENDS, PROXSUITE, QPSOLVERS_BACKENDS, QPConfig
from r1opt.qp.problem import QPProblem
from r1opt.section import ConfigError

__all__ = ["BACKENDS", "QPSOLVERS_BACKENDS", "ProxsuiteBackend", "QPBackend", "QPSolution", "QpsolversBackend",
           "make_backend"]
#: the options that ask each qpsolvers backend (:data:`QPSOLVERS_BACKENDS`) for accuracy ``eps``
_ACCURACY_OPTIONS: dict[str, Callable[[float, int], dict]] = {
    "daqp": lambda eps, iters: {"primal_tol": eps, "dual_tol": eps, "iter_limit": iters},
    "quadprog": lambda eps, iters: {},
    "osqp": lambda eps, iters: {"eps_abs": eps, "eps_rel": 0.0, "max_iter": iters, "polishing": True},
    "piqp": lambda eps, iters: {"eps_abs": eps, "eps_rel": 0.0, "max_iter": iters},
    "clarabel": lambda eps, iters: {"tol_gap_abs": eps, "tol_gap_rel": eps, "tol_feas": eps, "max_iter": iters},
    "highs": lambda eps, iters: {"primal_feasibility_tolerance": eps, "dual_feasibility_tolerance": eps},
    # proxqp sees l ≤ Cx ≤ u as [C; −C] x ≤ [u; −l] through qpsolvers and can then flag a feasible
    # problem infeasible; solving for the closest feasible point returns the solution (status SOLVED)
    "proxqp": lambda eps, iters: {"eps_abs": eps, "eps_rel": 0.0, "max_iter": iters,
                                  "primal_infeasibility_solving": True},
}
assert tuple(_ACCURACY_OPTIONS) == QPSOLVERS_BACKENDS, "r1opt.qp.config.QPSOLVERS_BACKENDS lists the same names"
#: qpsolvers backends that use a primal initial guess (the others ignore it or warn)
_WARM_STARTABLE = frozenset({"osqp", "proxqp"})
#: exceptions a backend raises on a problem it cannot solve (a failed QPSolution), besides qpsolvers.SolverError
SOLVER_FAILURES = (ValueError, ArithmeticError, RuntimeError)


class QPBackend(Protocol):
    """What the step solvers need of a backend."""

    name: str

    def solve(self, problem: QPProblem, slot: int = 0) -> "QPSolution": ...


@dataclass(frozen=True)
class QPSolution:
    """Result of one QP: the minimiser (or None), whether it is usable, and the backend's status word."""

    x: np.ndarray | None
    ok: bool
    status: str


class ProxsuiteBackend:
    """ProxSuite dense ProxQP with persistent, warm-started workspaces (one per slot and problem size).

    ``initial_guess = WARM_START_WITH_PREVIOUS_RESULT`` is set before ``init()``: proxsuite 0.8.0
    segfaults when it is set between ``init()`` and the first ``solve()``.
    """

    name = PROXSUITE

    def __init__(self, eps: float, max_iter: int):
        self.eps, self.max_iter = eps, max_iter
        self._workspaces: dict[tuple[int, int, int], proxqp.dense.QP] = {}

    def _workspace(self, slot: int, n: int, n_in: int) -> tuple[proxqp.dense.QP, bool]:
        key = (slot, n, n_in)
        qp = self._workspaces.get(key)
        if qp is not None:
            return qp, False
        qp = proxqp.dense.QP(n, 0, n_in, True)
        qp.settings.eps_abs = self.eps
        qp.settings.eps_rel = 0.0
        qp.settings.max_iter = self.max_iter
        qp.settings.max_iter_in = self.max_iter  # bounds the inner loop too (default 1500 per outer step)
        qp.settings.initial_guess = proxqp.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT
        self._workspaces[key] = qp
        return qp, True

    def solve(self, problem: QPProblem, slot: int = 0) -> QPSolution:
        qp, fresh = self._workspace(slot, problem.n, problem.n_in)
        C, l, u = (problem.C, problem.l, problem.u) if problem.n_in else (None, None, None)
        if fresh:
            qp.init(problem.H, problem.g, None, None, C, l, u, problem.lb, problem.ub)
        else:
            qp.update(problem.H, problem.g, None, None, C, l, u, problem.lb, problem.ub)
        qp.solve()
        status = qp.results.info.status
        x = qp.results.x
        ok = status == proxqp.QPSolverOutput.PROXQP_SOLVED and bool(np.isfinite(x).all())
        if not ok:  # its iterates are no warm start for anything: the next call starts afresh
            del self._workspaces[(slot, problem.n, problem.n_in)]
        return QPSolution(x.copy() if ok else None, ok, status.name)


class QpsolversBackend:
    """One qpsolvers backend by name; sparse-only solvers get CSC matrices, warm-startable ones the last x."""

    def __init__(self, name: str, eps: float, max_iter: int):
        import qpsolvers  # here: importing it loads every installed solver (~0.15 s), which proxsuite never needs

        if name not in qpsolvers.available_solvers:
            raise ConfigError(f"qp.backend: {name!r} is not installed (installed qpsolvers backends: "
                              f"{sorted(qpsolvers.available_solvers)})")
        self.name = name
        self.options = _ACCURACY_OPTIONS[name](eps, max_iter)
        self._sparse = name not in qpsolvers.dense_solvers
        self._last_x: dict[tuple[int, int], np.ndarray] = {}

    def solve(self, problem: QPProblem, slot: int = 0) -> QPSolution:
        import qpsolvers

        G = h = None
        if problem.n_in:
            upper, lower = np.isfinite(problem.u), np.isfinite(problem.l)
            G = np.vstack([problem.C[upper], -problem.C[lower]])
            h = np.concatenate([problem.u[upper], -problem.l[lower]])
        boxed = bool(np.isfinite(problem.lb).any() or np.isfinite(problem.ub).any())
        lb, ub = (problem.lb, problem.ub) if boxed else (None, None)
        P = problem.H
        if self._sparse:
            P = sp.csc_matrix(P)
            G = None if G is None else sp.csc_matrix(G)
        key = (slot, problem.n)
        initvals = self._last_x.get(key) if self.name in _WARM_STARTABLE else None
        qp = qpsolvers.Problem(P, problem.g, G, h, None, None, lb, ub)
        try:
            solution = qpsolvers.solve_problem(qp, solver=self.name, initvals=initvals, **self.options)
        except (*SOLVER_FAILURES, qpsolvers.SolverError) as exc:
            return QPSolution(None, False, f"error: {exc}")
        x = solution.x
        ok = bool(solution.found) and x is not None and bool(np.isfinite(x).all())
        if ok:
            self._last_x[key] = x
        return QPSolution(x if ok else None, ok, "solved" if ok else "failed")


def make_backend(config: QPConfig) -> ProxsuiteBackend | QpsolversBackend:
    """The backend named by ``qp.backend`` (a name of :data:`BACKENDS`: the config refuses any other)."""
    if config.backend == PROXSUITE:
        return ProxsuiteBackend(config.solver_eps, config.solver_max_iter)
    return QpsolversBackend(config.backend, config.solver_eps, config.solver_max_iter)
