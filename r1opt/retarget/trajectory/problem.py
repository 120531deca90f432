"""The trajectory QP of one window: task tables linearised per frame, smoothing, and the robot's limits.

Variables: the window's configurations in time-major order, ``x = [q_0; q_1; …; q_{N−1}]`` (21 each: base
x, y, yaw, 18 body joints), ``h = 1/fps``. The cost is a sum of squares ``Σ ‖C x − d‖²`` (so ``P = 2CᵀC``,
``q = −2Cᵀd``) of

* the task tables, Gauss–Newton at ``q̄_t``: ``‖√W (J_t (q_t − q̄_t) + e_t)‖²`` with ``(e_t, J_t)`` the frame
  tasks' residuals and Jacobians at ``q̄_t`` (paper eq. 3, the stage-2 weights);
* an anchor ``Σ_j a_tj (q_tj − q^ik_tj)²`` to the per-frame IK solution (the null space of the tasks,
  the squat gate's torso) and a Levenberg term ``λ ‖q_t − q̄_t‖²`` (the linearisation's trust region);
* acceleration and jerk, per coordinate: ``w_a,j ‖Δ²q_j / h²‖²``, ``w_J,j ‖Δ³q_j / h³‖²``.

Constraints (rows ``l ≤ A x ≤ u``), each row touching at most three consecutive frames, so ``P`` and
``AᵀA`` are banded with half-bandwidth ``≤ 3·21`` (``2·21`` without jerk):

* position limits ``q_min ≤ q_t ≤ q_max`` (body joints);
* joint speed ``|q_{t+1} − q_t| ≤ (1 − m) v_max h`` and acceleration ``|Δ²q_t| ≤ (1 − m) a_max h²``;
* base-frame twist ``ξ_t h = [R(ψ_t)ᵀ (p_{t+1} − p_t); ψ_{t+1} − ψ_t]``, linearised in yaw at ``ψ̄_t``::

      R(ψ)ᵀ Δp ≈ R(ψ̄)ᵀ Δp + (dRᵀ/dψ)(ψ̄) Δp̄ (ψ − ψ̄)

  with ``|ξ_t| ≤ (1 − m) ξ_max`` and ``|ξ_{t+1} − ξ_t| ≤ (1 − m) a_ξ,max h``. A first linearisation far
  from a feasible yaw (the per-frame IK's, jittery) can make this set empty, so there the rotation is
  frozen, ``R(ψ)ᵀΔp ≈ R(ψ̄)ᵀΔp`` (``x`` at rest is always feasible), and the next iterations add the yaw
  term within a trust region ``|ψ − ψ̄| ≤ δ`` (its error ``≈ |Δp| δ²/2`` then stays inside the margin);
* the window's first ``fixed`` frames equal to the previous window's solution (equality rows);
* a still base ``q_{t+1,b} = q_{t,b}`` (x, y, yaw) on the frames the stage holds it (``hold``);
* balance: the COM and the ZMP inside the inset support triangle, linearised at ``q̄``
  (:mod:`~r1opt.retarget.trajectory.balance`; ZMP rows touch frames ``t − 1 … t + 1``), and the joint torques
  within the effort limits (:mod:`~r1opt.retarget.trajectory.effort`, the same frames).

``m`` is the safety margin (``[retarget.trajectory] limit_margin``) that absorbs the solver's tolerance and
the yaw linearisation (position limits are inset by ``m`` of one frame's largest step; by ``m/2`` in the
first :data:`EASED_FRAMES` after fixed frames, which the previous window met only within its tolerance
``ε < m/2``: without the easing a joint it left braking at the inset could find no feasible continuation).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import scipy.sparse as sp

from r1opt.kinematics.planar import world_to_base
from r1opt.retarget.trajectory.admm import SparseQP
from r1opt.retarget.trajectory.balance import BalanceLinearization, SupportRegion, balance_rows

NV = 21  # coordinates per frame
#: free frames after the fixed ones whose position limits are inset by m/2 only (a joint braking at its limit
#: in the previous window, met there within the solver's tolerance, stops within them)
EASED_FRAMES = 10
BASE_XY, BASE_YAW = slice(0, 2), 2


@dataclass(frozen=True)
class RobotLimits:
    """Per-coordinate limits (21,) — ±inf where unbounded — and the base's twist bounds (3,) at the output rate."""

    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray  # |q̇| (inf for the base: its twist is bounded instead)
    acceleration: np.ndarray  # |q̈|
    twist: np.ndarray  # |v_x|, |v_y| (m/s), |ω| (rad/s), base frame
    twist_rate: np.ndarray  # m/s², m/s², rad/s²


