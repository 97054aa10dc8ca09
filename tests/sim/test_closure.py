"""Closure of the physics' own ideal signals against its truth: the wheel speeds are the contact
points' speeds (no lag, off only by the tyre's slip) and dead reckoning from them reproduces the
path of every reference maneuver, DSA maneuver and DSE segment."""

import numpy as np
import pytest

from odobench.sim.kinematics import contact_velocity
from odobench.sim.record import Drive


def rolling_speed(drive: Drive, r_xy: np.ndarray) -> np.ndarray:
    """Speed (T, 4) m/s of each contact point along its wheel plane, from the chassis truth."""
    vx, vy = drive.v * np.cos(drive.beta), drive.v * np.sin(drive.beta)
    ux, uy = contact_velocity(vx, vy, drive.omega, r_xy)
    return ux * np.cos(drive.steer) + uy * np.sin(drive.steer)


def dead_reckoning(drive: Drive, directions: np.ndarray, r_xy: np.ndarray) -> np.ndarray:
    """Position error (T,) m of dead reckoning from the ideal wheel speeds along ``directions``
    (T, 4) rad and the ideal yaw rate, from the true start pose (trapezoidal integration)."""
    dt, w = drive.meta.sample_time, drive.yaw_rate
    # each wheel's contact velocity, moved to the COG by the rigid-body relation, averaged
    vx = (drive.wheel_speed * np.cos(directions) + w[:, None] * r_xy[:, 1]).mean(1)
    vy = (drive.wheel_speed * np.sin(directions) - w[:, None] * r_xy[:, 0]).mean(1)

    def integral(rate, start):
        return start + np.concatenate([[0.0], np.cumsum((rate[1:] + rate[:-1]) / 2 * dt)])

    yaw = integral(w, drive.yaw[0])
    x = integral(np.cos(yaw) * vx - np.sin(yaw) * vy, drive.x[0])
    y = integral(np.sin(yaw) * vx + np.cos(yaw) * vy, drive.y[0])
    return np.hypot(x - drive.x, y - drive.y)


@pytest.fixture(scope="module")
def all_cases(drives, datasets):
    return [d for _, d in drives.values()] + datasets["DSA"].cases + datasets["DSE"].cases


def best_shift(a: np.ndarray, b: np.ndarray, most: int = 10) -> int:
    """The shift s (samples) minimizing mean |a[t] − b[t + s]|."""
    inner = slice(most, len(a) - most)
    errors = [
        np.abs(a[inner] - np.roll(b, -s, axis=0)[inner]).mean() for s in range(-most, most + 1)
    ]
    return int(np.argmin(errors)) - most


def test_wheel_speed_is_the_contact_speed_with_no_lag(all_cases, vehicle):
    """wheel_speed = contact speed + κ × |contact speed| at the same instant (κ > 0: the wheel
    turns faster forwards than the ground passes); off by the tyre's slip only, and never
    lagging in time."""
    for d in all_cases:
        roll = rolling_speed(d, vehicle.geometry.r_xy)
        moving = np.abs(roll) > 0.05
        explained = roll + d.slip_ratio * np.abs(roll)
        assert best_shift(d.wheel_speed, explained) == 0, d.name
        # what is left is the contact point's motion out of the plane truth (the chassis rolls
        # and pitches on its tyres): below 2 mm/s
        np.testing.assert_allclose(
            d.wheel_speed[moving], explained[moving], atol=2e-3, err_msg=d.name
        )
        # slip ∝ acceleration reads as a lead of v / (g c_κ), 10 ms at 1.5 m/s; a lag never
        assert best_shift(d.wheel_speed, roll) in (0, 1, 2), d.name
        # the tyres stay in their linear range (below the friction limit) while moving
        tyre = vehicle.tyre
        assert np.abs(d.slip_ratio[np.abs(roll) > 0.3]).max() < tyre.friction / tyre.slip_stiffness
        fast = np.abs(roll) > 0.3
        assert np.abs(np.tan(d.slip_angle[fast])).max() < tyre.friction / tyre.cornering_stiffness


def test_tyre_slip_has_the_physical_sign(drives, vehicle):
    """Speeding up, the wheel turns faster than the ground passes under it; slowing, slower."""
    _, d = drives["straight"]
    accel = np.gradient(d.v, d.t)
    driving = (accel > 0.2) & (d.v > 0.2)
    braking = (accel < -0.2) & (d.v > 0.2)
    assert driving.sum() > 50 and braking.sum() > 50
    assert np.all(d.slip_ratio[driving] > 0) and np.all(d.slip_ratio[braking] < 0)


def test_dead_reckoning_from_ideal_signals_closes(all_cases, vehicle):
    """Along the recorded contact directions ε: within 1 cm + 0.2 % of the distance."""
    r_xy = vehicle.geometry.r_xy
    for d in all_cases:
        error = dead_reckoning(d, d.eps, r_xy)
        assert error[-1] < 0.01 + 0.002 * d.distance, (d.name, error[-1])
        assert error.max() < 0.02 + 0.002 * d.distance, (d.name, error.max())
