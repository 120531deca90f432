"""The per-frame IK's arm pass in the trajectory QP: re-rooted arm rows and yielding orientation weights.

The IK's arm pass (:meth:`~r1opt.retarget.retargeter.Retargeter._reroot_arms`, ``[retarget.reroot]``) moves every
target of an arm chain by ``d = ρ_c (p_s(q) − p*_s)`` — ``ρ_c`` the squat gate's ρ_t or the shoulder's own miss
ramp, whichever is larger — and scales the chain's orientation weights by
``σ_c = 1 − (1 − r) clip((e_c − e_0) / e_r, 0, 1)`` where its worst shoulder-relative elbow / wrist error ``e_c``
exceeds ``e_0``. Refitting the clip with the plain stage-2 table undoes that (01_03's worst-side elbow / wrist mean
0.089 / 0.079 m after the IK, 0.124 / 0.119 after such a stage), so the stage's rows follow the pass:

* the elbow and wrist position rows are re-rooted exactly, in the linearisation: with the shift moving with the
  shoulder, ``e_j − ρ_c e_s`` and ``J_j − ρ_c J_s`` (the shoulder's own row keeps its absolute target, so the
  torso is still pulled toward it);
* the chain's orientation rows carry ``w_R σ_c``, with ``e_c`` measured at the per-frame solution. There the
  arm pass has already lowered ``e_c``, so the ramp starts ``e_r`` earlier than the IK's (``yield_lead``): a frame
  the pass brought just below ``e_0`` keeps the weights it was solved with.

``ρ_c`` and ``σ_c`` are computed once per clip at the per-frame solution and resampled with it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from r1opt.config import Config
from r1opt.qp import TASK_ROWS
from r1opt.retarget.retargeter import arm_chains
from r1opt.retarget.trajectory.timescale import interpolate


@dataclass(frozen=True)
class ArmRows:
    """Each chain's task columns (shoulder first) in the stage's task order and the ``[retarget.reroot]`` ramps."""

    chains: tuple[tuple[int, ...], ...]
    start: float
    ramp: float
    arm_start: float
    arm_ramp: float
    orientation_scale: float

    @classmethod
    def of(cls, cfg: Config, links: tuple[str, ...], lead: float) -> "ArmRows | None":
        """From the config (None with ``[retarget.reroot] enabled`` false: the IK ran no such pass);
        ``lead`` (m): how much earlier than the IK's ``arm_start`` the orientation weights yield."""
        reroot = cfg.retarget.reroot
        if not reroot.enabled:
            return None
        chains = tuple(tuple(links.index(link) for link in chain) for chain in arm_chains(cfg).values())
        return cls(chains, reroot.start, reroot.ramp, max(reroot.arm_start - lead, 0.0), reroot.arm_ramp,
                   reroot.orientation_scale)

    def state(self, error: np.ndarray, override: np.ndarray) -> "ArmState":
        """``ρ_c`` and ``σ_c`` (N, C) from task residuals ``error`` (N, 6L) at the per-frame solution and the squat
        gate's ρ_t (N,) (module docstring)."""
        position = error.reshape(len(error), -1, 2, 3)[:, :, 0]
        rho, sigma = [], []
        for chain in self.chains:
            miss = position[:, list(chain)]  # (N, 3, 3): shoulder, elbow, wrist
            shoulder = np.linalg.norm(miss[:, 0], axis=1)
            relative = np.linalg.norm(miss[:, 1:] - miss[:, :1], axis=2).max(axis=1)
            rho.append(np.maximum(override, _ramp(shoulder, self.start, self.ramp)))
            sigma.append(1.0 - (1.0 - self.orientation_scale) * _ramp(relative, self.arm_start, self.arm_ramp))
        return ArmState(self.chains, np.stack(rho, axis=1), np.stack(sigma, axis=1))


@dataclass(frozen=True)
class ArmState:
    """Per frame and chain: the re-rooting weight ``ρ_c`` and the orientation factor ``σ_c`` (N, C)."""

    chains: tuple[tuple[int, ...], ...]
    rho: np.ndarray
    sigma: np.ndarray

    def subset(self, frames: slice) -> "ArmState":
        return ArmState(self.chains, self.rho[frames], self.sigma[frames])

    def resampled(self, s: np.ndarray) -> "ArmState":
        """At fractional source frames ``s`` (the stage's time map)."""
        return ArmState(self.chains, interpolate(self.rho, s), interpolate(self.sigma, s))

    def rows(self, error: np.ndarray, jacobian: np.ndarray,
             row_weights: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Residuals (N, 6L) and Jacobians (N, 6L, 21) with each chain's elbow / wrist position rows re-rooted at
        its shoulder, ``e_j − ρ_c e_s`` and ``J_j − ρ_c J_s`` (copies), and the (N, 6L) row weights with the chain's
        orientation rows scaled by ``σ_c``."""
        error, jacobian = error.copy(), jacobian.copy()
        weights = np.tile(row_weights, (len(error), 1))
        for c, chain in enumerate(self.chains):
            shoulder = slice(TASK_ROWS * chain[0], TASK_ROWS * chain[0] + 3)
            rho = self.rho[:, c]
            for link in chain[1:]:
                rows = slice(TASK_ROWS * link, TASK_ROWS * link + 3)
                error[:, rows] -= rho[:, None] * error[:, shoulder]
                jacobian[:, rows] -= rho[:, None, None] * jacobian[:, shoulder]
            for link in chain:
                weights[:, TASK_ROWS * link + 3:TASK_ROWS * (link + 1)] *= self.sigma[:, c, None]
        return error, jacobian, weights


def _ramp(value: np.ndarray, start: float, width: float) -> np.ndarray:
    """``clip((value − start) / width, 0, 1)``."""
    return np.clip((value - start) / width, 0.0, 1.0)
