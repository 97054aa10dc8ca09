#!/usr/bin/env python3
"""Tune on DSE and on DSA with the same PSO budget, validate both (and Table 1) on both
datasets with held-out noise, over several seeds: the paper's Fig. 18/19 per sensor
configuration, and its claim that DSE cuts the tuning effort without losing accuracy.

    odobench compare --out runs/compare [--sensors real-um7 --sensors real-bno055]
        [--seeds 5] [--particles 16 --iters 20 --reps 8 --seed 0] [--json] [--cache DIR]

Seed k (--seed, --seed + 1, …) is a tuning seed and its noise streams (tuning and
validation). Per configuration and seed: tune on DSE and on DSA, then validate Table 1 and
both tuned σ's together on the seed's validation noise of DSA and of DSE (common random
numbers: the DSE/DSA ratio per seed is paired). Reported per validation set and candidate:
the median and 90 % bootstrap interval over seeds of each metric; the paired ratio
e_rp(DSE-tuned) / e_rp(DSA-tuned) and the share of seeds with it ≤ 1.2; the tuning cost.

Writes DIR/compare.json, DIR/compare-CFG.png and each tuning run under
DIR/CFG/seed-K/tune-DSE|tune-DSA/result.json. Each dataset is validated with the repetitions
its tuning used (with --reps auto, the count chosen on that dataset for that seed).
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
from odobench.errors import OdobenchError
from odobench.estimator.noise import TABLE1
from odobench.optimize.report.compare_figures import comparison_figure
from odobench.optimize.report.views import EXPECTED
from odobench.optimize.tuning.results import (
    CANDIDATES,
    COMPARISON_METRICS,
    VALIDATED_ON,
    ComparisonResult,
    SeedComparison,
)
from odobench.optimize.tuning.tune import tune, validate
from odobench.sim.datasets import Dataset, load_dataset
from odobench.sim.drive import default_vehicle
from odobench.sim.files import write_json_atomic
from odobench.sim.sensors.config import SensorConfig

DATASETS = ("DSE", "DSA")
DEFAULT_SENSORS = ("real-um7", "real-bno055")
DEFAULT_SEEDS = 5
MAX_SEEDS = 100


def add_seeds_arg(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--seeds",
        type=int,
        default=DEFAULT_SEEDS,
        help=f"number of seeds (--seed, --seed + 1, …; 1..{MAX_SEEDS})",
    )


def seed_list(args) -> list[int]:
    """--seed … --seed + --seeds − 1, checked (each a valid tuning seed) before any work."""
    if isinstance(args.seeds, bool) or not 1 <= args.seeds <= MAX_SEEDS:
        raise OdobenchError(f"--seeds must be an integer in 1..{MAX_SEEDS}, got {args.seeds!r}")
    seeds = [args.seed + k for k in range(args.seeds)]
    settings = settings_from_args(args)
    for s in (seeds[0], seeds[-1]):
        replace(settings, seed=s)  # raises naming the seed's range
    return seeds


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


def main(argv=None) -> int:
    p = ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument(
        "--sensors",
        action="append",
        metavar="CFG",
        help=f"sensor configuration (repeatable; default: {' and '.join(DEFAULT_SENSORS)})",
    )
    add_seeds_arg(p)
    add_out_arg(p)
    add_json_arg(p)
    add_cache_arg(p)
    add_tuning_args(p)
    args = p.parse_args(argv)
    names = list(dict.fromkeys(args.sensors or DEFAULT_SENSORS))
    configs = [SensorConfig.parse(name) for name in names]
    settings = settings_from_args(args)
    seeds = seed_list(args)
    out = output_dir(args.out)
    r_xy = default_vehicle().geometry.r_xy
    cases = {d: load_dataset(Dataset(d), cache=args.cache).cases for d in DATASETS}

    from tqdm import tqdm

    runs = {}
    with tqdm(
        total=len(configs) * len(seeds), desc="compare", unit="seed", disable=args.json
    ) as bar:
        for config in configs:
            runs[config.name] = []
            for s in seeds:
                bar.set_postfix(sensors=config.name, seed=s)
                runs[config.name].append(
                    compare_seed(
                        cases,
                        config,
                        replace(settings, seed=s),
                        r_xy=r_xy,
                        out=out / config.name / f"seed-{s}",
                        progress=not args.json,
                    )
                )
                bar.update(1)
    result = ComparisonResult(
        budget={
            "particles": settings.particles,
            "iterations": settings.iterations,
            "reps": settings.reps,
            "seed": settings.seed,
        },
        runs={k: tuple(v) for k, v in runs.items()},
        chi2_expectations=EXPECTED,
    )
    report = result.to_json()
    write_json_atomic(out / "compare.json", report)
    for cfg, entry in report["sensors"].items():
        comparison_figure(
            entry["validation"],
            out / f"compare-{cfg}.png",
            f"{cfg}: tuned on DSE vs DSA, held-out noise, {len(seeds)} seeds",
        )
    if args.json:
        print(json.dumps(report, indent=2))
        return 0
    for cfg, entry in report["sensors"].items():
        print(f"== {cfg}: {len(seeds)} seeds, median [90 % interval] over seeds")
        for d in DATASETS:
            t = entry["tuning"][d]
            print(
                f"tuning on {d}: {t['wall_s']:.0f} s, {t['filter_steps'] / 1e6:.3g} M filter-steps"
            )
        for key in COMPARISON_METRICS:
            print(f"{key:24}" + "".join(f"{c:>28}" for c in CANDIDATES))
            for on in VALIDATED_ON:
                row = entry["validation"][on]
                cells = "".join(f" {_iv(row[c][key]):>27}" for c in CANDIDATES)
                print(f"  validated on {on:8}{cells}")
        for on in VALIDATED_ON:
            pr = entry["paired"][on]
            print(
                f"on {on}: e_rp DSE-tuned / DSA-tuned {_iv(pr['ratio'])}, "
                f"within 20 % in {pr['within_20pct_share']:.0%} of seeds"
            )
    return 0


def _iv(v: dict) -> str:
    return f"{v['median']:.3g} [{v['lo']:.3g}, {v['hi']:.3g}]"
