"""Why one set of σ's validates worse than another: the σ's, the reference and the σ's with
the reference's value of each σ in turn, scored in one call on the same held-out noise
(``tuning.attribution``), with the test cases where the σ's do most worse."""

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from odobench.optimize.tuning.attribution import Attribution, attribute
from odobench.optimize.tuning.evaluation import Evaluator
from odobench.optimize.tuning.tune import resolve_reps
from odobench.sim.datasets import Dataset, load_dataset
from odobench.sim.drive import default_vehicle
from odobench.sim.files import write_json_atomic
from odobench.sim.sensors.config import SensorConfig
from odobench.sim.world import World

FORMAT_VERSION = 1  # of attribute.json


@dataclass(frozen=True)
class AttributeSpec:
    """sigmas, reference: (7,) σ's named ``label`` and ``reference_label``; reps: a count or
    "auto"; out: where attribute.json goes (None: nowhere; claimed by the caller)."""

    config: SensorConfig
    dataset: Dataset
    sigmas: np.ndarray
    label: str
    reference: np.ndarray
    reference_label: str
    seed: int
    reps: int | str
    world: World
    out: Path | None = None
    cache: Path | None = None


@dataclass(frozen=True)
class AttributeOutcome:
    """record: attribute.json's content; found: the attribution; test_cases: how many."""

    record: dict
    found: Attribution
    test_cases: int


def run(spec: AttributeSpec) -> AttributeOutcome:
    cases = load_dataset(spec.dataset, cache=spec.cache, progress=True, world=spec.world).cases
    r_xy = default_vehicle().geometry.r_xy
    reps, _ = resolve_reps(spec.reps, cases, spec.config, seed=spec.seed, r_xy=r_xy)
    evaluator = Evaluator(
        cases, spec.config, reps=reps, seed=spec.seed, purpose="validate", r_xy=r_xy
    )
    found = attribute(evaluator, spec.sigmas, spec.reference)
    record = {
        "format_version": FORMAT_VERSION,
        "sensors": spec.config.name,
        "dataset": str(spec.dataset),
        "sigmas": spec.label,
        "against": spec.reference_label,
        "seed": spec.seed,
        "reps": reps,
        **found.to_json(),
    }
    if spec.out is not None:
        write_json_atomic(spec.out / "attribute.json", record)
    return AttributeOutcome(record, found, len(cases))
