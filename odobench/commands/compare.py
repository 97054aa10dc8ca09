#!/usr/bin/env python3
"""Tune on DSE and on DSA with the same PSO budget, validate both (and Table 1) on both
datasets with held-out noise: the paper's Fig. 18/19 for one sensor configuration, and its
claim that DSE cuts the tuning effort without losing accuracy.

    odobench compare --sensors real-um7 --out runs/compare
        [--particles 16 --iters 20 --reps 8 --seed 0] [--json] [--cache DIR]

Writes DIR/compare.json, DIR/compare.png and each tuning run under DIR/tune-DSE, DIR/tune-DSA.
Each dataset is validated with the repetitions its tuning used (with --reps auto, the count
chosen on that dataset; settings.reps in compare.json is then {dataset: count}).
"""

import argparse
import json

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
from odobench.estimator.noise import TABLE1
from odobench.optimize.report.compare_figures import comparison_figure
from odobench.optimize.report.views import EXPECTED
from odobench.optimize.tuning.results import ComparisonResult
from odobench.optimize.tuning.tune import tune, validate
from odobench.sim.datasets import Dataset, load_dataset
from odobench.sim.drive import default_vehicle
from odobench.sim.files import write_json_atomic
from odobench.sim.sensors.config import SensorConfig

DATASETS = ("DSE", "DSA")
TABLES = (  # criterion key, table title
    ("e_rp", "e_rp (m/m)"),
    ("lost_share", "lost share"),
    ("nis_mean", "mean NIS"),
    ("nees_mean", "mean NEES of v, ω, β"),
)


def main(argv=None) -> int:
    p = ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--sensors", required=True, metavar="CFG")
    add_out_arg(p)
    add_json_arg(p)
    add_cache_arg(p)
    add_tuning_args(p)
    args = p.parse_args(argv)
    config = SensorConfig.parse(args.sensors)
    settings = settings_from_args(args)
    out = output_dir(args.out)
    r_xy = default_vehicle().geometry.r_xy
    cases = {d: load_dataset(Dataset(d), cache=args.cache).cases for d in DATASETS}

    tuned, tuning, reps = {}, {}, {}
    for d in DATASETS:
        outcome = tune(cases[d], config, settings, r_xy=r_xy, dataset=d, progress=not args.json)
        (out / f"tune-{d}").mkdir(parents=True, exist_ok=True)
        write_json_atomic(out / f"tune-{d}" / "result.json", outcome.record.to_json())
        tuned[d] = outcome.record.sigmas
        tuning[d] = {"wall_s": outcome.record.wall_s, "filter_steps": outcome.record.filter_steps}
        reps[d] = outcome.record.reps  # with --reps auto, what that dataset's band needs
    candidates = {"table1": TABLE1.tuned(), "DSE-tuned": tuned["DSE"], "DSA-tuned": tuned["DSA"]}
    validation = {}
    for on in ("DSA", "DSE"):  # each validated with the repetitions chosen on it
        ev = validate(
            cases[on],
            config,
            np.stack(list(candidates.values())),
            reps=reps[on],
            seed=settings.seed,
            r_xy=r_xy,
        )
        validation[on] = {name: ev.criteria.row(k) for k, name in enumerate(candidates)}
    fixed = len(set(reps.values())) == 1
    result = ComparisonResult(
        sensors=config.name,
        tuning=tuning,
        validation=validation,
        chi2_expectations=EXPECTED,
        settings={
            "particles": settings.particles,
            "iterations": settings.iterations,
            "reps": reps["DSE"] if fixed else dict(reps),
            "seed": settings.seed,
        },
    )
    report = result.to_json()
    write_json_atomic(out / "compare.json", report)
    comparison_figure(
        validation, out / "compare.png", f"{config.name}: tuned on DSE vs DSA, held-out noise"
    )
    if args.json:
        print(json.dumps(report, indent=2))
        return 0
    for d in DATASETS:
        steps_m = tuning[d]["filter_steps"] / 1e6
        print(f"tuning on {d}: {tuning[d]['wall_s']:.0f} s, {steps_m:.0f} M filter-steps")
    print(f"effort DSE / DSA: {result.effort_ratio}")
    for key, title in TABLES:
        if key in EXPECTED:
            title = f"{title} (χ² {EXPECTED[key]:g})"
        print(f"{title:24}{'table1':>11}{'DSE-tuned':>11}{'DSA-tuned':>11}")
        for on in ("DSA", "DSE"):
            row = validation[on]
            print(f"  validated on {on:8}" + "".join(f"{row[k][key]:>11.4g}" for k in candidates))
    return 0
