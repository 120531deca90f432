"""TOPP-RA time scaling of references the base or the body cannot follow at their own speed.

The clip is a geometric path ``q(s) = [x, y, ψ, body₁…₁₈, x̄, ȳ, ψ̄](s)`` (cubic spline through the
frames, the path parameter ``s`` is the clip's own time; its derivatives at the frames are the frames' finite
differences, :class:`GridPath`): the raw base of the retargeter, the body
joints and the *filtered* base ``(x̄, ȳ, ψ̄)``, the raw base low-passed without lag (Butterworth of
order n at ``f_c``, run forwards and backwards). The base planner does not follow what the raw base
has above ``f_c`` — a walking pelvis's step-to-step sway harmonics, frame-to-frame jitter of the
retargeter — beyond its own filter and rate limits, and it need not: the acceleration and wheel limits
are judged on the filtered base, the base it will actually drive (the raw base itself when its twist rate is
within the bound at every frame: :meth:`TimeScaler.judged_base`). A raw base faster than ``ξ_max``
cannot be followed without a growing lag, so the raw base is held to the twist bound too. Along a
re-timing ``s(t)`` every velocity is ``q' ṡ`` and every acceleration ``q' s̈ + q'' ṡ²`` — linear in
``(u, x) = (s̈, ṡ²)``, the canonical form TOPP-RA works in (``a u + b x + c ∈ F``,
``x ∈ [x_lo, x_hi]``). The constraints, each an object:

* :class:`BaseTwistConstraint` on the filtered base (and its twist part alone,
  :class:`BaseSpeedConstraint`, on the raw base): base-frame twist ``ξ = M(ψ) q'_b ṡ`` with
  ``M = diag(R(ψ)ᵀ, 1)`` bounded by ``ξ_max`` (an ``x`` bound), and its rate
  ``ξ̇ = M q'_b u + (M q''_b + M_ψ ψ' q'_b) x`` bounded by ``a_ξ,max``;
* :class:`WheelConstraint` on the filtered base: contact velocities ``v_i = A_i ξ``: rolling rate
  ``‖v_i‖/r_w`` and rolling acceleration ``v̂_i · A_i ξ̇ / r_w``. The steering rate is no constraint here: the
  decoder bounds it itself, and what a steering lag costs — the twist the wheels realise missing the planned one —
  depends on the steering targets the decoder chooses over the clip; the planner judges that on the decoded
  wheels and slows the time where it is too large (:mod:`r1opt.planner.slip`, the ``speed_max`` of :meth:`scale`).
  A bound ``|φ_i' ṡ| ≤ φ̇_max`` (``φ_i' = (v_i' × v_i'') / ‖v_i'‖²`` above ``s_on``) re-timed CMU 01_03 by 1.08
  and left it at 0.13 m/s of twist error (the lag of its swings by π);
* toppra's joint velocity (URDF) and acceleration (config) constraints on the body joints;
* :class:`NominalSpeedConstraint`: ``ṡ ≤ 1``, so the result never plays faster than the clip (with ``speed_max``,
  ``ṡ`` at most that at each frame).

If the nominal timing ``(u, x) = (0, 1)`` satisfies everything the clip is left untouched;
otherwise TOPP-RA gives the fastest re-timing within the limits and the slowdown factor is the
duration ratio. The path's values and derivatives at the gridpoints are computed once
(:class:`GridPath`): every constraint and the at-speed check read them. Beyond ``max_slowdown`` (or
when TOPP-RA finds no parameterisation) the clip is marked infeasible and kept at its own timing.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np
import toppra
from toppra.constraint import DiscretizationType, JointAccelerationConstraint, JointVelocityConstraint, LinearConstraint
from toppra.constraint.linear_constraint import canlinear_colloc_to_interpolate

from r1opt.kinematics import BODY_JOINTS
from r1opt.kinematics.planar import zero_phase_low_pass
from r1opt.planner.config import PlannerConfig
from r1opt.planner.decoder import WheelGeometry

toppra.setup_logging("WARNING")


def _rotation_rows(yaw: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(N, 3, 3) ``M(ψ) = diag(R(ψ)ᵀ, 1)`` and its derivative ``dM/dψ``."""
    c, s, z, o = np.cos(yaw), np.sin(yaw), np.zeros_like(yaw), np.ones_like(yaw)
    M = np.stack([np.stack([c, s, z], -1), np.stack([-s, c, z], -1), np.stack([z, z, o], -1)], -2)
    dM = np.stack([np.stack([-s, c, z], -1), np.stack([-c, -s, z], -1), np.stack([z, z, z], -1)], -2)
    return M, dM


