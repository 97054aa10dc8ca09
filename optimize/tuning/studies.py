"""Studies over seeds: the DSE-against-DSA comparison of one seed (tune on both, validate
Table 1 and both tunings together on the seed's validation noise) and the budget study of one
seed (half, default and twice the PSO iterations and noise repetitions), and the optimizer
study of one seed (each optimizer at the same budget on the same tuning noise).
``odobench compare``, ``budget`` and ``optimizers`` run them over seeds and summarize
(``results``)."""

from dataclasses import replace

import numpy as np

from odobench.estimator.noise import TABLE1
from odobench.optimize.tuning.results import BUDGETS, CANDIDATES, VALIDATED_ON, SeedComparison
from odobench.optimize.tuning.tune import tune, validate
from odobench.sim.files import write_json_atomic

DATASETS = ("DSE", "DSA")  # tuned on, in this order
RUNS = {"iters*2": "tune-iters-x2", "reps/2": "tune-reps-half", "reps*2": "tune-reps-x2"}


def compare_seed(cases, config, settings, *, r_xy, out, progress) -> SeedComparison:
    """One seed: tune on DSE and DSA, validate the three candidates together on each."""
    tuned, tuning = {}, {}
    for d in DATASETS:
        outcome = tune(cases[d], config, settings, r_xy=r_xy, dataset=d, progress=progress)
        run_dir = out / f"tune-{d}"
        run_dir.mkdir(parents=True, exist_ok=True)
        write_json_atomic(run_dir / "result.json", outcome.record.to_json())
        tuned[d] = outcome.record.sigmas
        tuning[d] = {
            "wall_s": outcome.record.wall_s,
            "filter_steps": outcome.record.filter_steps,
            "reps": outcome.record.reps,  # with --reps auto, what that dataset's band needs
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


def optimizer_seed(cases, config, settings, optimizers, *, r_xy, out, progress) -> dict:
    """One seed: tune on DSE with each optimizer at the same budget and on the same tuning
    noise (the noise depends on the seed alone: their criteria are paired), then validate
    their σ's together on the seed's validation noise of DSA and DSE."""
    records = {}
    for name in optimizers:
        s = replace(settings, optimizer=name)
        outcome = tune(cases["DSE"], config, s, r_xy=r_xy, dataset="DSE", progress=progress)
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
