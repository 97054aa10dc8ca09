"""Wheel speed sensor (Fig. 7): pulses from the true wheel rotation, counted per sample.

All pulses are detected and their direction is known, so the count up to a sample is the
number of pulse marks the wheel has passed: floor(φ / q + phase), with q = 2π / PPR and the
pulse wheel's phase (a fraction of q) random per repetition and wheel. The speed of a sample is
the count in that sample time × q × tyre radius / Δt (the first sample, with no interval
before it, reads 0).
"""

import math
from collections.abc import Sequence

import numpy as np

from sim.sensors.config import WheelSpeedSpec
from sim.sensors.draws import uniforms


def pulse_counts(wheel_angle: np.ndarray, spec: WheelSpeedSpec, phase: np.ndarray) -> np.ndarray:
    """wheel_angle: (T, 4) rad cumulative; phase: (reps, 4) in [0, 1) -> counts (reps, T, 4)."""
    pulse = 2 * math.pi / spec.ppr
    return np.floor(wheel_angle[None] / pulse + phase[:, None, :])


def measure_wheel_speeds(
    wheel_angle: np.ndarray,
    spec: WheelSpeedSpec,
    tyre_radius: float,
    sample_time: float,
    generators: Sequence[np.random.Generator],
) -> np.ndarray:
    """Measured wheel speeds (reps, T, 4) m/s from wheel_angle (T, 4) rad."""
    counts = pulse_counts(wheel_angle, spec, uniforms(generators, (wheel_angle.shape[1],)))
    per_sample = np.diff(counts, axis=1, prepend=counts[:, :1])
    return per_sample * (2 * math.pi / spec.ppr * tyre_radius / sample_time)
