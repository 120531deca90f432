"""Receding-horizon base-twist planner in CasADi (the ``mpc`` planner).

At frame t, with the current pose ``p_0`` and the previously applied twist ``ξ_{−1}``, solve over
the horizon k = 0 … N−1

    min  Σ_k  ‖e(p_ref,k+1, p_{k+1})‖²_Q + ‖ξ_k − ξ_ref,k‖²_R + ‖(ξ_k − ξ_{k−1})/Δt‖²_S
    s.t. p_{k+1} = p_k + Δt [R(ψ_k) v_k; ω_k]           (the Euler base model of ``twist.py``)
         |ξ_k| ≤ ξ_max,   |ξ_k − ξ_{k−1}| / Δt ≤ a_ξ,max,

with ``e`` the base-frame pose error in the reference's heading, then apply ``ξ_0``. The NLP
(multiple shooting, variables ``[ξ_0, p_1, ξ_1, p_2, …]``) is built once per clip with ``nlpsol``;
each step is warm-started from the previous solution shifted by one stage (primal and dual).
``solver`` is an ``nlpsol`` plugin (``ipopt``) or a conic plugin (``proxqp``, ``osqp``, ``piqp``,
``daqp``, ``highs``) that ``sqpmethod`` uses for its QPs. Of the other conic plugins the pip build
loads, ``qrqp`` returned steps outside the twist bounds on references far beyond the limits,
``hpipm`` needs the OCP structure passed separately and ``qpoases`` prints a banner per solve.
"""

from __future__ import annotations

import time

import casadi as ca
import numpy as np

from r1opt.config import MpcConfig, PlannerConfig
from r1opt.planner.base_plan import BasePlan, TwistLimits
from r1opt.planner.twist import integrate_twist

#: options that silence a conic plugin inside sqpmethod
_QUIET_CONIC = {
    "osqp": {"osqp": {"verbose": False, "eps_abs": 1e-9, "eps_rel": 1e-9, "polish": True}},
    "proxqp": {"proxqp": {"eps_abs": 1e-9}},
    "daqp": {},
    "piqp": {},
    "highs": {"highs": {"output_flag": False}},
}
_NLP_OPTIONS = {
    "ipopt": {"ipopt.print_level": 0, "ipopt.sb": "yes", "ipopt.warm_start_init_point": "yes", "print_time": False},
}


def _solver_options(config: MpcConfig) -> tuple[str, dict]:
    """``(nlpsol plugin, options)`` for the configured solver name."""
    if config.solver in _NLP_OPTIONS:
        return config.solver, dict(_NLP_OPTIONS[config.solver])
    return "sqpmethod", {
        "qpsol": config.solver, "qpsol_options": {"error_on_fail": False, **_QUIET_CONIC[config.solver]},
        "max_iter": config.sqp_iterations, "print_header": False, "print_iteration": False,
        "print_status": False, "print_time": False, "error_on_fail": False,
    }


def _shift_blocks(vector: np.ndarray, sizes: list[int], stage: int) -> np.ndarray:
    """Shift each consecutive block of ``vector`` (lengths ``sizes``) by one stage, repeating its last stage."""
    blocks = np.split(vector, np.cumsum(sizes)[:-1])
    return np.concatenate([np.r_[block[stage:], block[-stage:]] for block in blocks])


