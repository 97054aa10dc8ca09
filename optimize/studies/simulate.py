"""Maneuvers driven in MuJoCo: their Drive files (NAME.npz) and, with sensors, their
Monte-Carlo measurement sets (NAME.<CFG>.meas.npz). Every maneuver is simulated and every
measurement drawn before anything is written, so bad input leaves no partial output."""

from dataclasses import dataclass
from pathlib import Path

from odobench.errors import OdobenchError
from odobench.optimize.tuning.tune import resolve_reps
from odobench.progress import progress
from odobench.sim.drive import SimulationResult, default_vehicle, simulate
from odobench.sim.maneuver import Maneuver
from odobench.sim.sensors.config import SensorConfig
from odobench.sim.sensors.corrupt import corrupt
from odobench.sim.sensors.measurements import measurement_path, save_measurements
from odobench.sim.world import World


@dataclass(frozen=True)
class SimulateSpec:
    """maneuvers: each written as NAME.npz under ``out`` (claimed by the caller); config:
    with it, ``reps`` repetitions (a count or "auto") of its noise from ``seed`` as well."""

    maneuvers: tuple[Maneuver, ...]
    out: Path
    world: World
    config: SensorConfig | None = None
    reps: int | str = 1
    seed: int = 0

    def __post_init__(self):
        seen = [m.name for m in self.maneuvers]
        twice = sorted({n for n in seen if seen.count(n) > 1})
        if twice:
            raise OdobenchError(f"maneuver names given twice (one Drive file each): {twice}")


@dataclass(frozen=True)
class Simulated:
    """results: each maneuver's simulation; reps: the repetitions drawn (None without
    sensors)."""

    results: list[SimulationResult]
    reps: int | None


def run(spec: SimulateSpec) -> Simulated:
    results = [
        simulate(m, world=spec.world)
        for m in progress(list(spec.maneuvers), desc="simulating", unit="maneuver")
    ]
    config, reps = spec.config, None
    measurements = [None] * len(results)
    if config is not None:
        r_xy = default_vehicle().geometry.r_xy
        drives = [r.drive for r in results]
        reps, _ = resolve_reps(spec.reps, drives, config, seed=spec.seed, r_xy=r_xy)
        measurements = [corrupt(d, config, seed=spec.seed, reps=reps) for d in drives]
    for r, meas in zip(results, measurements, strict=True):
        r.drive.save(spec.out / f"{r.drive.name}.npz")
        if meas is not None:
            path = measurement_path(spec.out, r.drive, config)
            save_measurements(path, meas, r.drive, config, seed=spec.seed)
    return Simulated(results, reps)
