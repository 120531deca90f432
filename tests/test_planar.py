"""r1opt.kinematics.planar against independent references: complex numbers for angles and rotations, an explicit
recursion and scipy's zero-order-hold discretisation for the low-pass, the defining bounds for saturate / rate limit."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.signal import cont2discrete

from r1opt.kinematics.planar import (
    base_to_world,
    clamp,
    low_pass,
    low_pass_gain,
    low_pass_step,
    pose_error,
    rate_limit,
    reference_heading_error,
    saturate,
    to_heading_frame,
    world_to_base,
    wrap_angle,
)

angle = st.floats(-50.0, 50.0)
coordinate = st.floats(-20.0, 20.0)
pose = st.tuples(coordinate, coordinate, angle)


def same_angle(a, b, atol=1e-9):
    return np.allclose(np.exp(1j * np.asarray(a)), np.exp(1j * np.asarray(b)), atol=atol)


@given(arrays(float, st.integers(1, 20), elements=st.floats(-1e3, 1e3)))
def test_wrap_angle_is_the_complex_argument_in_half_open_range(a):
    wrapped = wrap_angle(a)
    assert np.all(wrapped >= -math.pi) and np.all(wrapped < math.pi)
    assert same_angle(wrapped, a, atol=1e-9)
    reference = np.angle(np.exp(1j * a))  # (−π, π]: equal except at the one endpoint
    assert np.allclose(np.where(np.isclose(reference, math.pi), -math.pi, reference), wrapped, atol=1e-7)


@given(st.floats(-1e3, 1e3))
def test_wrap_angle_floats_match_arrays(a):
    assert isinstance(wrap_angle(a), float)
    assert wrap_angle(a) == wrap_angle(np.array([a]))[0]


def test_wrap_angle_endpoint():
    assert wrap_angle(math.pi) == -math.pi and wrap_angle(-math.pi) == -math.pi and wrap_angle(0.0) == 0.0


@given(pose, pose)
def test_pose_error_is_the_complex_rotation_of_the_offset(reference, current):
    xr, yr, yaw_r = reference
    x, y, yaw = current
    offset = complex(xr - x, yr - y) * np.exp(-1j * yaw)  # R(ψ)ᵀ (p_ref − p) as a complex number
    error = pose_error(np.array(reference), np.array(current))
    assert np.allclose(error[:2], [offset.real, offset.imag], atol=1e-9)
    assert same_angle(error[2], yaw_r - yaw) and -math.pi <= error[2] < math.pi
    floats = pose_error(reference, current, math)
    assert isinstance(floats, tuple) and np.allclose(floats, error, atol=1e-12)


@given(pose, pose)
def test_reference_heading_error_rotates_by_the_reference_yaw_without_wrapping(reference, current):
    xr, yr, yaw_r = reference
    x, y, yaw = current
    offset = complex(xr - x, yr - y) * np.exp(-1j * yaw_r)
    ex, ey, eyaw = reference_heading_error(reference, current, math)
    assert np.allclose([ex, ey], [offset.real, offset.imag], atol=1e-9) and eyaw == yaw_r - yaw
    # the two conventions differ by the rotation R(ψ − ψ_ref) of the position part
    robot = pose_error(np.array(reference), np.array(current))
    rotated = complex(ex, ey) * np.exp(1j * (yaw_r - yaw))
    assert np.allclose(robot[:2], [rotated.real, rotated.imag], atol=1e-8)


def test_reference_heading_error_in_casadi_matches_numpy():
    rng = np.random.default_rng(3)
    r, p = ca.SX.sym("r", 3), ca.SX.sym("p", 3)
    function = ca.Function("e", [r, p], [ca.vertcat(*reference_heading_error(r, p, ca))])
    for _ in range(5):
        reference, current = rng.uniform(-3, 3, 3), rng.uniform(-3, 3, 3)
        assert np.allclose(np.array(function(reference, current)).ravel(),
                           reference_heading_error(reference, current), atol=1e-12)


@given(arrays(float, (4, 2), elements=coordinate), arrays(float, 4, elements=angle))
def test_world_and_base_rotations_are_inverse_complex_rotations(vec, yaw):
    z = (vec[:, 0] + 1j * vec[:, 1]) * np.exp(-1j * yaw)
    assert np.allclose(world_to_base(yaw, vec), np.column_stack([z.real, z.imag]), atol=1e-9)
    assert np.allclose(base_to_world(yaw, world_to_base(yaw, vec)), vec, atol=1e-9)
    assert np.allclose(np.column_stack(to_heading_frame(yaw, vec[:, 0], vec[:, 1], np)), world_to_base(yaw, vec))


@given(st.floats(-1e3, 1e3), st.floats(0.0, 1e3))
def test_saturate_bounds_and_passes_inside(u, b):
    out = saturate(u, b)
    assert abs(out) <= b
    assert out == u if abs(u) <= b else (abs(out) == b and math.copysign(1, out) == math.copysign(1, u))
    assert saturate(np.array([u]), np.array([b]))[0] == out


@given(st.floats(-10, 10), st.floats(-10, 10), st.floats(-10, 10))
def test_clamp_floats_match_arrays(u, a, b):
    lo, hi = min(a, b), max(a, b)
    assert lo <= clamp(u, lo, hi) <= hi and clamp(np.array(u), lo, hi) == clamp(u, lo, hi)


@given(arrays(float, st.integers(1, 60), elements=st.floats(-10, 10)), st.floats(0.05, 5.0), st.floats(-10, 10))
def test_rate_limit_never_exceeds_its_step_and_reaches_a_held_target(targets, step, start):
    y = start
    for u in targets.tolist():
        new = rate_limit(y, u, step)
        assert abs(new - y) <= step * (1 + 1e-12) + 1e-12
        assert abs(u - new) <= abs(u - y) + 1e-9  # always towards the target
        if abs(u - y) <= step:
            assert math.isclose(new, u, abs_tol=1e-12)
        y = new
    target = float(targets[-1]) + 1.0
    for _ in range(math.ceil(abs(target - y) / step) + 1):
        y = rate_limit(y, target, step)
    assert math.isclose(y, target, abs_tol=1e-12)


@given(arrays(float, (30, 2), elements=st.floats(-5, 5)), st.floats(0.01, 1.0))
def test_low_pass_is_the_explicit_recursion(signal, alpha):
    y, expected = signal[0].copy(), []
    for u in signal:
        y = y + alpha * (u - y)
        expected.append(y.copy())
    assert np.allclose(low_pass(signal, alpha), expected, atol=1e-9)
    start = np.array([1.0, -1.0])
    stepped, y = [], start
    for u in signal:
        y = low_pass_step(y, u, alpha)
        stepped.append(y)
    assert np.allclose(low_pass(signal, alpha, initial=start), stepped, atol=1e-9)
    assert np.allclose(low_pass(signal.T, alpha, initial=start, axis=1), np.array(stepped).T, atol=1e-9)


@given(st.floats(0.1, 20.0), st.floats(1e-3, 0.1))
def test_low_pass_gain_is_the_zero_order_hold_discretisation(cutoff, dt):
    omega = 2 * math.pi * cutoff  # ẏ = ω (u − y)
    ad, bd, *_ = cont2discrete((np.array([[-omega]]), np.array([[omega]]), np.eye(1), np.zeros((1, 1))), dt, "zoh")
    alpha = low_pass_gain(cutoff, dt)
    assert math.isclose(1 - alpha, ad[0, 0], rel_tol=1e-9) and math.isclose(alpha, bd[0, 0], rel_tol=1e-9)
    constant = np.full(10, 2.5)
    assert np.allclose(low_pass(constant, alpha), constant)
