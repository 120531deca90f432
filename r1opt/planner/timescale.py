"""TOPP-RA time scaling of references the base or the body cannot follow at their own speed.

The clip is a geometric path ``q(s) = [x, y, ψ, body₁…₁₈](s)`` (cubic spline through the frames, the
path parameter ``s`` is the clip's own time). Along a re-timing ``s(t)`` every velocity is
``q' ṡ`` and every acceleration ``q' s̈ + q'' ṡ²`` — linear in ``(u, x) = (s̈, ṡ²)``, the canonical
form TOPP-RA works in (``a u + b x + c ∈ F``, ``x ∈ [x_lo, x_hi]``). The constraints, each an object:

* :class:`BaseTwistConstraint`: base-frame twist ``ξ = M(ψ) q'_b ṡ`` with ``M = diag(R(ψ)ᵀ, 1)``
  bounded by ``ξ_max`` (an ``x`` bound), and its rate ``ξ̇ = M q'_b u + (M q''_b + M_ψ ψ' q'_b) x``
  bounded by ``a_ξ,max``;
* :class:`WheelConstraint`: contact velocities ``v_i = A_i ξ``: rolling rate ``‖v_i‖/r_w``,
  rolling acceleration ``v̂_i · A_i ξ̇ / r_w`` and steering rate ``φ_i' ṡ`` with
  ``φ_i' = (v_i' × v_i'') / ‖v_i'‖²`` (wherever the contact moves faster than ``s_on`` at nominal speed);
* toppra's joint velocity (URDF) and acceleration (config) constraints on the body joints;
* :class:`NominalSpeedConstraint`: ``ṡ ≤ 1``, so the result never plays faster than the clip.

If the nominal timing ``(u, x) = (0, 1)`` satisfies everything the clip is left untouched;
otherwise TOPP-RA gives the fastest re-timing within the limits and the slowdown factor is the
duration ratio. Beyond ``max_slowdown`` (or when TOPP-RA finds no parameterisation) the clip is
marked infeasible and kept at its own timing.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import toppra
from toppra.constraint import (
    DiscretizationType, JointAccelerationConstraint, JointVelocityConstraint, LinearConstraint,
)
from toppra.constraint.linear_constraint import canlinear_colloc_to_interpolate

from r1opt.config import PlannerConfig
from r1opt.planner.decoder import WheelGeometry

toppra.setup_logging("WARNING")


def _rotation_rows(yaw: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(N, 3, 3) ``M(ψ) = diag(R(ψ)ᵀ, 1)`` and its derivative ``dM/dψ``."""
    c, s, z, o = np.cos(yaw), np.sin(yaw), np.zeros_like(yaw), np.ones_like(yaw)
    M = np.stack([np.stack([c, s, z], -1), np.stack([-s, c, z], -1), np.stack([z, z, o], -1)], -2)
    dM = np.stack([np.stack([-s, c, z], -1), np.stack([-c, -s, z], -1), np.stack([z, z, z], -1)], -2)
    return M, dM


