"""Gyro error model checked with a peer's tool (allantools), a PSD fit (scipy) and the spread
of a test case's mean bias that a 1/f process over the band predicts (integrated here)."""

import itertools
import math

import allantools
import numpy as np
import pytest
from scipy.signal import welch

from odobench.sim.sensors.config import BIS_FLOOR_PER_B, GyroSpec, deg_per_h, deg_per_sqrt_h
from odobench.sim.sensors.gyro import (
    flicker_embedding,
    flicker_length,
    flicker_rate_noise,
    measure_yaw_rate,
)

DT = 0.01
N = int(3600 / DT)  # one hour at 100 Hz, standing still
TAUS = np.logspace(-1, 2.5, 36)
BAND = 3600.0  # s: the named worlds' flicker band


def stationary(spec: GyroSpec, seed: int = 7) -> np.ndarray:
    generators = [tuple(np.random.default_rng([seed, i]) for i in range(3))]
    return measure_yaw_rate(np.zeros(N), spec, DT, generators, band_s=BAND)[0]


def allan(y: np.ndarray):
    taus, adev, _, _ = allantools.oadev(y, rate=1 / DT, data_type="freq", taus=TAUS)
    return taus, adev


def test_arw_is_the_allan_deviation_at_one_second():
    spec = GyroSpec(arw=deg_per_sqrt_h(1.0), bis=0.0, rrw=0.0, resolution=0.0)
    taus, adev = allan(stationary(spec))
    assert np.interp(1.0, taus, adev) == pytest.approx(spec.arw, rel=0.10)
    slope = np.polyfit(np.log(taus), np.log(adev), 1)[0]
    assert slope == pytest.approx(-0.5, abs=0.05)


def test_bias_instability_is_the_flat_allan_floor():
    spec = GyroSpec(arw=0.0, bis=deg_per_h(17.0), rrw=0.0, resolution=0.0)
    taus, adev = allan(stationary(spec))
    inside = (taus >= 1) & (taus <= 100)
    assert adev[inside].min() == pytest.approx(spec.bis, rel=0.30)
    flat = np.polyfit(np.log(taus[inside]), np.log(adev[inside]), 1)[0]
    assert abs(flat) < 0.1


def test_bias_instability_has_a_one_over_f_spectrum():
    spec = GyroSpec(arw=0.0, bis=deg_per_h(17.0), rrw=0.0, resolution=0.0)
    f, psd = welch(stationary(spec), fs=1 / DT, nperseg=2**16)
    band = (f > 0.01) & (f < 5.0)
    slope = np.polyfit(np.log(f[band]), np.log(psd[band]), 1)[0]
    assert slope == pytest.approx(-1.0, abs=0.2)


def test_rate_random_walk_rises_with_slope_one_half():
    rrw = deg_per_h(17.0) * math.sqrt(3 / 1000)
    spec = GyroSpec(arw=0.0, bis=0.0, rrw=rrw, resolution=0.0)
    taus, adev = allan(stationary(spec))
    long = taus >= 10
    assert np.polyfit(np.log(taus[long]), np.log(adev[long]), 1)[0] == pytest.approx(0.5, abs=0.1)
    assert np.interp(3.0, taus, adev) == pytest.approx(rrw * math.sqrt(3.0 / 3), rel=0.2)


def test_deterministic_errors_and_resolution():
    true = np.linspace(-0.5, 0.5, 1001)
    spec = GyroSpec(
        arw=0, bis=0, rrw=0, resolution=math.radians(0.01), bias=0.002, scale_error=0.01
    )
    gens = [tuple(np.random.default_rng(i) for i in range(3))]
    out = measure_yaw_rate(true, spec, DT, gens, band_s=BAND)[0]
    np.testing.assert_allclose(out, 1.01 * true + 0.002, atol=spec.resolution / 2 + 1e-15)
    steps = out / spec.resolution
    np.testing.assert_allclose(steps, np.round(steps), atol=1e-9)


def test_sample_sigma_is_the_white_noise_and_the_rounding():
    # true rates spread over the rounding grid: the rounding error is uniform and independent
    # of the white noise, so the variances add exactly
    true = np.random.default_rng(5).uniform(-1.0, 1.0, 200_000)
    spec = GyroSpec(arw=deg_per_sqrt_h(1.0), bis=0.0, rrw=0.0, resolution=math.radians(0.5))
    gens = [tuple(np.random.default_rng([9, i]) for i in range(3))]
    error = measure_yaw_rate(true, spec, DT, gens, band_s=BAND)[0] - true
    assert error.std() == pytest.approx(spec.sample_sigma(DT), rel=0.02)
    white = spec.arw / math.sqrt(DT)
    assert spec.sample_sigma(DT) > 1.2 * white  # the rounding counts here


def predicted_mean_sd(b: float, n: int, band_s: float) -> float:
    """σ of the mean over n samples of 1/f noise S(f) = b² / (2π |f|) on [1 / band_s, Nyquist]:
    Var = 2 ∫ S(f) |H(f)|² df with the n-sample average's gain H, integrated numerically over
    log f (independent of the model's FFT shaping)."""
    from scipy.integrate import quad

    def integrand(log_f):
        f = math.exp(log_f)
        h = math.sin(math.pi * f * n * DT) / (n * math.sin(math.pi * f * DT))
        return 2 * b * b / (2 * math.pi * f) * h * h * f  # d f = f d log f

    lo, hi = math.log(1 / band_s), math.log(0.5 / DT)
    edges = np.linspace(lo, hi, 200)
    return math.sqrt(sum(quad(integrand, a, c, limit=200)[0] for a, c in itertools.pairwise(edges)))


def test_a_test_cases_mean_bias_has_the_spread_of_the_whole_band():
    # a 42 s case (the circle) in many repetitions, each cut from its own hour of 1/f noise:
    # its mean bias spreads as the slow part of the band predicts, not as zero
    spec = GyroSpec(arw=0.0, bis=deg_per_h(65.0), rrw=0.0, resolution=0.0)
    n, reps = 4200, 400
    gens = [tuple(np.random.default_rng([11, k, i]) for i in range(3)) for k in range(reps)]
    means = measure_yaw_rate(np.zeros(n), spec, DT, gens, band_s=BAND).mean(axis=1)
    b = spec.bis / BIS_FLOOR_PER_B
    expected = predicted_mean_sd(b, n, BAND)
    assert means.std() == pytest.approx(expected, rel=0.12)
    # the case's own band alone (the record as the lowest frequency) leaves far less
    assert predicted_mean_sd(b, n, n * DT) < 0.5 * expected


def test_a_cases_stretch_is_embedded_with_the_bands_covariance():
    """The circulant that draws a case's n samples (about 2n, not the band's hour) holds the
    autocovariance of the band's shaped noise at every lag below n: the n samples have the
    distribution of n consecutive samples of the band's realization."""
    bis, n = deg_per_h(17.0), 4200
    eig = flicker_embedding(bis, DT, n, BAND)
    assert eig.size < 3 * n and eig.min() >= 0.0
    embedded_cov = np.fft.ifft(eig).real[:n]
    n_fft = flicker_length(n, DT, BAND)
    # the shaping's covariance from its own impulse response, not from the embedding's code
    h = flicker_rate_noise(np.eye(1, n_fft, 0)[0], bis, DT, n_fft)
    band_cov = np.array([h @ np.roll(h, -k) for k in (0, 1, 10, 100, 1000, n - 1)])
    np.testing.assert_allclose(
        embedded_cov[[0, 1, 10, 100, 1000, n - 1]], band_cov, rtol=1e-9, atol=1e-12 * band_cov[0]
    )