class MpcPlanner:
    """The receding-horizon problem above, built once per clip (per ``dt``) and re-solved every frame."""

    def __init__(self, config: PlannerConfig, dt: float):
        self.limits = TwistLimits.from_config(config)
        self.horizon = config.mpc.horizon
        self.dt = dt
        self.solver_name = config.mpc.solver
        self._solver = self._build(config.mpc)
        N = self.horizon
        self._lbx = np.tile(np.r_[-self.limits.twist_max, np.full(3, -np.inf)], N)
        self._ubx = -self._lbx
        accel = np.tile(self.limits.accel_max, N)
        self._lbg = np.r_[np.zeros(3 * N), -accel]
        self._ubg = np.r_[np.zeros(3 * N), accel]

    def _build(self, config: MpcConfig) -> ca.Function:
        N, dt = self.horizon, self.dt
        Q, R, S = (ca.DM(np.diag(w)) for w in (config.pose_weight, config.twist_weight, config.accel_weight))
        w = ca.SX.sym("w", 6 * N)
        p = ca.SX.sym("p", 6 + 6 * N)
        stages = ca.reshape(w, 6, N)
        twists, poses = stages[:3, :], stages[3:, :]
        pose_ref, twist_ref = ca.reshape(p[6 : 6 + 3 * N], 3, N), ca.reshape(p[6 + 3 * N :], 3, N)
        previous_pose, previous_twist = p[:3], p[3:6]
        cost, dynamics, accel = 0, [], []
        for k in range(N):
            xi = twists[:, k]
            c, s = ca.cos(previous_pose[2]), ca.sin(previous_pose[2])
            step = ca.vertcat(c * xi[0] - s * xi[1], s * xi[0] + c * xi[1], xi[2])
            dynamics.append(poses[:, k] - (previous_pose + dt * step))
            rate = (xi - previous_twist) / dt
            accel.append(rate)
            ref = pose_ref[:, k]
            cr, sr = ca.cos(ref[2]), ca.sin(ref[2])
            d = ref - poses[:, k]
            error = ca.vertcat(cr * d[0] + sr * d[1], -sr * d[0] + cr * d[1], d[2])
            twist_error = xi - twist_ref[:, k]
            cost += ca.bilin(Q, error, error) + ca.bilin(R, twist_error, twist_error) + ca.bilin(S, rate, rate)
            previous_pose, previous_twist = poses[:, k], xi
        nlp = {"x": w, "p": p, "f": cost, "g": ca.vertcat(*dynamics, *accel)}
        plugin, options = _solver_options(config)
        return ca.nlpsol("base_mpc", plugin, nlp, options)

    def _extend(self, reference_pose: np.ndarray, reference_twist: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The reference continued for N frames past its end at its last twist (the horizon's view of the end)."""
        poses, twists = [reference_pose], [reference_twist, np.repeat(reference_twist[-1:], self.horizon, axis=0)]
        last = reference_pose[-1]
        for _ in range(self.horizon):
            last = integrate_twist(last, reference_twist[-1], self.dt)
            poses.append(last[None])
        return np.vstack(poses), np.vstack(twists)

    def _shift(self, solution: np.ndarray) -> np.ndarray:
        """Warm start: drop stage 0, repeat the last twist and extend the last pose with it."""
        stages = solution.reshape(self.horizon, 6)
        last = np.r_[stages[-1, :3], integrate_twist(stages[-1, 3:], stages[-1, :3], self.dt)]
        return np.vstack([stages[1:], last]).ravel()

    def _project(self, previous: np.ndarray, twist: np.ndarray) -> np.ndarray:
        """The solved ``ξ_0`` projected onto ``|ξ − ξ_{−1}| ≤ a Δt`` then ``|ξ| ≤ ξ_max``, in that order (the
        second clip only moves towards ``ξ_{−1}``, so both hold): removes the ~1e-5 excursions of
        first-order solvers such as OSQP, so every applied twist meets the bounds exactly."""
        step = self.limits.accel_max * self.dt
        return np.clip(previous + np.clip(twist - previous, -step, step), -self.limits.twist_max, self.limits.twist_max)

    def plan(self, reference_pose: np.ndarray, reference_twist: np.ndarray) -> BasePlan:
        """Track (T, 3) reference poses (continuous yaw) and (T, 3) base-frame twists, one solve per frame."""
        T, N = len(reference_pose), self.horizon
        twist_max = self.limits.twist_max
        pose = np.empty((T, 3))
        twist = np.empty((T, 3))
        seconds = np.empty(T)
        pose[0] = reference_pose[0]
        applied = np.clip(reference_twist[0], -twist_max, twist_max)
        guess = np.tile(np.r_[applied, pose[0]], N)
        lam_x, lam_g = np.zeros(6 * N), np.zeros(6 * N)
        future_pose, future_twist = self._extend(reference_pose, reference_twist)
        for t in range(T):
            start = time.perf_counter()
            params = np.r_[pose[t], applied, future_pose[t + 1 : t + 1 + N].ravel(), future_twist[t : t + N].ravel()]
            result = self._solver(x0=guess, p=params, lbx=self._lbx, ubx=self._ubx, lbg=self._lbg,
                                  ubg=self._ubg, lam_x0=lam_x, lam_g0=lam_g)
            solution = result["x"].full().ravel()
            applied = self._project(applied, solution[:3])
            guess = self._shift(solution)
            lam_x = _shift_blocks(result["lam_x"].full().ravel(), [6 * N], 6)
            lam_g = _shift_blocks(result["lam_g"].full().ravel(), [3 * N, 3 * N], 3)
            twist[t] = applied
            if t + 1 < T:
                pose[t + 1] = integrate_twist(pose[t], applied, self.dt)
            seconds[t] = time.perf_counter() - start
        return BasePlan(pose, twist, seconds, f"mpc:{self.solver_name}")