#: path columns: raw base, body joints, filtered base
PATH_DOF = 6 + len(BODY_JOINTS)
RAW_BASE, BODY, FILTERED_BASE = slice(0, 3), slice(3, PATH_DOF - 3), slice(PATH_DOF - 3, PATH_DOF)


def frame_derivatives(waypoints: np.ndarray, h: float, order: int) -> np.ndarray:
    """(T, n) derivatives of frames ``q_k`` sampled every ``h``: ``q'_k = (q_{k+1} − q_{k−1}) / 2h`` (one-sided at the
    ends), ``q''_k = (q_{k+1} − 2 q_k + q_{k−1}) / h²`` (the ends take their neighbour's)."""
    if order == 1:
        return np.gradient(waypoints, h, axis=0)
    second = np.empty_like(waypoints)
    second[1:-1] = (waypoints[2:] - 2.0 * waypoints[1:-1] + waypoints[:-2]) / (h * h)
    second[0], second[-1] = second[1], second[-2]
    return second


class GridPath(toppra.SplineInterpolator):
    """toppra's cubic spline through the clip's frames, with the frames' own finite differences as its derivatives
    at the gridpoints (:func:`frame_derivatives`): the speeds and accelerations the reference's samples have — its
    ``joint_vel`` are those central differences, and the trajectory stage bounds the same second differences — where
    the cubic spline's ``q''`` at a knot overshoots the second difference (by up to 64 % at a frame of CMU 05_06),
    so a clip the trajectory stage made feasible would fail the at-speed check. Between the frames (the re-timed
    samples) it is the spline. What is computed at the gridpoints — values, derivatives, the base twist terms — is
    computed once and shared, read-only, by every constraint and the at-speed check."""

    def __init__(self, gridpoints: np.ndarray, waypoints: np.ndarray):
        super().__init__(gridpoints, waypoints)
        self._at_grid: dict = {}
        step = float(gridpoints[1] - gridpoints[0])
        if not np.allclose(np.diff(gridpoints), step):
            raise ValueError("GridPath: gridpoints must be evenly spaced (the frames of a clip)")
        self._frames, self._step = np.asarray(waypoints, dtype=float), step

    def at_grid(self, key, path_positions, compute):
        """``compute()`` once per ``key`` when ``path_positions`` are the gridpoints, else every time."""
        s = np.asarray(path_positions)
        if s.shape != self.ss_waypoints.shape or not np.array_equal(s, self.ss_waypoints):
            return compute()
        if key not in self._at_grid:
            self._at_grid[key] = compute()
            for value in self._at_grid[key] if isinstance(self._at_grid[key], tuple) else [self._at_grid[key]]:
                value.setflags(write=False)
        return self._at_grid[key]

    def __call__(self, path_positions, order=0):
        def compute():
            s = np.asarray(path_positions)
            if order in (1, 2) and s.shape == self.ss_waypoints.shape and np.array_equal(s, self.ss_waypoints):
                return frame_derivatives(self._frames, self._step, order)
            return super(GridPath, self).__call__(path_positions, order)
        return self.at_grid(order, path_positions, compute)


def _base_twist_terms(path, gridpoints: np.ndarray, columns: slice) -> tuple[np.ndarray, np.ndarray]:
    return twist_terms(path(gridpoints)[:, columns], path(gridpoints, 1)[:, columns], path(gridpoints, 2)[:, columns])