@dataclass(frozen=True)
class Smoothing:
    """Weights of the regularisation terms (module docstring): anchor (N, 21), λ, acceleration and jerk (21,)."""

    anchor: np.ndarray
    levenberg: float
    acceleration: np.ndarray
    jerk: np.ndarray


@dataclass(frozen=True)
class WindowData:
    """One window: linearisation point ``q̄`` (N, 21), task rows ``e`` (N, R), ``J`` (N, R, 21), row weights
    ``w`` (R,) or per frame (N, R), the anchor ``q^ik`` (N, 21) and the values of its first ``fixed`` frames."""

    q_lin: np.ndarray
    error: np.ndarray
    jacobian: np.ndarray
    weights: np.ndarray
    anchor: np.ndarray
    fixed: np.ndarray  # (F, 21), F = 0 for the first window
    hold: np.ndarray | None = None  # (N − 1,) bool: the base does not move from frame t to t + 1
    balance: BalanceLinearization | None = None  # COM / momentum at ``q̄`` for the balance rows

    @property
    def frames(self) -> int:
        return self.q_lin.shape[0]


@lru_cache(maxsize=64)
def difference(frames: int, order: int) -> sp.csr_matrix:
    """(``(N − order)·21``, ``N·21``) forward difference of ``order`` along time, per coordinate (time-major); built
    once per window length (callers do not modify it)."""
    coefficients = {1: [-1.0, 1.0], 2: [1.0, -2.0, 1.0], 3: [-1.0, 3.0, -3.0, 1.0]}[order]
    n = frames * NV
    rows = max(frames - order, 0) * NV
    return sp.diags(coefficients, [NV * k for k in range(order + 1)], shape=(rows, n), format="csr")


def _select(frames: int, coords: np.ndarray, rows_per_frame: int | None = None) -> np.ndarray:
    """Row indices of ``coords`` (per-frame indices) in a time-major stack of ``frames`` frames."""
    return (np.arange(frames)[:, None] * (rows_per_frame or NV) + coords[None, :]).ravel()


def _block_diagonal(blocks: np.ndarray) -> sp.csc_matrix:
    """(N·21, N·21) sparse block diagonal of (N, 21, 21) blocks."""
    N = blocks.shape[0]
    index = np.arange(N)[:, None] * NV + np.arange(NV)[None, :]  # (N, 21)
    rows = np.broadcast_to(index[:, :, None], blocks.shape)
    cols = np.broadcast_to(index[:, None, :], blocks.shape)
    return sp.csc_matrix((blocks.ravel(), (rows.ravel(), cols.ravel())), shape=(N * NV, N * NV))


def cost(data: WindowData, smoothing: Smoothing, h: float) -> tuple[sp.csc_matrix, np.ndarray]:
    """``P = 2 CᵀC`` and ``q = −2 Cᵀd`` of the sum of squares ``Σ ‖C x − d‖²`` of every term (module
    docstring), term by term: the task blocks ``2 J_tᵀ W J_t`` and ``2 J_tᵀ W (e_t − J_t q̄_t)``, the diagonal of
    the anchor and Levenberg terms, and ``2 Dₖᵀ diag(w / h^{2k}) Dₖ`` of the differences of order ``k``."""
    N = data.frames
    weighted = np.broadcast_to(data.weights, data.error.shape)[:, :, None] * data.jacobian  # W_t J_t
    blocks = np.einsum("nrc,nrd->ncd", weighted, data.jacobian)
    linear = np.einsum("nrc,nr->nc", weighted, np.einsum("nrc,nc->nr", data.jacobian, data.q_lin) - data.error)
    P = _block_diagonal(blocks) + sp.diags(smoothing.anchor.ravel() + smoothing.levenberg)
    q = linear.ravel() + smoothing.anchor.ravel() * data.anchor.ravel() + smoothing.levenberg * data.q_lin.ravel()
    for order, weight in ((2, smoothing.acceleration), (3, smoothing.jerk)):
        if N > order and np.any(weight > 0):
            P = P + _smoothing_block(N, order, tuple(weight / h ** (2 * order)))
    return (2.0 * P).tocsc(), -2.0 * q


@lru_cache(maxsize=64)
def _smoothing_block(frames: int, order: int, weights: tuple[float, ...]) -> sp.csr_matrix:
    """``Dₖᵀ diag(w) Dₖ`` (w per coordinate, (21,)): the same for every window of a clip, built once."""
    D = difference(frames, order)
    return (D.T @ sp.diags(np.tile(np.asarray(weights), frames - order)) @ D).tocsr()


