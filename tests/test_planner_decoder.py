"""Three-wheel decoder (paper §9.2–9.3): inversion, equivalent steering, hysteresis, bounds."""

from __future__ import annotations

import numpy as np
import pytest

from r1opt.planner import WheelCommands, WheelDecoder, WheelGeometry
from r1opt.planner.decoder import recomposition_error, speed_hysteresis
from r1opt.planner.slip import slip_speed_bounds

DT = 1.0 / 30.0


@pytest.fixture(scope="module")
def geometry(full_robot) -> WheelGeometry:
    return WheelGeometry.from_model(full_robot)


@pytest.fixture(scope="module")
def decoder(geometry, cfg) -> WheelDecoder:
    return WheelDecoder(geometry, cfg.planner.decoder, DT)


def test_geometry_comes_from_the_model(geometry, full_robot):
    full_robot.update(full_robot.neutral())
    assert np.allclose(geometry.contacts, full_robot.wheel_contact_points()[:, :2])
    assert geometry.radius == full_robot.wheel_radius
    assert np.linalg.matrix_rank(np.c_[geometry.contacts, np.ones(3)]) == 3  # three non-collinear wheels


def test_decoding_then_recomposing_gives_the_twist_back(decoder, geometry, cfg):
    rng = np.random.default_rng(0)
    twists = rng.uniform([-1.0, -1.0, -1.5], [1.0, 1.0, 1.5], size=(300, 3))
    speeds = np.linalg.norm(geometry.contact_velocities(twists), axis=-1)
    twists = twists[(speeds > cfg.planner.decoder.s_on).all(axis=1)]
    assert len(twists) > 200
    for twist in twists:  # each twist from a fresh decoder state: no rate limit is active
        wheels = decoder.decode(twist[None])
        assert np.abs(geometry.twist_from_wheels(wheels.steer, wheels.rate) - twist).max() < 1e-9


def test_smooth_arc_is_recomposed_along_the_whole_clip(decoder, geometry):
    t = np.arange(150) * DT
    twists = np.c_[0.6 + 0.1 * np.sin(t), 0.2 * np.cos(0.5 * t), 0.3 + 0.05 * t]
    wheels = decoder.decode(twists)
    assert wheels.moving.all()
    assert np.abs(geometry.twist_from_wheels(wheels.steer, wheels.rate) - twists).max() < 1e-9


@pytest.mark.parametrize("lookahead", (False, True))
def test_every_command_respects_its_bounds_on_a_violent_twist_sequence(decoder, geometry, cfg, lookahead):
    rng = np.random.default_rng(1)
    twists = rng.uniform(-1.5, 1.5, size=(400, 3))
    wheels = decoder.decode(twists, lookahead=lookahead)
    velocity = geometry.contact_velocities(twists)
    heading = np.arctan2(velocity[..., 1], velocity[..., 0])
    off_axis = (wheels.target - heading + np.pi / 2) % np.pi - np.pi / 2  # a moving wheel's target: heading + kπ
    assert np.abs(off_axis[wheels.moving]).max() < 1e-9
    limits = cfg.planner.decoder
    steer_rate = min(limits.steer_rate_max, geometry.steer_rate_limit.min())
    assert np.abs(np.diff(wheels.steer, axis=0)).max() <= steer_rate * DT + 1e-12
    assert np.abs(np.diff(wheels.rate, axis=0)).max() <= limits.wheel_acc_max * DT + 1e-12
    assert np.abs(wheels.rate).max() <= limits.wheel_rate_max + 1e-12
    assert (wheels.steer >= geometry.steer_lower).all() and (wheels.steer <= geometry.steer_upper).all()


def test_reversing_path_flips_the_rolling_sign_not_the_steering(decoder):
    t = np.linspace(0.0, 1.0, 120)
    twists = np.c_[0.5 * np.cos(np.pi * t), 0.1 * np.cos(np.pi * t), np.zeros_like(t)]  # forward, stop, back
    wheels = decoder.decode(twists)
    assert np.abs(np.diff(wheels.steer, axis=0)).max() < 1e-12  # no π jump: the same steering angle throughout
    assert (wheels.rate[:10] > 0).all() and (wheels.rate[-10:] < 0).all()


