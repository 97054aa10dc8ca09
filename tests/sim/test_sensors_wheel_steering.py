"""Encoder and steering angle sensor: quantization bounds, the first sample's interval, noise
level, resolution grid."""

import itertools
import math

import numpy as np
import pytest

from odobench.sim.sensors.config import WHEEL_PPR, SteeringSpec, WheelSpeedSpec
from odobench.sim.sensors.steering import measure_steering
from odobench.sim.sensors.wheel import measure_wheel_speeds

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


def test_constant_speed_from_before_the_first_sample_is_read_at_once():
    # a wheel turning at a known rate since before t = 0: every sample, the first included,
    # reads that rate within one pulse
    rate = np.array([3.0, -2.0, 5.5, 0.0])  # rad/s
    angle = (np.arange(200) * DT)[:, None] * rate[None]
    spec = WheelSpeedSpec(240)
    gens = [np.random.default_rng(k) for k in range(16)]
    meas = measure_wheel_speeds(angle, spec, RADIUS, DT, gens, angle_before=-rate * DT)
    pulse_m_s = 2 * math.pi / spec.ppr * RADIUS / DT
    assert np.abs(meas - rate * RADIUS).max() < pulse_m_s
    # and the first sample's pulses are those of its own interval, not an average
    first = meas[:, 0] * DT / (2 * math.pi / spec.ppr * RADIUS)
    np.testing.assert_allclose(first, np.round(first), atol=1e-9)


def test_a_drive_that_starts_at_rest_reads_0_first(drives):
    for _, d in drives.values():
        assert d.meta.wheel_angle_before is None
        gens = [np.random.default_rng(k) for k in range(4)]
        meas = measure_wheel_speeds(d.wheel_angle, WheelSpeedSpec(960), RADIUS, DT, gens)
        assert not meas[:, 0].any()


def test_a_segment_reads_the_speed_it_starts_with(drives):
    _, d = drives["straight"]
    first = int(np.searchsorted(d.t, d.duration / 2))  # mid-hold, 1.5 m/s
    seg = d.segment(first, len(d.t) - 1, "straight-second-half")
    np.testing.assert_array_equal(seg.meta.wheel_angle_before, d.wheel_angle[first - 1])
    spec = WheelSpeedSpec(96)
    pulse_m_s = 2 * math.pi / spec.ppr * seg.meta.tyre_radius / DT
    gens = [np.random.default_rng(k) for k in range(8)]
    meas = measure_wheel_speeds(
        seg.wheel_angle,
        spec,
        seg.meta.tyre_radius,
        DT,
        gens,
        angle_before=seg.meta.wheel_angle_before,
    )
    assert seg.v[0] == pytest.approx(1.5, abs=0.01)
    assert np.abs(meas[:, 0] - seg.wheel_speed[0]).max() < pulse_m_s


def test_same_pulse_counts_whether_cut_or_not(drives):
    _, d = drives["circle"]
    spec, r = WheelSpeedSpec(480), d.meta.tyre_radius
    whole = measure_wheel_speeds(d.wheel_angle, spec, r, DT, [np.random.default_rng(7)])
    for first, last in ((0, 900), (901, 2500), (2500, len(d.t) - 1)):
        seg = d.segment(first, last, "cut")
        cut = measure_wheel_speeds(
            seg.wheel_angle,
            spec,
            r,
            DT,
            [np.random.default_rng(7)],
            angle_before=seg.meta.wheel_angle_before,
        )
        np.testing.assert_array_equal(cut[0], whole[0, first : last + 1])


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


@pytest.mark.parametrize("ppr", (96, 960))
def test_encoder_sample_sigma_is_the_rms_error_of_a_sample(ppr):
    # wheels accelerating from rest: the pulses per sample sweep their fractions evenly, and
    # the pulse wheel's phase is random per repetition; the error of a sample is against the
    # true mean speed over its interval
    t = np.arange(3000) * DT
    angle = 0.5 * np.array([30.0, 41.0, 52.0, 63.0])[None] * t[:, None] ** 2  # rad
    spec = WheelSpeedSpec(ppr)
    meas = measure_wheel_speeds(
        angle, spec, RADIUS, DT, [np.random.default_rng(k) for k in range(64)]
    )
    true = np.diff(angle, axis=0, prepend=angle[:1]) * RADIUS / DT
    rms = np.sqrt(np.mean((meas - true[None]) ** 2))
    assert rms == pytest.approx(spec.sample_sigma(RADIUS, DT), rel=0.03)


def test_steering_sample_sigma_adds_the_rounding_to_the_noise():
    # a grid coarser than the noise: true angles spread over the grid make the rounding error
    # uniform and independent of the noise, so the variances add exactly
    true = np.random.default_rng(3).uniform(-1.0, 1.0, (50_000, 4))
    spec = SteeringSpec(accuracy=math.radians(0.5), resolution=math.radians(2.0))
    meas = measure_steering(true, spec, [np.random.default_rng(k) for k in range(4)])
    assert (meas - true[None]).std() == pytest.approx(spec.sample_sigma(), rel=0.02)
    assert spec.sample_sigma() > 1.5 * spec.accuracy  # the rounding counts here