def base_twist_path_terms(path, gridpoints: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(N, 3) ``ξ_s = M q'_b`` (twist per unit ṡ) and ``ξ_ss = M q''_b + M_ψ ψ' q'_b`` (the ṡ² term of ξ̇)."""
    q, qs, qss = path(gridpoints)[:, :3], path(gridpoints, 1)[:, :3], path(gridpoints, 2)[:, :3]
    M, dM = _rotation_rows(q[:, 2])
    twist_s = np.einsum("nij,nj->ni", M, qs)
    twist_ss = np.einsum("nij,nj->ni", M, qss) + qs[:, 2:3] * np.einsum("nij,nj->ni", dM, qs)
    return twist_s, twist_ss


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
    """``|ξ| ≤ ξ_max`` and ``|ξ̇| ≤ a_ξ,max`` on the base-frame twist of the path's first three coordinates."""

    def __init__(self, twist_max: np.ndarray, accel_max: np.ndarray, dof: int):
        super().__init__()
        self.twist_max, self.dof, self.identical = np.asarray(twist_max), dof, True
        self.F, self.g = _box(np.asarray(accel_max))

    def collocation_terms(self, path, gridpoints):
        twist_s, twist_ss = base_twist_path_terms(path, gridpoints)
        return twist_s, twist_ss, self.F, self.g, _speed_bound(twist_s, self.twist_max)


class WheelConstraint(_CanonicalConstraint):
    """Rolling rate, rolling acceleration and steering rate of the three wheels along the path."""

    def __init__(self, geometry: WheelGeometry, rate_max: float, acc_max: float, steer_rate_max: float,
                 moving_speed: float, dof: int):
        super().__init__()
        self.geometry, self.dof, self.identical = geometry, dof, True
        self.rate_max, self.steer_rate_max, self.moving_speed = rate_max, steer_rate_max, moving_speed
        self.F, self.g = _box(np.full(3, acc_max))

    def collocation_terms(self, path, gridpoints):
        twist_s, twist_ss = base_twist_path_terms(path, gridpoints)
        v_s = self.geometry.contact_velocities(twist_s)  # (N, 3, 2) contact velocity per unit ṡ
        v_ss = self.geometry.contact_velocities(twist_ss)  # ṡ² term of the contact acceleration
        speed_s = np.linalg.norm(v_s, axis=-1)
        direction = np.divide(v_s, speed_s[..., None], out=np.zeros_like(v_s), where=speed_s[..., None] > 0)
        r = self.geometry.radius
        a = np.einsum("nik,nik->ni", direction, v_s) / r
        b = np.einsum("nik,nik->ni", direction, v_ss) / r
        moving = speed_s >= self.moving_speed
        cross = v_s[..., 0] * v_ss[..., 1] - v_s[..., 1] * v_ss[..., 0]
        steer_s = np.divide(cross, speed_s**2, out=np.zeros_like(cross), where=moving)
        x_hi = np.minimum(_speed_bound(speed_s / r, self.rate_max), _speed_bound(steer_s, self.steer_rate_max))
        return a, b, self.F, self.g, x_hi


class NominalSpeedConstraint(LinearConstraint):
    """``ṡ ≤ 1``: a re-timed clip is never faster than the original."""

    def __init__(self, dof: int):
        super().__init__()
        self.dof = dof

    def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
        xbound = np.tile([0.0, 1.0], (len(gridpoints), 1))
        return None, None, None, None, None, None, xbound


@dataclass(frozen=True)
class TimeScaling:
    """The re-timed clip: base poses and body joints sampled at the clip's fps along ``s(t)``."""

    base_pose: np.ndarray  # (T', 3) continuous yaw
    joint_pos: np.ndarray  # (T', 18)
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
        dof = 3 + len(body_velocity_limit)
        cfg = config.toppra
        unbounded = np.full(3, np.inf)
        self.config = cfg
        self.constraints = [
            BaseTwistConstraint(np.array(config.twist_max), np.array(config.accel_max), dof),
            WheelConstraint(geometry, config.decoder.wheel_rate_max, config.decoder.wheel_acc_max,
                            min(config.decoder.steer_rate_max, geometry.steer_rate_limit.min()), config.decoder.s_on, dof),
            JointVelocityConstraint(np.r_[unbounded, body_velocity_limit]),
            JointAccelerationConstraint(np.r_[unbounded, np.full(dof - 3, cfg.body_acc_max)]),
            NominalSpeedConstraint(dof),
        ]

    def nominal_violation(self, path, gridpoints: np.ndarray) -> float:
        """Largest relative excess over any limit at the clip's own timing ``(u, x) = (0, 1)`` (0 if none)."""
        worst = 0.0
        for constraint in self.constraints:
            constraint.set_discretization_type(DiscretizationType.Collocation)
            a, b, c, F, g, _, xbound = constraint.compute_constraint_params(path, gridpoints)
            if xbound is not None:
                worst = max(worst, float(np.max(1.0 / np.maximum(xbound[:, 1], 1e-300))) - 1.0)
            if a is not None:
                value = b + c
                usage = (F @ value[..., None])[..., 0] if F.ndim == 2 else np.einsum("nkm,nm->nk", F, value)
                worst = max(worst, float(np.max(usage / g)) - 1.0)
            constraint.set_discretization_type(DiscretizationType.Interpolation)
        return max(worst, 0.0)

    def scale(self, base_pose: np.ndarray, joint_pos: np.ndarray, fps: float) -> TimeScaling:
        """Re-time (T, 3) continuous-yaw base poses and (T, 18) body joints if the limits require it."""
        T = len(base_pose)
        unchanged = TimeScaling(base_pose, joint_pos, np.arange(T) / fps, np.ones(T), 1.0, True, False)
        if T < 4:
            return unchanged
        gridpoints = np.arange(T) / fps
        path = toppra.SplineInterpolator(gridpoints, np.hstack([base_pose, joint_pos]))
        if self.nominal_violation(path, gridpoints) <= self.config.tolerance:
            return unchanged
        algorithm = toppra.algorithm.TOPPRA(self.constraints, path, gridpoints=gridpoints,
                                            parametrizer="ParametrizeConstAccel")
        trajectory = algorithm.compute_trajectory(0.0, 0.0)
        if trajectory is None:
            return TimeScaling(base_pose, joint_pos, gridpoints, np.ones(T), np.inf, False, False)
        duration = float(trajectory.duration)
        slowdown = float(duration / gridpoints[-1])
        if slowdown > self.config.max_slowdown:
            return TimeScaling(base_pose, joint_pos, gridpoints, np.ones(T), slowdown, False, False)
        times = np.arange(int(np.floor(duration * fps + 1e-9)) + 1) / fps
        path_time, path_speed, _ = trajectory._eval_params(times)  # s(t), ṡ(t) of the const-accel parameterisation
        samples = path(path_time)
        return TimeScaling(samples[:, :3], samples[:, 3:], path_time, path_speed, slowdown, True, True)
