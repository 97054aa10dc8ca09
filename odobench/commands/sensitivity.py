"""The paper's sensitivity analysis in full: every sensor-class cell tuned on DSE and on DSA
and validated on both, a second seed on a subset, and the report with the paper's findings.

    odobench sensitivity --out runs/sensitivity [--wheel 1-5 --steer 1-5 --gyro 1-8]
        [--seed 0 --second-seed 1 --subset W3-S3] [--particles 16 --iters 20 --reps 8]
        [--workers N | --scheduler tcp://HOST:PORT] [--report-only] [--json]

Two sweeps (``odobench sweep``'s tasks, resumable: running the command again runs only what
has no result yet): DIR/seed-S, the grid at S = --seed, and DIR/seed-S2, the cells of
--subset's wheel and steering classes at every gyro class of the grid at S2 = --second-seed
(the seed band: how far another seed moves a number). The subset's cells run first, at both
seeds, so that a partial run already has its seed band. Then, from whatever results exist (a
partial run says how many cells it holds): DIR/results.csv (the grid's rows),
DIR/seed_variation.csv (the subset's rows of both seeds), DIR/sweep_DSA.png and
DIR/sweep_DSE.png (the paper's Fig. 18 and 19), DIR/report.md (findings (a)–(e) of section
VII.A.2 with verdicts, the variance shares, the seed band, the cells whose paired ratios lie
beyond it, each traced to the σ that makes it (``odobench attribute``'s swaps, kept in
DIR/attributions/, with the command that reruns it), the cheapest classes for
1 %, 0.3 % and 0.1 % e_r,p) and DIR/sensitivity.json (the same, with every run's wall time,
versions and the machine). --report-only writes them without running a sweep task (it traces
the cells beyond the band that have no record yet: seconds each, after the kernel's compile
where it has none). DIR is the publication: copied whole, the trace commands still run in it.
"""

import json
import re
import sys

from odobench.commands.common import (
    JSON_FORMAT_VERSION,
    ArgumentParser,
    add_json_arg,
    add_out_arg,
    add_tuning_args,
    add_world_arg,
)
from odobench.errors import OdobenchError
from odobench.optimize.studies.sensitivity import SensitivitySpec, run
from odobench.optimize.tuning.sweep import SweepSpec, parse_classes
from odobench.optimize.tuning.tunings import OPTIMIZED
from odobench.progress import say
from odobench.sim.sensors.config import GYRO_CLASSES, STEERING_CLASSES, WHEEL_PPR

SUBSET = re.compile(r"W(\d{1,2})-S(\d{1,2})")


def specs(args) -> tuple[SweepSpec, SweepSpec]:
    """The grid's sweep and the seed-band subset's."""
    budget = dict(
        tune_on=OPTIMIZED,
        particles=args.particles,
        iterations=args.iters,
        reps=args.reps,
        optimizer=args.optimizer,
        world=args.world,
    )
    grid = SweepSpec(
        wheel=tuple(parse_classes(args.wheel, "wheel", WHEEL_PPR)),
        steer=tuple(parse_classes(args.steer, "steer", STEERING_CLASSES)),
        gyro=tuple(parse_classes(args.gyro, "gyro", GYRO_CLASSES)),
        seed=args.seed,
        **budget,
    )
    m = SUBSET.fullmatch(args.subset.strip())
    if not m:
        raise OdobenchError(f"--subset must look like W3-S3, got {args.subset!r}")
    w, s = int(m.group(1)), int(m.group(2))
    if w not in WHEEL_PPR or s not in STEERING_CLASSES:
        raise OdobenchError(f"--subset {args.subset}: no such wheel or steering class")
    if w not in grid.wheel or s not in grid.steer:
        raise OdobenchError(f"--subset {args.subset}: not among the grid's classes")
    if args.second_seed == args.seed:
        raise OdobenchError("--second-seed must differ from --seed (it measures their spread)")
    subset = SweepSpec(wheel=(w,), steer=(s,), gyro=grid.gyro, seed=args.second_seed, **budget)
    return grid, subset


def main(argv=None) -> int:
    p = ArgumentParser(description=__doc__)
    add_out_arg(p, help="run directory")
    add_world_arg(p)
    p.add_argument("--wheel", help="wheel classes, e.g. 1,5 or 1-5 (default all)")
    p.add_argument("--steer", help="steering classes (default all)")
    p.add_argument("--gyro", help="gyro classes (default all)")
    p.add_argument(
        "--subset", default="W3-S3", help="wheel and steering class of the second seed's cells"
    )
    p.add_argument("--second-seed", type=int, default=1, help="the subset's sweep seed")
    p.add_argument("--scheduler", help="address of an existing Dask scheduler")
    p.add_argument("--workers", type=int, help="LocalCluster workers (default: one per core)")
    p.add_argument(
        "--report-only", action="store_true", help="write the report from the results there"
    )
    add_json_arg(p, help="print the findings as JSON")
    add_tuning_args(p, reps_auto=False, budget=(SweepSpec.iterations, SweepSpec.reps))
    args = p.parse_args(argv)
    grid, subset = specs(args)
    # the command that runs (and resumes) this analysis: without the output-only flags
    given = [str(a) for a in (argv if argv is not None else sys.argv[1:])]
    command = "odobench sensitivity " + " ".join(
        a for a in given if a not in ("--report-only", "--json", "-q", "--quiet")
    )
    study = run(
        SensitivitySpec(
            out=args.out,
            grid=grid,
            subset=subset,
            command=command.strip(),
            report_only=args.report_only,
            workers=args.workers,
            scheduler=args.scheduler,
        )
    )
    result = study.publication
    if args.json:
        print(json.dumps({"format_version": JSON_FORMAT_VERSION, **result}, indent=2))
    else:
        done = result["progress"]
        print(
            f"{done['grid_tasks_done']} of {done['grid_tasks']} grid tasks and "
            f"{done['subset_tasks_done']} of {done['subset_tasks']} subset tasks done"
        )
        for claim in result["findings"]:
            print(f"- {claim['claim']}: {claim['verdict']}")
        say(f"wrote {args.out}/report.md")
    # what a run leaves undone failed (Dask retried it twice; the next run tries again)
    for name in study.failed:
        print(f"failed: {name}", file=sys.stderr)
    return 1 if study.failed else 0
