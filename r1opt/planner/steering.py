"""Steering targets chosen over a whole clip: which of a wheel's equivalent angles ``φ + kπ`` to steer to, and when.

Online, the decoder steers each wheel to the equivalent nearest its previous target (paper §9.2), which is
optimal frame by frame but blind to the joint limits ahead: a wheel whose contact direction keeps turning one
way reaches its steering limit and must swing by π to the other equivalent, at whatever speed the base has
then (on CMU 01_03 at 0.6 m/s: the wheel lags its heading for π / φ̇_max = 0.5 s and the base twist re-composed
from the wheels is off by up to 0.58 m/s). A planned clip is known in full, so the representation sequence is
chosen for the clip: per wheel, over its moving frames ``m_0 < m_1 < …`` (hysteresis state ``h = 1``), among the
in-range equivalents ``C_j = {θ_{m_j} + kπ ∈ [φ_lo, φ_hi]}`` of the contact heading θ, the sequence minimising

    Σ_j  s_{m_j} · max(0, |φ_j − φ_{j−1}| − (m_j − m_{j−1}) φ̇_max Δt)

— each frame's steering the rate bound cannot cover, weighted by the contact speed ``s`` at which the wheel
runs misaligned (a steering lag of α costs ``s sin α`` of contact velocity) — by dynamic programming (Viterbi
over the ≤ 3 equivalents a frame: the transition costs built for all frames and wheels at once, then one (W, K, K)
min-plus step a frame). A necessary swing so lands where the wheel is slowest or stopped; where the contact
direction winds through more than the steering range with no slow frame between, one at speed remains, and
:mod:`r1opt.planner.slip` slows the time there. While a wheel is held (``h = 0``) its target is already the next
moving frame's (it turns to its next heading while the base is still; at the clip start this is the first moving
heading), after its last moving frame the last one is held.
"""

from __future__ import annotations

import math

import numpy as np

#: tie-break per radian of steering between equally cheap equivalents: the nearer one (the online rule's choice)
_NEARER = 1e-9


def equivalents(heading: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """(T, W, K) angles ``heading + kπ`` within ``[lower, upper]`` of (T, W) headings, smallest first, NaN past the
    last (``K = ⌊(upper − lower)/π⌋ + 1``; at least one for a range of π or more)."""
    count = int(np.floor(np.max(upper - lower) / math.pi + 1e-9)) + 1
    first = np.ceil((lower - heading) / math.pi - 1e-12)
    angle = heading[..., None] + (first[..., None] + np.arange(count)) * math.pi
    return np.where(angle <= upper[:, None] + 1e-12, np.clip(angle, lower[:, None], upper[:, None]), np.nan)


def _transitions(candidates: np.ndarray, speed: np.ndarray, moving: np.ndarray, start: np.ndarray | None,
                 step: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(T, W, K, K) costs from equivalent p of a wheel's previous moving frame (or of its start) to equivalent c of
    frame t, identity where the wheel is held, and the (T, W, K) equivalents each frame carries (module docstring)."""
    T, W, K = candidates.shape
    frames = np.arange(T)[:, None]
    last = np.maximum.accumulate(np.where(moving, frames, -1), axis=0)  # latest moving frame at or before t
    origin = np.full((1, W, K), np.nan)
    origin[0, :, 0] = 0.0 if start is None else start
    carried = np.concatenate([origin, candidates])[last + 1, np.arange(W)]  # (T, W, K): frame −1 is the origin
    before = np.concatenate([origin, carried[:-1]])
    previous_moving = np.concatenate([np.full((1, W), -1), last[:-1]])
    reach = (frames - previous_moving) * step
    weight = speed if start is not None else np.where(previous_moving < 0, 0.0, speed)  # a clip start is free
    distance = np.abs(carried[:, :, None, :] - before[:, :, :, None])  # [t, w, p, c]
    cost = weight[..., None, None] * np.maximum(0.0, distance - reach[..., None, None]) + _NEARER * distance
    cost = np.where(np.isnan(cost), np.inf, cost)
    identity = np.where(np.eye(K, dtype=bool), 0.0, np.inf)
    return np.where(moving[..., None, None], cost, identity), carried


def planned_targets(heading: np.ndarray, speed: np.ndarray, moving: np.ndarray, start: np.ndarray | None,
                    lower: np.ndarray, upper: np.ndarray, step: np.ndarray) -> np.ndarray:
    """(T, W) steering targets of (T, W) contact headings, speeds and hysteresis states (module docstring): the
    Viterbi recursion over each wheel's in-range equivalents, then every frame takes the choice of the next moving
    frame at or after it (the last one after the last).

    ``start``: the (W,) targets before the clip (the decoder state it continues from), or None at a clip start
    (the first equivalent is then free). ``step``: ``φ̇_max Δt`` per wheel.
    """
    T, W = heading.shape
    candidates = equivalents(heading, lower, upper)
    transitions, carried = _transitions(candidates, speed, moving, start, step)
    K = candidates.shape[2]
    cost = np.where(np.arange(K) == 0, 0.0, np.inf) * np.ones((W, 1))
    back = np.empty((T, W, K), dtype=int)
    for t in range(T):
        total = cost[:, :, None] + transitions[t]
        back[t] = total.argmin(axis=1)
        cost = total.min(axis=1)
    slot = cost.argmin(axis=1)
    chosen = np.empty((T, W))
    rows = np.arange(W)
    for t in range(T - 1, -1, -1):
        chosen[t] = carried[t, rows, slot]
        slot = back[t, rows, slot]
    held = np.zeros(W) if start is None else np.asarray(start, dtype=float)
    following = np.minimum.accumulate(np.where(moving, np.arange(T)[:, None], T)[::-1], axis=0)[::-1]
    last_moving = np.where(moving.any(axis=0), T - 1 - np.argmax(moving[::-1], axis=0), -1)
    index = np.where(following < T, following, last_moving)  # the next moving frame, else the last one
    return np.where(index >= 0, chosen[np.maximum(index, 0), rows], held)