def twist_terms(q: np.ndarray, qs: np.ndarray, qss: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(N, 3) ``ξ_s = M q'_b`` and ``ξ_ss = M q''_b + M_ψ ψ' q'_b`` of (N, 3) base poses and their path derivatives."""
    M, dM = _rotation_rows(q[:, 2])
    twist_s = np.einsum("nij,nj->ni", M, qs)
    twist_ss = np.einsum("nij,nj->ni", M, qss) + qs[:, 2:3] * np.einsum("nij,nj->ni", dM, qs)
    return twist_s, twist_ss


def base_twist_path_terms(path, gridpoints: np.ndarray, columns: slice = RAW_BASE) -> tuple[np.ndarray, np.ndarray]:
    """(N, 3) ``ξ_s = M q'_b`` (twist per unit ṡ) and ``ξ_ss = M q''_b + M_ψ ψ' q'_b`` (the ṡ² term of ξ̇)
    of the base in path ``columns``."""
    if isinstance(path, GridPath):
        return path.at_grid(("twist", columns.start), gridpoints, lambda: _base_twist_terms(path, gridpoints, columns))
    return _base_twist_terms(path, gridpoints, columns)


def _box(limit: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``F v ≤ g`` for ``|v| ≤ limit``: ``F = [I; −I]``, ``g = [limit; limit]``."""
    n = len(limit)
    return np.vstack([np.eye(n), -np.eye(n)]), np.r_[limit, limit]


def _speed_bound(rate_per_sd: np.ndarray, limit) -> np.ndarray:
    """(N,) upper bound on ``x = ṡ²`` from ``|rate_per_sd| ṡ ≤ limit`` over the last axis."""
    with np.errstate(divide="ignore"):
        return np.min((np.asarray(limit) / np.abs(rate_per_sd)) ** 2, axis=-1)


class _CanonicalConstraint(LinearConstraint):
    """A linear constraint given by its collocation terms; converted for the interpolation scheme."""

    def __init__(self):
        super().__init__()
        self.discretization_type = DiscretizationType.Interpolation

    def collocation_terms(self, path, gridpoints):
        """``(a, b, F, g, x_hi)`` at each gridpoint (``c = 0`` for every constraint here)."""
        raise NotImplementedError

    def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
        a, b, F, g, x_hi = self.collocation_terms(path, gridpoints)
        xbound = np.stack([np.zeros_like(x_hi), x_hi], axis=1)
        c = np.zeros_like(a)
        if self.discretization_type == DiscretizationType.Collocation:
            return a, b, c, F, g, None, xbound
        a, b, c, F, g, _, _ = canlinear_colloc_to_interpolate(a, b, c, F, g, None, None, gridpoints, identical=True)
        return a, b, c, F, g, None, xbound


class BaseTwistConstraint(_CanonicalConstraint):
    """``|ξ| ≤ ξ_max`` and ``|ξ̇| ≤ a_ξ,max`` on the base-frame twist of the base in path ``columns``."""

    def __init__(self, twist_max: np.ndarray, accel_max: np.ndarray, dof: int, columns: slice = FILTERED_BASE):
        super().__init__()
        self.twist_max, self.dof, self.columns, self.identical = np.asarray(twist_max), dof, columns, True
        self.F, self.g = _box(np.asarray(accel_max))

    def collocation_terms(self, path, gridpoints):
        twist_s, twist_ss = base_twist_path_terms(path, gridpoints, self.columns)
        return twist_s, twist_ss, self.F, self.g, _speed_bound(twist_s, self.twist_max)


class BaseSpeedConstraint(LinearConstraint):
    """``|ξ| ≤ ξ_max`` alone (an ``x`` bound) on the base-frame twist of the base in path ``columns``."""

    def __init__(self, twist_max: np.ndarray, dof: int, columns: slice = RAW_BASE):
        super().__init__()
        self.twist_max, self.dof, self.columns = np.asarray(twist_max), dof, columns

    def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
        twist_s, _ = base_twist_path_terms(path, gridpoints, self.columns)
        x_hi = _speed_bound(twist_s, self.twist_max)
        return None, None, None, None, None, None, np.stack([np.zeros_like(x_hi), x_hi], axis=1)


class WheelConstraint(_CanonicalConstraint):
    """Rolling rate and rolling acceleration of the three wheels along the base in ``columns``."""

    def __init__(self, geometry: WheelGeometry, rate_max: float, acc_max: float, dof: int,
                 columns: slice = FILTERED_BASE):
        super().__init__()
        self.geometry, self.dof, self.columns, self.identical = geometry, dof, columns, True
        self.rate_max = rate_max
        self.F, self.g = _box(np.full(3, acc_max))

    def collocation_terms(self, path, gridpoints):
        twist_s, twist_ss = base_twist_path_terms(path, gridpoints, self.columns)
        v_s = self.geometry.contact_velocities(twist_s)  # (N, 3, 2) contact velocity per unit ṡ
        v_ss = self.geometry.contact_velocities(twist_ss)  # ṡ² term of the contact acceleration
        speed_s = np.linalg.norm(v_s, axis=-1)
        direction = np.divide(v_s, speed_s[..., None], out=np.zeros_like(v_s), where=speed_s[..., None] > 0)
        r = self.geometry.radius
        a = np.einsum("nik,nik->ni", direction, v_s) / r
        b = np.einsum("nik,nik->ni", direction, v_ss) / r
        return a, b, self.F, self.g, _speed_bound(speed_s / r, self.rate_max)


class NominalSpeedConstraint(LinearConstraint):
    """``ṡ ≤ 1``: a re-timed clip is never faster than the original; with ``speed_max`` (one bound per gridpoint),
    ``ṡ ≤ speed_max_k`` (:mod:`r1opt.planner.slip`)."""

    def __init__(self, dof: int, speed_max: np.ndarray | None = None):
        super().__init__()
        self.dof, self.speed_max = dof, speed_max

    def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
        upper = np.ones(len(gridpoints)) if self.speed_max is None else np.minimum(self.speed_max, 1.0) ** 2
        return None, None, None, None, None, None, np.stack([np.zeros_like(upper), upper], axis=1)


def retime_in_motion(algorithm: toppra.algorithm.TOPPRA):
    """TOPP-RA's trajectory keeping the clip's own speed at both ends, ``ṡ = 1``, where the limits allow it; else the
    end at 1 with the fastest start within its controllable set ``K_0``, else from and to rest (None if even that
    fails). A clip that starts or ends in motion (a walk cut from a longer take) keeps it, as the base planner does
    (its filters start on the first reference twist); re-timing from and to rest instead added the run-up and the
    stop to every retimed walk (CMU 02_01: 1.26 where its worst excess needed 1.03). The first try costs one TOPP-RA
    solve; a failed one leaves its ``K`` in the problem data, which the second reads."""
    toppra_log = logging.getLogger("toppra")
    level = toppra_log.level
    toppra_log.setLevel(logging.ERROR)  # an end the path cannot keep at speed is an answer here, not a warning
    try:
        trajectory = algorithm.compute_trajectory(1.0, 1.0)
        K = algorithm.problem_data.K
        if trajectory is None and K is not None and not np.isnan(K).any():
            trajectory = algorithm.compute_trajectory(math.sqrt(min(1.0, float(K[0, 1])) * (1.0 - 1e-9)), 1.0)
    finally:
        toppra_log.setLevel(level)
    return trajectory if trajectory is not None else algorithm.compute_trajectory(0.0, 0.0)


@dataclass(frozen=True)
class TimeScaling:
    """The re-timed clip: raw base, body joints and filtered base sampled at the clip's fps along ``s(t)``."""

    base_pose: np.ndarray  # (T', 3) raw base, continuous yaw
    joint_pos: np.ndarray  # (T', 18)
    filtered_base: np.ndarray  # (T', 3) the base the base limits were judged on (low-passed, or the raw base)
    path_time: np.ndarray  # (T',) s(t_k): the original clip time shown at output frame k
    time_scale: np.ndarray  # (T',) ṡ at output frame k (1 = original speed)
    slowdown: float  # output duration / input duration
    feasible: bool  # False beyond max_slowdown or when TOPP-RA finds no parameterisation
    retimed: bool

    def summary(self) -> dict:
        return {"retimed": self.retimed, "feasible": self.feasible, "slowdown": self.slowdown}


class TimeScaler:
    """Checks a clip against the base, wheel and body limits and re-times it with TOPP-RA when needed."""

    def __init__(self, config: PlannerConfig, geometry: WheelGeometry, body_velocity_limit: np.ndarray):
        if len(body_velocity_limit) != len(BODY_JOINTS):
            raise ValueError(f"body_velocity_limit: {len(body_velocity_limit)} limits for "
                             f"{len(BODY_JOINTS)} body joints")
        cfg, dof = config.toppra, PATH_DOF
        twist_max = np.array(config.twist_max)
        velocity_limit, acceleration_limit = np.full(dof, np.inf), np.full(dof, np.inf)
        velocity_limit[BODY], acceleration_limit[BODY] = body_velocity_limit, cfg.body_acc_max
        self.config, self.accel_max = cfg, np.array(config.accel_max)
        # the body's limits first: most often the ones a clip breaks (nominal_violation stops there)
        self.constraints = [
            JointVelocityConstraint(velocity_limit),
            JointAccelerationConstraint(acceleration_limit),
            BaseSpeedConstraint(twist_max, dof, RAW_BASE),
            BaseTwistConstraint(twist_max, np.array(config.accel_max), dof, FILTERED_BASE),
            WheelConstraint(geometry, config.decoder.wheel_rate_max, config.decoder.wheel_acc_max, dof, FILTERED_BASE),
            NominalSpeedConstraint(dof),
        ]

    def nominal_violation(self, path, gridpoints: np.ndarray, stop_above: float = np.inf,
                          constraints: list | None = None) -> float:
        """Largest relative excess over any limit at the clip's own timing ``(u, x) = (0, 1)`` (0 if none); the
        constraints are checked in order and the first excess beyond ``stop_above`` is returned at once."""
        worst = 0.0
        for constraint in constraints or self.constraints:
            constraint.set_discretization_type(DiscretizationType.Collocation)
            a, b, c, F, g, _, xbound = constraint.compute_constraint_params(path, gridpoints)
            constraint.set_discretization_type(DiscretizationType.Interpolation)
            if xbound is not None:
                worst = max(worst, float(np.max(1.0 / np.maximum(xbound[:, 1], 1e-300))) - 1.0)
            if a is not None:
                value = b + c
                usage = (F @ value[..., None])[..., 0] if F.ndim == 2 else np.einsum("nkm,nm->nk", F, value)
                worst = max(worst, float(np.max(usage / g)) - 1.0)
            if worst > stop_above:
                break
        return max(worst, 0.0)

    def filtered(self, base_pose: np.ndarray, fps: float) -> np.ndarray:
        """(T, 3) zero-phase Butterworth low-pass of (T, 3) continuous-yaw base poses at ``base_cutoff_hz``, order
        ``base_filter_order`` (:func:`~r1opt.kinematics.planar.zero_phase_low_pass`)."""
        return zero_phase_low_pass(base_pose, fps, self.config.base_cutoff_hz, self.config.base_filter_order)

    def judged_base(self, base_pose: np.ndarray, fps: float) -> np.ndarray:
        """The base the acceleration and wheel limits are judged on: the raw base itself where its twist rate is within
        ``a_ξ,max`` at every frame (the frames' ``ξ_ss``, :func:`frame_derivatives`), else :meth:`filtered`.

        A raw base within the rate bound (the trajectory stage's output) has nothing above the cutoff for the planner
        to leave out, and the Butterworth's impulse response has negative lobes: its output's rate can exceed a raw
        rate within the bound (CMU 02_01's yaw acceleration 0.99 of the bound raw, 1.06 filtered).
        """
        if len(base_pose) >= 3:
            h = 1.0 / fps
            _, rate = twist_terms(base_pose, frame_derivatives(base_pose, h, 1), frame_derivatives(base_pose, h, 2))
            if np.all(np.abs(rate) <= self.accel_max * (1.0 + self.config.tolerance)):
                return base_pose
        return self.filtered(base_pose, fps)

    def scale(self, base_pose: np.ndarray, joint_pos: np.ndarray, fps: float,
              speed_max: np.ndarray | None = None) -> TimeScaling:
        """Re-time (T, 3) continuous-yaw raw base poses and (T, 18) body joints if the limits require it; ``speed_max``:
        (T,) bounds on ṡ at the frames besides them (:mod:`r1opt.planner.slip`)."""
        T = len(base_pose)
        filtered_base = self.judged_base(base_pose, fps)
        gridpoints = np.arange(T) / fps
        unchanged = TimeScaling(base_pose, joint_pos, filtered_base, gridpoints, np.ones(T), 1.0, True, False)
        if T < 4:
            return unchanged
        path = GridPath(gridpoints, np.hstack([base_pose, joint_pos, filtered_base]))
        constraints = self.constraints[:-1] + [NominalSpeedConstraint(PATH_DOF, speed_max)]
        if self.nominal_violation(path, gridpoints, self.config.tolerance, constraints) <= self.config.tolerance:
            return unchanged
        algorithm = toppra.algorithm.TOPPRA(constraints, path, gridpoints=gridpoints,
                                            solver_wrapper="seidel", parametrizer="ParametrizeConstAccel")
        trajectory = retime_in_motion(algorithm)
        if trajectory is None:
            return TimeScaling(base_pose, joint_pos, filtered_base, gridpoints, np.ones(T), np.inf, False, False)
        duration = float(trajectory.duration)
        slowdown = float(duration / gridpoints[-1])
        if slowdown > self.config.max_slowdown:
            return TimeScaling(base_pose, joint_pos, filtered_base, gridpoints, np.ones(T), slowdown, False, False)
        times = np.arange(int(np.floor(duration * fps + 1e-9)) + 1) / fps
        path_time, path_speed, _ = trajectory._eval_params(times)  # s(t), ṡ(t) of the const-accel parameterisation
        samples = path(path_time)
        return TimeScaling(samples[:, RAW_BASE], samples[:, BODY], samples[:, FILTERED_BASE], path_time, path_speed,
                           slowdown, True, True)
