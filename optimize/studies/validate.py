"""One validation: σ's scored on a dataset with held-out noise (never the tuning seeds), with
the filter's consistency (mean NIS and NEES of (v, ω, β)) beside their χ² expectations, and
optionally every test case's TUM files."""

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from odobench.optimize.report.tum import sigmas_label
from odobench.optimize.studies.views import export_tum
from odobench.optimize.tuning.evaluation import Evaluator
from odobench.optimize.tuning.metrics import EXPECTED
from odobench.optimize.tuning.results import ValidationResult
from odobench.optimize.tuning.tune import choose_reps
from odobench.sim.datasets import Dataset, load_dataset
from odobench.sim.drive import default_vehicle
from odobench.sim.files import write_json_atomic
from odobench.sim.sensors.config import SensorConfig
from odobench.sim.world import World


@dataclass(frozen=True)
class ValidateSpec:
    """sigmas: (7,) in ``estimator.noise.TUNED`` order, read from ``sigmas_from`` ("table1" or
    a result.json) and named ``label``; reps: a count or "auto" (``tune.choose_reps`` on the
    validated dataset with this seed); out: where validate.json goes (None: nowhere);
    tum_dir: where the TUM files go (None: none)."""

    config: SensorConfig
    dataset: Dataset
    sigmas: np.ndarray
    sigmas_from: str
    label: str
    seed: int
    reps: int | str
    world: World
    out: Path | None = None
    tum_dir: Path | None = None
    cache: Path | None = None


def run(spec: ValidateSpec) -> ValidationResult:
    cases = load_dataset(spec.dataset, cache=spec.cache, progress=True, world=spec.world).cases
    r_xy = default_vehicle().geometry.r_xy
    reps, reps_trace = (
        choose_reps(cases, spec.config, seed=spec.seed, r_xy=r_xy)
        if spec.reps == "auto"
        else (spec.reps, [])
    )
    evaluator = Evaluator(
        cases, spec.config, reps=reps, seed=spec.seed, purpose="validate", r_xy=r_xy
    )
    row = evaluator.evaluate_sigmas(spec.sigmas).criteria.row()
    if spec.tum_dir:
        tracks = {sigmas_label(spec.sigmas_from): evaluator.tracks(spec.sigmas[None])[0]}
        export_tum(spec.tum_dir, evaluator, tracks)
    expected = {f"{key.removesuffix('_mean')}_expected": v for key, v in EXPECTED.items()}
    about = {
        "sensors": spec.config.name,
        "world": evaluator.world.label(),
        "dataset": str(spec.dataset),
        "sigmas": spec.label,
        "seed": spec.seed,
        "reps": reps,
        "reps_trace": reps_trace,
        "test_cases": len(cases),
    }
    result = ValidationResult(row, expected, about)
    if spec.out is not None:
        write_json_atomic(spec.out / "validate.json", result.to_json())
    return result