def _twist_rows(q_lin: np.ndarray, first_order: bool) -> tuple[sp.csr_matrix, np.ndarray]:
    """Rows ``B`` (3(N−1), 21N) and offsets ``b`` with ``ξ_t h ≈ (B x − b)_t`` (yaw-linearised, module
    docstring; without ``first_order`` the rotation is frozen at ``ψ̄``, ``R(ψ)ᵀΔp ≈ R(ψ̄)ᵀΔp``)."""
    N = q_lin.shape[0]
    yaw = q_lin[:-1, BASE_YAW]
    c, s = np.cos(yaw), np.sin(yaw)
    dx, dy = np.diff(q_lin[:, 0]), np.diff(q_lin[:, 1])
    g_x, g_y = -s * dx + c * dy, -c * dx - s * dy  # (dRᵀ/dψ) Δp̄
    if not first_order:
        g_x, g_y = np.zeros_like(g_x), np.zeros_like(g_y)
    t = np.arange(N - 1)
    row_x, row_y, row_w = 3 * t, 3 * t + 1, 3 * t + 2
    now, nxt = NV * t, NV * (t + 1)
    rows = np.concatenate([row_x, row_x, row_x, row_x, row_x, row_y, row_y, row_y, row_y, row_y, row_w, row_w])
    cols = np.concatenate([nxt, now, nxt + 1, now + 1, now + 2, nxt, now, nxt + 1, now + 1, now + 2, nxt + 2, now + 2])
    data = np.concatenate([c, -c, s, -s, g_x, -s, s, c, -c, g_y, np.ones(N - 1), -np.ones(N - 1)])
    B = sp.csr_matrix((data, (rows, cols)), shape=(3 * (N - 1), NV * N))
    offset = np.stack([g_x * yaw, g_y * yaw, np.zeros(N - 1)], axis=1).ravel()
    return B, offset


def step_scale(limits: RobotLimits, h: float) -> np.ndarray:
    """(21,) the largest step of each coordinate in one frame, ``v_max h`` (the base's: its twist bound × h)."""
    base = np.array([limits.twist[0], limits.twist[0], limits.twist[2]])
    return np.where(np.isfinite(limits.velocity), limits.velocity, np.r_[base, np.ones(NV - 3)]) * h


