"""One sweep task, run on a Dask worker (or in-process): tune a cell, validate it."""

from functools import lru_cache

import numba

from odobench.estimator.noise import TABLE1
from odobench.optimize.tuning.results import SweepTask, TaskResult
from odobench.optimize.tuning.tune import TuneSettings, tune, validate
from odobench.sim.datasets import VALIDATED_ON, load_dataset
from odobench.sim.drive import default_vehicle
from odobench.sim.sensors.config import SensorConfig
from odobench.sim.world import load_world


@lru_cache(maxsize=4)
def _cases(dataset: str, world: str):
    return load_dataset(dataset, world=world).cases


def run_task(task: SweepTask) -> TaskResult:
    """Tune the task's cell on its dataset (Table 1 for "none") with its budget and validate
    the σ's on DSA and DSE (``validation_reps`` repetitions)."""
    threads = numba.get_num_threads()
    numba.set_num_threads(1)  # parallelism comes from the workers
    try:
        return _run(task)
    finally:
        numba.set_num_threads(threads)


def _run(task: SweepTask) -> TaskResult:
    config = SensorConfig.from_classes(*task.cell)
    r_xy = default_vehicle().geometry.r_xy
    if task.tuned_on == "none":
        sigmas, tuning = TABLE1.tuned(), None
    else:
        settings = TuneSettings(
            particles=task.particles,
            iterations=task.iterations,
            reps=task.reps,
            seed=task.seed,
            optimizer=task.optimizer,
        )
        found = tune(
            _cases(task.tuned_on, task.world), config, settings, r_xy=r_xy, dataset=task.tuned_on
        )
        sigmas = found.record.sigmas
        tuning = {
            "wall_s": found.record.wall_s,
            "filter_steps": found.record.filter_steps,
            "criterion_after": found.record.criterion_after,
            "cost_history": list(found.record.cost_history),
        }
    validation = {
        on: validate(
            _cases(on, task.world),
            config,
            sigmas,
            reps=task.validation_reps,
            seed=task.seed,
            r_xy=r_xy,
        ).criteria.row()
        for on in VALIDATED_ON
    }
    return TaskResult(
        name=task.name,
        cell=tuple(task.cell),
        tuned_on=task.tuned_on,
        seed=task.seed,
        budget=task.budget,
        tuning=tuning,
        sigmas=sigmas,
        validation=validation,
        optimizer=task.optimizer,
        world={"name": load_world(task.world).name, "hash": task.world_hash},
    )
