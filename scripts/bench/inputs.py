"""The inputs the parts share: a 10-minute Drive, and one PSO iteration's kernel call as
``tune()`` makes it (its Evaluator and swarm, and the ``run_filters`` arguments the Evaluator
passes for it)."""

from functools import cache

import numpy as np


@cache
def ten_minute_drive():
    """A 10-minute Drive (a slow circle, repeated), simulated once per process."""
    from odobench.sim.drive import simulate
    from odobench.sim.maneuver import Hold, Maneuver, Stop

    circle = Hold(1.5, 0.0, 1.5 / 8.0, 600.0 - 13.0)
    return simulate(Maneuver("bench-10min", (Stop(), circle, Stop()))).drive


def tune_call():
    """The Evaluator of real-um7 on DSE at the default repetitions, and a swarm of the default
    size (P, 7) σ's drawn log-uniform in the bounds, Table 1 first (as PSO's first
    particle)."""
    from odobench.estimator.noise import TABLE1
    from odobench.optimize.tuning.evaluation import Evaluator
    from odobench.optimize.tuning.tune import TuneSettings
    from odobench.sim.datasets import load_dataset
    from odobench.sim.drive import default_vehicle
    from odobench.sim.sensors.config import SensorConfig

    settings = TuneSettings()
    r_xy = default_vehicle().geometry.r_xy
    config = SensorConfig.parse("real-um7")
    ev = Evaluator(
        load_dataset("DSE").cases, config, reps=settings.reps, seed=0, purpose="tune", r_xy=r_xy
    )
    rng = np.random.default_rng(0)
    lo, hi = settings.bounds.lower, settings.bounds.upper
    swarm = 10.0 ** rng.uniform(lo, hi, (settings.particles, len(lo)))
    swarm[0] = TABLE1.tuned()
    return ev, swarm


def kernel_arguments(ev, sigmas: np.ndarray) -> dict:
    """The keyword arguments of the ``run_filters`` call that ``ev.evaluate_sigmas(sigmas,
    nees=False)`` makes (``Evaluator.kernel_arguments``); ``same_call`` checks a result of
    them against that evaluation."""
    from odobench.estimator.noise import noise_diagonals

    q, r = noise_diagonals(np.atleast_2d(sigmas))
    return ev.kernel_arguments(q, r, nees=False)


def same_call(result, evaluation) -> bool:
    """Whether a FilterResult of ``kernel_arguments`` is the kernel call behind
    ``evaluation`` (an Evaluation of the same σ's): the same filter-steps and, to the bit, the
    same poses (P, K, G + 1, 3)."""
    n_conf = evaluation.poses.shape[0]
    poses = result.poses.reshape(-1, n_conf, *result.poses.shape[1:]).swapaxes(0, 1)
    return result.filter_steps == evaluation.filter_steps and np.array_equal(
        poses, evaluation.poses, equal_nan=True
    )
