"""Tune on DSE and on DSA with the same budget (PSO, or --optimizer), validate both (and
Table 1) on both datasets with held-out noise, over several seeds: the paper's Fig. 18/19 per
sensor configuration, and its claim that DSE cuts the tuning effort without losing accuracy.

    odobench compare --out runs/compare [--sensors real-um7 --sensors real-bno055]
        [--seeds 5] [--particles 16 --iters 20 --reps 8 --seed 0 --optimizer pso|cmaes|random]
        [--json] [--cache DIR]

Seed k (--seed, --seed + 1, …) is a tuning seed and its noise streams (tuning and
validation). Per configuration and seed: tune on DSE and on DSA, then validate Table 1 and
both tuned σ's together on the seed's validation noise of DSA and of DSE (common random
numbers: the DSE/DSA ratio per seed is paired). Reported per validation set and candidate:
the median and 90 % bootstrap interval over seeds of each metric; the paired ratio
e_rp(DSE-tuned) / e_rp(DSA-tuned) and the share of seeds with it ≤ 1.2; the tuning cost.

Writes DIR/compare.json, DIR/compare.md (the tables and the paper's claims with verdicts),
DIR/compare-CFG.png and each tuning run under DIR/CFG/seed-K/tune-DSE|tune-DSA/result.json
(``optimize.studies.compare``).
"""

import json

from odobench.commands.common import (
    ArgumentParser,
    add_cache_arg,
    add_json_arg,
    add_out_arg,
    add_seeds_arg,
    add_sensors_arg,
    add_tuning_args,
    add_world_arg,
    output_dir,
    seed_list,
    sensor_configs,
    settings_from_args,
    world_from_args,
)
from odobench.optimize.report.markdown import format_interval
from odobench.optimize.studies import compare
from odobench.optimize.studies.common import SeedStudySpec
from odobench.optimize.tuning.results import CANDIDATES, COMPARISON_METRICS
from odobench.sim.datasets import TUNED_ON, VALIDATED_ON


def main(argv=None) -> int:
    p = ArgumentParser(description=__doc__)
    add_sensors_arg(p, compare.DEFAULT_SENSORS)
    add_seeds_arg(p)
    add_out_arg(p)
    add_json_arg(p)
    add_cache_arg(p)
    add_world_arg(p)
    add_tuning_args(p)
    args = p.parse_args(argv)
    spec = SeedStudySpec(
        configs=tuple(sensor_configs(args.sensors, compare.DEFAULT_SENSORS)),
        settings=settings_from_args(args),
        seeds=tuple(seed_list(args)),
        world=world_from_args(args),
        out=output_dir(args.out),
        cache=args.cache,
    )
    report = compare.run(spec).to_json()
    if args.json:
        print(json.dumps(report, indent=2))
        return 0
    for cfg, entry in report["sensors"].items():
        print(f"== {cfg}: {len(spec.seeds)} seeds, median [90 % interval] over seeds")
        for d in TUNED_ON:
            t = entry["tuning"][d]
            print(
                f"tuning on {d}: {t['wall_s']:.0f} s, {t['filter_steps'] / 1e6:.3g} M filter-steps"
            )
        for key in COMPARISON_METRICS:
            print(f"{key:24}" + "".join(f"{c:>28}" for c in CANDIDATES))
            for on in VALIDATED_ON:
                row = entry["validation"][on]
                cells = "".join(f" {format_interval(row[c][key]):>27}" for c in CANDIDATES)
                print(f"  validated on {on:8}{cells}")
        for on in VALIDATED_ON:
            pr = entry["paired"][on]
            print(
                f"on {on}: e_rp DSE-tuned / DSA-tuned {format_interval(pr['ratio'])}, "
                f"within 20 % in {pr['within_20pct_share']:.0%} of seeds"
            )
    return 0
