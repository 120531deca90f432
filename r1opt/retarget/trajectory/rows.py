"""Constraint rows of the trajectory QP in a fixed-width layout, and their assembly into one sparse matrix.

Every row class of the window QP (:mod:`~r1opt.retarget.trajectory.problem`) touches a fixed number ``W`` of
columns per row — one for a bound on a coordinate, ``k + 1`` for a difference of order ``k``, ``3·21`` for a ZMP
or torque row over frames ``t − 1 … t + 1`` — so a class is two (R, W) arrays, its columns (ascending along each
row) and their values, with its bounds ``l ≤ A x ≤ u``. The rows of a window are then one CSR matrix whose row
pointers are a running sum of the widths: stacking the classes copies their values once, with no sparse-format
conversion per linearisation. (Structural zeros a class carries, e.g. the base columns of a COM row, stay stored.)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
import scipy.sparse as sp


@dataclass(frozen=True)
class Rows:
    """``lower ≤ A x ≤ upper`` for R rows, row ``r`` with values ``values[r]`` at the (ascending) ``columns[r]``;
    hard, or elastic with a ``penalty`` ρ > 0 per unit of violation of a row as stored (after :meth:`scaled`):
    :class:`~r1opt.retarget.trajectory.admm.SparseQP`."""

    columns: np.ndarray  # (R, W) int
    values: np.ndarray  # (R, W)
    lower: np.ndarray  # (R,)
    upper: np.ndarray  # (R,)
    penalty: float = 0.0

    @classmethod
    def bounds(cls, index: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> "Rows":
        """``lower ≤ x[index] ≤ upper`` (one coordinate a row)."""
        return cls(index[:, None], np.ones((len(index), 1)), lower, upper)

    def __len__(self) -> int:
        return len(self.lower)

    def scaled(self, scale: np.ndarray | float) -> "Rows":
        """Every row divided by its ``scale`` (R,) (or one for all)."""
        scale = np.broadcast_to(np.asarray(scale, dtype=float), self.lower.shape)
        return Rows(self.columns, self.values / scale[:, None], self.lower / scale, self.upper / scale, self.penalty)

    def elastic(self, penalty: float) -> "Rows":
        """The same rows with ``penalty`` (0: hard)."""
        return Rows(self.columns, self.values, self.lower, self.upper, penalty)


def stack(blocks: Sequence[Rows], n: int) -> tuple[sp.csr_matrix, np.ndarray, np.ndarray, np.ndarray | None]:
    """``(A, l, u, ρ)`` of the row classes one below the other; ``A`` in CSR with sorted column indices, ``ρ`` the
    rows' penalties (None where every row is hard)."""
    blocks = [b for b in blocks if len(b)]
    if not blocks:
        return sp.csr_matrix((0, n)), np.zeros(0), np.zeros(0), None
    widths = np.concatenate([np.full(len(b), b.columns.shape[1]) for b in blocks])
    indptr = np.zeros(len(widths) + 1, dtype=np.int32)
    np.cumsum(widths, out=indptr[1:])
    indices = np.concatenate([b.columns.ravel() for b in blocks]).astype(np.int32, copy=False)
    data = np.concatenate([b.values.ravel() for b in blocks])
    A = sp.csr_matrix((data, indices, indptr), shape=(len(widths), n))
    A.has_sorted_indices = True  # ascending within every row by construction
    penalty = np.concatenate([np.full(len(b), b.penalty) for b in blocks]) if any(b.penalty for b in blocks) else None
    return A, np.concatenate([b.lower for b in blocks]), np.concatenate([b.upper for b in blocks]), penalty
