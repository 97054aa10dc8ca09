"""The sensitivity analysis: tune and validate every sensor-class combination on Dask.

    odobench sweep --out runs/sweep [--wheel 1,5 --steer 1-5 --gyro 3-8]
        [--tune-on DSE|DSA|DSE,DSA] [--particles 16 --iters 20 --reps 8 --seed 0]
        [--optimizer pso|cmaes|random]
        [--scheduler tcp://HOST:PORT | --workers N] [--json]

By default a LocalCluster with one single-threaded worker per core runs the tasks; with
--scheduler (or DASK_SCHEDULER_ADDRESS) they go to an existing cluster. Running the same
command again runs only the tasks that have no result yet. Writes DIR/results.csv,
DIR/report.md and DIR/sweep_DSA.png, DIR/sweep_DSE.png (the paper's Fig. 18/19).
"""

import json
import sys

from odobench.commands.common import (
    JSON_FORMAT_VERSION,
    ArgumentParser,
    add_json_arg,
    add_out_arg,
    add_tuning_args,
    add_world_arg,
)
from odobench.optimize.studies.sweep import SweepStudySpec, run
from odobench.optimize.tuning.sweep import SweepSpec, parse_classes
from odobench.progress import say
from odobench.sim.sensors.config import GYRO_CLASSES, STEERING_CLASSES, WHEEL_PPR


def main(argv=None) -> int:
    p = ArgumentParser(description=__doc__)
    add_out_arg(p, help="sweep directory")
    add_world_arg(p)
    p.add_argument("--wheel", help="wheel classes, e.g. 1,5 or 1-5 (default all)")
    p.add_argument("--steer", help="steering classes (default all)")
    p.add_argument("--gyro", help="gyro classes (default all)")
    p.add_argument("--tune-on", default="DSE", help="DSE, DSA or DSE,DSA")
    p.add_argument("--scheduler", help="address of an existing Dask scheduler")
    p.add_argument("--workers", type=int, help="LocalCluster workers (default: one per core)")
    add_json_arg(p, help="print the run summary and findings")
    add_tuning_args(p, reps_auto=False, budget=(SweepSpec.iterations, SweepSpec.reps))
    args = p.parse_args(argv)
    spec = SweepSpec(
        wheel=tuple(parse_classes(args.wheel, "wheel", WHEEL_PPR)),
        steer=tuple(parse_classes(args.steer, "steer", STEERING_CLASSES)),
        gyro=tuple(parse_classes(args.gyro, "gyro", GYRO_CLASSES)),
        tune_on=tuple(d.strip().upper() for d in args.tune_on.split(",")),
        particles=args.particles,
        iterations=args.iters,
        reps=args.reps,
        seed=args.seed,
        optimizer=args.optimizer,
        world=args.world,
    )
    study = run(SweepStudySpec(spec, args.out, workers=args.workers, scheduler=args.scheduler))
    summary = {
        "format_version": JSON_FORMAT_VERSION,
        **study.summary,
        "findings": study.findings,
    }
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        print(
            f"{summary['ran']} tasks run, {summary['skipped']} already done, "
            f"{len(summary['failed'])} failed, {summary['wall_s']:.0f} s"
        )
        for line in summary["findings"]:
            print(f"- {line}")
        if study.report:
            say(f"wrote {args.out}/results.csv and {study.report}")
    for name, error in summary["failed"].items():
        print(f"failed: {name}: {error}", file=sys.stderr)
    return 1 if summary["failed"] else 0
