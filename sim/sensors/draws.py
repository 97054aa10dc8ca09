"""Random draws for many repetitions at once, each repetition from its own generator."""

from collections.abc import Sequence

import numpy as np


def normals(generators: Sequence[np.random.Generator], shape: tuple[int, ...]) -> np.ndarray:
    """Standard normals (reps, *shape), row k from generators[k]."""
    out = np.empty((len(generators), *shape))
    for k, g in enumerate(generators):  # one draw call per repetition, not per sample
        g.standard_normal(shape, out=out[k])
    return out


def uniforms(generators: Sequence[np.random.Generator], shape: tuple[int, ...]) -> np.ndarray:
    """Uniforms on [0, 1) (reps, *shape), row k from generators[k]."""
    return np.stack([g.random(shape) for g in generators])
