"""Where the wheels still turn towards their headings, the clip slows down: the slip of a lagging wheel.

A wheel steered at ``φ`` whose contact moves at ``v_i`` rolls along ``φ`` and slips sideways at
``u_i = ‖v_i‖ |sin(θ_i − φ)|`` (θ the contact heading; the decoder rolls at the projection on ``φ``). The steering
turns at most ``φ̇_max``, so where the target jumps — a wheel whose contact direction winds past its steering limit
must swing by π to the other equivalent; :mod:`r1opt.planner.steering` puts that where the contact is slowest but
cannot avoid it — the wheel lags for up to π / φ̇_max, and at speed the base twist re-composed from the wheels
leaves the planned one (CMU 01_03: nine swings at 0.11–0.28 m/s, up to 0.17 m/s of twist error). The lag runs in
real time whatever the speed, and the slip with it scales with the speed: the error ``e_t`` of the twist the wheels
realise (least squares over the three, :func:`~r1opt.planner.decoder.twist_errors`) is cut by slowing the
clip's time there, not its path: over each run of moving frames ``[a, b)`` with ``e_t > e_max`` the path speed is
bounded by

    ṡ ≤ r ṡ_a,   r = min_{t∈[a,b)} e_max / e_t,

over the path stretch the slowed run covers, ``[s_a, s_a + (b − a) Δt r ṡ_a]`` (the run keeps its real duration),
widened by a frame each way (the steering targets of the re-timed clip may move a little).
TOPP-RA then re-times the whole clip with these bounds beside every other limit (the base and the body slow down
before and speed up after within their acceleration bounds), and the clip is planned and decoded again.
"""

from __future__ import annotations

import numpy as np

from r1opt.planner.decoder import WheelCommands, WheelGeometry, twist_errors


def slip_speed_bounds(geometry: WheelGeometry, wheels: WheelCommands, twist: np.ndarray, path_time: np.ndarray,
                      time_scale: np.ndarray, fps: float, error_max: float, moving_speed: float, path_frames: int
                      ) -> np.ndarray | None:
    """(N,) bounds on ṡ at the N frames of the clip's own path (1 where free) from decoded ``wheels`` of (T, 3) planned
    twists at a timing ``path_time`` (s(t_k), s) / ``time_scale`` (ṡ), or None where the wheels realise every twist
    within ``error_max`` wherever the base moves (:func:`~r1opt.planner.decoder.twist_errors`; module docstring)."""
    error, moving = twist_errors(geometry, wheels, twist, moving_speed)
    over = (error > error_max) & moving
    if not over.any():
        return None
    bounds = np.ones(path_frames)
    edges = np.flatnonzero(np.diff(np.r_[0, over.astype(int), 0]))
    for a, b in zip(edges[::2], edges[1::2]):
        ratio = float(error_max / error[a:b].max())
        start = path_time[a] * fps
        end = start + (b - a) * ratio * time_scale[a]
        lo, hi = max(int(np.floor(start)) - 1, 0), min(int(np.ceil(end)) + 1, path_frames - 1)
        bounds[lo : hi + 1] = np.minimum(bounds[lo : hi + 1], ratio * time_scale[a])
    return bounds
