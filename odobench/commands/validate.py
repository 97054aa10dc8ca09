#!/usr/bin/env python3
"""Validate noise σ's on a dataset with held-out noise (never the tuning seeds).

odobench validate --sensors real-um7 --sigmas (table1 | DIR/result.json)
    --dataset DSA --seed 0 [--reps 8] [--json] [--cache DIR]

Prints the criteria, the shares of diverged and lost filters, and the filter's consistency:
the mean NIS and the mean NEES of (v, ω, β), each next to its χ² expectation (nis_expected,
nees_expected in the JSON).
"""

import argparse
import json
from pathlib import Path

from odobench.commands.common import (
    ArgumentParser,
    add_cache_arg,
    add_json_arg,
    check_noise_args,
    output_dir,
)
from odobench.optimize.report.views import EXPECTED, export_tum
from odobench.optimize.tuning.evaluation import Evaluator
from odobench.optimize.tuning.results import ValidationResult
from odobench.optimize.tuning.tune import load_sigmas
from odobench.sim.datasets import Dataset, load_dataset
from odobench.sim.drive import default_vehicle
from odobench.sim.sensors.config import SensorConfig


def main(argv=None) -> int:
    p = ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--sensors", required=True, metavar="CFG")
    p.add_argument("--sigmas", required=True, help="table1 or a tune result.json")
    p.add_argument("--dataset", required=True, help="DSA or DSE")
    p.add_argument("--seed", type=int, default=0, help="experiment seed (validation stream)")
    p.add_argument("--reps", type=int, default=8, help="noise repetitions per test case")
    add_json_arg(p)
    p.add_argument(
        "--export-tum",
        type=Path,
        metavar="DIR",
        help="write reference and estimated trajectories (TUM) per test case",
    )
    add_cache_arg(p)
    args = p.parse_args(argv)
    config = SensorConfig.parse(args.sensors)
    check_noise_args(args.reps, args.seed)
    sigmas, label = load_sigmas(args.sigmas)
    if args.export_tum:
        output_dir(args.export_tum, "--export-tum")  # writable before the filtering
    dataset = Dataset.parse(args.dataset).value
    cases = load_dataset(dataset, cache=args.cache, progress=not args.json).cases
    evaluator = Evaluator(
        cases,
        config,
        reps=args.reps,
        seed=args.seed,
        purpose="validate",
        r_xy=default_vehicle().geometry.r_xy,
    )
    row = evaluator.evaluate_sigmas(sigmas).criteria.row()
    if args.export_tum:
        export_tum(args.export_tum, evaluator, {"estimate": evaluator.tracks(sigmas[None])[0]})
    if args.json:
        expected = {f"{key.removesuffix('_mean')}_expected": v for key, v in EXPECTED.items()}
        print(json.dumps(ValidationResult(row, expected).to_json(), indent=2))
        return 0
    print(
        f"{config.name}, σ's from {label}, validated on {dataset} ({len(cases)} test cases × "
        f"{args.reps} repetitions of held-out noise, seed {args.seed}):"
    )
    for key, value in row.items():
        expectation = f"  (χ² expectation {EXPECTED[key]:g})" if key in EXPECTED else ""
        print(f"  {key:22}{value:.4g}{expectation}")
    return 0
