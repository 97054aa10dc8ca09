"""CMA-ES and random search beside PSO, behind the same ``Optimizer`` interface (``pso``).

Equal budget is equal cost evaluations: each runs ``iterations`` iterations of ``particles``
points, the whole batch of an iteration scored in one call of the vectorized cost, so the
result's ``history`` and ``best_x_history`` have one row per iteration for all three.

- ``CMAES``: the ``cmaes`` library's CMA with population size ``particles``, one generation per
  iteration, searching the box scaled to the unit cube (so one step size fits dimensions of
  any width) with σ0 = ``sigma0`` of it, bounded by the box (samples outside are redrawn, and
  clipped after 100 tries, by the library). The mean starts at ``init_pos[0]`` (tuning puts
  Table 1 there), or the box's centre; that start is the first point of the first generation
  (in place of one sample), so the result is never worse than the start on the same cost.
- ``RandomSearch``: uniform points in the box, ``particles`` per iteration; the first
  iteration's are ``init_pos`` when given.

Both draw only from their own generator, seeded with ``seed``: same seed, same result, and
numpy's global RNG is left alone. The draws of an iteration do not depend on how many follow,
so a run of 2I iterations with one seed passes through the run of I (the budget study
relies on it, as for PSO).
"""

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from odobench.errors import OdobenchError
from odobench.optimize.tuning.pso import (
    PSO,
    Bounds,
    Cost,
    GlobalBest,
    OptimizeResult,
    check_iterations,
    check_particles,
)


def _check(name: str, particles, iterations, bounds: Bounds, init_pos):
    """``init_pos`` as a (particles, d) array inside the box, or None; errors name ``name``."""
    check_iterations(name, iterations)
    if init_pos is None:
        return None
    init = np.asarray(init_pos, dtype=float)
    if init.shape != (particles, len(bounds.lower)):
        raise OdobenchError(
            f"{name}: init_pos must have shape ({particles}, {len(bounds.lower)}), got {init.shape}"
        )
    if not bounds.contains(init):
        raise OdobenchError(f"{name}: init_pos must lie inside the bounds")
    return init


@dataclass(frozen=True)
class CMAES:
    """CMA-ES (``cmaes.CMA``): ``particles`` the population size (at least 2), ``sigma0``
    the initial step as a share of the box width."""

    particles: int = 16
    sigma0: float = 0.25

    def __post_init__(self):
        check_particles("CMA-ES", self.particles, 2)  # one point has no recombination
        if not (
            isinstance(self.sigma0, (int, float))
            and not isinstance(self.sigma0, bool)
            and math.isfinite(self.sigma0)
            and 0 < self.sigma0 <= 1
        ):
            raise OdobenchError(f"CMA-ES: sigma0 must be in (0, 1], got {self.sigma0!r}")

    def minimize(
        self,
        cost: Cost,
        bounds: Bounds,
        *,
        iterations: int,
        seed: int,
        callback: Callable[[int, float], None] | None = None,
        init_pos: np.ndarray | None = None,
    ) -> OptimizeResult:
        """Run ``iterations`` generations; ``init_pos[0]`` is the start mean."""
        from cmaes import CMA

        init = _check("CMA-ES", self.particles, iterations, bounds, init_pos)
        lo, width = bounds.lower, bounds.upper - bounds.lower
        d = len(lo)
        start = np.full(d, 0.5) if init is None else (init[0] - lo) / width
        # a population of 2 or 3 has one parent and no rank-μ update: the library divides by
        # its zero learning rate while bounding the negative weights and keeps the finite bound
        with np.errstate(divide="ignore"):
            cma = CMA(
                mean=start,
                sigma=float(self.sigma0),
                bounds=np.stack([np.zeros(d), np.ones(d)], axis=1),
                seed=seed,  # its own RandomState
                population_size=self.particles,
            )
        track = GlobalBest(cost, "CMA-ES", callback)
        for generation in range(iterations):
            u = np.stack([cma.ask() for _ in range(self.particles)])
            if generation == 0:
                u[0] = start
            # back to the box; clipped, since lo + u·width may round a hair outside it
            x = np.clip(lo + u * width, bounds.lower, bounds.upper)
            c = track(x)
            cma.tell([(u[k], float(c[k])) for k in range(self.particles)])
        return track.result()


@dataclass(frozen=True)
class RandomSearch:
    """Uniform random search: ``particles`` points per iteration."""

    particles: int = 16

    def __post_init__(self):
        check_particles("random search", self.particles, 1)

    def minimize(
        self,
        cost: Cost,
        bounds: Bounds,
        *,
        iterations: int,
        seed: int,
        callback: Callable[[int, float], None] | None = None,
        init_pos: np.ndarray | None = None,
    ) -> OptimizeResult:
        """``iterations`` batches; ``init_pos`` (particles, d), if given, is the first."""
        init = _check("random search", self.particles, iterations, bounds, init_pos)
        rng = np.random.default_rng(seed)
        track = GlobalBest(cost, "random search", callback)
        shape = (self.particles, len(bounds.lower))
        for iteration in range(iterations):
            x = rng.uniform(bounds.lower, bounds.upper, shape)
            if iteration == 0 and init is not None:
                x = init.copy()
            track(x)
        return track.result()


OPTIMIZERS = {"pso": PSO, "cmaes": CMAES, "random": RandomSearch}


def make_optimizer(name: str, particles: int, *, w: float, c1: float, c2: float):
    """The optimizer ``name`` (a key of ``OPTIMIZERS``) with ``particles`` points per
    iteration; w, c1, c2 are PSO's and ignored by the others."""
    if not isinstance(name, str) or name not in OPTIMIZERS:
        raise OdobenchError(f"optimizer must be one of {', '.join(OPTIMIZERS)}, got {name!r}")
    if name == "pso":
        return PSO(particles, w, c1, c2)
    return OPTIMIZERS[name](particles)