def test_reversing_arc_has_no_pi_jumps(decoder):
    t = np.linspace(0.0, 2.0, 240)
    speed = 0.6 * np.cos(np.pi * t / 2.0)  # moving forward along an arc, stopping, backing up the same arc
    twists = np.c_[speed, np.zeros_like(t), 0.8 * speed]
    wheels = decoder.decode(twists)
    assert np.abs(np.diff(wheels.steer, axis=0)).max() < 0.05


def test_hysteresis_holds_the_steering_at_rest(decoder, cfg):
    rng = np.random.default_rng(2)
    moving = np.tile([0.0, 0.4, 0.0], (30, 1))
    noise = rng.normal(scale=0.004, size=(90, 3))  # contact speeds well below s_off, random directions
    wheels = decoder.decode(np.vstack([moving, noise]))
    rest = slice(40, None)
    assert not wheels.moving[rest].any()
    assert np.ptp(wheels.steer[rest], axis=0).max() == 0.0  # steering held exactly
    assert np.allclose(wheels.steer[rest], wheels.steer[29])


def test_hysteresis_band_keeps_the_previous_state(decoder, geometry, cfg):
    limits = cfg.planner.decoder
    middle = 0.5 * (limits.s_on + limits.s_off)
    fast, slow = np.array([[0.3, 0.0, 0.0]]), np.array([[0.005, 0.0, 0.0]])
    band = np.array([[middle, 0.0, 0.0]])
    from_moving = decoder.decode(np.vstack([np.repeat(fast, 5, 0), np.repeat(band, 5, 0)]))
    from_rest = decoder.decode(np.vstack([np.repeat(slow, 5, 0), np.repeat(band, 5, 0)]))
    assert from_moving.moving[5:].all()
    assert not from_rest.moving[5:].any()


def test_spin_in_place_steers_every_wheel_tangentially(decoder, geometry):
    twists = np.tile([0.0, 0.0, 1.0], (30, 1))
    wheels = decoder.decode(twists)
    assert wheels.moving.all()
    tangent = np.arctan2(geometry.contacts[:, 0], -geometry.contacts[:, 1])
    residual = (wheels.steer[-1] - tangent + np.pi / 2) % np.pi - np.pi / 2  # equal modulo π
    assert np.abs(residual).max() < 1e-9
    assert np.abs(geometry.twist_from_wheels(wheels.steer, wheels.rate) - twists).max() < 1e-9


def test_speed_hysteresis_follows_its_definition(cfg):
    limits = cfg.planner.decoder
    rng = np.random.default_rng(4)
    speed = rng.uniform(0.0, 0.1, size=(500, 3))
    expected, state = np.empty_like(speed, dtype=bool), np.zeros(3, dtype=bool)
    for t, s in enumerate(speed):  # the recursion of paper §9.3, literally
        state = np.where(s >= limits.s_on, True, np.where(s <= limits.s_off, False, state))
        expected[t] = state
    assert np.array_equal(speed_hysteresis(speed, limits.s_on, limits.s_off), expected)


def test_decoding_continues_from_a_state_as_if_the_clip_were_whole(decoder):
    t = np.arange(40) / 30.0
    twists = np.c_[0.5 * np.sin(t), 0.3 * np.cos(2 * t), 0.8 * np.sin(3 * t)]
    whole = decoder.decode(twists)
    first = decoder.decode(twists[:15])
    state = first.state()
    parts = [decoder.decode(twists[15:25], state)]
    for twist in twists[25:]:  # one frame at a time, as online tracking does
        parts.append(decoder.decode(twist[None], parts[-1].state()))
    for key in ("steer", "rate", "moving", "target"):
        joined = np.concatenate([getattr(first, key)] + [getattr(p, key) for p in parts])
        assert np.array_equal(joined, getattr(whole, key)), key


