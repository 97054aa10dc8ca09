"""Particle swarm optimization in log10 space behind a small interface.

``Optimizer`` is what tuning needs: minimize a vectorized cost over a box. ``PSO`` implements
it with pyswarms' GlobalBestPSO (CMA-ES and random search: ``optimizers``); ``GlobalBest``
keeps the best after each iteration for all of them. pyswarms draws from numpy's global RNG
and, when an optimizer is imported or made, configures logging to write ``report.log`` into
the working directory; here the global RNG is seeded and restored around every call and that
logging set-up is skipped, so runs are reproducible and leave no files behind.
"""

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol
from unittest import mock

import numpy as np

from odobench.errors import OdobenchError

Cost = Callable[[np.ndarray], np.ndarray]  # (n, d) -> (n,)


@dataclass(frozen=True)
class Bounds:
    """Box bounds (d,) each; lower < upper everywhere."""

    lower: np.ndarray
    upper: np.ndarray

    def __post_init__(self):
        lo, hi = np.asarray(self.lower, float), np.asarray(self.upper, float)
        if lo.shape != hi.shape or lo.ndim != 1 or lo.size == 0:
            raise OdobenchError(f"bounds: lower {lo.shape} and upper {hi.shape} must be equal 1-D")
        if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
            raise OdobenchError("bounds: must be finite")
        if np.any(lo >= hi):
            k = int(np.argmax(lo >= hi))
            raise OdobenchError(f"bounds: lower {lo[k]} >= upper {hi[k]} in dimension {k}")
        object.__setattr__(self, "lower", lo)
        object.__setattr__(self, "upper", hi)

    def contains(self, x: np.ndarray) -> bool:
        return bool(np.all((x >= self.lower) & (x <= self.upper)))


@dataclass(frozen=True)
class OptimizeResult:
    """best_x (d,), best_cost; history: best cost after each iteration (I,); evaluations;
    best_x_history (I, d): the global best position after each iteration (the best point
    evaluated so far; a run of 2I iterations with the same seed passes through the run of I,
    so its row I − 1 is that run's best_x)."""

    best_x: np.ndarray
    best_cost: float
    history: list[float]
    evaluations: int
    best_x_history: np.ndarray | None = None


class Optimizer(Protocol):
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
        """Minimize ``cost`` over ``bounds``; ``init_pos`` (n, d) may seed the first points
        (tuning puts Table 1 there); same seed, same result."""
        ...


def check_particles(name: str, value, least: int) -> None:
    """``particles`` of optimizer ``name``: an integer >= ``least``."""
    if not isinstance(value, int) or isinstance(value, bool) or value < least:
        raise OdobenchError(f"{name}: particles must be an integer >= {least}, got {value!r}")


def check_iterations(name: str, iterations) -> None:
    """``iterations`` of optimizer ``name``: an integer >= 1."""
    if not isinstance(iterations, int) or isinstance(iterations, bool) or iterations < 1:
        raise OdobenchError(f"{name}: iterations must be an integer >= 1, got {iterations!r}")


class GlobalBest:
    """Wraps a cost: checks each batch, counts evaluations and keeps the global best after
    each call (one call is one iteration), reporting ``callback(iteration, best)``. The first
    of equal costs stays the best, as pyswarms keeps it."""

    def __init__(self, cost: Cost, name: str, callback: Callable[[int, float], None] | None):
        self.cost, self.name, self.callback = cost, name, callback
        self.history: list[float] = []
        self.best_xs: list[np.ndarray] = []
        self.evaluations = 0

    def __call__(self, x: np.ndarray) -> np.ndarray:
        c = np.asarray(self.cost(x), dtype=float)
        if c.shape != (len(x),) or not np.all(np.isfinite(c)):
            raise OdobenchError(f"{self.name}: the cost must be finite with shape ({len(x)},)")
        self.evaluations += len(x)
        k = int(np.argmin(c))
        if not self.history or c[k] < self.history[-1]:
            self.history.append(float(c[k]))
            self.best_xs.append(np.array(x[k], dtype=float))
        else:
            self.history.append(self.history[-1])
            self.best_xs.append(self.best_xs[-1])
        if self.callback is not None:
            self.callback(len(self.history), self.history[-1])
        return c

    def result(self) -> OptimizeResult:
        return OptimizeResult(
            self.best_xs[-1].copy(),
            self.history[-1],
            list(self.history),
            self.evaluations,
            np.stack(self.best_xs),
        )


@dataclass(frozen=True)
class PSO:
    """Global-best PSO: ``particles`` per swarm; w inertia, c1 cognitive, c2 social."""

    particles: int = 16
    w: float = 0.7
    c1: float = 1.5
    c2: float = 1.5

    def __post_init__(self):
        check_particles("PSO", self.particles, 1)
        for name in ("w", "c1", "c2"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise OdobenchError(f"PSO: {name} must be a finite number >= 0, got {value!r}")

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
        """Run ``iterations`` swarm updates; ``init_pos`` (particles, d) may seed the swarm."""
        check_iterations("PSO", iterations)
        track = GlobalBest(cost, "PSO", callback)
        # pyswarms draws from numpy's global RNG: seed it here and restore it afterwards
        state = np.random.get_state()  # noqa: NPY002
        np.random.seed(seed)  # noqa: NPY002
        try:
            # pyswarms' Reporter (made on import and per optimizer) calls dictConfig with a
            # file handler for ./report.log; skip that, and leave logging as the user set it
            with mock.patch("logging.config.dictConfig"):
                from pyswarms.single.global_best import GlobalBestPSO

                opt = GlobalBestPSO(
                    n_particles=self.particles,
                    dimensions=len(bounds.lower),
                    options={"w": self.w, "c1": self.c1, "c2": self.c2},
                    bounds=(bounds.lower, bounds.upper),
                    init_pos=init_pos,
                )
            best_cost, best_x = opt.optimize(track, iters=iterations, verbose=False)
        finally:
            np.random.set_state(state)  # noqa: NPY002
        result = track.result()
        return OptimizeResult(
            np.asarray(best_x, float),
            float(best_cost),
            result.history,
            result.evaluations,
            result.best_x_history,
        )
