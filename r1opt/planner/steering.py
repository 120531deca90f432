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
over the ≤ 3 equivalents a frame). A necessary swing so lands where the wheel is slowest or stopped.
While a wheel is held (``h = 0``) its target is already the next moving frame's (it turns to its next heading
while the base is still; at the clip start this is the first moving heading), after its last moving frame
the last one is held.
"""

from __future__ import annotations

import math

import numpy as np

#: tie-break per radian of steering between equally cheap equivalents: the nearer one (the online rule's choice)
_NEARER = 1e-9


def equivalents(heading: float, lower: float, upper: float) -> list[float]:
    """The angles ``heading + kπ`` within ``[lower, upper]`` (at least one for a range of π or more)."""
    first, last = math.ceil((lower - heading) / math.pi - 1e-12), math.floor((upper - heading) / math.pi + 1e-12)
    return [min(max(heading + k * math.pi, lower), upper) for k in range(first, last + 1)]


def _moving_choice(frames: list[int], heading: list[float], speed: list[float], start: float | None,
                   lower: float, upper: float, step: float) -> list[float]:
    """The cost-minimising equivalent at each moving frame of one wheel (module docstring)."""
    candidates = [equivalents(heading[t], lower, upper) for t in frames]
    origin = 0.0 if start is None else start
    reach = (frames[0] + 1) * step
    cost = [(0.0 if start is None else speed[frames[0]] * max(0.0, abs(c - origin) - reach)) + _NEARER * abs(c - origin)
            for c in candidates[0]]
    back: list[list[int]] = []
    for j in range(1, len(frames)):
        s, reach, previous = speed[frames[j]], (frames[j] - frames[j - 1]) * step, candidates[j - 1]
        links, new_cost = [], []
        for c in candidates[j]:
            options = [cost[p] + s * max(0.0, abs(c - a) - reach) + _NEARER * abs(c - a)
                       for p, a in enumerate(previous)]
            best = min(range(len(options)), key=options.__getitem__)
            links.append(best)
            new_cost.append(options[best])
        back.append(links)
        cost = new_cost
    index = min(range(len(cost)), key=cost.__getitem__)
    chosen = [candidates[-1][index]]
    for j in range(len(frames) - 2, -1, -1):
        index = back[j][index]
        chosen.append(candidates[j][index])
    return chosen[::-1]


def planned_targets(heading: np.ndarray, speed: np.ndarray, moving: np.ndarray, start: np.ndarray | None,
                    lower: np.ndarray, upper: np.ndarray, step: np.ndarray) -> np.ndarray:
    """(T, 3) steering targets of (T, 3) contact headings, speeds and hysteresis states (module docstring).

    ``start``: the targets before the clip (the decoder state it continues from), or None at a clip start
    (the first equivalent is then free). ``step``: ``φ̇_max Δt`` per wheel.
    """
    T = len(heading)
    out = np.empty((T, heading.shape[1]))
    for i in range(heading.shape[1]):
        frames = np.flatnonzero(moving[:, i])
        held = 0.0 if start is None else float(start[i])
        if len(frames) == 0:
            out[:, i] = held
            continue
        chosen = _moving_choice(frames.tolist(), heading[:, i].tolist(), speed[:, i].tolist(),
                                None if start is None else held, float(lower[i]), float(upper[i]), float(step[i]))
        # every frame takes the choice of the next moving frame at or after it, the last one after the last
        following = np.minimum(np.searchsorted(frames, np.arange(T)), len(frames) - 1)
        out[:, i] = np.asarray(chosen)[following]
    return out
