"""Yaw-rate sensor (Fig. 9, Table 4): deterministic errors, ARW, bias instability, RRW, resolution.

measured = (1 + scale_error) · ω + bias + white(ARW) + flicker(BIS) + random walk(RRW),
rounded to the resolution. Conventions (IEEE 952, two-sided rate PSD S(f)):

- ARW N: S = N², per-sample σ = N / √Δt; Allan deviation N / √τ.
- Bias instability: S(f) = B² / (2π f) over the band [1 / record length, Nyquist], made by
  shaping white noise in the frequency domain (a true 1/f spectrum, not a first-order Markov
  stand-in); the band's lower edge is the record length because a minutes-long maneuver
  cannot see slower drift. Its Allan deviation is flat at √(2 ln 2 / π) · B ≈ 0.664 B for
  τ inside the band; the spec's ``bis`` is that floor. The component has zero mean over the
  record (the constant part is ``bias``).
- RRW K: the bias walks with increments K √Δt; Allan deviation K √(τ / 3).
"""

import math
from collections.abc import Sequence

import numpy as np
import scipy.fft

from odobench.sim.sensors.config import BIS_FLOOR_PER_B, GyroSpec
from odobench.sim.sensors.draws import normals
from odobench.sim.sensors.steering import quantize


def white_rate_noise(z: np.ndarray, arw: float, sample_time: float) -> np.ndarray:
    """z: (..., T) standard normals -> rate noise (rad/s) of ARW ``arw`` (rad/√s)."""
    return z * (arw / math.sqrt(sample_time))


def flicker_length(n: int) -> int:
    """Length of the white noise the flicker of n samples is shaped from (a fast FFT size)."""
    return scipy.fft.next_fast_len(n, real=True)


def flicker_rate_noise(z: np.ndarray, bis: float, sample_time: float, n: int) -> np.ndarray:
    """z: (..., flicker_length(n)) standard normals -> (..., n) 1/f rate noise (rad/s) with
    Allan floor ``bis`` (rad/s). Shaped over the FFT length, then cut to n samples."""
    n_fft = z.shape[-1]
    b = bis / BIS_FLOOR_PER_B
    freqs = np.fft.rfftfreq(n_fft, sample_time)
    gain = np.zeros_like(freqs)
    # White noise of unit variance has the flat two-sided PSD Δt; scale it to B²/(2π f).
    gain[1:] = np.sqrt(b * b / (2 * math.pi * freqs[1:]) / sample_time)
    return scipy.fft.irfft(scipy.fft.rfft(z, axis=-1) * gain, n_fft, axis=-1)[..., :n]


def rate_random_walk(z: np.ndarray, rrw: float, sample_time: float) -> np.ndarray:
    """z: (..., T) standard normals -> random-walk bias (rad/s) of RRW ``rrw`` (rad/s/√s)."""
    return np.cumsum(z, axis=-1) * (rrw * math.sqrt(sample_time))


def measure_yaw_rate(
    yaw_rate: np.ndarray,
    spec: GyroSpec,
    sample_time: float,
    generators: Sequence[np.random.Generator],
) -> np.ndarray:
    """Measured yaw rates (reps, T) rad/s from the true yaw_rate (T,) rad/s.

    Each component draws from its own generator of the repetition (generators: (reps, 3)
    nested sequence: ARW, BIS, RRW), so switching one component off leaves the others'
    realizations unchanged.
    """
    shape = yaw_rate.shape
    arw_g, bis_g, rrw_g = zip(*generators, strict=True)
    out = (1.0 + spec.scale_error) * yaw_rate[None] + spec.bias
    if spec.arw > 0:
        out = out + white_rate_noise(normals(arw_g, shape), spec.arw, sample_time)
    if spec.bis > 0:
        z = normals(bis_g, (flicker_length(shape[0]),))
        out = out + flicker_rate_noise(z, spec.bis, sample_time, shape[0])
    if spec.rrw > 0:
        out = out + rate_random_walk(normals(rrw_g, shape), spec.rrw, sample_time)
    return quantize(out, spec.resolution)
