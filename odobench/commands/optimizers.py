"""The optimizer study: PSO (the paper's), CMA-ES and random search at the same budget, over
seeds and sensor configurations, on the same tuning noise per seed.

    odobench optimizers --out runs/optimizers [--sensors real-um7 --sensors W3-S3-G2 ...]
        [--seeds 5] [--optimizers pso,cmaes,random]
        [--particles 16 --iters 20 --reps 8 --seed 0] [--json] [--cache DIR]

Per configuration and seed k (a tuning seed and its noise streams): tune on DSE with each
optimizer (particles points per iteration × iterations: the same cost evaluations, at reps
repetitions), then validate all their σ's together on the seed's validation noise of DSA and
DSE.
Reported per configuration and optimizer: the median and 90 % interval over seeds of the
final tuning criterion (also relative to the best any optimizer found on that seed) and of
the validated e_rp, their paired ratios to PSO's, and the filter-steps and evaluations each
needed to come within 5 % of the seed's best (over the seeds where it did, and their share).
Filter-steps differ a little at equal evaluations: lost or diverged filters stop early.

Default configurations: real-um7 and, at middle wheel and steering classes, a poor gyro
(W3-S3-G2, ARW 5 °/√h) and a good one (W3-S3-G7, ARW 0.1 °/√h).

Writes DIR/optimizers.json, DIR/optimizers.md (the tables and which optimizer to use: one
that beats PSO on DSA in every configuration, the whole interval of the paired ratio below 1),
DIR/optimizers.png (criterion against filter-steps) and each
tuning run under DIR/CFG/seed-K/tune-OPTIMIZER/result.json.
"""

import json
from dataclasses import replace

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
from odobench.optimize.studies import optimizers
from odobench.optimize.tuning.optimizers import OPTIMIZERS


def main(argv=None) -> int:
    p = ArgumentParser(description=__doc__)
    add_sensors_arg(p, optimizers.DEFAULT_SENSORS)
    add_seeds_arg(p)
    p.add_argument(
        "--optimizers", default=",".join(OPTIMIZERS), help="comma-separated, pso among them"
    )
    add_out_arg(p)
    add_json_arg(p)
    add_cache_arg(p)
    add_world_arg(p)
    add_tuning_args(p, reps_auto=False, optimizer=False)
    args = p.parse_args(argv)
    args.optimizer = optimizers.REFERENCE  # settings_from_args reads it; each run replaces it
    spec = optimizers.OptimizerSpec(  # checks every optimizer before the directory is claimed
        configs=tuple(sensor_configs(args.sensors, optimizers.DEFAULT_SENSORS)),
        settings=settings_from_args(args),
        seeds=tuple(seed_list(args)),
        world=world_from_args(args),
        out=args.out,
        cache=args.cache,
        optimizers=tuple(n.strip() for n in args.optimizers.split(",") if n.strip()),
    )
    report = optimizers.run(replace(spec, out=output_dir(args.out))).to_json()
    if args.json:
        print(json.dumps(report, indent=2))
        return 0
    for cfg, entry in report["sensors"].items():
        print(f"== {cfg}: {len(spec.seeds)} seeds, median [90 % interval] over seeds")
        for name, o in entry["optimizers"].items():
            reach = o["steps_to_within_5pct_of_best"]
            to_best = (
                f"{reach['median'] / 1e6:.3g} M steps to within 5 % of best "
                f"({reach['reached_share']:.0%} of seeds)"
                if reach["median"] is not None
                else "never within 5 % of best"
            )
            print(
                f"{name:7} criterion {format_interval(o['tuning_criterion'])} "
                f"(× {format_interval(o['paired_to_reference']['tuning']['ratio'])} of pso); "
                f"e_rp on DSA {format_interval(o['validation']['DSA']['e_rp'])}; " + to_best
            )
    return 0
