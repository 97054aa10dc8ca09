"""The error budget: what each error source of a world costs the DSE-tuned odometry on DSA.

    odobench errorbudget --sensors real-um7 --out runs/errorbudget [--world realistic]
        [--seeds 3 --seed 0] [--particles 16 --iters 20 --reps 8 --optimizer pso]
        [--scheduler tcp://HOST:PORT | --workers N] [--json] [--cache DIR]

For the whole world, the paper's world (the class noise alone) and every source the world
switches on, alone and left out: tune on DSE with PSO, validate on DSA's held-out noise, per
seed (the entries of a seed share their noise), and validate each entry with the σ's the whole
world's tuning of that seed found (the source's cost at fixed σ's). Tasks run on Dask (a
LocalCluster by default); a stopped run resumes from DIR/tasks/ and DIR/fixed/. Writes
DIR/errorbudget.json (medians with 90 % intervals over seeds, each seed's values, paired
ratios), DIR/errorbudget.md and DIR/errorbudget.png.
"""

import json
import shlex
import sys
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
from odobench.optimize.studies import errorbudget
from odobench.progress import say
from odobench.sim.sensors.config import SensorConfig
from odobench.sim.world import SOURCES


def main(argv=None) -> int:
    p = ArgumentParser(description=__doc__)
    p.add_argument("--sensors", default="real-um7", metavar="CFG", help="sensor configuration")
    add_out_arg(p, help="run directory")
    add_world_arg(p)
    add_seeds_arg(p)
    p.add_argument(
        "--sources",
        help=f"only these of the world's sources, comma-separated ({', '.join(SOURCES)}); "
        "none: the whole world and the paper's alone (a prediction of the vehicle)",
    )
    p.add_argument("--scheduler", help="address of an existing Dask scheduler")
    p.add_argument("--workers", type=int, help="LocalCluster workers (default: one per core)")
    add_json_arg(p)
    add_cache_arg(p)
    add_tuning_args(p, reps_auto=False)
    p.set_defaults(seeds=3)
    args = p.parse_args(argv)
    if args.sources == "none":
        sources = ()
    elif args.sources:
        sources = tuple(s.strip() for s in args.sources.split(",") if s.strip())
    else:
        sources = None
    given = sys.argv[2:] if argv is None else argv
    spec = errorbudget.ErrorBudgetSpec(  # checks the sources before the directory is claimed
        config=SensorConfig.parse(args.sensors),
        world=world_from_args(args),
        settings=settings_from_args(args),
        seeds=tuple(seed_list(args)),
        out=args.out,
        sources=sources,
        scheduler=args.scheduler,
        workers=args.workers,
        cache=args.cache,
        command="odobench errorbudget " + shlex.join(given),
    )
    done = errorbudget.run(replace(spec, out=output_dir(args.out)))
    if args.json:
        print(json.dumps(done.report, indent=2))
        return 0
    for label, row in done.report["entries"].items():
        m, f = row["metrics"], row["fixed"]["metrics"]
        print(
            f"{label:28} end position {format_interval(m['end_pos_mean_m'])} m "
            f"(the whole world's σ's: {format_interval(f['end_pos_mean_m'])}), "
            f"orientation {format_interval(m['end_yaw_mean_deg'])}° "
            f"({format_interval(f['end_yaw_mean_deg'])})"
        )
    say(f"wrote {done.markdown}, {done.figure} and {spec.out}/errorbudget.json")
    return 0
