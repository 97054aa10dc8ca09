"""One sweep task, run on a Dask worker (or in-process): tune a cell, validate it."""

from functools import lru_cache

import numpy as np
from odobench.estimator.noise import TABLE1
from odobench.optimize.tuning.tune import TuneSettings, sigmas_dict, tune, validate


@lru_cache(maxsize=2)
def _cases(dataset: str):
    from odobench.sim.datasets import load_dataset

    return load_dataset(dataset).cases


def run_task(task: dict) -> dict:
    """task: name, cell [w, s, g], tuned_on (none | DSE | DSA), seed, particles, iterations,
    reps -> the task's result (σ's, tuning cost, validation rows on DSA and DSE)."""
    import numba

    threads = numba.get_num_threads()
    numba.set_num_threads(1)  # parallelism comes from the workers
    try:
        return _run(task)
    finally:
        numba.set_num_threads(threads)


def _run(task: dict) -> dict:
    from odobench.sim.drive import default_vehicle
    from odobench.sim.sensors.config import SensorConfig

    config = SensorConfig.from_classes(*task["cell"])
    r_xy = default_vehicle().geometry.r_xy
    result = {k: task[k] for k in ("name", "cell", "tuned_on", "seed")}
    result["budget"] = {k: task[k] for k in ("particles", "iterations", "reps")}
    if task["tuned_on"] == "none":
        sigmas = TABLE1.tuned()
        result["tuning"] = None
    else:
        settings = TuneSettings(
            particles=task["particles"],
            iterations=task["iterations"],
            reps=task["reps"],
            seed=task["seed"],
        )
        outcome = tune(
            _cases(task["tuned_on"]), config, settings, r_xy=r_xy, dataset=task["tuned_on"]
        )
        sigmas = np.array(list(outcome.result["sigmas"].values()))
        result["tuning"] = {
            k: outcome.result[k]
            for k in ("wall_s", "filter_steps", "criterion_after", "cost_history")
        }
    result["sigmas"] = sigmas_dict(sigmas)
    result["validation"] = {
        on: validate(
            _cases(on), config, sigmas, reps=task["reps"], seed=task["seed"], r_xy=r_xy
        ).criteria.row()
        for on in ("DSA", "DSE")
    }
    return result
