"""The budget study: how the tuning criterion converges over seeds, and what half or twice
the default PSO iterations or noise repetitions give on held-out noise.

    odobench budget --out runs/budget [--sensors real-um7] [--seeds 5]
        [--particles 16 --iters 20 --reps 8 --seed 0 --optimizer pso|cmaes|random]
        [--json] [--cache DIR]

--iters and --reps are the default budget. Per seed k (a tuning seed and its noise streams):
tune on DSE with twice the iterations (each optimizer with one seed passes through the
shorter runs, so its best σ's after half, default and twice the iterations are those runs'
results), and tune with half and twice the repetitions at the default iterations; validate
all five budgets' σ's together on the seed's validation noise of DSA and DSE (--reps
repetitions, paired).
Reported per budget: the median and 90 % interval over seeds of the validated e_rp, the
filter-steps and wall time the tuning took (up to that iteration), and the paired ratio of
e_rp to the default budget's.

Writes DIR/budget.json, DIR/budget.md (the table), DIR/convergence.png (best tuning criterion
against iteration and filter-steps, per seed and median), DIR/budget.png and each tuning run
under
DIR/seed-K/tune-iters-x2|tune-reps-half|tune-reps-x2/result.json.
"""

import json
from dataclasses import replace

from odobench.commands.common import (
    ArgumentParser,
    add_cache_arg,
    add_json_arg,
    add_out_arg,
    add_seeds_arg,
    add_tuning_args,
    add_world_arg,
    output_dir,
    seed_list,
    settings_from_args,
    world_from_args,
)
from odobench.optimize.report.markdown import format_interval
from odobench.optimize.studies import budget
from odobench.sim.datasets import VALIDATED_ON
from odobench.sim.sensors.config import SensorConfig


def main(argv=None) -> int:
    p = ArgumentParser(description=__doc__)
    p.add_argument("--sensors", default="real-um7", metavar="CFG", help="sensor configuration")
    add_seeds_arg(p)
    add_out_arg(p)
    add_json_arg(p)
    add_cache_arg(p)
    add_world_arg(p)
    add_tuning_args(p, reps_auto=False)
    args = p.parse_args(argv)
    config = SensorConfig.parse(args.sensors)
    settings = settings_from_args(args)
    world = world_from_args(args)
    seeds = tuple(seed_list(args))
    spec = budget.BudgetSpec(  # checks the doubled budget before the run directory is claimed
        configs=(config,),
        settings=settings,
        seeds=seeds,
        world=world,
        out=args.out,
        cache=args.cache,
    )
    report = budget.run(replace(spec, out=output_dir(args.out))).to_json()
    if args.json:
        print(json.dumps(report, indent=2))
        return 0
    print(f"== {config.name}: {len(seeds)} seeds, median [90 % interval] over seeds")
    for name, b in report["budgets"].items():
        cells = "  ".join(
            f"e_rp on {on} {format_interval(b['validation'][on]['e_rp'])} "
            f"(× {format_interval(b['paired_to_default'][on]['ratio'])} of default)"
            for on in VALIDATED_ON
        )
        print(
            f"{name:8} {b['iterations']:>4} it × {b['reps']:>3} reps: "
            f"{b['filter_steps']['median'] / 1e6:.0f} M steps, {b['wall_s']['median']:.0f} s; "
            + cells
        )
    return 0