def constraints(data: WindowData, limits: RobotLimits, h: float, margin: float, yaw_trust: float | None = None,
                region: SupportRegion | None = None, body_trust: float | None = None,
                extra: tuple[tuple[sp.spmatrix, np.ndarray, np.ndarray], ...] = ()) -> tuple[sp.csr_matrix, np.ndarray,
                                                                                            np.ndarray]:
    """``(A, l, u)`` of every constraint of the window (module docstring), every row divided by its limit
    (difference rows: ``|row| ≤ 1 − m``) or, for position and fixed-frame rows, by the coordinate's largest
    step in one frame: a violation of ``ε`` in any row is then a fraction ``ε`` of a limit or of one frame's step."""
    N, keep, step = data.frames, 1.0 - margin, step_scale(limits, h)
    blocks, lows, highs = [], [], []

    def add(rows: sp.spmatrix, low: np.ndarray, high: np.ndarray, scale: np.ndarray) -> None:
        blocks.append(sp.diags(1.0 / scale) @ rows), lows.append(low / scale), highs.append(high / scale)

    identity = sp.identity(N * NV, format="csr")
    F = data.fixed.shape[0]  # rows among the fixed frames alone are left out: the previous window met them
    if F:
        add(identity[: F * NV], data.fixed.ravel(), data.fixed.ravel(), np.tile(step, F))
    bounded = np.flatnonzero(np.isfinite(limits.lower) | np.isfinite(limits.upper))
    inset = margin * step[bounded] * np.where(np.arange(N - F) < (EASED_FRAMES if F else 0), 0.5, 1.0)[:, None]
    add(identity[_select(N, bounded)[F * len(bounded):]], (limits.lower[bounded] + inset).ravel(),
        (limits.upper[bounded] - inset).ravel(), np.tile(step[bounded], N - F))
    for order, limit in ((1, limits.velocity * h), (2, limits.acceleration * h * h)):
        coords, first = np.flatnonzero(np.isfinite(limit)), max(F - order, 0)
        if N > order and coords.size:
            bound = np.tile(limit[coords], N - order - first)
            rows = difference(N, order)[_select(N - order, coords)[first * len(coords):]]
            add(rows, -keep * bound, keep * bound, bound)
    if data.hold is not None and data.hold[F:].any():  # a still base: Δ(x, y, ψ) = 0 (before F: already fixed)
        held = np.flatnonzero(data.hold)
        held = held[held >= max(F - 1, 0)]
        rows = difference(N, 1)[_select(N - 1, np.arange(3))].tocsr()[(held[:, None] * 3 + np.arange(3)).ravel()]
        add(rows, np.zeros(rows.shape[0]), np.zeros(rows.shape[0]), np.tile(step[:3], len(held)))
    if body_trust is not None:  # |q − q̄| ≤ δ_b on the body: the balance rows' COM error ~ ‖Δq‖², × κ/h² in the ZMP
        body = _select(N, np.arange(3, NV))[F * (NV - 3):]
        centre = data.q_lin[F:, 3:].ravel()
        add(identity[body], centre - body_trust, centre + body_trust, np.tile(step[3:], N - F))
    if N > 1:
        B, offset = _twist_rows(data.q_lin, yaw_trust is not None)
        if yaw_trust is not None:  # |ψ − ψ̄| ≤ δ: the yaw term's error, ~|Δp| δ²/2, stays far inside the margin
            yaw = _select(N, np.array([BASE_YAW]))[F:]
            add(identity[yaw], data.q_lin[F:, BASE_YAW] - yaw_trust, data.q_lin[F:, BASE_YAW] + yaw_trust,
                np.full(N - F, step[BASE_YAW]))
        first = max(F - 1, 0)
        bound = np.tile(limits.twist * h, N - 1 - first)
        add(B[3 * first:], offset[3 * first:] - keep * bound, offset[3 * first:] + keep * bound, bound)
        if N > 2:
            S = sp.diags([-1.0, 1.0], [0, 3], shape=(3 * (N - 2), 3 * (N - 1)), format="csr")[3 * max(F - 2, 0):]
            rate = np.tile(limits.twist_rate * h * h, S.shape[0] // 3)
            width = keep * rate
            if F >= 2:  # from a fixed twist beyond (1 − m) ξ_max (the previous window's yaw linearisation), the
                # first rate row allows the step back within the bound (else no continuation is feasible)
                fixed_twist = np.abs(base_twist(data.fixed[-2:], h)[0]) * h
                width[:3] += np.maximum(fixed_twist - keep * limits.twist * h, 0.0)
            add(S @ B, S @ offset - width, S @ offset + width, rate)
    if region is not None and data.balance is not None:  # rows already divided by their length scale
        G, low = balance_rows(data.balance, h, region, F)
        add(G, low, np.full(len(low), np.inf), np.ones(len(low)))
    for rows, low, high in extra:  # already scaled (the joint torques: effort.py)
        add(rows, low, high, np.ones(len(low)))
    return sp.vstack(blocks, format="csr"), np.concatenate(lows), np.concatenate(highs)


def window_qp(data: WindowData, smoothing: Smoothing, limits: RobotLimits, h: float, margin: float,
              yaw_trust: float | None = None, region: SupportRegion | None = None, body_trust: float | None = None,
              extra: tuple[tuple[sp.spmatrix, np.ndarray, np.ndarray], ...] = ()) -> SparseQP:
    """The window's :class:`SparseQP`; with ``yaw_trust`` δ the twist rows carry the yaw term and the yaw is
    held within ``δ`` of ``ψ̄``, without it the rotation is frozen (:func:`_twist_rows`); with ``region`` (and
    ``data.balance``) the balance rows; with ``body_trust`` δ_b every body joint within ``δ_b`` of ``q̄``;
    ``extra``: more scaled rows ``(G, l, u)``."""
    P, q = cost(data, smoothing, h)
    A, lower, upper = constraints(data, limits, h, margin, yaw_trust, region, body_trust, extra)
    return SparseQP(P, q, A.tocsc(), lower, upper)


def base_twist(q: np.ndarray, h: float) -> np.ndarray:
    """(N−1, 3) exact base-frame forward-difference twist ``[R(ψ_t)ᵀ (p_{t+1} − p_t); ψ_{t+1} − ψ_t] / h``."""
    linear = world_to_base(q[:-1, BASE_YAW], np.diff(q[:, BASE_XY], axis=0))
    return np.hstack([linear, np.diff(q[:, BASE_YAW:BASE_YAW + 1], axis=0)]) / h
