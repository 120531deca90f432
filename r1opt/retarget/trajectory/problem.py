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
  within the effort limits (:mod:`~r1opt.retarget.trajectory.effort`, the same frames); both elastic (an L1 penalty
  per unit of violation, :class:`~r1opt.retarget.trajectory.admm.SparseQP`): the QP is feasible whatever they ask.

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
from r1opt.retarget.trajectory.rows import Rows, stack

NV = 21  # coordinates per frame
#: free frames after the fixed ones whose position limits are inset by m/2 only (a joint braking at its limit
#: in the previous window, met there within the solver's tolerance, stops within them)
EASED_FRAMES = 10
BASE_XY, BASE_YAW = slice(0, 2), 2
COEFFICIENTS = {1: (-1.0, 1.0), 2: (1.0, -2.0, 1.0), 3: (-1.0, 3.0, -3.0, 1.0)}  # forward differences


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


def difference(frames: int, order: int) -> sp.csr_matrix:
    """(``(N − order)·21``, ``N·21``) forward difference of ``order`` along time, per coordinate (time-major)."""
    n = frames * NV
    rows = max(frames - order, 0) * NV
    return sp.diags(COEFFICIENTS[order], [NV * k for k in range(order + 1)], shape=(rows, n), format="csr")


def _select(frames: int, coords: np.ndarray, rows_per_frame: int | None = None) -> np.ndarray:
    """Row indices of ``coords`` (per-frame indices) in a time-major stack of ``frames`` frames."""
    return (np.arange(frames)[:, None] * (rows_per_frame or NV) + coords[None, :]).ravel()


