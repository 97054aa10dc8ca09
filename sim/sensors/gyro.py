"""Yaw-rate sensor (Fig. 9, Table 4): deterministic errors, ARW, bias instability, RRW, resolution.

measured = gain · ω + bias + white(ARW) + flicker(BIS) + random walk(RRW), rounded to the
resolution; gain = (1 + scale_error) times each repetition's drawn scale error and tilt, bias
the spec's constant plus each repetition's residual bias (``sim.sensors.fleet``).
Conventions (IEEE 952, two-sided rate PSD S(f)):

- ARW N: S = N², per-sample σ = N / √Δt; Allan deviation N / √τ.
- Bias instability: S(f) = B² / (2π f) over the band [1 / band, Nyquist] (a true 1/f
  spectrum, not a first-order Markov stand-in). Each test case and repetition is a stretch
  of its own realization of the whole band (``World.flicker_band_s``, an hour in the named
  worlds), so the drift slower than the case shifts it like a bias, as on a vehicle: a
  minutes-long case sees the slow part as a different offset in every repetition. Its Allan
  deviation is flat at √(2 ln 2 / π) · B ≈ 0.664 B for τ inside the band; the spec's ``bis``
  is that floor. The band's realization is white noise shaped over the band's period L; a
  case of n ≪ L samples is drawn from the same distribution of its n samples (their
  covariance, from the band's spectrum) by circulant embedding in about 2n (Davies and
  Harte), not by shaping all L samples of each repetition.
- RRW K: the bias walks with increments K √Δt; Allan deviation K √(τ / 3).
"""

import math
from collections.abc import Sequence
from functools import lru_cache

import numpy as np
import scipy.fft

from odobench.sim.sensors.config import BIS_FLOOR_PER_B, GyroSpec
from odobench.sim.sensors.draws import normals
from odobench.sim.sensors.steering import quantize


def white_rate_noise(z: np.ndarray, arw: float, sample_time: float) -> np.ndarray:
    """z: (..., T) standard normals -> rate noise (rad/s) of ARW ``arw`` (rad/√s)."""
    return z * (arw / math.sqrt(sample_time))


def flicker_length(n: int, sample_time: float, band_s: float) -> int:
    """The period L of the band's realization of n samples: the band's period (at least n),
    a fast FFT size."""
    return scipy.fft.next_fast_len(max(n, math.ceil(band_s / sample_time)), real=True)


@lru_cache(maxsize=64)
def _band_covariance(bis: float, sample_time: float, n_fft: int) -> np.ndarray:
    """(n_fft,) the autocovariance (rad²/s²) over lags 0 … n_fft − 1 of ``flicker_rate_noise``
    shaped over n_fft samples: the inverse transform of its squared gain."""
    return np.fft.irfft(flicker_gain(bis, sample_time, n_fft) ** 2, n_fft)


