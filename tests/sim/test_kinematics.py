"""Twist <-> wheel kinematics: folding, eq. 1g, eq. 2a, rigid-body identities."""

import numpy as np
import pytest

from odobench.sim.kinematics import (
    contact_velocity,
    fold_direction,
    hold_where_undefined,
    twist_from_velocity,
    velocity_from_twist,
    wheel_commands,
    wheel_speeds,
    wheel_velocity_angles,
)

R_XY = np.array([[1.25, 0.8], [1.25, -0.8], [-1.45, 0.8], [-1.45, -0.8]])


def test_fold_keeps_directions_within_90_degrees():
    a = np.radians([0, 45, 90, 91, 135, 180, -90, -91, -180, 260])
    folded, sign = fold_direction(a)
    np.testing.assert_allclose(
        np.degrees(folded), [0, 45, 90, -89, -45, 0, -90, 89, 0, 80], atol=1e-9
    )
    np.testing.assert_array_equal(sign, [1, 1, 1, -1, -1, -1, 1, -1, -1, -1])


def test_folded_direction_times_sign_is_the_same_vector():
    a = np.linspace(-7, 7, 1001)
    folded, sign = fold_direction(a)
    np.testing.assert_allclose(sign * np.cos(folded), np.cos(a), atol=1e-12)
    np.testing.assert_allclose(sign * np.sin(folded), np.sin(a), atol=1e-12)


def test_twist_velocity_round_trip_and_reverse_convention():
    rng = np.random.default_rng(1)
    v = rng.uniform(-2, 2, 200)
    beta = rng.uniform(-np.pi / 2 + 1e-6, np.pi / 2 - 1e-6, 200)
    v2, beta2 = twist_from_velocity(*velocity_from_twist(v, beta))
    np.testing.assert_allclose(v2, v, atol=1e-12)
    np.testing.assert_allclose(beta2, beta, atol=1e-12)
    assert twist_from_velocity(-1.0, 0.0) == (pytest.approx(-1.0), pytest.approx(0.0))


def test_pure_rotation_steers_tangentially():
    """Spin on the spot: each wheel points perpendicular to its radius from the COG."""
    steer, speed, moving = wheel_commands(0.0, 0.0, 0.5, R_XY)
    radial = np.arctan2(R_XY[:, 1], R_XY[:, 0])
    np.testing.assert_allclose(np.cos(steer - radial), 0, atol=1e-12)
    np.testing.assert_allclose(np.abs(speed), 0.5 * np.hypot(*R_XY.T))
    assert moving.all()


def test_eq_1g_equals_direction_of_contact_velocity():
    rng = np.random.default_rng(2)
    v, beta, omega = (
        rng.uniform(-2, 2, 500),
        rng.uniform(-1.5, 1.5, 500),
        rng.uniform(-0.5, 0.5, 500),
    )
    eps = wheel_velocity_angles(v, beta, omega, R_XY)
    ux, uy = contact_velocity(*velocity_from_twist(v, beta), omega, R_XY)
    # the folded eps is parallel to the contact velocity
    np.testing.assert_allclose(np.cos(eps) * uy - np.sin(eps) * ux, 0, atol=1e-12)
    assert np.all(np.abs(eps) <= np.pi / 2)


def test_eq_2a_is_the_signed_contact_speed_along_eps():
    rng = np.random.default_rng(3)
    v, beta, omega = (
        rng.uniform(-2, 2, 500),
        rng.uniform(-1.5, 1.5, 500),
        rng.uniform(-0.5, 0.5, 500),
    )
    eps = wheel_velocity_angles(v, beta, omega, R_XY)
    steer, speed, _ = wheel_commands(*velocity_from_twist(v, beta), omega, R_XY)
    np.testing.assert_allclose(wheel_speeds(v, beta, omega, eps, R_XY), speed, atol=1e-12)
    np.testing.assert_allclose(steer, eps, atol=1e-12)


def test_reverse_drive_rolls_every_wheel_backwards():
    steer, speed, _ = wheel_commands(-1.0, 0.0, 0.0, R_XY)
    np.testing.assert_allclose(steer, 0)
    np.testing.assert_allclose(speed, -1.0)


def test_crab_beyond_90_degrees_reverses_rotation():
    """Driving to the back-left (direction 100°) steers to −80° and rolls backwards."""
    vx, vy = np.cos(np.radians(100)), np.sin(np.radians(100))
    steer, speed, _ = wheel_commands(vx, vy, 0.0, R_XY)
    np.testing.assert_allclose(np.degrees(steer), -80)
    np.testing.assert_allclose(speed, -1.0)


def test_hold_where_undefined_carries_values():
    values = np.array([[9.0], [1.0], [7.0], [2.0], [8.0]])
    defined = np.array([[False], [True], [False], [True], [False]])
    np.testing.assert_array_equal(hold_where_undefined(values, defined)[:, 0], [1, 1, 1, 2, 2])
    np.testing.assert_array_equal(hold_where_undefined(values, ~np.ones_like(defined))[:, 0], 0)
