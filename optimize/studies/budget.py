"""The budget study: how the tuning criterion converges over seeds, and what half or twice the
default PSO iterations or noise repetitions give on held-out noise.

Per seed (a tuning seed and its noise streams): tune on DSE with twice the iterations (an
optimizer with one seed passes through the shorter runs, so its best σ's after half, default
and twice the iterations are those runs' results), and with half and twice the repetitions at
the default iterations; validate all five budgets' σ's together on the seed's validation noise
of DSA and DSE (the default repetitions, paired).

Writes DIR/budget.json, DIR/budget.md, DIR/convergence.png, DIR/budget.png and each tuning run
under DIR/seed-K/tune-iters-x2|tune-reps-half|tune-reps-x2/result.json.
"""

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from odobench.errors import OdobenchError
from odobench.optimize.report.compare_figures import budget_figure, convergence_figure
from odobench.optimize.report.compare_report import write_budget_report
from odobench.optimize.studies.common import SeedStudySpec, budget_record, load_cases, over_seeds
from odobench.optimize.tuning.results import BUDGETS, BudgetStudyResult
from odobench.optimize.tuning.tune import MAX_ITERATIONS, MAX_REPS, TuneSettings, tune, validate
from odobench.sim.datasets import VALIDATED_ON, Dataset
from odobench.sim.drive import default_vehicle
from odobench.sim.files import write_json_atomic
from odobench.sim.record import Drive
from odobench.sim.sensors.config import SensorConfig

RUNS = {"iters*2": "tune-iters-x2", "reps/2": "tune-reps-half", "reps*2": "tune-reps-x2"}


@dataclass(frozen=True)
class BudgetSpec(SeedStudySpec):
    """One sensor configuration; ``settings`` is the default budget the study halves and
    doubles (its reps a count, not "auto")."""

    def __post_init__(self):
        if len(self.configs) != 1:
            raise OdobenchError(f"sensors: the budget study takes one, got {len(self.configs)}")
        s = self.settings
        for what, value, most in (
            ("--iters", s.iterations, MAX_ITERATIONS),
            ("--reps", s.reps, MAX_REPS),
        ):
            if not isinstance(value, int) or 2 * value > most:
                raise OdobenchError(f"{what}: the study doubles it; {value} × 2 exceeds {most}")


def study_seed(
    cases: dict[Dataset, list[Drive]],
    config: SensorConfig,
    settings: TuneSettings,
    *,
    r_xy: np.ndarray,
    out: Path,
    progress: bool,
) -> dict:
    """One seed: the three tunings on DSE, the five budgets validated together."""
    i, r = settings.iterations, settings.reps
    runs = {
        "iters*2": replace(settings, iterations=2 * i),
        "reps/2": replace(settings, reps=max(1, r // 2)),
        "reps*2": replace(settings, reps=2 * r),
    }
    records = {}
    for name, s in runs.items():
        outcome = tune(cases[Dataset.DSE], config, s, r_xy=r_xy, dataset="DSE", progress=progress)
        (out / RUNS[name]).mkdir(parents=True, exist_ok=True)
        write_json_atomic(out / RUNS[name] / "result.json", outcome.record.to_json())
        records[name] = outcome.record
    long = records["iters*2"]
    at = {"iters*2": (long, 2 * i), "default": (long, i), "iters/2": (long, max(1, i // 2))}
    at |= {name: (records[name], i) for name in ("reps/2", "reps*2")}
    budgets = {}
    for name in BUDGETS:
        record, iteration = at[name]
        step = record.trajectory[iteration - 1]
        budgets[name] = {
            "particles": record.particles,
            "iterations": iteration,
            "reps": record.reps,
            "filter_steps": step["filter_steps"],
            "wall_s": step["wall_s"],
            "tuning_criterion": step["best_cost"],
            "sigmas": step["sigmas"],
        }
    sigmas = np.stack([at[name][0].sigmas_at(at[name][1]) for name in BUDGETS])
    for on in VALIDATED_ON:
        ev = validate(cases[on], config, sigmas, reps=r, seed=settings.seed, r_xy=r_xy)
        for k, name in enumerate(BUDGETS):
            budgets[name].setdefault("validation", {})[on] = ev.criteria.row(k)
    convergence = {
        name: [
            {k: t[k] for k in ("iteration", "best_cost", "filter_steps", "wall_s")}
            for t in records[name].trajectory
        ]
        for name in RUNS
    }
    return {"seed": settings.seed, "budgets": budgets, "convergence": convergence}


def run(spec: BudgetSpec) -> BudgetStudyResult:
    """The budget study over the spec's seeds, written under ``spec.out``."""
    r_xy = default_vehicle().geometry.r_xy
    cases = load_cases(spec)
    (config,) = spec.configs
    runs = over_seeds(
        spec,
        lambda config, settings, out: study_seed(
            cases, config, settings, r_xy=r_xy, out=out, progress=True
        ),
        "budget study",
        per_config=False,
    )[config.name]
    result = BudgetStudyResult(sensors=config.name, budget=budget_record(spec), runs=tuple(runs))
    report = result.to_json()
    write_json_atomic(spec.out / "budget.json", report)
    render(spec.out, report)
    return result


def render(out: Path, report: dict) -> list[Path]:
    """DIR/budget.md, convergence.png and budget.png from budget.json's ``report``."""
    s, n, cfg = report["budget"], report["seeds"], report["sensors"]
    i = s["iterations"]
    return [
        convergence_figure(
            [r["convergence"]["iters*2"] for r in report["per_seed"]],
            out / "convergence.png",
            f"{cfg}: tuning on DSE ({s['optimizer']}), {s['particles']} particles × "
            f"{s['reps']} reps, {n} seeds",
            marks=sorted({max(1, i // 2), i, 2 * i}),
        ),
        budget_figure(report["budgets"], out / "budget.png", f"{cfg}: tuned on DSE, {n} seeds"),
        write_budget_report(out, report),
    ]