def test_a_clip_that_starts_at_rest_begins_with_the_wheels_on_its_first_heading(decoder, cfg):
    """The initial steering target is each wheel's heading at its first moving frame (mutation trial: taking the
    argmax over the flattened frames, or ``>`` for ``≥ s_on``, survived every other test)."""
    s_on = cfg.planner.decoder.s_on
    twist = np.zeros((40, 3))
    twist[:12, 1] = s_on  # frames 0-11 creep sideways at exactly s_on (moving: s ≥ s_on), then forward
    twist[12:, 0] = 0.5
    wheels = decoder.decode(twist)
    assert np.allclose(np.abs(wheels.target[0]), np.pi / 2)  # moving along +y from frame 0: steered sideways
    assert np.allclose(wheels.steer[0], wheels.target[0])  # started aligned: no steering at the first frame
    late = np.zeros((40, 3))
    late[10:15, 1] = 0.4  # at rest for ten frames, sideways for five, then forward
    late[15:, 0] = 0.4
    late_wheels = decoder.decode(late)
    assert np.allclose(np.abs(late_wheels.steer[:11]), np.pi / 2)  # aligned with the first move while at rest


def test_roll_angle_integrates_the_rolling_rate(decoder):
    wheels = decoder.decode(np.tile([0.4, 0.0, 0.3], (30, 1)))
    angle = wheels.roll_angle(DT)
    assert angle.shape == wheels.rate.shape and np.array_equal(angle[0], np.zeros(3))
    assert np.allclose(np.diff(angle, axis=0), wheels.rate[:-1] * DT)  # per wheel, frame to frame
    assert not np.allclose(wheels.rate[:, 0], wheels.rate[:, 1])  # the wheels differ: the axis matters


def _translation(direction: np.ndarray, speed: np.ndarray) -> np.ndarray:
    """(T, 3) twists translating the base at ``speed`` along ``direction`` (rad, base frame), no rotation."""
    return np.c_[speed * np.cos(direction), speed * np.sin(direction), np.zeros_like(speed)]


def _recomposition_error(geometry, wheels, twists) -> np.ndarray:
    return np.linalg.norm((geometry.twist_from_wheels(wheels.steer, wheels.rate) - twists)[:, :2], axis=1)


def test_lookahead_picks_the_equivalent_that_stays_within_the_steering_limits(decoder, geometry):
    """The direction turns 2.5 rad one way from 1.2 rad: steered from 1.2 (the online rule's nearest-to-zero
    start) the wheels reach the +π limit at speed and swing by π; from 1.2 − π they never meet a limit."""
    direction = 1.2 + np.linspace(0.0, 2.5, 90)
    twists = _translation(direction, np.full(90, 0.4))
    online, planned = decoder.decode(twists), decoder.decode(twists, lookahead=True)
    assert _recomposition_error(geometry, online, twists).max() > 0.3
    assert _recomposition_error(geometry, planned, twists).max() < 1e-9
    assert np.allclose(planned.target[0], 1.2 - np.pi)


def test_lookahead_swings_a_wheel_where_the_base_is_slowest(decoder, geometry):
    """7 rad of turning cannot fit the 2π steering range: the one swing by π lands on the slowest frame."""
    T = 240
    direction = np.linspace(0.0, 7.0, T)
    speed = 0.4 - 0.35 * np.exp(-(((np.arange(T) - 150) / 6.0) ** 2))  # a dip to 0.05 m/s at frame 150
    wheels = decoder.decode(_translation(direction, speed), lookahead=True)
    swings = np.flatnonzero(np.abs(np.diff(wheels.target[:, 0])) > np.pi / 2) + 1
    assert swings.tolist() == [150]


def test_lookahead_turns_a_stopped_wheel_to_its_next_heading(decoder, geometry):
    """Forward, a stop, then sideways: the wheels turn during the stop and start the second move aligned."""
    ramp = np.linspace(0.0, 0.4, 10)  # within the rolling acceleration bound
    speed = np.r_[ramp, np.full(10, 0.4), ramp[::-1], np.zeros(20), ramp, np.full(10, 0.4)]
    twists = _translation(np.r_[np.zeros(50), np.full(20, np.pi / 2)], speed)
    online, planned = decoder.decode(twists), decoder.decode(twists, lookahead=True)
    assert np.allclose(np.abs(planned.steer[50]), np.pi / 2)
    assert _recomposition_error(geometry, planned, twists).max() < 1e-9
    assert _recomposition_error(geometry, online, twists)[50:].max() > 0.1