@lru_cache(maxsize=64)
def flicker_embedding(bis: float, sample_time: float, n: int, band_s: float) -> np.ndarray:
    """(m,) the eigenvalues of a circulant of size m whose top-left n × n block is the
    covariance of n consecutive samples of the band's 1/f noise (``flicker_rate_noise`` over
    ``flicker_length``): its first row the autocovariance up to lag m / 2, mirrored. m starts
    at the smallest fast FFT size ≥ 2n and doubles until every eigenvalue is ≥ 0 (to 1e-12 of
    the largest); at the band's period it is the band's own circulant, exact by construction.
    Read-only (cached per argument set)."""
    n_fft = flicker_length(n, sample_time, band_s)
    cov = _band_covariance(bis, sample_time, n_fft)
    m = scipy.fft.next_fast_len(2 * n)
    while m < n_fft:
        row = np.concatenate([cov[: m // 2 + 1], cov[1 : m - m // 2][::-1]])
        eig = np.fft.fft(row).real
        if eig.min() >= -1e-12 * eig.max():
            return _read_only(np.maximum(eig, 0.0))
        m = scipy.fft.next_fast_len(2 * m)
    return _read_only(np.fft.fft(cov).real.clip(0.0))


def _read_only(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a


def embedded_flicker(z: np.ndarray, eig: np.ndarray, n: int) -> np.ndarray:
    """z: (..., 2, m) standard normals -> (..., n) 1/f rate noise (rad/s): the first n samples
    of the real part of the transform of √(eig / m) (z₀ + i z₁), a Gaussian vector with the
    circulant's covariance (``flicker_embedding``), so its first n samples have the band's."""
    m = eig.size
    w = np.sqrt(eig / m) * (z[..., 0, :] + 1j * z[..., 1, :])
    return scipy.fft.fft(w, axis=-1).real[..., :n]


def flicker_gain(bis: float, sample_time: float, n_fft: int) -> np.ndarray:
    """(n_fft // 2 + 1,) the gain that shapes unit white noise of n_fft samples into 1/f rate
    noise with Allan floor ``bis`` (rad/s) over [1 / (n_fft Δt), Nyquist]."""
    b = bis / BIS_FLOOR_PER_B
    freqs = np.fft.rfftfreq(n_fft, sample_time)
    gain = np.zeros_like(freqs)
    # White noise of unit variance has the flat two-sided PSD Δt; scale it to B²/(2π f).
    gain[1:] = np.sqrt(b * b / (2 * math.pi * freqs[1:]) / sample_time)
    return gain


def flicker_rate_noise(z: np.ndarray, bis: float, sample_time: float, n: int) -> np.ndarray:
    """z: (..., L) standard normals -> (..., n) 1/f rate noise (rad/s) with Allan floor
    ``bis`` (rad/s) over the band [1 / (L Δt), Nyquist]. Shaped over the FFT length L, then
    cut to its first n samples (the realization is stationary: any n would do). The band's
    definition; measurements draw a case's samples with ``embedded_flicker``, the same
    distribution at a fraction of the cost."""
    n_fft = z.shape[-1]
    gain = flicker_gain(bis, sample_time, n_fft)
    return scipy.fft.irfft(scipy.fft.rfft(z, axis=-1) * gain, n_fft, axis=-1)[..., :n]


def rate_random_walk(z: np.ndarray, rrw: float, sample_time: float) -> np.ndarray:
    """z: (..., T) standard normals -> random-walk bias (rad/s) of RRW ``rrw`` (rad/s/√s)."""
    return np.cumsum(z, axis=-1) * (rrw * math.sqrt(sample_time))


def measure_yaw_rate(
    yaw_rate: np.ndarray,
    spec: GyroSpec,
    sample_time: float,
    generators: Sequence[np.random.Generator],
    *,
    band_s: float,
    rrw: bool = True,
    gain: np.ndarray | None = None,
    bias: np.ndarray | None = None,
) -> np.ndarray:
    """Measured yaw rates (reps, T) rad/s from the true yaw rates (T,) or (reps, T) rad/s (a
    repetition's own where its latency differs).

    Each component draws from its own generator of the repetition (generators: (reps, 3)
    nested sequence: ARW, BIS, RRW), so switching one component off leaves the others'
    realizations unchanged. band_s: the flicker band's period (s); rrw: the rate random walk
    on; gain, bias: (reps,) each repetition's scale (× the spec's) and residual bias (rad/s).
    """
    arw_g, bis_g, rrw_g = zip(*generators, strict=True)
    reps, n = len(arw_g), yaw_rate.shape[-1]
    shape = (n,)
    rate = np.broadcast_to(yaw_rate, (reps, n))
    gain = np.ones(reps) if gain is None else gain
    bias = np.zeros(reps) if bias is None else bias
    out = (1.0 + spec.scale_error) * gain[:, None] * rate + (spec.bias + bias)[:, None]
    if spec.arw > 0:
        out = out + white_rate_noise(normals(arw_g, shape), spec.arw, sample_time)
    if spec.bis > 0:
        eig = flicker_embedding(float(spec.bis), float(sample_time), n, float(band_s))
        out = out + embedded_flicker(normals(bis_g, (2, eig.size)), eig, n)
    if rrw and spec.rrw > 0:
        out = out + rate_random_walk(normals(rrw_g, shape), spec.rrw, sample_time)
    return quantize(out, spec.resolution)
