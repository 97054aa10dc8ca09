"""How much of the feasible state set a dataset visits, and how evenly (paper Fig. 17).

The box v ∈ ±v_max, ω ∈ ±ω_max, β ∈ ±90° is cut into ``bins``³ cells; the cells whose centre is
feasible make up the feasible set. A dataset's moving samples (|v| ≥ ``MOVING_M_S``) are
counted per cell: coverage is the share of feasible cells with at least one sample;
homogeneity is the coefficient of variation (std / mean) of the counts over the visited
feasible cells (0 = perfectly even).
"""

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from odobench.errors import OdobenchError
from odobench.sim.feasible import FeasibleSet
from odobench.sim.record import Drive

MOVING_M_S = 0.05


@dataclass(frozen=True)
class Coverage:
    """coverage: share of feasible cells visited (0 … 1); homogeneity_cv: std / mean of the
    visited cells' sample counts; visited_cells, feasible_cells: counts; samples: moving samples."""

    coverage: float
    homogeneity_cv: float
    visited_cells: int
    feasible_cells: int
    samples: int


def state_samples(drives: Sequence[Drive]) -> np.ndarray:
    """Moving truth samples (n, 3): v (m/s), ω (rad/s), β (rad)."""
    v = np.concatenate([d.v for d in drives])
    keep = np.abs(v) >= MOVING_M_S
    omega = np.concatenate([d.omega for d in drives])
    beta = np.concatenate([d.beta for d in drives])
    return np.stack([v, omega, beta], axis=1)[keep]


def coverage(drives: Sequence[Drive], feasible: FeasibleSet, bins: int = 8) -> Coverage:
    """The coverage of ``feasible`` by the drives' moving samples over ``bins``³ cells."""
    if not isinstance(bins, int) or bins < 2:
        raise OdobenchError(f"coverage: bins must be an integer >= 2, got {bins!r}")
    lim = np.array([feasible.v_max, feasible.omega_max, np.pi / 2])
    edges = [np.linspace(-m, m, bins + 1) for m in lim]
    centres = [(e[1:] + e[:-1]) / 2 for e in edges]
    cv, cw, cb = np.meshgrid(*centres, indexing="ij")
    feasible_cells = feasible.contains(cv, cw, cb)
    samples = state_samples(drives)
    counts, _ = np.histogramdd(samples, bins=edges)
    visited = (counts > 0) & feasible_cells
    n = counts[visited]
    return Coverage(
        coverage=float(visited.sum() / feasible_cells.sum()),
        homogeneity_cv=float(n.std() / n.mean()) if n.size else float("nan"),
        visited_cells=int(visited.sum()),
        feasible_cells=int(feasible_cells.sum()),
        samples=len(samples),
    )