@dataclass(frozen=True)
class _Pattern:
    """The CSC structure of ``P`` for a window of N frames — the 21 × 21 block of every frame and each coordinate's
    couplings up to three frames apart (the jerk term) — and where the blocks and the diagonal sit in its values."""

    indptr: np.ndarray
    indices: np.ndarray
    blocks: np.ndarray  # (N·21·21,) value positions of the blocks, in (frame, row, column) order
    diagonal: np.ndarray  # (N·21,)

    def positions(self, matrix: sp.spmatrix) -> np.ndarray:
        """Value positions of the entries of a matrix of this pattern (or a part of it), in its COO order."""
        coo = matrix.tocoo()
        return self._find(coo.row, coo.col)

    def _find(self, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
        n = len(self.indptr) - 1
        keys = np.repeat(np.arange(n, dtype=np.int64), np.diff(self.indptr)) * n + self.indices
        return np.searchsorted(keys, cols.astype(np.int64) * n + rows)


@lru_cache(maxsize=4)
def _pattern(frames: int) -> _Pattern:
    """:class:`_Pattern` of ``frames`` frames, built once per window length (a clip's: its windows' three and its
    own, for the smoothed solve; the last clip's are the ones kept)."""
    n = frames * NV
    index = np.arange(frames)[:, None] * NV + np.arange(NV)[None, :]
    rows = np.broadcast_to(index[:, :, None], (frames, NV, NV)).ravel()
    cols = np.broadcast_to(index[:, None, :], (frames, NV, NV)).ravel()
    blocks = sp.csc_matrix((np.ones(len(rows)), (rows, cols)), shape=(n, n))
    offsets = [NV * k for k in range(-3, 4) if abs(NV * k) < n]
    template = (blocks + sp.diags([np.ones(n - abs(k)) for k in offsets], offsets, shape=(n, n))).tocsc()
    template.sort_indices()
    pattern = _Pattern(template.indptr, template.indices, np.zeros(0, int), np.zeros(0, int))
    return _Pattern(template.indptr, template.indices, pattern._find(rows, cols),
                    pattern._find(np.arange(n), np.arange(n)))


@lru_cache(maxsize=4)
def _smoothing_values(frames: int, acceleration: tuple[float, ...], jerk: tuple[float, ...], h: float) -> np.ndarray:
    """Values (in :func:`_pattern`'s layout) of ``Σₖ Dₖᵀ diag(w / h^{2k}) Dₖ``: the same for every window of a clip
    of this length, built once."""
    pattern = _pattern(frames)
    values = np.zeros(len(pattern.indices))
    for order, weight in ((2, np.array(acceleration)), (3, np.array(jerk))):
        if frames > order and np.any(weight > 0):
            D = difference(frames, order)
            block = (D.T @ sp.diags(np.tile(weight / h ** (2 * order), frames - order)) @ D).tocoo()
            np.add.at(values, pattern.positions(block), block.data)
    return values


def cost(data: WindowData, smoothing: Smoothing, h: float) -> tuple[sp.csc_matrix, np.ndarray]:
    """``P = 2 CᵀC`` and ``q = −2 Cᵀd`` of the sum of squares ``Σ ‖C x − d‖²`` of every term (module
    docstring), term by term: the task blocks ``2 J_tᵀ W J_t`` and ``2 J_tᵀ W (e_t − J_t q̄_t)``, the diagonal of
    the anchor and Levenberg terms, and ``2 Dₖᵀ diag(w / h^{2k}) Dₖ`` of the differences of order ``k`` (their
    values cached per window length: only the blocks and the diagonal are filled per linearisation)."""
    N = data.frames
    weighted = np.broadcast_to(data.weights, data.error.shape)[:, :, None] * data.jacobian  # W_t J_t
    blocks = np.matmul(weighted.transpose(0, 2, 1), data.jacobian)
    linear = np.einsum("nrc,nr->nc", weighted, np.einsum("nrc,nc->nr", data.jacobian, data.q_lin) - data.error)
    pattern = _pattern(N)
    values = _smoothing_values(N, tuple(smoothing.acceleration), tuple(smoothing.jerk), h).copy()
    values[pattern.blocks] += blocks.ravel()
    values[pattern.diagonal] += smoothing.anchor.ravel() + smoothing.levenberg
    q = linear.ravel() + smoothing.anchor.ravel() * data.anchor.ravel() + smoothing.levenberg * data.q_lin.ravel()
    P = sp.csc_matrix((2.0 * values, pattern.indices, pattern.indptr), shape=(N * NV, N * NV))
    P.has_sorted_indices = True
    return P, -2.0 * q


def _differences(frames: np.ndarray, coords: np.ndarray, order: int) -> tuple[np.ndarray, np.ndarray]:
    """Columns and values (R, order + 1) of the forward differences of ``order`` from each of ``frames`` of each
    of ``coords`` (time-major: the rows of :func:`difference` at those frames and coordinates)."""
    start = (frames[:, None] * NV + coords[None, :]).ravel()
    columns = start[:, None] + NV * np.arange(order + 1)
    return columns, np.broadcast_to(np.array(COEFFICIENTS[order]), columns.shape)


def _base_columns(first: np.ndarray, span: int) -> np.ndarray:
    """(R, 3·span) columns of the base's x, y, yaw on frames ``first … first + span − 1`` of each row."""
    return (first[:, None, None] + np.arange(span)[None, :, None]) * NV + np.arange(3)[None, None, :]


def _twist_rows(q_lin: np.ndarray, first_order: bool) -> tuple[np.ndarray, np.ndarray]:
    """Coefficients ``K`` (N−1, 3, 2, 3) — per transition ``t``, twist component, frame ``t`` / ``t + 1`` and base
    coordinate — and offsets ``b`` (N−1, 3) with ``ξ_t h ≈ K_t [q_t; q_{t+1}]_base − b_t`` (yaw-linearised, module
    docstring; without ``first_order`` the rotation is frozen at ``ψ̄``, ``R(ψ)ᵀΔp ≈ R(ψ̄)ᵀΔp``)."""
    yaw = q_lin[:-1, BASE_YAW]
    c, s = np.cos(yaw), np.sin(yaw)
    dx, dy = np.diff(q_lin[:, 0]), np.diff(q_lin[:, 1])
    g_x, g_y = -s * dx + c * dy, -c * dx - s * dy  # (dRᵀ/dψ) Δp̄
    if not first_order:
        g_x, g_y = np.zeros_like(g_x), np.zeros_like(g_y)
    zero, one = np.zeros_like(c), np.ones_like(c)
    K = np.stack([np.stack([np.stack([-c, -s, g_x], -1), np.stack([c, s, zero], -1)], -2),
                  np.stack([np.stack([s, -c, g_y], -1), np.stack([-s, c, zero], -1)], -2),
                  np.stack([np.stack([zero, zero, -one], -1), np.stack([zero, zero, one], -1)], -2)], 1)
    return K, np.stack([g_x * yaw, g_y * yaw, zero], axis=1)


def step_scale(limits: RobotLimits, h: float) -> np.ndarray:
    """(21,) the largest step of each coordinate in one frame, ``v_max h`` (the base's: its twist bound × h)."""
    base = np.array([limits.twist[0], limits.twist[0], limits.twist[2]])
    return np.where(np.isfinite(limits.velocity), limits.velocity, np.r_[base, np.ones(NV - 3)]) * h


def limit_rows(data: WindowData, limits: RobotLimits, h: float, margin: float) -> list[Rows]:
    """The rows of a window that do not depend on its linearisation point (module docstring): the fixed frames,
    position limits, joint speed and acceleration and the held base, every row divided by its limit (difference
    rows: ``|row| ≤ 1 − m``) or, for position and fixed-frame rows, by the coordinate's largest step in one frame:
    a violation of ``ε`` in any row is then a fraction ``ε`` of a limit or of one frame's step."""
    N, keep, step = data.frames, 1.0 - margin, step_scale(limits, h)
    F = data.fixed.shape[0]  # rows among the fixed frames alone are left out: the previous window met them
    blocks = [Rows.bounds(np.arange(F * NV), data.fixed.ravel(), data.fixed.ravel()).scaled(np.tile(step, F))]
    bounded = np.flatnonzero(np.isfinite(limits.lower) | np.isfinite(limits.upper))
    inset = margin * step[bounded] * np.where(np.arange(N - F) < (EASED_FRAMES if F else 0), 0.5, 1.0)[:, None]
    blocks.append(Rows.bounds(_select(N, bounded)[F * len(bounded):], (limits.lower[bounded] + inset).ravel(),
                              (limits.upper[bounded] - inset).ravel()).scaled(np.tile(step[bounded], N - F)))
    for order, limit in ((1, limits.velocity * h), (2, limits.acceleration * h * h)):
        coords, first = np.flatnonzero(np.isfinite(limit)), max(F - order, 0)
        if N > order and coords.size:
            bound = np.tile(limit[coords], N - order - first)
            columns, values = _differences(np.arange(first, N - order), coords, order)
            blocks.append(Rows(columns, values / bound[:, None], np.full(len(bound), -keep), np.full(len(bound), keep)))
    if data.hold is not None and data.hold[F:].any():  # a still base: Δ(x, y, ψ) = 0 (before F: already fixed)
        held = np.flatnonzero(data.hold)
        held = held[held >= max(F - 1, 0)]
        columns, values = _differences(held, np.arange(3), 1)
        zero = np.zeros(len(columns))
        blocks.append(Rows(columns, values, zero, zero).scaled(np.tile(step[:3], len(held))))
    return blocks


def constraints(data: WindowData, limits: RobotLimits, h: float, margin: float, yaw_trust: float | None = None,
                region: SupportRegion | None = None, body_trust: float | None = None,
                extra: tuple[Rows, ...] = (), fixed_rows: list[Rows] | None = None
                ) -> tuple[sp.csr_matrix, np.ndarray, np.ndarray, np.ndarray | None]:
    """``(A, l, u, ρ)`` (:func:`~r1opt.retarget.trajectory.rows.stack`) of every constraint of the window (module
    docstring), scaled as :func:`limit_rows`' (the trust regions by one frame's step, the twist rows by their
    bounds); ``fixed_rows``: :func:`limit_rows` of the window when already built (the same at every linearisation)."""
    N, keep, step = data.frames, 1.0 - margin, step_scale(limits, h)
    F = data.fixed.shape[0]
    blocks = list(limit_rows(data, limits, h, margin) if fixed_rows is None else fixed_rows)
    if body_trust is not None:  # |q − q̄| ≤ δ_b on the body: the balance rows' COM error ~ ‖Δq‖², × κ/h² in the ZMP
        centre = data.q_lin[F:, 3:].ravel()
        blocks.append(Rows.bounds(_select(N, np.arange(3, NV))[F * (NV - 3):], centre - body_trust,
                                  centre + body_trust).scaled(np.tile(step[3:], N - F)))
    if N > 1:
        K, offset = _twist_rows(data.q_lin, yaw_trust is not None)
        if yaw_trust is not None:  # |ψ − ψ̄| ≤ δ: the yaw term's error, ~|Δp| δ²/2, stays far inside the margin
            yaw = data.q_lin[F:, BASE_YAW]
            blocks.append(Rows.bounds(_select(N, np.array([BASE_YAW]))[F:], yaw - yaw_trust,
                                      yaw + yaw_trust).scaled(step[BASE_YAW]))
        first = max(F - 1, 0)
        bound = np.tile(limits.twist * h, N - 1 - first)
        b = offset[first:].ravel()
        columns = np.repeat(_base_columns(np.arange(first, N - 1), 2).reshape(-1, 6), 3, axis=0)
        blocks.append(Rows(columns, K[first:].reshape(-1, 6), b - keep * bound, b + keep * bound).scaled(bound))
        if N > 2:
            first = max(F - 2, 0)
            rate = np.tile(limits.twist_rate * h * h, N - 2 - first)
            width = keep * rate
            if F >= 2:  # from a fixed twist beyond (1 − m) ξ_max (the previous window's yaw linearisation), the
                # first rate row allows the step back within the bound where that is more than its own width (else
                # no continuation is feasible); widened by the whole excess, a window used it as extra rate (draw
                # 58615687 of the limits test: 1.025 of the twist rate after a junction at 0.953 of the twist)
                fixed_twist = np.abs(base_twist(data.fixed[-2:], h)[0]) * h
                width[:3] += np.maximum(fixed_twist - keep * limits.twist * h - width[:3], 0.0)
            before, after = K[first:-1], K[first + 1:]  # the twist of transitions t and t + 1
            change = np.concatenate([-before[:, :, :1], after[:, :, :1] - before[:, :, 1:], after[:, :, 1:]], axis=2)
            b = (offset[first + 1:] - offset[first:-1]).ravel()
            columns = np.repeat(_base_columns(np.arange(first, N - 2), 3).reshape(-1, 9), 3, axis=0)
            blocks.append(Rows(columns, change.reshape(-1, 9), b - width, b + width).scaled(rate))
    if region is not None and data.balance is not None:  # rows already divided by their length scale
        blocks.extend(balance_rows(data.balance, h, region, F))
    blocks.extend(extra)  # already scaled (the joint torques: effort.py)
    return stack(blocks, N * NV)


def window_qp(data: WindowData, smoothing: Smoothing, limits: RobotLimits, h: float, margin: float,
              yaw_trust: float | None = None, region: SupportRegion | None = None, body_trust: float | None = None,
              extra: tuple[Rows, ...] = (), fixed_rows: list[Rows] | None = None) -> SparseQP:
    """The window's :class:`SparseQP` (``A`` in CSR); with ``yaw_trust`` δ the twist rows carry the yaw term and the
    yaw is held within ``δ`` of ``ψ̄``, without it the rotation is frozen (:func:`_twist_rows`); with ``region``
    (and ``data.balance``) the balance rows; with ``body_trust`` δ_b every body joint within ``δ_b`` of ``q̄``;
    ``extra``: more scaled rows; ``fixed_rows``: the window's :func:`limit_rows` when already built."""
    P, q = cost(data, smoothing, h)
    return SparseQP(P, q, *constraints(data, limits, h, margin, yaw_trust, region, body_trust, extra, fixed_rows))


def base_twist(q: np.ndarray, h: float) -> np.ndarray:
    """(N−1, 3) exact base-frame forward-difference twist ``[R(ψ_t)ᵀ (p_{t+1} − p_t); ψ_{t+1} − ψ_t] / h``."""
    linear = world_to_base(q[:-1, BASE_YAW], np.diff(q[:, BASE_XY], axis=0))
    return np.hstack([linear, np.diff(q[:, BASE_YAW:BASE_YAW + 1], axis=0)]) / h
