"""Receding-horizon base-twist planner in CasADi (the ``mpc`` planner).

At frame t, with the current pose ``p_0`` and the previously applied twist ``ξ_{−1}``, the problem over
the horizon k = 0 … N−1 is

    min  Σ_k  ‖e(p_ref,k+1, p_{k+1})‖²_Q + ‖ξ_k − ξ_ref,k‖²_R + ‖(ξ_k − ξ_{k−1})/Δt‖²_S
    s.t. p_{k+1} = p_k + Δt [R(ψ_k) v_k; ω_k]           (the Euler base model of ``twist.py``)
         |ξ_k| ≤ ξ_max,   |ξ_k − ξ_{k−1}| / Δt ≤ a_ξ,max,

with ``e`` the pose error in the *reference's* heading frame, yaw unwrapped
(:func:`~r1opt.kinematics.planar.reference_heading_error`, not the reactive law's robot-frame error); ``ξ_0``
is applied. The poses are
rolled out from ``p_0`` (condensed onto ``ξ = [ξ_0 … ξ_{N−1}]``), so the cost is ``½‖r(ξ)‖²`` with the
stacked weighted residuals ``r = [√Q e_k; √R (ξ_k − ξ_ref,k); √S (ξ_k − ξ_{k−1})/Δt]``. Each step is
one Gauss-Newton SQP iteration (a real-time iteration): linearised at the warm start ``ξ̄``,
``r ≈ r̄ + J (ξ − ξ̄)``, it is the QP

    min ½ ξᵀ H ξ + gᵀ ξ,    H = JᵀJ,    g = Jᵀ (r̄ − J ξ̄)
    s.t. −ξ_max ≤ ξ_k ≤ ξ_max,    −a_ξ,max Δt ≤ ξ_k − ξ_{k−1} ≤ a_ξ,max Δt,

solved by a CasADi ``conic`` plugin warm-started with the previous primal and dual solution shifted by
the stages applied since. ``r`` and ``J`` are one SX Function of the step's parameters; it, ``H``,
``g`` and the QP are composed into one CasADi Function, called on in-place numpy buffers, so a step
is one call without conversions; ``sqp_iterations > 1``
re-linearises at the new solution and solves again inside that call. With ``replan_every = k`` the
QP is solved every k-th frame and the frames in between apply the solution's next twists
``ξ_1 … ξ_{k−1}`` (each projected onto the bounds from the twist applied before it). Of the conic
plugins the pip build loads, ``qrqp`` returned steps outside the twist bounds on references far beyond
the limits, ``hpipm`` needs the OCP structure passed separately and ``qpoases`` prints a banner.
"""

from __future__ import annotations

import time

import casadi as ca
import numpy as np

from r1opt.kinematics.planar import rate_limit, reference_heading_error, saturate, to_heading_frame
from r1opt.planner.base_plan import BasePlan, TwistLimits
from r1opt.planner.config import MpcConfig, PlannerConfig
from r1opt.planner.twist import euler_step, integrate_twist
from r1opt.section import ConfigError

#: options of each conic plugin: quiet, tight tolerances
_CONIC_OPTIONS = {
    "daqp": {},
    "proxqp": {"proxqp": {"eps_abs": 1e-9, "backend": "dense"}},
    "osqp": {"osqp": {"verbose": False, "eps_abs": 1e-9, "eps_rel": 1e-9}},
    "piqp": {},
    "highs": {"highs": {"output_flag": False}},
}


def _residuals(config: MpcConfig, horizon: int, dt: float) -> ca.Function:
    """SX Function ``(ξ, p_0, ξ_{−1}, p_ref, ξ_ref) ↦ (r, ∂r/∂ξ)`` of the condensed problem (module docstring)."""
    n = 3 * horizon
    xi, start, applied = ca.SX.sym("xi", n), ca.SX.sym("p0", 3), ca.SX.sym("xi_prev", 3)
    pose_ref, twist_ref = ca.SX.sym("pose_ref", n), ca.SX.sym("twist_ref", n)
    q, r, s = (np.sqrt(np.array(w)) for w in (config.pose_weight, config.twist_weight, config.accel_weight))
    pose, previous, residuals = start, applied, []
    for k in range(horizon):
        twist, reference = xi[3 * k : 3 * k + 3], pose_ref[3 * k : 3 * k + 3]
        pose = pose + dt * ca.vertcat(*to_heading_frame(-pose[2], twist[0], twist[1], ca), twist[2])  # R(ψ) v
        error = ca.vertcat(*reference_heading_error(reference, pose, ca))
        residuals += [q * error, r * (twist - twist_ref[3 * k : 3 * k + 3]), s * (twist - previous) / dt]
        previous = twist
    residual = ca.vertcat(*residuals)
    inputs = [xi, start, applied, pose_ref, twist_ref]
    return ca.Function("mpc_residuals", inputs, [residual, ca.jacobian(residual, xi)])


def _shifted(vector: np.ndarray, stages: int) -> np.ndarray:
    """Drop the first ``stages`` 3-vectors of ``vector`` and repeat its last one as many times."""
    return np.concatenate([vector[3 * stages :], np.tile(vector[-3:], stages)])