def test_recomposition_error_is_judged_where_the_base_moves(decoder, geometry, cfg):
    """The metric of ``meta["wheel_twist_error"]``: the online decoder's π swing counts, a still base does not."""
    direction = 1.2 + np.linspace(0.0, 2.5, 90)
    twists = np.vstack([_translation(direction, np.full(90, 0.4)), np.zeros((30, 3))])
    wheels = decoder.decode(twists)
    error = recomposition_error(geometry, wheels, twists, cfg.planner.decoder.s_on)
    per_frame = _recomposition_error(geometry, wheels, twists)
    assert error["moving_frames"] == 90 and error["max_m_s"] == per_frame[:90].max() > 0.3
    assert 0.0 < error["p99_m_s"] <= error["max_m_s"]
    still = recomposition_error(geometry, wheels, np.zeros_like(twists), cfg.planner.decoder.s_on)
    assert still == {"max_m_s": 0.0, "p99_m_s": 0.0, "moving_frames": 0}


def test_slip_bounds_slow_the_path_stretch_a_lagging_run_covers(geometry, cfg):
    """Wheels turned across a 0.4 m/s translation for frames 5-9 realise no twist there (error 0.4): the path speed
    is bounded by 0.04 / 0.4 over the 0.5 path frames the run covers once slowed, widened by a frame each way."""
    T = 20
    twists = np.tile([0.4, 0.0, 0.0], (T, 1))
    steer = np.zeros((T, 3))
    steer[5:10] = np.pi / 2
    rate = np.full((T, 3), 0.4 / geometry.radius)
    rate[5:10] = 0.0  # rolling at the projection of the contact velocity on the wheels' heading, as decoded
    wheels = WheelCommands(steer, rate, np.ones((T, 3), dtype=bool), steer)
    frames = np.arange(T) / 30.0
    bounds = slip_speed_bounds(geometry, wheels, twists, frames, np.ones(T), 30.0, 0.04, cfg.planner.decoder.s_on, T)
    expected = np.ones(T)
    expected[4:8] = 0.1
    assert np.allclose(bounds, expected)
    rate[5:10] = 0.4 / geometry.radius
    aligned = WheelCommands(np.zeros((T, 3)), rate, np.ones((T, 3), dtype=bool), np.zeros((T, 3)))
    assert slip_speed_bounds(geometry, aligned, twists, frames, np.ones(T), 30.0, 0.04, 0.06, T) is None


def _steering_cost(targets: np.ndarray, speed: np.ndarray, moving: np.ndarray, step: float) -> float:
    """The cost the lookahead minimises, for one wheel: Σ over moving frames of s · (steering beyond the reach)."""
    frames = np.flatnonzero(moving)
    gaps = np.diff(frames)
    excess = np.maximum(0.0, np.abs(np.diff(targets[frames])) - gaps * step)
    return float(np.sum(speed[frames[1:]] * excess))


def test_lookahead_targets_cost_no_more_than_the_online_rule(decoder, geometry):
    """On random winding clips the chosen equivalents steer less at speed than the nearest-equivalent rule (the
    Viterbi recursion is exact: it can only match or beat any other in-range sequence with the same start)."""
    rng = np.random.default_rng(7)
    step = decoder.steer_step[0]
    for _ in range(5):
        T = 200
        direction = np.cumsum(rng.normal(0.0, 0.15, T))
        speed = np.abs(0.3 + 0.2 * np.cumsum(rng.normal(0.0, 0.05, T)))
        twists = _translation(direction, speed)
        online, planned = decoder.decode(twists), decoder.decode(twists, lookahead=True)
        contact_speed = np.linalg.norm(geometry.contact_velocities(twists), axis=-1)
        for i in range(3):
            online_cost, planned_cost = (_steering_cost(w.target[:, i], contact_speed[:, i], w.moving[:, i], step)
                                         for w in (online, planned))
            assert planned_cost <= online_cost + 1e-6
