#!/usr/bin/env python3
"""Tune on DSE and on DSA with the same PSO budget, validate both (and Table 1) on both
datasets with held-out noise: the paper's Fig. 18/19 for one sensor configuration, and its
claim that DSE cuts the tuning effort without losing accuracy.

    python scripts/compare_datasets.py --sensors real-um7 --out runs/compare
        [--particles 16 --iters 20 --reps 8 --seed 0] [--json] [--cache DIR]

Writes DIR/compare.json, DIR/compare.png and each tuning run under DIR/tune-DSE, DIR/tune-DSA.
"""

import argparse
import json
from pathlib import Path

import numpy as np

from odobench.commands.common import (
    ArgumentParser,
    add_tuning_args,
    output_dir,
    settings_from_args,
)
from odobench.estimator.noise import TABLE1
from odobench.optimize.report.views import EXPECTED
from odobench.optimize.tuning.tune import tune, validate, write_json_atomic
from odobench.sim.datasets import Dataset, load_dataset
from odobench.sim.drive import default_vehicle
from odobench.sim.figures import pyplot
from odobench.sim.files import save_figure
from odobench.sim.sensors.config import SensorConfig

DATASETS = ("DSE", "DSA")
TABLES = (  # criterion key, table title
    ("e_rp", "e_rp (m/m)"),
    ("lost_share", "lost share"),
    ("nis_mean", "mean NIS"),
    ("nees_mean", "mean NEES of v, ω, β"),
)


def figure(validation: dict, path: Path, title: str) -> None:
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, key, unit in ((axes[0], "e_rp", "m/m"), (axes[1], "e_rtheta_deg_per_m", "°/m")):
        for i, on in enumerate(("DSA", "DSE")):
            for j, (tuned, colour) in enumerate(
                (("table1", "tab:grey"), ("DSE-tuned", "tab:green"), ("DSA-tuned", "tab:pink"))
            ):
                ax.bar(
                    i + (j - 1) * 0.27,
                    validation[on][tuned][key],
                    0.25,
                    color=colour,
                    label=tuned if i == 0 else None,
                )
        ax.set_xticks([0, 1], ["validated on DSA", "validated on DSE"])
        ax.set_yscale("log")
        ax.set_ylabel(f"{key} ({unit})")
        ax.legend()
        ax.grid(alpha=0.3, axis="y")
    fig.suptitle(title)
    fig.tight_layout()
    save_figure(fig, path, dpi=120)
    plt.close(fig)


def main(argv=None) -> int:
    p = ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--sensors", required=True, metavar="CFG")
    p.add_argument("--out", required=True, type=Path, help="run directory")
    p.add_argument("--json", action="store_true")
    p.add_argument("--cache", type=Path, help="Drive cache ($ODOBENCH_CACHE or .cache/drives)")
    add_tuning_args(p)
    args = p.parse_args(argv)
    config = SensorConfig.parse(args.sensors)
    settings = settings_from_args(args)
    out = output_dir(args.out)
    r_xy = default_vehicle().geometry.r_xy
    cases = {d: load_dataset(Dataset(d), cache=args.cache).cases for d in DATASETS}

    tuned, tuning = {}, {}
    for d in DATASETS:
        outcome = tune(cases[d], config, settings, r_xy=r_xy, dataset=d, progress=not args.json)
        (out / f"tune-{d}").mkdir(parents=True, exist_ok=True)
        write_json_atomic(out / f"tune-{d}" / "result.json", outcome.result)
        tuned[d] = np.array(list(outcome.result["sigmas"].values()))
        tuning[d] = {k: outcome.result[k] for k in ("wall_s", "filter_steps")}
    reps = outcome.result["reps"]
    candidates = {"table1": TABLE1.tuned(), "DSE-tuned": tuned["DSE"], "DSA-tuned": tuned["DSA"]}
    validation = {}
    for on in ("DSA", "DSE"):
        ev = validate(
            cases[on],
            config,
            np.stack(list(candidates.values())),
            reps=reps,
            seed=settings.seed,
            r_xy=r_xy,
        )
        validation[on] = {name: ev.criteria.row(k) for k, name in enumerate(candidates)}
    report = {
        "sensors": config.name,
        "tuning": tuning,
        "validation": validation,
        "chi2_expectations": EXPECTED,
        "effort_ratio_DSE_to_DSA": {
            "wall_s": round(tuning["DSE"]["wall_s"] / tuning["DSA"]["wall_s"], 3),
            "filter_steps": round(tuning["DSE"]["filter_steps"] / tuning["DSA"]["filter_steps"], 3),
        },
        "settings": {
            "particles": settings.particles,
            "iterations": settings.iterations,
            "reps": reps,
            "seed": settings.seed,
        },
    }
    write_json_atomic(out / "compare.json", report)
    figure(validation, out / "compare.png", f"{config.name}: tuned on DSE vs DSA, held-out noise")
    if args.json:
        print(json.dumps(report, indent=2))
        return 0
    for d in DATASETS:
        steps_m = tuning[d]["filter_steps"] / 1e6
        print(f"tuning on {d}: {tuning[d]['wall_s']:.0f} s, {steps_m:.0f} M filter-steps")
    print(f"effort DSE / DSA: {report['effort_ratio_DSE_to_DSA']}")
    for key, title in TABLES:
        if key in EXPECTED:
            title = f"{title} (χ² {EXPECTED[key]:g})"
        print(f"{title:24}{'table1':>11}{'DSE-tuned':>11}{'DSA-tuned':>11}")
        for on in ("DSA", "DSE"):
            row = validation[on]
            print(f"  validated on {on:8}" + "".join(f"{row[k][key]:>11.4g}" for k in candidates))
    return 0
