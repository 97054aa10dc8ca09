"""The optimizer study: PSO, CMA-ES and random search at the same budget, over seeds.

Per sensor configuration and seed: tune on DSE with each optimizer on the same tuning noise
(the noise depends on the seed alone: their criteria are paired), then validate their σ's
together on the seed's validation noise of DSA and DSE.

Writes DIR/optimizers.json, DIR/optimizers.md, DIR/optimizers.png and each tuning run under
DIR/CFG/seed-K/tune-OPTIMIZER/result.json.
"""

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from odobench.errors import OdobenchError
from odobench.optimize.report.compare_figures import optimizer_figure
from odobench.optimize.report.compare_report import write_optimizers_report
from odobench.optimize.studies.common import SeedStudySpec, budget_record, load_cases, over_seeds
from odobench.optimize.tuning.optimizers import OPTIMIZERS
from odobench.optimize.tuning.results import CLOSE_TO_BEST, OptimizerStudyResult
from odobench.optimize.tuning.tune import TuneSettings, tune, validate
from odobench.sim.datasets import VALIDATED_ON, Dataset
from odobench.sim.drive import default_vehicle
from odobench.sim.files import write_json_atomic
from odobench.sim.record import Drive
from odobench.sim.sensors.config import SensorConfig

DEFAULT_SENSORS = ("real-um7", "W3-S3-G2", "W3-S3-G7")
REFERENCE = "pso"  # the ratios are to its results


@dataclass(frozen=True)
class OptimizerSpec(SeedStudySpec):
    """``optimizers``: the names compared (``REFERENCE`` among them); ``settings.optimizer``
    is replaced by each."""

    optimizers: tuple[str, ...] = tuple(OPTIMIZERS)

    def __post_init__(self):
        names = self.optimizers
        unknown = [n for n in names if n not in OPTIMIZERS]
        if unknown or not names:
            given = ", ".join(unknown) or "none given"
            raise OdobenchError(f"--optimizers: {given}; choose from {', '.join(OPTIMIZERS)}")
        if len(set(names)) != len(names):
            raise OdobenchError(f"--optimizers: {','.join(names)!r} names one twice")
        if REFERENCE not in names:
            raise OdobenchError(f"--optimizers: the ratios are to {REFERENCE}'s; include it")
        for name in names:  # each optimizer's own checks (CMA-ES needs 2 particles) before work
            replace(self.settings, optimizer=name)


def optimizer_seed(
    cases: dict[Dataset, list[Drive]],
    config: SensorConfig,
    settings: TuneSettings,
    optimizers: tuple[str, ...],
    *,
    r_xy: np.ndarray,
    out: Path,
    progress: bool,
) -> dict:
    """One seed: tune on DSE with each optimizer at the same budget and on the same tuning
    noise, then validate their σ's together on the seed's validation noise of DSA and DSE."""
    records = {}
    for name in optimizers:
        s = replace(settings, optimizer=name)
        outcome = tune(cases[Dataset.DSE], config, s, r_xy=r_xy, dataset="DSE", progress=progress)
        (out / f"tune-{name}").mkdir(parents=True, exist_ok=True)
        write_json_atomic(out / f"tune-{name}" / "result.json", outcome.record.to_json())
        records[name] = outcome.record
    sigmas = np.stack([records[n].sigmas for n in optimizers])
    validation = {}
    for on in VALIDATED_ON:
        ev = validate(cases[on], config, sigmas, reps=settings.reps, seed=settings.seed, r_xy=r_xy)
        validation[on] = {n: ev.criteria.row(k) for k, n in enumerate(optimizers)}
    return {
        "seed": settings.seed,
        "optimizers": {
            n: {
                "filter_steps": r.filter_steps,
                "wall_s": r.wall_s,
                "tuning_criterion": r.trajectory[-1]["best_cost"],
                "validation": {on: validation[on][n] for on in VALIDATED_ON},
                "trajectory": [
                    {k: t[k] for k in ("iteration", "best_cost", "filter_steps", "wall_s")}
                    for t in r.trajectory
                ],
            }
            for n, r in records.items()
        },
    }


def run(spec: OptimizerSpec) -> OptimizerStudyResult:
    """The optimizer study over the spec's configurations and seeds, under ``spec.out``."""
    r_xy = default_vehicle().geometry.r_xy
    cases = load_cases(spec)
    runs = over_seeds(
        spec,
        lambda config, settings, out: optimizer_seed(
            cases, config, settings, spec.optimizers, r_xy=r_xy, out=out, progress=True
        ),
        "optimizer study",
    )
    result = OptimizerStudyResult(
        budget=budget_record(spec, optimizer=False),
        optimizers=spec.optimizers,
        runs={cfg: tuple(r) for cfg, r in runs.items()},
        reference=REFERENCE,
    )
    report = result.to_json()
    write_json_atomic(spec.out / "optimizers.json", report)
    render(spec.out, report)
    return result


def render(out: Path, report: dict) -> list[Path]:
    """DIR/optimizers.md and optimizers.png from optimizers.json's ``report``."""
    s = report["budget"]
    return [
        write_optimizers_report(out, report),
        optimizer_figure(
            report,
            out / "optimizers.png",
            f"Tuning on DSE at equal budget: {s['particles']} points × {s['iterations']} "
            f"iterations × {s['reps']} reps, {report['seeds']} seeds",
            CLOSE_TO_BEST,
        ),
    ]
