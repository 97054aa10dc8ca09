"""Simulated drives: known answers of the physics, consistency with the kinematics, errors."""

import math

import numpy as np
import pytest

from odobench.errors import OdobenchError
from odobench.sim.drive import simulate
from odobench.sim.kinematics import fold_direction, wheel_speeds, wheel_velocity_angles
from odobench.sim.library import maneuver_by_name
from odobench.sim.maneuver import Hold, Maneuver, PieceKind, Stop


def cruising(maneuver, drive, settle_s=1.0):
    """Mask of the samples inside Hold pieces, after the servos settled."""
    mask = np.zeros(len(drive.t), bool)
    for p in maneuver.pieces:
        if p.kind is PieceKind.HOLD:
            mask |= (drive.t > p.t0 + settle_s) & (drive.t < p.t1)
    return mask


def test_straight(drives):
    _, d = drives["straight"]
    assert d.x[-1] == pytest.approx(10.0, rel=0.02)
    assert abs(d.y[-1]) < 0.05
    assert abs(math.degrees(d.yaw[-1] - d.yaw[0])) < 0.2


def test_reverse(drives):
    m, d = drives["reverse"]
    assert d.x[-1] == pytest.approx(-10.0, rel=0.02)
    assert abs(d.y[-1]) < 0.05
    assert np.all(d.v[cruising(m, d)] < 0)


def test_crab90(drives):
    m, d = drives["crab90"]
    assert d.y[-1] == pytest.approx(10.0, rel=0.02)
    assert abs(d.x[-1]) < 0.05
    assert abs(math.degrees(d.yaw[-1] - d.yaw[0])) < 0.2
    cruise = cruising(m, d)
    np.testing.assert_allclose(np.degrees(np.abs(d.beta[cruise])), 90, atol=0.5)


def test_diagonal45(drives):
    m, d = drives["diagonal45"]
    assert math.hypot(d.x[-1], d.y[-1]) == pytest.approx(10.0, rel=0.02)
    assert math.degrees(math.atan2(d.y[-1], d.x[-1])) == pytest.approx(45, abs=0.5)
    np.testing.assert_allclose(np.degrees(d.beta[cruising(m, d)]), 45, atol=0.5)


def test_circle_radius_and_closure(drives):
    m, d = drives["circle"]
    cruise = cruising(m, d)
    x, y = d.x[cruise], d.y[cruise]
    # algebraic circle fit: x² + y² = 2 a x + 2 b y + c
    a, b, c = np.linalg.lstsq(np.c_[2 * x, 2 * y, np.ones_like(x)], x**2 + y**2, rcond=None)[0]
    radius = math.sqrt(c + a * a + b * b)
    hold = next(s for s in m.steps if isinstance(s, Hold))
    assert radius == pytest.approx(hold.v / hold.omega, rel=0.03)
    assert math.hypot(d.x[-1], d.y[-1]) < 0.1 * radius
    assert math.degrees(d.yaw[-1]) == pytest.approx(360, abs=2)


def test_spin(drives):
    _, d = drives["spin"]
    assert math.degrees(d.yaw[-1] - d.yaw[0]) == pytest.approx(180, abs=2)
    assert np.hypot(d.x - d.x[0], d.y - d.y[0]).max() < 0.05


@pytest.mark.parametrize("name", ["circle", "diagonal45", "spin", "crab90", "straight"])
def test_recording_agrees_with_the_kinematics(drives, vehicle, name):
    """Wheel speeds follow eq. 2a and ε follows eq. 1g on the recorded truth; yaw_rate = dyaw/dt."""
    m, d = drives[name]
    r_xy = vehicle.geometry.r_xy
    c = cruising(m, d)
    predicted = wheel_speeds(d.v[c], d.beta[c], d.omega[c], d.eps[c], r_xy)
    assert np.all(np.abs(predicted - d.wheel_speed[c]) <= 0.02 * np.abs(d.wheel_speed[c]))
    eps_1g = wheel_velocity_angles(d.v[c], d.beta[c], d.omega[c], r_xy)
    assert np.degrees(np.abs(fold_direction(eps_1g - d.eps[c])[0])).max() < 1.0
    # central differences of yaw against the gyro at the same instants
    dyaw = (d.yaw[2:] - d.yaw[:-2]) / (d.t[2:] - d.t[:-2])
    np.testing.assert_allclose(d.yaw_rate[1:-1], dyaw, atol=2e-3)


def test_signals_are_aligned_with_the_truth(drives):
    """The gyro reading of a row is the yaw rate of that row's state (no one-step lag)."""
    _, d = drives["circle"]
    np.testing.assert_allclose(d.yaw_rate, d.omega, atol=1e-6)
    wheel_rate = np.gradient(d.wheel_angle, d.t, axis=0)
    np.testing.assert_allclose(d.wheel_speed[1:-1] / 0.32, wheel_rate[1:-1], atol=0.02)


def test_tyre_slip_is_small(drives):
    """The physics adds slip (ε − δ) of at most a few tenths of a degree at parking speeds."""
    for m, d in drives.values():
        c = cruising(m, d)
        slip = np.degrees(np.abs(fold_direction(d.eps[c] - d.steer[c])[0]))
        assert slip.max() < 0.5, m.name


def test_time_distance_columns(drives):
    _, d = drives["straight"]
    np.testing.assert_allclose(np.diff(d.t), 0.01)
    assert np.all(np.diff(d.dist) >= 0)
    assert d.distance == pytest.approx(10.0, rel=0.02)


def test_same_maneuver_twice_gives_identical_arrays():
    m = maneuver_by_name("diagonal45")
    a, b = simulate(m).drive, simulate(m).drive
    for name, col in a.columns().items():
        np.testing.assert_array_equal(col, b.columns()[name], err_msg=name)


def test_target_beyond_top_speed_is_refused(vehicle):
    top = vehicle.geometry.top_speed
    m = Maneuver("fast", (Hold(top * 1.2, 0.0, 0.0, 1.0),), accel_max=5.0)
    with pytest.raises(OdobenchError, match=r"wheel fl needs .* the drive servos reach"):
        simulate(m)


def test_resteer_while_moving_is_refused():
    """Crab right after crab left: directions pass ±90° only through a Stop."""
    left = Hold(1.0, math.radians(80), 0.0, 1.0)
    right = Hold(1.0, math.radians(100 - 180), 0.0, 1.0)  # −80°: a 160° re-steer
    with pytest.raises(OdobenchError, match="insert a Stop"):
        simulate(Maneuver("zigzag", (Stop(), left, right)))
    ok = simulate(Maneuver("zigzag", (Stop(), left, Stop(2.5), right, Stop(2.5)))).drive
    assert ok.distance > 1.0


def test_too_short_stop_is_refused():
    with pytest.raises(OdobenchError, match="too short"):
        simulate(Maneuver("quick", (Stop(0.5), Hold(1.0, math.pi / 2, 0.0, 1.0))))


def test_bad_sample_time_is_refused():
    with pytest.raises(OdobenchError, match="sample_time"):
        simulate(maneuver_by_name("straight"), sample_time=0.0123)
