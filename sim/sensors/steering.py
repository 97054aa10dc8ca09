"""Steering angle sensor (Tables 2, 3): accuracy as white noise (1σ), resolution as rounding."""

from collections.abc import Sequence

import numpy as np

from odobench.sim.sensors.config import SteeringSpec
from odobench.sim.sensors.draws import normals


def quantize(values: np.ndarray, resolution: float) -> np.ndarray:
    """Round to the nearest multiple of ``resolution`` (0: unchanged)."""
    return values if resolution == 0 else np.round(values / resolution) * resolution


def measure_steering(
    steer: np.ndarray, spec: SteeringSpec, generators: Sequence[np.random.Generator]
) -> np.ndarray:
    """Measured steering angles (reps, T, 4) rad from the joint angles steer (T, 4) rad."""
    noisy = steer[None] + spec.accuracy * normals(generators, steer.shape)
    return quantize(noisy, spec.resolution)
