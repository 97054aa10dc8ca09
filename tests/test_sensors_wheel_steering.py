"""Encoder and steering angle sensor: quantization bounds, noise level, resolution grid."""

import itertools
import math

import numpy as np
import pytest

from sim.sensors.config import WHEEL_PPR, SteeringSpec, WheelSpeedSpec
from sim.sensors.steering import measure_steering
from sim.sensors.wheel import measure_wheel_speeds

DT, RADIUS = 0.01, 0.32


@pytest.mark.parametrize("ppr", WHEEL_PPR.values())
def test_encoder_error_is_under_one_pulse(drives, ppr):
    _, d = drives["circle"]
    gens = [np.random.default_rng(k) for k in range(4)]
    meas = measure_wheel_speeds(d.wheel_angle, WheelSpeedSpec(ppr), RADIUS, DT, gens)
    pulse_m = 2 * math.pi / ppr * RADIUS
    true_step = np.diff(d.wheel_angle, axis=0, prepend=d.wheel_angle[:1]) * RADIUS
    assert np.abs(meas * DT - true_step[None]).max() < pulse_m
    total = meas.sum(axis=1) * DT  # distance each wheel rolled, (reps, 4)
    true_total = (d.wheel_angle[-1] - d.wheel_angle[0]) * RADIUS
    assert np.abs(total - true_total).max() < pulse_m


def test_higher_ppr_gives_lower_error(drives):
    _, d = drives["circle"]
    errors = []
    for ppr in WHEEL_PPR.values():
        gens = [np.random.default_rng(k) for k in range(8)]
        meas = measure_wheel_speeds(d.wheel_angle, WheelSpeedSpec(ppr), RADIUS, DT, gens)
        errors.append(np.sqrt(np.mean((meas - d.wheel_speed[None]) ** 2)))
    assert all(a > b for a, b in itertools.pairwise(errors)), errors


def test_measured_speeds_are_whole_pulses_per_sample(drives):
    _, d = drives["straight"]
    spec = WheelSpeedSpec(96)
    meas = measure_wheel_speeds(d.wheel_angle, spec, RADIUS, DT, [np.random.default_rng(0)])
    pulses = meas * DT / (2 * math.pi / spec.ppr * RADIUS)
    np.testing.assert_allclose(pulses, np.round(pulses), atol=1e-9)


def test_steering_noise_level_and_grid(drives):
    _, d = drives["circle"]
    spec = SteeringSpec(accuracy=math.radians(0.5), resolution=math.radians(0.01))
    meas = measure_steering(d.steer, spec, [np.random.default_rng(k) for k in range(4)])
    error = meas - d.steer[None]
    assert error.std() == pytest.approx(spec.accuracy, rel=0.10)
    assert abs(error.mean()) < 0.05 * spec.accuracy
    grid = meas / spec.resolution
    np.testing.assert_allclose(grid, np.round(grid), atol=1e-6)


def test_steering_resolution_alone_rounds_to_nearest(drives):
    _, d = drives["circle"]
    spec = SteeringSpec(accuracy=0.0, resolution=math.radians(0.1))
    meas = measure_steering(d.steer, spec, [np.random.default_rng(0)])[0]
    assert np.abs(meas - d.steer).max() <= spec.resolution / 2 + 1e-12