class MpcPlanner:
    """The receding-horizon problem above, built once per clip (per ``dt``) and re-solved every
    ``replan_every`` frames."""

    def __init__(self, config: PlannerConfig, dt: float):
        if config.mpc.solver not in _CONIC_OPTIONS:
            raise ConfigError(f"planner.mpc.solver {config.mpc.solver!r}: not one of {sorted(_CONIC_OPTIONS)}")
        self.limits = TwistLimits.from_config(config)
        self.horizon = config.mpc.horizon
        self.replan_every = config.mpc.replan_every
        self.dt = dt
        self.solver_name = config.mpc.solver
        self._step = self._build(config.mpc)
        self._twist_max, self._step_max = self.limits.twist_max.tolist(), (self.limits.accel_max * dt).tolist()

    def _build(self, config: MpcConfig) -> ca.Function:
        """One CasADi Function per step: ``[p_0, ξ_{−1}, p_ref, ξ_ref, ξ̄, λ_x, λ_a] ↦ [ξ*, λ_x, λ_a]`` (one vector
        each way), ``sqp_iterations`` Gauss-Newton QPs from the warm start ``ξ̄`` with its duals."""
        N, n, dt = self.horizon, 3 * self.horizon, self.dt
        residuals = _residuals(config, N, dt)
        sizes = [3, 3, n, n, n, n, n]
        packed = ca.MX.sym("step_in", sum(sizes))
        start, applied, pose_ref, twist_ref, xi, lam_x, lam_a = ca.vertsplit(packed, np.cumsum([0, *sizes]).tolist())
        step = self.limits.accel_max * dt
        difference = ca.DM(np.eye(n) - np.eye(n, k=-3))  # rows ξ_k − ξ_{k−1}; row 0 is ξ_0 (− ξ_{−1} in the bounds)
        lba = ca.vertcat(applied - step, ca.DM(np.tile(-step, N - 1)))
        uba = ca.vertcat(applied + step, ca.DM(np.tile(step, N - 1)))
        bound = np.tile(self.limits.twist_max, N)
        qp = ca.conic("base_mpc_qp", self.solver_name, {"h": ca.Sparsity.dense(n, n), "a": difference.sparsity()},
                      {"error_on_fail": False, **_CONIC_OPTIONS[self.solver_name]})
        for _ in range(config.sqp_iterations):
            r, J = residuals(xi, start, applied, pose_ref, twist_ref)
            H = ca.mtimes(J.T, J)
            solution = qp(h=H, g=ca.mtimes(J.T, r - ca.mtimes(J, xi)), a=difference, lba=lba, uba=uba, lbx=-bound,
                          ubx=bound, x0=xi, lam_x0=lam_x, lam_a0=lam_a)
            xi, lam_x, lam_a = solution["x"], solution["lam_x"], solution["lam_a"]
        return ca.Function("base_mpc_step", [packed], [ca.vertcat(xi, lam_x, lam_a)])

    def _extend(self, reference_pose: np.ndarray, reference_twist: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The reference continued for N frames past its end at its last twist (the horizon's view of the end)."""
        poses, twists = [reference_pose], [reference_twist, np.repeat(reference_twist[-1:], self.horizon, axis=0)]
        last = reference_pose[-1]
        for _ in range(self.horizon):
            last = integrate_twist(last, reference_twist[-1], self.dt)
            poses.append(last[None])
        return np.vstack(poses), np.vstack(twists)

    def _project(self, previous: list[float], twist) -> list[float]:
        """A planned twist projected onto ``|ξ − ξ_{−1}| ≤ a Δt`` then ``|ξ| ≤ ξ_max``, in that order (the
        second clip only moves towards ``ξ_{−1}``, so both hold): removes the ~1e-5 excursions of
        first-order solvers such as OSQP, so every applied twist meets the bounds exactly."""
        bounds = zip(previous, twist, self._step_max, self._twist_max)
        return [saturate(rate_limit(p, w, d), m) for p, w, d, m in bounds]

    def plan(self, reference_pose: np.ndarray, reference_twist: np.ndarray) -> BasePlan:
        """Track (T, 3) reference poses (continuous yaw) and (T, 3) base-frame twists, one QP per ``replan_every``
        frames."""
        T, N, n, k = len(reference_pose), self.horizon, 3 * self.horizon, self.replan_every
        twist, seconds = [], np.empty(T)
        pose = [reference_pose[0].tolist()]
        applied = saturate(reference_twist[0], self.limits.twist_max).tolist()
        planned, lam_x, lam_a = np.tile(applied, N), np.zeros(n), np.zeros(n)
        future_pose, future_twist = self._extend(reference_pose, reference_twist)
        future_pose, future_twist = future_pose.ravel(), future_twist.ravel()
        packed, result = np.zeros(self._step.nnz_in(0)), np.zeros(self._step.nnz_out(0))
        buffer, evaluate = self._step.buffer()  # in-place numpy arguments: no numpy → DM conversion (~25 µs) per step
        buffer.set_arg(0, memoryview(packed))
        buffer.set_res(0, memoryview(result))
        for t in range(T):
            start = time.perf_counter()
            stage = t % k
            if stage == 0:
                if t > 0:
                    planned, lam_x, lam_a = _shifted(planned, k), _shifted(lam_x, k), _shifted(lam_a, k)
                packed[:] = np.concatenate([pose[-1], applied, future_pose[3 * t + 3 : 3 * (t + 1 + N)],
                                            future_twist[3 * t : 3 * (t + N)], planned, lam_x, lam_a])
                evaluate()
                planned, lam_x, lam_a = np.split(result.copy(), 3)
            applied = self._project(applied, planned[3 * stage : 3 * stage + 3].tolist())
            twist.append(applied)
            if t + 1 < T:
                pose.append(euler_step(pose[-1], applied, self.dt))
            seconds[t] = time.perf_counter() - start
        return BasePlan(np.array(pose), np.array(twist), seconds, f"mpc:{self.solver_name}")
