#!/usr/bin/env python3
"""The budget study: how the tuning criterion converges over seeds, and what half or twice
the default PSO iterations or noise repetitions give on held-out noise.

    odobench budget --out runs/budget [--sensors real-um7] [--seeds 5]
        [--particles 16 --iters 20 --reps 8 --seed 0] [--json] [--cache DIR]

--iters and --reps are the default budget. Per seed k (a tuning seed and its noise streams):
tune on DSE with twice the iterations (PSO with one seed passes through the shorter runs, so
its best σ's after half, default and twice the iterations are those runs' results), and tune
with half and twice the repetitions at the default iterations; validate all five budgets'
σ's together on the seed's validation noise of DSA and DSE (--reps repetitions, paired).
Reported per budget: the median and 90 % interval over seeds of the validated e_rp, the
filter-steps and wall time the tuning took (up to that iteration), and the paired ratio of
e_rp to the default budget's.

Writes DIR/budget.json, DIR/convergence.png (best tuning criterion against iteration and
filter-steps, per seed and median), DIR/budget.png and each tuning run under
DIR/seed-K/tune-iters-x2|tune-reps-half|tune-reps-x2/result.json.
"""

import argparse
import json
from dataclasses import replace

import numpy as np

from odobench.commands.common import (
    ArgumentParser,
    add_cache_arg,
    add_json_arg,
    add_out_arg,
    add_tuning_args,
    output_dir,
    settings_from_args,
)
from odobench.commands.compare import add_seeds_arg, seed_list
from odobench.errors import OdobenchError
from odobench.optimize.report.compare_figures import budget_figure, convergence_figure
from odobench.optimize.tuning.results import BUDGETS, VALIDATED_ON, BudgetStudyResult
from odobench.optimize.tuning.tune import MAX_ITERATIONS, MAX_REPS, tune, validate
from odobench.sim.datasets import Dataset, load_dataset
from odobench.sim.drive import default_vehicle
from odobench.sim.files import write_json_atomic
from odobench.sim.sensors.config import SensorConfig

RUNS = {"iters*2": "tune-iters-x2", "reps/2": "tune-reps-half", "reps*2": "tune-reps-x2"}


def study_seed(cases, config, settings, *, r_xy, out, progress) -> dict:
    """One seed: the three tunings on DSE, the five budgets validated together."""
    i, r = settings.iterations, settings.reps
    runs = {
        "iters*2": replace(settings, iterations=2 * i),
        "reps/2": replace(settings, reps=max(1, r // 2)),
        "reps*2": replace(settings, reps=2 * r),
    }
    records = {}
    for name, s in runs.items():
        outcome = tune(cases["DSE"], config, s, r_xy=r_xy, dataset="DSE", progress=progress)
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


def main(argv=None) -> int:
    p = ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--sensors", default="real-um7", metavar="CFG")
    add_seeds_arg(p)
    add_out_arg(p)
    add_json_arg(p)
    add_cache_arg(p)
    add_tuning_args(p)
    args = p.parse_args(argv)
    config = SensorConfig.parse(args.sensors)
    settings = settings_from_args(args)
    if settings.reps == "auto":
        raise OdobenchError("--reps: the budget study needs a count (it halves and doubles it)")
    for what, value, most in (
        ("--iters", settings.iterations, MAX_ITERATIONS),
        ("--reps", settings.reps, MAX_REPS),
    ):
        if 2 * value > most:
            raise OdobenchError(f"{what}: the study doubles it; {value} × 2 exceeds {most}")
    seeds = seed_list(args)
    out = output_dir(args.out)
    r_xy = default_vehicle().geometry.r_xy
    cases = {d: load_dataset(Dataset(d), cache=args.cache).cases for d in VALIDATED_ON}

    from tqdm import tqdm

    runs = []
    for s in tqdm(seeds, desc="budget study", unit="seed", disable=args.json):
        runs.append(
            study_seed(
                cases,
                config,
                replace(settings, seed=s),
                r_xy=r_xy,
                out=out / f"seed-{s}",
                progress=not args.json,
            )
        )
    result = BudgetStudyResult(
        sensors=config.name,
        budget={
            "particles": settings.particles,
            "iterations": settings.iterations,
            "reps": settings.reps,
            "seed": settings.seed,
        },
        runs=tuple(runs),
    )
    report = result.to_json()
    write_json_atomic(out / "budget.json", report)
    i = settings.iterations
    convergence_figure(
        [r["convergence"]["iters*2"] for r in runs],
        out / "convergence.png",
        f"{config.name}: tuning on DSE, {settings.particles} particles × {settings.reps} reps, "
        f"{len(seeds)} seeds",
        marks=sorted({max(1, i // 2), i, 2 * i}),
    )
    budget_figure(
        report["budgets"], out / "budget.png", f"{config.name}: tuned on DSE, {len(seeds)} seeds"
    )
    if args.json:
        print(json.dumps(report, indent=2))
        return 0
    print(f"== {config.name}: {len(seeds)} seeds, median [90 % interval] over seeds")
    for name, b in report["budgets"].items():
        cells = "  ".join(
            f"e_rp on {on} {_iv(b['validation'][on]['e_rp'])} "
            f"(× {_iv(b['paired_to_default'][on]['ratio'])} of default)"
            for on in VALIDATED_ON
        )
        print(
            f"{name:8} {b['iterations']:>4} it × {b['reps']:>3} reps: "
            f"{b['filter_steps']['median'] / 1e6:.0f} M steps, {b['wall_s']['median']:.0f} s; "
            + cells
        )
    return 0


def _iv(v: dict) -> str:
    return f"{v['median']:.3g} [{v['lo']:.3g}, {v['hi']:.3g}]"
