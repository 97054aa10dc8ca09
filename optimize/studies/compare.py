"""The paper's Fig. 18/19 and its claim that DSE cuts the tuning effort without losing
accuracy: per sensor configuration and seed, tune on DSE and on DSA with the same budget, then
validate Table 1 and both tunings together on the seed's validation noise of DSA and of DSE
(common random numbers: the DSE/DSA ratio per seed is paired).

Writes DIR/compare.json, DIR/compare.md, DIR/compare-CFG.png and each tuning run under
DIR/CFG/seed-K/tune-DSE|tune-DSA/result.json. Each dataset is validated with the repetitions its
tuning used (with reps "auto", the count chosen on that dataset for that seed).
"""

from pathlib import Path

import numpy as np

from odobench.estimator.noise import TABLE1
from odobench.optimize.report.compare_figures import comparison_figure
from odobench.optimize.report.compare_report import dataset_samples, write_compare_report
from odobench.optimize.studies.common import SeedStudySpec, budget_record, load_cases, over_seeds
from odobench.optimize.tuning.metrics import EXPECTED
from odobench.optimize.tuning.results import CANDIDATES, ComparisonResult, SeedComparison
from odobench.optimize.tuning.tune import TuneSettings, tune, validate
from odobench.sim.datasets import TUNED_ON, VALIDATED_ON, Dataset
from odobench.sim.drive import default_vehicle
from odobench.sim.files import write_json_atomic
from odobench.sim.record import Drive
from odobench.sim.sensors.config import SensorConfig

DEFAULT_SENSORS = ("real-um7", "real-bno055")


def compare_seed(
    cases: dict[Dataset, list[Drive]],
    config: SensorConfig,
    settings: TuneSettings,
    *,
    r_xy: np.ndarray,
    out: Path,
    progress: bool,
) -> SeedComparison:
    """One seed: tune on DSE and DSA, validate the three candidates together on each."""
    tuned, tuning = {}, {}
    for d in TUNED_ON:
        outcome = tune(cases[d], config, settings, r_xy=r_xy, dataset=d, progress=progress)
        run_dir = out / f"tune-{d}"
        run_dir.mkdir(parents=True, exist_ok=True)
        write_json_atomic(run_dir / "result.json", outcome.record.to_json())
        tuned[d] = outcome.record.sigmas
        tuning[d] = {
            "wall_s": outcome.record.wall_s,
            "filter_steps": outcome.record.filter_steps,
            "reps": outcome.record.reps,  # with reps "auto", what that dataset's band needs
        }
    sigmas = {"table1": TABLE1.tuned(), "DSE-tuned": tuned["DSE"], "DSA-tuned": tuned["DSA"]}
    validation = {}
    for on in VALIDATED_ON:  # each validated with the repetitions chosen on it
        ev = validate(
            cases[on],
            config,
            np.stack([sigmas[c] for c in CANDIDATES]),
            reps=tuning[on]["reps"],
            seed=settings.seed,
            r_xy=r_xy,
        )
        validation[on] = {c: ev.criteria.row(k) for k, c in enumerate(CANDIDATES)}
    return SeedComparison(seed=settings.seed, validation=validation, tuning=tuning)


def run(spec: SeedStudySpec) -> ComparisonResult:
    """The comparison over the spec's configurations and seeds, written under ``spec.out``."""
    r_xy = default_vehicle().geometry.r_xy
    cases = load_cases(spec)
    runs = over_seeds(
        spec,
        lambda config, settings, out: compare_seed(
            cases, config, settings, r_xy=r_xy, out=out, progress=True
        ),
        "compare",
    )
    result = ComparisonResult(
        budget=budget_record(spec),
        runs={k: tuple(v) for k, v in runs.items()},
        chi2_expectations=EXPECTED,
    )
    report = result.to_json()
    write_json_atomic(spec.out / "compare.json", report)
    render(spec.out, report, dataset_samples(cases))
    return result


def render(out: Path, report: dict, samples: dict) -> list[Path]:
    """DIR/compare-CFG.png and compare.md from compare.json's ``report``; samples: the
    datasets' sizes the claims weigh ({"DSE"|"DSA": samples})."""
    figures = [
        comparison_figure(
            entry["validation"],
            out / f"compare-{cfg}.png",
            f"{cfg}: tuned on DSE vs DSA, held-out noise, {report['seeds']} seeds",
        )
        for cfg, entry in report["sensors"].items()
    ]
    return [*figures, write_compare_report(out, report, samples)]
