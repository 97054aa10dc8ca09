"""What the studies over seeds share: the datasets they load, the budget they record and the
loop over sensor configurations × seeds."""

from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TypeVar

from odobench.optimize.tuning.tune import TuneSettings
from odobench.progress import progress
from odobench.sim.datasets import Dataset, load_dataset
from odobench.sim.record import Drive
from odobench.sim.sensors.config import SensorConfig
from odobench.sim.world import World


@dataclass(frozen=True)
class SeedStudySpec:
    """A study over seeds: these sensor configurations, each tuned with ``settings`` once per
    seed (a tuning seed and its noise streams), in ``world``; outputs under ``out``; Drives
    from ``cache`` (default: the user's cache)."""

    configs: tuple[SensorConfig, ...]
    settings: TuneSettings
    seeds: tuple[int, ...]
    world: World
    out: Path
    cache: Path | None = None


def load_cases(spec: SeedStudySpec) -> dict[Dataset, list[Drive]]:
    """Both datasets' test cases in the spec's world."""
    return {d: load_dataset(d, cache=spec.cache, world=spec.world).cases for d in Dataset}


def budget_record(spec: SeedStudySpec, *, optimizer: bool = True) -> dict:
    """What a study's JSON records of its budget (``optimizer``: the study tunes with one)."""
    s = spec.settings
    record = {
        "particles": s.particles,
        "iterations": s.iterations,
        "reps": s.reps,
        "seed": s.seed,
        "world": spec.world.label(),  # what the filter did not know
    }
    if optimizer:
        record["optimizer"] = s.optimizer
    return record


T = TypeVar("T")


def over_seeds(
    spec: SeedStudySpec,
    one_seed: Callable[[SensorConfig, TuneSettings, Path], T],
    desc: str,
    *,
    per_config: bool = True,
) -> dict[str, list[T]]:
    """``one_seed(config, settings with the seed, its run directory)`` for every configuration
    and seed, under one progress bar; the results per configuration name, in seed order. Seed
    k's run directory is ``out/CFG/seed-k`` (``out/seed-k`` without ``per_config``)."""
    jobs = [(c, s) for c in spec.configs for s in spec.seeds]
    runs: dict[str, list[T]] = {c.name: [] for c in spec.configs}
    with progress(total=len(jobs), desc=desc, unit="seed") as bar:
        for config, seed in jobs:
            bar.set_postfix(sensors=config.name, seed=seed)
            under = spec.out / config.name if per_config else spec.out
            runs[config.name].append(
                one_seed(config, replace(spec.settings, seed=seed), under / f"seed-{seed}")
            )
            bar.update(1)
    return runs
