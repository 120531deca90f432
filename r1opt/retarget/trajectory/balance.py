"""Balance as constraints of the trajectory QP: the COM and the ZMP inside the support triangle (paper §8).

The screening layers (:mod:`r1opt.feasibility.com`, :mod:`r1opt.feasibility.zmp`) test, per frame, the COM's
ground projection and the multi-body ZMP against the wheel-contact triangle scaled by ``support_scale``
(:mod:`r1opt.kinematics.support`). The stage imposes the same tests as linear rows, inset by ``com_inset`` /
``zmp_inset`` (m) to absorb what the stage does not see exactly (the planner's own base path, its wheels'
steering, the linearisation)::

    n_kᵀ c^b_t ≥ b_k + inset_c,        n_kᵀ z^b_t ≥ b_k + inset_z            (k = 1 … 3)

(elastic: ``balance_penalty`` per :data:`BALANCE_SCALE` of violation, :class:`~r1opt.retarget.trajectory.admm.
SparseQP`, so a pose the body cannot balance leaves the QP feasible and its COM / ZMP as far in as the tasks allow)
with ``(n_k, b_k)`` the half-planes of the triangle in the base frame (:func:`~r1opt.kinematics.support.
half_planes`; the triangle is fixed in the base frame: steering does not move the contacts) and, in the base
frame of frame ``t`` (``R_t = R(ψ_t)``, ``p_t`` the base's xy):

* the COM ``c^b_t = R_tᵀ (c_t − p_t)``, which depends on the body joints only;
* the ZMP ``z^b_t = c^b_t − R_tᵀ (κ_t c̈_t + μ_t S L̇_t / m)``, ``κ = c_z / (g + c̈_z)``, ``μ = 1 / (g + c̈_z)``,
  ``S L̇ = (L̇_y, −L̇_x)``: the screen's ZMP (:func:`~r1opt.feasibility.zmp.zero_moment_point`) with the world-frame
  COM acceleration ``c̈_t = (c_{t+1} − 2c_t + c_{t−1}) / h²`` and the centroidal angular momentum rate
  ``L̇_t = (L_{t+½} − L_{t−½}) / h``, ``L_{t+½} = ½ (A_t + A_{t+1}) (q_{t+1} − q_t) / h`` (``A``: the angular x, y
  rows of the centroidal momentum matrix, Pinocchio's ``Ag``). Every row touches frames ``t − 1 … t + 1`` only,
  so the QP stays banded as it is. (The screen's central differences of central differences,
  ``(c_{t+2} − 2c_t + c_{t−2}) / 4h²``, are the ``(¼, ½, ¼)`` average of these: within a convex set at every
  frame, the screen's ZMP is, up to ``h² c̈ / 4`` ≈ 0.1 mm.)

Gauss–Newton at ``q̄``: ``c_t ≈ c̄_t + J_{c,t} (q_t − q̄_t)`` with the world COM Jacobian over all 21 coordinates
(the base's acceleration and turn enter ``c̈`` exactly to first order), ``c^b_t ≈ c̄^b_t + R̄_tᵀ J_{c,t}^{body}
(q_t − q̄_t)^{body}``, ``A``, ``κ``, ``μ`` frozen at ``q̄``, and the dynamic term rotated by ``R(ψ̄_t)ᵀ``: the
approximation is the one of a base-frame acceleration ``R̄ᵀ c̈`` for ``R_tᵀ c̈_t``, off by ``|κ c̈| |ψ − ψ̄|``
(≈ 1 mm at 2 cm of dynamic ZMP shift and the yaw trust region of 0.05 rad).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from r1opt.kinematics import RobotModel
from r1opt.kinematics.support import half_planes, scale_polygon
from r1opt.retarget.trajectory.rows import Rows

#: length (m) balance rows are divided by: the solver's relative tolerance ε is then ε × 1 cm of margin
BALANCE_SCALE = 0.01
_S = np.array([[0.0, 1.0], [-1.0, 0.0]])  # S L = (L_y, −L_x)


@dataclass(frozen=True)
class SupportRegion:
    """The support triangle as base-frame half-planes ``n_kᵀ p ≥ b_k`` (scaled like the screen's) and the insets."""

    normals: np.ndarray  # (K, 2) inward unit normals
    offsets: np.ndarray  # (K,)
    com_inset: float
    zmp_inset: float
    gravity: float
    mass: float
    penalty: float = 0.0  # ρ of the rows per BALANCE_SCALE of violation (elastic rows; 0: hard)

    @classmethod
    def of(cls, robot: RobotModel, support_scale: float, com_inset: float, zmp_inset: float,
           gravity: float, penalty: float = 0.0) -> "SupportRegion":
        """The triangle of ``robot``'s wheel contacts at the base origin (any body pose: the contacts sit on
        the base), scaled about its centroid by ``support_scale`` (``[feasibility] support_scale``)."""
        robot.update(robot.neutral())
        polygon = scale_polygon(robot.support_polygon(), support_scale)
        normals, offsets = half_planes(polygon)
        return cls(normals, offsets, com_inset, zmp_inset, gravity, robot.total_mass, penalty)

    def distance(self, points: np.ndarray) -> np.ndarray:
        """(T,) signed distance of base-frame points (T, 2): the screen's :func:`signed_distance`."""
        return np.min(points @ self.normals.T - self.offsets, axis=-1)


@dataclass(frozen=True)
class BalanceLinearization:
    """Per frame at ``q`` (N, 21): world COM (N, 3), its Jacobian (N, 3, 21) and the angular x, y rows of the
    centroidal momentum matrix (N, 2, 21)."""

    q: np.ndarray
    com: np.ndarray
    com_jacobian: np.ndarray
    momentum: np.ndarray

    @classmethod
    def at(cls, robot: RobotModel, q: np.ndarray) -> "BalanceLinearization":
        """Pinocchio's centroidal map per frame (``Ag``: its linear rows are ``m J_c``)."""
        N, model, data, mass, nv = len(q), robot.model, robot.data, robot.total_mass, robot.nv
        com, jacobian, momentum = np.empty((N, 3)), np.empty((N, 3, nv)), np.empty((N, 2, nv))
        for t in range(N):
            Ag = pin.computeCentroidalMap(model, data, q[t])
            com[t] = data.com[0]
            jacobian[t] = Ag[:3] / mass
            momentum[t] = Ag[3:5]
        return cls(q, com, jacobian, momentum)

    def subset(self, frames: slice) -> "BalanceLinearization":
        return BalanceLinearization(self.q[frames], self.com[frames], self.com_jacobian[frames], self.momentum[frames])


def _rotations_transposed(yaw: np.ndarray) -> np.ndarray:
    """(N, 2, 2) ``R(ψ)ᵀ``."""
    c, s = np.cos(yaw), np.sin(yaw)
    return np.stack([np.stack([c, s], -1), np.stack([-s, c], -1)], -2)


def com_base(lin: BalanceLinearization) -> np.ndarray:
    """(N, 2) ``c^b_t = R_tᵀ (c_t − p_t)`` at the linearisation point."""
    return np.einsum("nij,nj->ni", _rotations_transposed(lin.q[:, 2]), lin.com[:, :2] - lin.q[:, :2])


def _dynamic_factors(lin: BalanceLinearization, h: float, region: SupportRegion) -> tuple[np.ndarray, np.ndarray]:
    """(N − 2,) ``κ_t / h²`` and ``μ_t / (m h²)`` of frames 1 … N − 2, with ``c̈_z`` clipped to ``±g/2``: a first
    linearisation point (the per-frame IK's, resampled) may jump from frame to frame, and a ``g + c̈_z`` near 0
    there would scale its rows without bound (the motion the QP returns is smooth: well inside the clip)."""
    vertical = region.gravity + np.clip(np.diff(lin.com[:, 2], 2) / (h * h), -0.5 * region.gravity,
                                        0.5 * region.gravity)
    return lin.com[1:-1, 2] / vertical / (h * h), 1.0 / (vertical * region.mass * h * h)


def zmp_base(lin: BalanceLinearization, h: float, region: SupportRegion) -> np.ndarray:
    """(N − 2, 2) ``z^b_t`` of frames 1 … N − 2 at the linearisation point (module docstring)."""
    kappa, mu = _dynamic_factors(lin, h, region)
    half = 0.5 * (lin.momentum[1:] + lin.momentum[:-1])  # Ā_{t+½}, (N − 1, 2, 21)
    return _zmp(lin, kappa, mu, half, _rotations_transposed(lin.q[1:-1, 2]), com_base(lin))


def _zmp(lin: BalanceLinearization, kappa: np.ndarray, mu: np.ndarray, half: np.ndarray, rotations: np.ndarray,
         com: np.ndarray) -> np.ndarray:
    """:func:`zmp_base` from what :func:`balance_rows` has already computed: the dynamic factors, the half-step
    momentum matrices ``Ā_{t+½}``, ``R(ψ_t)ᵀ`` of frames 1 … N − 2 and the COM in the base frame ``c^b`` (N, 2)."""
    momentum = np.einsum("nij,nj->ni", half, np.diff(lin.q, axis=0))  # h L_{t+½}
    dynamic = kappa[:, None] * np.diff(lin.com[:, :2], 2, axis=0) + mu[:, None] * (np.diff(momentum, axis=0) @ _S.T)
    return com[1:-1] - np.einsum("nij,nj->ni", rotations, dynamic)


def balance_within(lin: BalanceLinearization, h: float, region: SupportRegion, fixed: int = 0) -> bool:
    """COM and ZMP at the linearisation point inside the triangle (no inset: what the screen will test) on the
    frames the rows of :func:`balance_rows` constrain."""
    inside = np.all(region.distance(com_base(lin)[fixed:]) >= 0.0)
    zmp = region.distance(zmp_base(lin, h, region)[max(fixed - 2, 0):]) if len(lin.q) >= 3 else np.zeros(0)
    return bool(inside and np.all(zmp >= 0.0))


def balance_rows(lin: BalanceLinearization, h: float, region: SupportRegion, fixed: int) -> tuple[Rows, Rows]:
    """Rows ``G x ≥ l`` of the COM of the free frames (21 columns: frame ``t``) and of the ZMP of every frame ``t``
    (1 … N − 2) that touches one (63 columns: frames ``t − 1 … t + 1``), linearised at ``lin.q`` (module
    docstring), divided by :data:`BALANCE_SCALE`."""
    (N, nv), K = lin.q.shape, len(region.offsets)
    Rt = _rotations_transposed(lin.q[:, 2])
    n = region.normals
    body = np.zeros((N, 2, nv))  # ∂c^b_t / ∂q_t
    body[:, :, 3:] = np.einsum("nij,njc->nic", Rt, lin.com_jacobian[:, :2, 3:])
    frames = np.arange(fixed, N)
    coefficient = np.einsum("kd,ndc->nkc", n, body[frames])  # (F', K, 21)
    com_b = com_base(lin)
    constant = com_b[frames] @ n.T - np.einsum("nkc,nc->nk", coefficient, lin.q[frames])
    com = _at_least(np.repeat(frames * nv, K)[:, None] + np.arange(nv), coefficient.reshape(-1, nv),
                    (region.offsets + region.com_inset - constant).ravel(), region.penalty)
    first = max(fixed - 1, 1)
    if N < 3 or first > N - 2:
        return com, _at_least(np.zeros((0, 3 * nv), int), np.zeros((0, 3 * nv)), np.zeros(0), region.penalty)
    kappa, mu = _dynamic_factors(lin, h, region)
    half = 0.5 * (lin.momentum[1:] + lin.momentum[:-1])
    t = np.arange(first, N - 1)
    k, m = kappa[t - 1, None, None], mu[t - 1, None, None]
    Jc = lin.com_jacobian[:, :2]
    S_before, S_after = _S @ half[t - 1], _S @ half[t]  # (T', 2, 21)
    inner = {-1: k * Jc[t - 1] + m * S_before, 0: -2.0 * k * Jc[t] - m * (S_after + S_before),
             1: k * Jc[t + 1] + m * S_after}
    coefficient = np.concatenate([body[t] * (shift == 0) - np.einsum("nij,njc->nic", Rt[t], inner[shift])
                                  for shift in (-1, 0, 1)], axis=-1)  # (T', 2, 63)
    coefficient = np.einsum("kd,ndc->nkc", n, coefficient)  # (T', K, 63)
    stacked = np.concatenate([lin.q[t - 1], lin.q[t], lin.q[t + 1]], axis=-1)
    constant = _zmp(lin, kappa, mu, half, Rt[1:-1], com_b)[t - 1] @ n.T - np.einsum("nkc,nc->nk", coefficient, stacked)
    zmp = _at_least(np.repeat((t - 1) * nv, K)[:, None] + np.arange(3 * nv), coefficient.reshape(-1, 3 * nv),
                    (region.offsets + region.zmp_inset - constant).ravel(), region.penalty)
    return com, zmp


def _at_least(columns: np.ndarray, values: np.ndarray, lower: np.ndarray, penalty: float) -> Rows:
    """``values · x[columns] ≥ lower``, divided by :data:`BALANCE_SCALE`, with ``penalty`` (elastic where > 0)."""
    return Rows(columns, values, lower, np.full(len(lower), np.inf)).scaled(BALANCE_SCALE).elastic(penalty)
